"""The CP-SAT engine: the bounded-horizon compilation of the qualitative transition system."""

from .compile import DEFAULT_TRANSITIONS, Compilation, Objective, TransitionEncoding
from .encoding import Encoding
from .solve import SolverOptions, count_plans, plan, plan_auto

__all__ = ["DEFAULT_TRANSITIONS", "Compilation", "Encoding", "Objective", "SolverOptions", "TransitionEncoding",
           "count_plans", "plan", "plan_auto"]

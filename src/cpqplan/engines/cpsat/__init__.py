"""The CP-SAT engine: the bounded-horizon compilation of the qualitative transition system."""

from .compile import Compilation, Objective
from .encoding import Encoding
from .solve import SolverOptions, count_plans, plan, plan_auto

__all__ = ["Compilation", "Encoding", "Objective", "SolverOptions", "count_plans", "plan", "plan_auto"]

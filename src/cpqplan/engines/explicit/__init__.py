"""The explicit-state engine: successor generation, QMD heuristics, search, simulation."""

from .planner import PlanResult, plan
from .simulate import Behaviour, simulate

__all__ = ["Behaviour", "PlanResult", "plan", "simulate"]

"""Refinement: continuous numbers for a qualitative plan (docs/refinement.md).

A plan fixes which landmark interval each quantity is in, state by state; ``refine`` chooses, by one convex
(linear) program solved with cvxpy, a value of every quantity in every state, a duration for every transition
and from those a per-action policy (control set-points, expected durations, end conditions), or names the
constraint groups that make the plan numerically infeasible::

    from cpqplan.refine import refine
    result = refine(plan, problem, objective="margin")
    result.status, result.values[3]["level"], result.policy.actions[0].setpoints

``Refiner`` keeps the built problem for re-solves with new parameter values (DPP).
"""

from __future__ import annotations

from .constraints import Group
from .policy import ActionPolicy, Policy, Setpoint
from .problem import Objective, Refinement, Refiner, Violation, optimal_values, refine, refine_or_reason
from .variables import Limits

__all__ = ["ActionPolicy", "Group", "Limits", "Objective", "Policy", "Refinement", "Refiner", "Setpoint",
           "Violation", "optimal_values", "refine", "refine_or_reason"]

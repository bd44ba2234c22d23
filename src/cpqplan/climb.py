"""The Negotiator end to end: plan, refine, execute closed-loop in MuJoCo, report.

``climb("20")`` plans the step with CP-SAT (shortest, cheapest, fewest actions), refines the plan's
numbers with cvxpy (``cpqplan.refine``), executes it on the simulated robot (``cpqplan.execute``) and
returns a ``ClimbReport``: whether it reached the goal or why not, the time to the goal, and the
planned against the observed qualitative states. No plan means no execution.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .domains.negotiator import classify
from .errors import ArgumentError
from .execute import Rollout
from .model.problem import Problem, load_problem
from .refine import Refinement, optimal_values, refine_or_reason
from .robot.executor import execute
from .shipped import negotiator_model
from .solve import solve
from .status import Status
from .units import looks_like_quantity, parse_quantity


@dataclass
class ClimbReport:
    step_height: str
    start: str
    quantitative: bool
    status: Status  # the planner's
    approach: str  # classify's label of the plan, "no climb" without one
    plan_seconds: float
    problem: Problem
    plan: Any = None  # cpqplan.plan.Plan
    refinement: Refinement | None = None
    refinement_error: str = ""  # the refinement solver failed: executed with the plan's own numbers
    rollout: Rollout | None = None

    @property
    def success(self) -> bool:
        return self.rollout is not None and self.rollout.success

    @property
    def refined_values(self) -> list[dict[str, float]] | None:
        """The refinement's per-state numbers when it is optimal (else the executor uses the plan's own)."""
        return optimal_values(self.refinement)

    def summary(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "step_height": self.step_height, "start": self.start, "quantitative": self.quantitative,
            "plan_status": self.status.value, "plan_length": self.plan.length if self.plan else None,
            "approach": self.approach, "plan_seconds": round(self.plan_seconds, 3), "success": self.success}
        if self.refinement_error:
            out["refinement"] = {"status": "failed", "reason": self.refinement_error}
        if self.refinement is not None:
            out["refinement"] = {"status": self.refinement.status,
                                 "total_duration_s": self.refinement.total_duration,
                                 "infeasible": [v.group.label for v in self.refinement.infeasible][:10]}
        if self.rollout is not None:
            out["rollout"] = self.rollout.summary()
        return out


def height_text(text: str, unit: str = "cm") -> str:
    """``20`` is 20 cm (the model's length unit); ``0.2m`` or ``200 mm`` keep their own unit."""
    text = str(text).strip()
    if not looks_like_quantity(text):
        raise ArgumentError(f"{text!r} is not a length (e.g. 20, 20cm or 0.2m)")
    quantity = parse_quantity(text)
    bare = str(quantity.units) == "dimensionless"  # no unit written: the model's unit
    # "10 deg" or "20 percent" are dimensionless too, but not lengths
    if not bare and not quantity.check("[length]"):
        raise ArgumentError(f"{text!r} is not a length")
    if not (math.isfinite(quantity.magnitude) and quantity.magnitude > 0):
        raise ArgumentError(f"{text!r}: a step height must be a positive, finite length")
    return f"{quantity.magnitude:g} {unit}" if bare else text


def plan_climb(step_height: str, *, start: str = "forward", quantitative: bool = True,
               model: str | Path | None = None, workers: int = 1, max_horizon: int = 40,
               refine_plan: bool = True, overrides: dict[str, str] | None = None) -> ClimbReport:
    """Plan and refine the climb of a step of ``step_height`` (``height_text``), without executing it.
    ``start`` is the model's scenario; ``overrides`` sets other parameters (e.g. ``f_length``). One CP-SAT
    worker by default: the same call then returns the same plan every time."""
    path = negotiator_model(model)
    height = height_text(step_height)
    problem = load_problem(path, start, overrides={**(overrides or {}), "h_step": height},
                           quantitative=quantitative)
    began = time.perf_counter()
    result = solve(problem, engine="cpsat", workers=workers, min_actions=True, gentle=True,
                   max_horizon=max_horizon)
    report = ClimbReport(height, start, quantitative, result.status, classify(result.plan).label,
                         time.perf_counter() - began, problem, result.plan)
    if result.plan is not None and refine_plan:
        report.refinement, report.refinement_error = refine_or_reason(result.plan, problem)
    return report


def climb(step_height: str, *, start: str = "forward", quantitative: bool = True, model: str | Path | None = None,
          workers: int = 1, max_horizon: int = 40, refine_plan: bool = True, max_time: float = 120.0,
          record: str | Path | None = None, progress: Callable[[str], None] | None = None) -> ClimbReport:
    """Plan, refine (`plan_climb`) and execute the climb of a step of ``step_height``; ``progress`` is told
    each stage as it begins ("plan", then "execute")."""
    tell = progress or (lambda stage: None)
    tell("plan")
    report = plan_climb(step_height, start=start, quantitative=quantitative, model=model, workers=workers,
                        max_horizon=max_horizon, refine_plan=refine_plan)
    if report.plan is None:
        return report
    tell("execute")
    report.rollout = execute(report.plan, report.problem, max_time=max_time, record=record,
                             values=report.refined_values)
    return report

"""The simulated start pose of a planning problem's scenario: where P is, which way the robot faces, the flippers.

The model's initial state gives hd and theta_f as landmarks (``fwd``/``rev``, ``zero``); their values are the
simulated angles. Only the start on flat ground is supported: P at (x0, 0), the base level.
"""

from __future__ import annotations

from typing import Any

from .params import RobotParams
from .world import Pose


def _initial_value(problem: Any, name: str, default: float) -> float:
    qty = problem.model.quantity(name)
    allowed = problem.initial.get(qty.index)
    if allowed is None or not allowed.mags:
        return default
    q = min(allowed.mags)
    k = q // 2
    if q % 2 == 0 and qty.values[k] is not None:
        return float(qty.values[k])
    lo, hi = qty.values[k], qty.values[k + 1]  # an interval: its midpoint
    return default if lo is None or hi is None else (float(lo) + float(hi)) / 2


def initial_pose(problem: Any, params: RobotParams | None = None) -> Pose:
    """The `Pose` of ``problem``'s initial state (``load_problem(...)``); x from params.x0 (or the model's x0)."""
    params = params or RobotParams.from_model(problem.model)
    return Pose(x=params.x0, hd=_initial_value(problem, "hd", 0.0), theta_f=_initial_value(problem, "theta_f", 0.0))

"""What every executor's policy is made of: an action's end-condition `Target`s, the numbers of a plan state
(`plan_value`), a point inside an interval (`interval_point`) and the per-action time-out's constants."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from ..plan import Plan

TIMEOUT_FACTOR = 3.0
TIMEOUT_SLACK = 10.0  # s


@dataclass(frozen=True)
class Target:
    """One quantity of an end condition: reach magnitude ``magnitude`` (or pass it coming from ``before``)."""

    name: str
    index: int
    magnitude: int
    direction: int
    before: int  # magnitude in the state before the action
    before_direction: int
    value: float  # numeric value of the target (witness or landmark / interval midpoint)
    after: int | None = None  # magnitude in the plan's state after the action (None at the plan's end)
    reach: float | None = None  # a number to reach or pass as well: the refined position inside an interval

    @property
    def direction_only(self) -> bool:
        return self.magnitude == self.before


def plan_value(plan: Plan, lms: Mapping[str, tuple[float, ...]], state: int, name: str,
           values: Sequence[Mapping[str, float]] | None = None) -> float:
    """A quantity's number at a plan state: the refined value, else the witness, else the landmark value
    (an interval's midpoint)."""
    if values is not None:
        return values[state][name]
    qty = plan.model.quantity(name)
    if plan.witnesses is not None:
        return qty.to_value(plan.witnesses[state][qty.index])
    q = plan.states[state][qty.index][0]
    values = lms[name]
    return values[q // 2] if q % 2 == 0 else (values[q // 2] + values[q // 2 + 1]) / 2


def interval_point(lo: float, hi: float, direction: int, margin: float) -> float:
    """A point inside (lo, hi) on the side ``direction`` moves to (inc: 3/4, dec: 1/4, std: 1/2)."""
    frac = {1: 0.75, -1: 0.25, 0: 0.5}[direction]
    return min(max(lo + frac * (hi - lo), lo + margin), hi - margin)

"""QMD heuristics (paper section 3.2): distance between magnitude indices to the goal's values.

The QMD of one quantity is ``min |q - g|`` over the goal's magnitudes g (halved, rounded up, for a
discrete quantity, which moves two indices per transition). A quantity at a goal magnitude with the
wrong direction needs at least one more transition, so its QMD is then 1. Each transition changes
every quantity's QMD by at most 1, so MaxQMD is admissible and consistent; TotalQMD is neither.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from ...model.problem import ValueSet
from ...model.quantity import Quantity

State = tuple[tuple[int, int], ...]


def qmd(q: int, d: int, goal: ValueSet, quantity: Quantity) -> int:
    if goal.contains(q, d):
        return 0
    distance = min(abs(q - m) for m in goal.mags)
    if quantity.discrete:
        distance = (distance + 1) // 2
    return max(distance, 1)


def make_heuristic(kind: str, goal: Mapping[int, ValueSet], quantities: tuple[Quantity, ...]
                   ) -> Callable[[State], int]:
    """``max`` (MaxQMD), ``total`` (TotalQMD) or ``zero`` (uniform-cost search)."""
    items = [(i, vs, quantities[i]) for i, vs in goal.items()]
    if kind == "zero":
        return lambda state: 0
    if kind == "max":
        return lambda state: max((qmd(*state[i], vs, qty) for i, vs, qty in items), default=0)
    if kind == "total":
        return lambda state: sum(qmd(*state[i], vs, qty) for i, vs, qty in items)
    raise ValueError(f"unknown heuristic {kind!r} (use max, total or zero)")


ADMISSIBLE = {"max": True, "zero": True, "total": False}

"""The Negotiator step-climbing model (models/negotiator_step.yaml): which approach a plan takes.

The classification reads only the plan's states — where the axle, the flipper tip and the base end
are — never the parameters it was planned with, so it can check that the planner *deduced* the
approach (docs/models/negotiator.md, "Approaches"). It reads any model with the Negotiator's quantities
and landmarks: both shipped models and a user's variant of them.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from ..errors import ModelError
from ..model.conditions import Condition
from ..plan import Plan

# The same region names as the model's conditions, as conditions over one state.
_AXLE_OVER_TOP = "pos_x > xs"
_END_OVER_TOP = "pos_bx > bxs"
_FALL_PREVENTION = "pos_fy = fh and pos_fx > fxs and pos_x > xs and pos_y > hdrop and pos_bx < bxs"
_ON_FLIPPERS = "pos_fy = fy0 and pos_y > y0 and pos_by > by0"
_MOVING = "v != zero"
_TURNING = "hd > fwd and hd < rev"


@dataclass(frozen=True)
class Classification:
    """What a plan does, in the paper's terms."""

    approach: int | None  # 1: front first over the edge; 2: base end first, after standing on the flippers
    # the flipper tip rests on the top while the axle is over it higher than the front may drop, before the base
    # end crosses (the flipper holds the front it will let down)
    fall_prevention: bool
    initial_turn: bool  # the robot turns in place before it first drives
    stands_on_flippers: bool  # the base end is lifted while the robot stands on its flipper tips

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)

    @property
    def label(self) -> str:
        if self.approach is None:
            return "no climb"
        extras = [name for name, on in (("fall prevention", self.fall_prevention),
                                        ("initial turn", self.initial_turn)) if on]
        return f"Approach {self.approach}" + (f" ({', '.join(extras)})" if extras else "")


def classify(plan: Plan | None) -> Classification:
    """The approach ``plan`` takes; ``None`` (no plan) gives approach None."""
    if plan is None:
        return Classification(None, False, False, False)
    model = plan.model
    try:
        conds = {text: model.condition(text) for text in
                 (_AXLE_OVER_TOP, _END_OVER_TOP, _FALL_PREVENTION, _ON_FLIPPERS, _MOVING, _TURNING)}
    except ModelError as exc:
        raise ModelError(f"not a Negotiator model, so its plans have no approach: {exc.reason}",
                         source=model.source) from exc

    def first(text: str) -> int | None:
        return next((i for i in range(len(plan.states)) if _holds(conds[text], plan, i)), None)

    axle, end = first(_AXLE_OVER_TOP), first(_END_OVER_TOP)
    if axle is None and end is None:
        approach = None
    elif end is None or (axle is not None and axle < end):
        approach = 1
    else:
        approach = 2
    moving, turning = first(_MOVING), first(_TURNING)
    prevention = first(_FALL_PREVENTION)
    return Classification(
        approach=approach,
        fall_prevention=prevention is not None and (end is None or prevention < end),
        initial_turn=turning is not None and (moving is None or turning < moving),
        stands_on_flippers=first(_ON_FLIPPERS) is not None,
    )


def _holds(cond: Condition, plan: Plan, i: int) -> bool:
    state = plan.states[i]
    return cond.holds(lambda step, q: state[q])


DIMENSIONS = ("f_length", "b_length", "drop")  # cm: what the thresholds are derived from


@dataclass(frozen=True)
class Thresholds:
    """The step heights where the model's answer changes, derived by hand from the dimensions
    (docs/models/negotiator.md, "Thresholds"): the planner is checked against them, never told them."""

    fall_prevention_above: float  # drop: the front may fall at most this far
    approach1_up_to: float  # min(F, L/2): the flipper must reach over the edge, the base rise 2h
    approach2_up_to: float  # F + L/2: the base must tip back over the corner with the axle on the flippers

    @classmethod
    def of(cls, f_length: float, b_length: float, drop: float) -> Thresholds:
        return cls(drop, min(f_length, b_length / 2), f_length + b_length / 2)

    @classmethod
    def of_model(cls, parameters: Any, source: str | None = None) -> Thresholds:
        """From a compiled model's parameters (pint quantities); ModelError if it is no Negotiator model."""
        missing = [k for k in DIMENSIONS if k not in parameters]
        if missing:
            raise ModelError(f"not a Negotiator model: it has no parameter {', '.join(missing)}", source=source)
        return cls.of(*(float(parameters[k].to("cm").magnitude) for k in DIMENSIONS))

    def expected(self, height: float) -> tuple[int | None, bool]:
        """(approach, fall prevention) the model should give for a step of ``height``."""
        if height > self.approach2_up_to:
            return None, False
        if height > self.approach1_up_to:
            return 2, False
        return 1, height > self.fall_prevention_above

"""Plan -> the generic per-action policy a plant runs (`PlantPolicy`): set-points, feedback holds, end conditions.

For each action (a maximal run of constant control values, `Plan.actions`):

- **set-points**: each control quantity's number in the action: a landmark's value, else the refined value or
  the witness at the action's last state (aimed where the next state has it when the control moves on), else a
  point of the interval on the side its direction moves to, kept two bands inside the interval;
- **holds** (`Hold`): a non-control quantity the plan keeps at a landmark, steady — through the whole action,
  or at the end of the plan's last action (the goal, held for the rest of an episode) — that a control acts on
  through at least one integration (`feedback.influence`), and that is not a function of a quantity already
  held: a feedback law on that control adds to its set-point while the quantity is within ``capture`` of the
  landmark. Its gains start from the command range (the law saturates at the capture's
  edge; the rate term damps over ``DAMPING_TIME``); refinement bounds and the learner tunes them;
- **end condition** (`stages`): the plan's transitions from the state before the action through its states, in
  order, each the magnitudes its non-algebraic quantities change to (`policy.Target`, matched by `matching`),
  then the landmarks they reach from an interval in the next action's first state (what the action's commands,
  held over the interval, bring about). An action spanning a half swing (out of a turning point, through the
  bottom, into the next turning point) is over when the plant has gone through all of it, not when its first
  and last states look alike. Where a control changes in the same transition, the quantities it sets without
  integration (`algebraic`) are left out: they change with the command, not before it;
- **time-out**: none of its own (the run's ``max_time`` bounds it): a plan's qualitative states say nothing of
  how long an action takes.

Nothing here names a quantity of a particular model: every choice comes from the plan and the model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from ..model.compiled import CompiledModel
from ..plan import Plan
from .abstraction import Abstraction, numeric_landmarks
from .feedback import influence
from .targets import Target, interval_point, plan_value

CAPTURE_SHARE = 0.25  # a hold's law runs within this share of the distance to the landmark's nearest neighbour
DAMPING_TIME = 0.2  # s: the rate gain of a PD hold is the error gain times this

CommandRange = Callable[[str], tuple[float, float]]


@dataclass(frozen=True)
class Hold:
    """Feedback holding ``quantity`` at ``target`` through ``control`` (module docstring)."""

    quantity: str
    control: str
    target: float  # the landmark's value (the quantity's unit)
    sign: int  # +1: a larger command moves the quantity up
    order: int  # integrations from the control to the quantity
    kp: float  # command per unit of error
    kd: float  # command per unit/s of the quantity's rate (0 for order < 2)
    capture: float  # |error| within which the law runs
    period: float | None = None  # an angle's period: the error is the shorter way round

    def error(self, value: float) -> float:
        gap = self.target - value
        return gap if self.period is None else math.remainder(gap, self.period)

    def engaged(self, value: float) -> bool:
        return abs(self.error(value)) <= self.capture

    def law(self, value: float, rate: float) -> float:
        return self.sign * (self.kp * self.error(value) - self.kd * rate)


@dataclass
class PlantAction:
    """What the generic executor does during one action and when the action is over."""

    number: int
    start: int
    end: int
    controls: dict[str, str]  # control quantity -> the plan's label
    setpoints: dict[str, float]
    holds: list[Hold] = field(default_factory=list)
    stages: list[list[Target]] = field(default_factory=list)  # the end condition: each stage met in turn
    timeout: float = math.inf  # s


@dataclass
class PlantPolicy:
    """Per-action commands of one plan for a plant (index i = action number i + 1)."""

    actions: list[PlantAction]

    def __len__(self) -> int:
        return len(self.actions)


def setpoint(plan: Plan, lms: Mapping[str, tuple[float, ...]], end: int, name: str, margin: float,
             values: Sequence[Mapping[str, float]] | None = None) -> float:
    """Control ``name``'s number in the action ending at state ``end`` (module docstring)."""
    qty = plan.model.quantity(name)
    mag, direction = plan.states[end][qty.index]
    marks = lms[name]
    if mag % 2 == 0:
        return marks[mag // 2]
    lo, hi = marks[mag // 2], marks[mag // 2 + 1]
    margin = min(margin, (hi - lo) / 4)  # a coarse band on a narrow interval still leaves its middle
    if values is None and plan.witnesses is None:
        return interval_point(lo, hi, direction, margin)
    value = plan_value(plan, lms, end, name, values)
    if direction and end + 1 < len(plan.states):
        ahead = plan_value(plan, lms, end + 1, name, values)
        if (ahead - value) * direction > 0:
            value = ahead
    return min(max(value, lo + margin), hi - margin)


def algebraic(model: CompiledModel, state: Sequence[tuple[int, int]]) -> set[str]:
    """The non-control quantities a control sets without integration in ``state`` (F -> tilt = F / (m g)):
    they change the instant the command does, so no action waits for them."""
    controls = [q.name for q in model.quantities if q.control]
    return {q.name for q in model.quantities if not q.control and any(
        (found := influence(model, state, c, q.name)) is not None and found.order == 0 for c in controls)}


def stages(plan: Plan, start: int, end: int, lms: Mapping[str, tuple[float, ...]],
           values: Sequence[Mapping[str, float]] | None = None) -> list[list[Target]]:
    """The action's end condition as a sequence (module docstring): per transition from the state before the
    action through its states, the magnitudes the non-algebraic quantities change to, then the landmarks they
    reach from an interval in the next action's first state; transitions that change nothing are left out."""
    model = plan.model
    steps = [(s - 1, s, False) for s in range(max(start, 1), end + 1)]
    if end + 1 < len(plan.states):
        steps.append((end, end + 1, True))
    out = []
    for origin, goal, onto_landmark in steps:
        moved = any(plan.states[goal][c.index] != plan.states[origin][c.index] for c in model.quantities if c.control)
        skip = algebraic(model, plan.states[goal]) | algebraic(model, plan.states[origin]) if moved else set()
        targets = []
        for q in model.quantities:
            (m, d), (mb, db) = plan.states[goal][q.index], plan.states[origin][q.index]
            if q.control or q.name in skip or m == mb or (onto_landmark and (mb % 2 == 0 or m % 2 == 1)):
                continue
            after = plan.states[goal + 1][q.index][0] if goal + 1 < len(plan.states) else None
            targets.append(Target(q.name, q.index, m, d, mb, db, plan_value(plan, lms, goal, q.name, values), after))
        if targets:
            out.append(targets)
    return out


def _capture(marks: tuple[float, ...], k: int) -> float:
    """``CAPTURE_SHARE`` of the distance from landmark k to its nearest finite neighbour."""
    gaps = [abs(marks[j] - marks[k]) for j in (k - 1, k + 1) if 0 <= j < len(marks) and math.isfinite(marks[j])]
    return CAPTURE_SHARE * min(gaps) if gaps else math.inf


def holds(plan: Plan, start: int, end: int, last: bool, lms: Mapping[str, tuple[float, ...]],
          command_range: CommandRange, periods: Mapping[str, float] | None = None) -> list[Hold]:
    """The feedback holds of the action from ``start`` to ``end`` (module docstring)."""
    model = plan.model
    out = []
    span = range(max(start - 1, 0), end + 1)
    for q in model.quantities:
        mag, direction = plan.states[end][q.index]
        if q.control or mag % 2 or direction or not math.isfinite(lms[q.name][mag // 2]):
            continue
        if not last and any(plan.states[s][q.index] != (mag, direction) for s in span):
            continue
        if any((tie := influence(model, plan.states[end], h.quantity, q.name)) is not None and tie.order == 0
               for h in out):
            continue  # a function of a quantity already held (u = com sin(phi)): held with it
        for c in (c for c in model.quantities if c.control):
            found = influence(model, plan.states[end], c.name, q.name)
            if found is None or found.order == 0:  # no relation, or the command sets it: nothing to feed back
                continue
            lo, hi = command_range(c.name)
            capture = _capture(lms[q.name], mag // 2)
            kp = max(abs(lo), abs(hi)) / capture if math.isfinite(capture) and capture > 0 else 0.0
            if kp > 0 and math.isfinite(kp):
                out.append(Hold(q.name, c.name, lms[q.name][mag // 2], found.sign, found.order, kp,
                                kp * DAMPING_TIME if found.order >= 2 else 0.0, capture,
                                (periods or {}).get(q.name)))
            break
    return out


def derive_plant_policy(plan: Plan, command_range: CommandRange, abstraction: Abstraction | None = None, *,
                        values: Sequence[Mapping[str, float]] | None = None,
                        periods: Mapping[str, float] | None = None) -> PlantPolicy:
    """The generic `PlantPolicy` of ``plan`` (module docstring); ``command_range`` and ``periods`` are the
    plant's."""
    model = plan.model
    abstraction = abstraction or Abstraction(model)
    lms = numeric_landmarks(model)
    controls = [q.name for q in model.quantities if q.control]
    acts = plan.actions()
    out = []
    for k, action in enumerate(acts):
        points = {n: setpoint(plan, lms, action.end, n, 2 * abstraction.bands[n], values) for n in controls}
        out.append(PlantAction(
            number=action.number, start=action.start, end=action.end, controls=dict(action.controls),
            setpoints=points,
            holds=holds(plan, action.start, action.end, k == len(acts) - 1, lms, command_range, periods),
            stages=stages(plan, action.start, action.end, lms, values)))
    return PlantPolicy(out)

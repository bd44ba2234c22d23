"""The parameter space of a Negotiator plan's policy (docs/learning.md).

Per action of the derived `Policy` (``cpqplan.execute.derive_policy``) the space has

- ``speed``: the track speed set-point (cm/s); for an *arrive* action (zero speed, a position to reach) the
  creep speed ``arrive_speed`` instead, which is what the executor commands there;
- ``flipper``: the flipper target angle (deg);
- ``heading``: the heading target (deg), only for actions that turn;
- ``duration`` (optional, ``durations=True``): the expected duration (s); the executor uses only the
  time-out derived from it (``TIMEOUT_FACTOR * duration + TIMEOUT_SLACK``), so it bounds the action rather
  than steering it.

**With the plan** every parameter ranges over what the plan allows for its control over the action: the hull
of the numeric intervals of the control's magnitudes in the action's states (a refinement's ``ranges``, or the
landmark values of the plan's magnitudes), shrunk at each end by ``margin`` (a fraction of the width, 2 %)
so a value never sits on a landmark the plan does not visit, and grown where needed to hold the derived
(refined) policy's own value, so the learner's first trial is that policy exactly. A control at a landmark
(``v = zero``, ``theta_f = zero``) gives a zero-width, fixed parameter. The speed range is v's converted to a
track speed (``v / cos hd``). The arrive speed ranges over v's values from the state before the action on (the plan's
approach speed) but at least the skill's minimum creep. Durations range over the refinement's
``duration_range`` (capped at ``DURATION_CAP``).

**Without the plan** (the baseline arm, `segment_space`) the policy is ``timed_segments``: as many segments as
the plan has actions, each with a track speed (± the motors' limit, 40 cm/s), a flipper angle (−180..180 deg),
a heading (0..180 deg) and a duration (0..``SEGMENT_CAP``), run one after the other by the same executor and
skills; nothing else of the plan (no states, no end conditions, no ranges) reaches it.

A parameter vector maps to a `Policy` with `dataclasses.replace` on the base policy's `ActionPolicy` records
(`PolicySpace.policy`; a timed segment's ``duration`` is its ``hold``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

from ..execute.abstraction import numeric_landmarks
from ..execute.targets import TIMEOUT_FACTOR, TIMEOUT_SLACK
from ..learn.space import MARGIN, Parameter, PolicySpace, hull, shrink, state_ranges
from .policy import Policy, derive_policy, timed_segments
from .skills import ARRIVE_MIN

FLIPPER_RANGE = (-180.0, 180.0)  # deg, the hinge turns all the way round
HEADING_RANGE = (0.0, 180.0)  # deg, hd is |yaw|
DURATION_CAP = 60.0  # s, the longest expected duration of one plan action the learner may choose
SEGMENT_CAP = 20.0  # s, the longest baseline segment (the plans' actions take 0.5-15 s)
FIELDS = ("speed", "arrive_speed", "flipper", "heading", "duration")


@dataclass
class NegotiatorSpace(PolicySpace):
    """A `PolicySpace` over a Negotiator `Policy`'s set-points (module docstring)."""

    def policy(self, x: Sequence[float]) -> Policy:
        """The base policy with the vector's set-points (``dataclasses.replace`` per action)."""
        if len(x) != len(self.parameters):
            raise ValueError(f"expected {len(self.parameters)} parameters, got {len(x)}")
        changes: dict[int, dict[str, Any]] = {}
        for p, v in zip(self.parameters, x, strict=True):
            v = float(v)
            ch = changes.setdefault(p.index, {})
            if p.field == "duration" and self.base.timed:
                ch["hold"] = v
            elif p.field == "duration":
                ch["expected_duration"] = v
                ch["timeout"] = TIMEOUT_FACTOR * v + TIMEOUT_SLACK
            else:
                ch[p.field] = v
        actions = [replace(a, **changes[i]) if i in changes else a for i, a in enumerate(self.base.actions)]
        return replace(self.base, actions=actions)


def policy_space(plan: Any, *, values: Sequence[Mapping[str, float]] | None = None, refinement: Any = None,
                 policy: Policy | None = None, margin: float = MARGIN,
                 durations: bool = False, v_max: float | None = None) -> NegotiatorSpace:
    """The `PolicySpace` of ``plan`` (module docstring). ``values`` (a refinement's per-state numbers) set the
    derived policy, the initial point; ``refinement`` (a `cpqplan.refine.Refinement`) supplies its ``ranges``
    and ``values`` (and the duration ranges); ``policy`` overrides the derived one."""
    if refinement is not None and getattr(refinement, "values", None) is not None and values is None:
        values = refinement.values
    base = policy or derive_policy(plan, values=values)
    if refinement is not None and getattr(refinement, "ranges", None):
        ranges = refinement.ranges
    else:
        ranges = state_ranges(plan)
    vname = base.speed_quantity
    vmax = v_max if v_max is not None else _landmark_speed(plan.model, vname)
    speed_phys = (-vmax, vmax)
    ref_actions = refinement.policy.actions if refinement is not None and refinement.policy is not None else None

    params: list[Parameter] = []

    def add(index: int, name: str, lo: float, hi: float, initial: float) -> None:
        # the refined set-point is allowed by definition: the executor aims a moving flipper at the next
        # state's value, outside the action's own states, so the box grows to hold it (trial 1 = the policy)
        params.append(Parameter(index, name, min(lo, initial), max(hi, initial), float(initial)))

    for i, act in enumerate(base.actions):
        states = range(act.start, act.end + 1)
        # --- speed (or the arrive creep)
        if act.arrive:
            lo, hi = hull([ranges[s][vname] for s in range(max(act.start - 1, 0), act.end + 1)])
            lo, hi = shrink(lo, hi, margin, speed_phys)
            sign = 1.0 if act.arrive_speed >= 0 else -1.0
            near = min(abs(lo), abs(hi)) if lo * hi > 0 else 0.0  # the slowest approach speed allowed
            fast = max(max(abs(lo), abs(hi)), ARRIVE_MIN)
            slow = min(max(near, ARRIVE_MIN), fast)
            lo, hi = (slow, fast) if sign > 0 else (-fast, -slow)
            add(i, "arrive_speed", lo, hi, act.arrive_speed)
        else:
            cos_h = math.cos(math.radians(act.heading))
            v_lo, v_hi = shrink(*hull([ranges[s][vname] for s in states]), margin, speed_phys)
            lo, hi = (0.0, 0.0) if abs(cos_h) < 0.5 else sorted((v_lo / cos_h, v_hi / cos_h))
            add(i, "speed", lo, hi, act.speed)
        # --- flipper
        add(i, "flipper", *shrink(*hull([ranges[s]["theta_f"] for s in states]), margin, FLIPPER_RANGE),
            act.flipper)
        # --- heading, where the action turns
        if act.turning:
            lo, hi = shrink(*hull([ranges[s]["hd"] for s in range(max(act.start - 1, 0), act.end + 1)]),
                             margin, HEADING_RANGE)
            add(i, "heading", lo, hi, act.heading)
        # --- duration (optional)
        if durations:
            if ref_actions is not None and i < len(ref_actions):
                d_lo, d_hi = ref_actions[i].duration_range
                lo, hi = shrink(d_lo, min(d_hi, DURATION_CAP), margin, (0.0, DURATION_CAP))
            else:
                lo, hi = 0.5 * act.expected_duration, min(2.0 * act.expected_duration, DURATION_CAP)
            add(i, "duration", lo, hi, act.expected_duration)
    return NegotiatorSpace(base, tuple(params), True)


def segment_space(model: Any, n: int, *, v_max: float | None = None) -> NegotiatorSpace:
    """The baseline's space: ``n`` timed segments, each control and the duration over its full physical range
    (module docstring); the initial point is the box's centre."""
    base = timed_segments(model, n)
    vmax = v_max if v_max is not None else _landmark_speed(model, base.speed_quantity)
    params: list[Parameter] = []
    for i in range(n):
        for name, (lo, hi) in (("speed", (-vmax, vmax)), ("flipper", FLIPPER_RANGE), ("heading", HEADING_RANGE),
                               ("duration", (0.0, SEGMENT_CAP))):
            params.append(Parameter(i, name, lo, hi, (lo + hi) / 2))
    return NegotiatorSpace(base, tuple(params), False)


def _landmark_speed(model: Any, vname: str) -> float:
    """The largest finite |landmark value| of the speed quantity (10 without one)."""
    finite = [abs(v) for v in numeric_landmarks(model)[vname] if math.isfinite(v)]
    return max(finite) if finite else 10.0

"""The operational policy of a solved refinement: per action, the control set-points, the expected duration
and the qualitative condition that ends it.

An action (``Plan.actions``: a maximal run of states ``start..end`` with equal control values) is in force
from the moment the previous action's end state holds until the plan reaches ``states[end]``, so it spans
the transitions into its states, ``start-1 .. end-1`` (the first action: ``0 .. end-1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model import constraints as C
from ..plan import Action, Plan
from .variables import Layout


@dataclass(frozen=True)
class Setpoint:
    """One control during one action. ``value`` is what to command: for the rate of a ``deriv`` (a speed)
    the average the refinement realises over the action, distance / duration (``average``); for any other
    control its refined value at the action's last state (the target it moves to or holds)."""

    name: str
    unit: str
    value: float
    low: float  # the control's refined values over the action's states
    high: float
    average: float | None = None


@dataclass(frozen=True)
class ActionPolicy:
    number: int
    start: int
    end: int
    controls: dict[str, str]  # the plan's qualitative control values
    setpoints: dict[str, Setpoint]
    duration: float  # s, the refinement's duration of the action's transitions
    duration_range: tuple[float, float]  # s, what the refined distances allow (inf: no upper bound)
    until: dict[str, str]  # MAG/DIR of the quantities that change during the action, at its end state
    targets: dict[str, float]  # their refined values there


@dataclass
class Policy:
    actions: list[ActionPolicy]

    def action(self, number: int) -> ActionPolicy:
        return self.actions[number - 1]


def action_transitions(action: Action) -> range:
    """The transitions (t: state t -> t+1) an action is in force for."""
    return range(max(action.start - 1, 0), action.end)


def transition_range(L: Layout, x: np.ndarray, t: int) -> tuple[float, float]:
    """Durations transition t can take with the refined values held: the speed bounds (lo*T <= d <= hi*T),
    the rate limits and the minimum duration."""
    lo, hi = L.limits.t_min, math.inf
    for pk, con in L.pairs[t].items():
        if not isinstance(con, C.Deriv):
            continue
        i, f = L.speed_index[(t, pk)], L.speed_factor(con)
        d = x[t + 1, con.x[1]] - x[t, con.x[1]]
        finite = L.speed_finite[(t, pk)]
        for bound, ok, below in ((L.speed_lo.value[i], finite[0], True), (L.speed_hi.value[i], finite[1], False)):
            rate = f * bound
            if not ok or rate == 0:
                continue
            limit = d / rate  # lo*T <= d: T <= d/lo if lo > 0, T >= d/lo if lo < 0 (mirrored for hi)
            if (rate > 0) == below:
                hi = min(hi, limit)
            else:
                lo = max(lo, limit)
    for j, qi in enumerate(L.rated):
        lo = max(lo, abs(x[t + 1, qi] - x[t, qi]) / L.rates.value[j])
    return (lo, max(lo, hi))


def build_policy(L: Layout, x: np.ndarray, durations: list[float]) -> Policy:
    model = L.model
    plan = Plan(model, L.states)
    rate_of = {con.y[1]: con for rule in model.rules for con in rule.constraints if isinstance(con, C.Deriv)}
    out = []
    for action in plan.actions():
        steps = action_transitions(action)
        duration = float(sum(durations[t] for t in steps))
        ranges = [transition_range(L, x, t) for t in steps]
        setpoints = {}
        for ci in model.controls:
            q = model.quantities[ci]
            held = x[action.start:action.end + 1, ci]
            average = None
            if ci in rate_of and duration > 0:
                con = rate_of[ci]
                distance = x[steps.stop, con.x[1]] - x[steps.start, con.x[1]]
                average = float(distance / (L.speed_factor(con) * duration))
            value = average if average is not None else float(x[action.end, ci])
            setpoints[q.name] = Setpoint(q.name, q.unit, value, float(held.min()), float(held.max()), average)
        before = L.states[max(action.start - 1, 0)]
        changing = [q for q in model.quantities if not q.control
                    and any(L.states[t][q.index] != before[q.index] for t in range(action.start, action.end + 1))]
        out.append(ActionPolicy(
            action.number, action.start, action.end, action.controls, setpoints, duration,
            (float(sum(r[0] for r in ranges)), float(sum(r[1] for r in ranges))),
            {q.name: plan.label(action.end, q.index) for q in changing},
            {q.name: float(x[action.end, q.index]) for q in changing}))
    return Policy(out)

"""Does an observed qualitative state satisfy an action's end condition? Tolerant, magnitudes only.

A target is met when the observed magnitude *reached or passed* the planned one, coming from the magnitude the
quantity had before the action (the bands of the abstraction already make "at a landmark" a few mm / 1.5 deg
wide; "passed" keeps a fast quantity, e.g. the flipper moving 2 deg per tick, from jumping over a band, and makes
a conjunction of targets monotone: once each is passed it stays passed while the robot moves on).
Directions are not matched: a finite-difference direction flickers around its dead band, and the skills
deliberately hold still where the plan says ``inc`` (the tipping wait), so a target that only changes a
direction is an instant of the plan, met as soon as the action starts. One shortcut counts as met too: when the
plan enters the target magnitude for one state and goes straight back to a magnitude between it and where the
quantity came from (c2y: (cy0, cyh) -> (cyh, cymax) -> cyh), observing that in-between magnitude (a robot that
drops flat onto the top) meets the target. And a *blip* is optional: when the plan leaves a magnitude for one
state and returns to it in the next (theta_b: zero -> (zero, p90) -> zero, the pitch of a 5 cm step's base end
going up; c2y: cyh -> above -> cyh), observing the magnitude it returns to meets the target, since a robot that
never makes the excursion has not fallen behind the plan (the conjunction's other targets still end the action).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence

from .abstraction import State
from .targets import Target


def target_met(target: Target, observed: int) -> bool:
    if target.direction_only:
        return True
    lo, hi = sorted((target.before, target.magnitude))
    if observed == target.after and (lo < observed < hi or observed == target.before):
        return True  # the plan visits the target for one state and comes straight back: the robot took the shortcut
    if target.magnitude > target.before:
        return observed >= target.magnitude
    return observed <= target.magnitude


def reached(target: Target, value: float) -> bool:
    """Has the observed number passed the target's ``reach`` (if it has one), moving as the target moves?"""
    if target.reach is None:
        return True
    return value >= target.reach if target.magnitude > target.before else value <= target.reach


def unmet(targets: Sequence[Target], state: State, obs: Mapping[str, float] | None = None,
          stale: Collection[str] = ()) -> list[Target]:
    """The targets ``state`` (and the numbers ``obs``, for a target's ``reach``) does not meet yet; targets on a
    ``stale`` quantity (one the model does not define now, `derived.py`) are not waited for."""
    return [t for t in targets if t.name not in stale and (
        not target_met(t, state[t.index][0]) or (obs is not None and not reached(t, obs[t.name])))]


def matches(targets: Sequence[Target], state: State, obs: Mapping[str, float] | None = None,
            stale: Collection[str] = ()) -> bool:
    return not unmet(targets, state, obs, stale)


def goal_holds(goal: dict, state: State) -> bool:
    """``problem.goal`` (quantity index -> ValueSet) on an observed state: magnitudes *and* directions (at rest)."""
    return all(vs.contains(*state[i]) for i, vs in goal.items())

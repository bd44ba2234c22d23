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
drops flat onto the top) meets the target.
"""

from __future__ import annotations

from collections.abc import Sequence

from .abstraction import State
from .policy import Target


def target_met(target: Target, observed: int) -> bool:
    if target.direction_only:
        return True
    lo, hi = sorted((target.before, target.magnitude))
    if lo < observed < hi and observed == target.after:
        return True  # the plan visits the target for one state and comes straight back: the robot took the shortcut
    if target.magnitude > target.before:
        return observed >= target.magnitude
    return observed <= target.magnitude


def unmet(targets: Sequence[Target], state: State) -> list[Target]:
    """The targets ``state`` does not meet yet."""
    return [t for t in targets if not target_met(t, state[t.index][0])]


def matches(targets: Sequence[Target], state: State) -> bool:
    return not unmet(targets, state)


def goal_holds(goal: dict, state: State) -> bool:
    """``problem.goal`` (quantity index -> ValueSet) on an observed state: magnitudes *and* directions (at rest)."""
    return all(vs.contains(*state[i]) for i, vs in goal.items())

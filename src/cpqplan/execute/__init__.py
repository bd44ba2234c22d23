"""Closed-loop execution of plans on the simulated Negotiator (docs/execution.md).

``abstraction`` (observation -> qualitative state), ``policy`` (plan -> per-action set-points and end
conditions), ``matching`` (end conditions and the goal on observed states), ``skills`` (generic low-level skills
and which one runs), ``executor`` (the control loop, failure detection), ``rollout`` (the record, CSV/JSON/plot).
"""

from .abstraction import Abstraction, magnitude_index, numeric_landmarks
from .executor import execute
from .matching import goal_holds, matches, unmet
from .policy import ActionPolicy, Arrive, Policy, Target, derive_policy, timed_segments
from .rollout import Impact, Rollout
from .skills import FlipperServo, SkillChooser, TipWatch

__all__ = [
    "Abstraction",
    "ActionPolicy",
    "Arrive",
    "FlipperServo",
    "Impact",
    "Policy",
    "Rollout",
    "SkillChooser",
    "Target",
    "TipWatch",
    "derive_policy",
    "execute",
    "goal_holds",
    "magnitude_index",
    "matches",
    "numeric_landmarks",
    "timed_segments",
    "unmet",
]

"""Closed-loop execution of plans on a plant (docs/execution.md).

``abstraction`` (observation -> qualitative state), ``targets`` (end conditions, a plan state's numbers),
``matching`` (end conditions and the goal on observed states), ``derived`` (quantities no sensor gives),
``setpoints`` (plan -> the generic per-action policy), ``feedback`` (a control's effect, from the model),
``loop`` (the generic executor over a `cpqplan.plant.Plant`), ``rollout`` (the record, CSV/JSON/plot). The
Negotiator's own executor, policy and skills live with its simulator (`cpqplan.robot.executor`).
"""

from .abstraction import Abstraction, magnitude_index, numeric_landmarks
from .loop import run_plan
from .matching import goal_holds, matches, unmet
from .rollout import Impact, Rollout
from .setpoints import Hold, PlantAction, PlantPolicy, derive_plant_policy
from .targets import Target

__all__ = [
    "Abstraction",
    "Hold",
    "Impact",
    "PlantAction",
    "PlantPolicy",
    "Rollout",
    "Target",
    "derive_plant_policy",
    "goal_holds",
    "magnitude_index",
    "matches",
    "numeric_landmarks",
    "run_plan",
    "unmet",
]

"""The reward of one rollout (docs/learning.md).

    reward = SUCCESS_BONUS·[goal] + PROGRESS·progress + ACTIONS·actions + TIME·speed_bonus
             − PITCH·pitch_penalty − IMPACT·impact_penalty

- ``progress`` in [0, 1]: the largest pos_x reached, as a fraction of the way from x0 to x_goal (pos_x
  beyond x_goal counts as x_goal), less how far the rollout *ends* beyond x_goal, as a fraction of the same
  span: driving through the goal and off the end of the world is not progress;
- ``actions`` in [0, 1]: (last action reached − 1) / (actions − 1), the plan's own measure of progress;
- ``speed_bonus`` in [0, 1], only on success: 1 − time to goal / ``max_time``;
- ``pitch_penalty`` in [0, 1]: the peak |pitch| above ``PITCH_FREE`` (45 deg: the 20 cm climb peaks at 39),
  as a fraction of the way to the tip-over limit (75 deg);
- ``impact_penalty`` in [0, 1]: the peak landing speed of P as a fraction of the fall-impact limit
  (0.99 m/s), capped at 1.

With the weights below a failure scores at most PROGRESS + ACTIONS = 60 and a success at least
SUCCESS_BONUS + PROGRESS + ACTIONS − PITCH − IMPACT = 140, so every success outranks every failure; among
failures the reward grows with the distance covered and the actions completed, which is what a sampler can
climb.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from .params import TIP_PITCH

SUCCESS_BONUS = 100.0
PROGRESS = 30.0
ACTIONS = 30.0
TIME = 10.0
PITCH = 10.0
IMPACT = 10.0
PITCH_FREE = 45.0  # deg
IMPACT_LIMIT = 0.99  # m/s (sqrt(2 g 5 cm), the executor's fall-impact limit)


@dataclass(frozen=True)
class RewardParts:
    success: bool
    progress: float
    actions: float
    speed_bonus: float
    pitch_penalty: float
    impact_penalty: float

    @property
    def total(self) -> float:
        return (SUCCESS_BONUS * self.success + PROGRESS * self.progress + ACTIONS * self.actions
                + TIME * self.speed_bonus - PITCH * self.pitch_penalty - IMPACT * self.impact_penalty)


def reward_parts(rollout: Any, *, n_actions: int, x0: float, x_goal: float, max_time: float = 120.0,
                 impact_limit: float = IMPACT_LIMIT, timed: bool = False) -> RewardParts:
    """The components of the reward of ``rollout`` (a `cpqplan.execute.Rollout`); ``x0``, ``x_goal`` in cm.
    ``timed``: the policy is timed segments (no plan), whose count says nothing of progress: ``actions``
    repeats ``progress``, so both arms are scored on the same 0..60 failure scale."""
    pos = rollout.series.get("pos_x")
    reached = float(pos.max()) if pos is not None and len(pos) else x0
    span = x_goal - x0
    overshoot = max(float(pos[-1]) - x_goal, 0.0) if pos is not None and len(pos) else 0.0
    progress = 0.0 if span == 0 else min(max((reached - x0) / span, 0.0), 1.0) - min(overshoot / span, 1.0)
    progress = max(progress, 0.0)
    if timed:
        actions = progress
    else:
        actions = 1.0 if n_actions <= 1 else min(max((rollout.last_action - 1) / (n_actions - 1), 0.0), 1.0)
    speed = 0.0
    if rollout.success and rollout.time_to_goal is not None and max_time > 0:
        speed = min(max(1.0 - rollout.time_to_goal / max_time, 0.0), 1.0)
    pitch = min(max((rollout.peak_pitch - PITCH_FREE) / (TIP_PITCH - PITCH_FREE), 0.0), 1.0)
    impact_value = rollout.peak_impact
    impact = 0.0 if not math.isfinite(impact_value) else min(max(impact_value / impact_limit, 0.0), 1.0)
    return RewardParts(bool(rollout.success), progress, actions, speed, pitch, impact)


def reward(rollout: Any, *, n_actions: int, x0: float, x_goal: float, max_time: float = 120.0,
           impact_limit: float = IMPACT_LIMIT, timed: bool = False) -> float:
    """The scalar reward (module docstring)."""
    return reward_parts(rollout, n_actions=n_actions, x0=x0, x_goal=x_goal, max_time=max_time,
                        impact_limit=impact_limit, timed=timed).total

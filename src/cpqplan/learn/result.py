"""What a learning run gives back: the outcome, the best point and the sampler's record."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .sampler import Sampler, Trial
from .space import PolicySpace


@dataclass
class LearnResult:
    success: bool
    trials: int | None  # trials to the first success (1-based, in the sampler's fixed order); None: none
    count: int  # trials counted
    best_params: dict[str, float]
    best_vector: list[float]
    best_reward: float
    history: list[float]  # reward per counted trial
    space: PolicySpace
    sampler: Sampler
    wall_time: float = 0.0
    evaluations: int = 0  # rollouts simulated (>= count with a pool: a success ends a round early)
    records: list[Trial] = field(default_factory=list)

    @property
    def trials_per_second(self) -> float:
        return self.evaluations / self.wall_time if self.wall_time > 0 else 0.0

    def policy(self) -> Any:
        """The best point's `Policy`."""
        return self.space.policy(self.best_vector)

    def summary(self) -> dict[str, Any]:
        return {"success": self.success, "trials": self.trials, "count": self.count,
                "best_reward": round(self.best_reward, 3), "with_plan": self.space.with_plan,
                "wall_time_s": round(self.wall_time, 2), "evaluations": self.evaluations,
                "trials_per_second": round(self.trials_per_second, 3)}

    @classmethod
    def of(cls, sampler: Sampler, space: PolicySpace, evaluations: int) -> LearnResult:
        """The result of a finished ``sampler`` over ``space`` (``evaluations``: rollouts simulated)."""
        best = sampler.best
        return cls(success=sampler.success_trial is not None, trials=sampler.success_trial, count=sampler.count,
                   best_params=space.as_dict(best.x) if best else {}, best_vector=list(best.x) if best else [],
                   best_reward=best.reward if best else float("-inf"), history=sampler.rewards_history,
                   space=space, sampler=sampler, wall_time=sampler.wall_time, evaluations=evaluations,
                   records=list(sampler.trials))

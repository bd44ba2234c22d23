"""Trial-and-error learning of a plan's policy on the simulated robot (the seed paper's last stage).

``learn(plan, problem, values=refinement.values, robot=perturbed_params)`` searches the policy's set-points
(`space.PolicySpace`: with the plan, the ranges the plan allows; without it, the controls' full physical
ranges) by Metropolis–Hastings (`sampler.Sampler`) on the reward of closed-loop rollouts (`reward.reward`),
stopping at the first success or the trial budget. `perturb` samples robot perturbations (friction, COM,
flipper torque). docs/learning.md has the details and the measurements.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..arguments import whole
from ..robot import RobotParams
from .perturb import Perturbation, perturb, sample_perturbation
from .reward import RewardParts, reward, reward_parts
from .sampler import Evaluation, RolloutEvaluator, Sampler, Trial
from .space import Parameter, PolicySpace, policy_space, segment_space, state_ranges

__all__ = [
    "Evaluation",
    "LearnResult",
    "Parameter",
    "Perturbation",
    "PolicySpace",
    "RewardParts",
    "RolloutEvaluator",
    "Sampler",
    "Trial",
    "learn",
    "perturb",
    "policy_space",
    "reward",
    "reward_parts",
    "sample_perturbation",
    "segment_space",
    "state_ranges",
]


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


def learn(plan: Any, problem: Any, *, values: Sequence[Mapping[str, float]] | None = None,
          robot: RobotParams | None = None, budget: int = 200, chains: int = 4, seed: int = 0,
          with_plan: bool = True, workers: int = 1, refinement: Any = None, start: str | None = None,
          temperature: float | None = None, step: float | None = None, max_time: float = 60.0,
          durations: bool = False, resume: str | Path | None = None, save: str | Path | None = None,
          executor: str = "processes", scheduler: str | None = None,
          on_trial: Callable[[Trial], None] | None = None) -> LearnResult:
    """Search the policy of ``plan`` on ``robot`` (default: the nominal robot of ``problem``) for a success.

    ``values``/``refinement`` give the starting set-points (and, with a refinement, its ranges and duration
    ranges); ``start`` is ``"policy"`` (default with the plan: the derived policy's point), ``"random"``
    (default without the plan: uniform in the space) or ``"centre"``; ``workers`` > 1 evaluates each round in
    local processes (``executor="processes"``) or on Dask (``executor="dask"``, ``scheduler``), with the same
    trial count as serial. Without the plan (``with_plan=False``) the space is `segment_space`: as many timed
    segments as the plan has actions, the track speed up to the motors' limit. ``resume`` loads a sampler saved
    for this same plan and robot and continues it to ``budget`` trials in all, with the saved run's chains,
    seed, temperature, step and start (those arguments are then not used); ``save`` writes the sampler's state
    (JSON) at the end; ``on_trial`` sees every counted trial (progress output). An argument it cannot take is
    an ArgumentError; a saved sampler that is damaged or of another plan, a DataFileError.
    """
    from .sampler import STEP, TEMPERATURE

    whole("budget", budget)
    robot = robot or RobotParams.from_model(problem.model)
    if with_plan:
        space = policy_space(plan, values=values, refinement=refinement, durations=durations, v_max=robot.v_max * 100)
    else:
        space = segment_space(plan.model, len(plan.actions()), v_max=robot.max_track_speed * 100)
    if resume is not None:
        sampler = Sampler.load(space, resume)
    else:
        sampler = Sampler(space, chains=chains, seed=seed, start=start or ("policy" if with_plan else "random"),
                          temperature=TEMPERATURE if temperature is None else temperature,
                          step=STEP if step is None else step)
    with RolloutEvaluator(plan, problem, space, robot, max_time=max_time, workers=workers, executor=executor,
                          scheduler=scheduler) as evaluator:
        sampler.run(evaluator, budget, on_trial)
    if save is not None:
        sampler.save(save)
    best = sampler.best
    return LearnResult(
        success=sampler.success_trial is not None, trials=sampler.success_trial, count=sampler.count,
        best_params=space.as_dict(best.x) if best else {}, best_vector=list(best.x) if best else [],
        best_reward=best.reward if best else float("-inf"), history=sampler.rewards_history, space=space,
        sampler=sampler, wall_time=sampler.wall_time, evaluations=sampler.evaluations, records=list(sampler.trials))

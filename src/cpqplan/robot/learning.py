"""Trial-and-error learning of a Negotiator plan's policy on the simulated robot (the seed paper's last stage).

``learn(plan, problem, values=refinement.values, robot=perturbed_params)`` searches the policy's set-points
(`policy_space.NegotiatorSpace`: with the plan, the ranges the plan allows; without it, the controls' full
physical ranges) by Metropolis–Hastings (`cpqplan.learn.Sampler`) on the reward of closed-loop rollouts
(`reward.reward`), stopping at the first success or the trial budget. `perturb` samples robot perturbations
(friction, COM, flipper torque). docs/learning.md has the details and the measurements.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..arguments import whole
from ..learn.result import LearnResult
from ..learn.sampler import Evaluation, Sampler, Trial
from ..learn.space import PolicySpace
from .params import RobotParams
from .policy_space import policy_space, segment_space
from .reward import reward_parts


def _evaluate(ctx: dict[str, Any], x: Sequence[float]) -> Evaluation:
    """One trial: the rollout of ``x``'s policy (a job for `cpqplan.jobs`; ``ctx`` is the evaluator's context)."""
    from .executor import execute

    space: PolicySpace = ctx["space"]
    began = time.perf_counter()
    rollout = execute(ctx["plan"], ctx["problem"], policy=space.policy(x), params=ctx["robot"],
                      max_time=ctx["max_time"])
    parts = reward_parts(rollout, n_actions=len(space.base), x0=ctx["x0"], x_goal=ctx["x_goal"],
                         max_time=ctx["max_time"], timed=space.base.timed)
    pos = rollout.series.get("pos_x")
    return Evaluation(parts.total, bool(rollout.success), rollout.reason, int(rollout.last_action),
                      float(pos.max()) if pos is not None and len(pos) else ctx["x0"], rollout.time_to_goal,
                      float(rollout.peak_pitch), float(rollout.peak_impact), float(rollout.duration),
                      time.perf_counter() - began)


class RolloutEvaluator:
    """Evaluates parameter vectors by closed-loop rollouts through a `cpqplan.jobs` executor: in this process
    (``workers=1``), in local processes, or on Dask (``executor="dask"``, ``scheduler``).

    The context (plan, problem, space, robot) goes to each worker once and is kept there for every later
    rollout (plans, problems and `RobotParams` pickle)."""

    def __init__(self, plan: Any, problem: Any, space: PolicySpace, robot: Any, *, max_time: float = 60.0,
                 workers: int = 1, executor: str = "processes", scheduler: str | None = None) -> None:
        from ..jobs import make_executor

        self.context = {"plan": plan, "problem": problem, "space": space, "robot": robot, "max_time": max_time,
                        "x0": robot.x0 * 100, "x_goal": robot.x_goal * 100}
        self.jobs = make_executor(executor, workers=workers, scheduler=scheduler, context=self.context)
        self.evaluations = 0

    @property
    def parallel(self) -> bool:
        return self.jobs.parallel

    def __call__(self, xs: Sequence[Sequence[float]]) -> list[Evaluation]:
        xs = [list(map(float, x)) for x in xs]
        self.evaluations += len(xs)
        return self.jobs.map(_evaluate, xs)

    def close(self) -> None:
        self.jobs.close()

    def __enter__(self) -> RolloutEvaluator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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
    from ..learn.sampler import STEP, TEMPERATURE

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
    return LearnResult.of(sampler, space, sampler.evaluations)

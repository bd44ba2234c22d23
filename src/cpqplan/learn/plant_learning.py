"""Trial-and-error learning of a plan's generic policy on a model's own plant (docs/learning.md, "Any plant").

The space (`plant_space`) has, per action of the `PlantPolicy`,

- ``setpoint.<control>``: with the plan, the hull of the control's numeric intervals over the action's states
  (a landmark: fixed), shrunk by ``space.MARGIN`` and grown to hold the derived policy's value; without it, the
  plant's whole command range;
- per feedback hold: ``kp.<quantity>`` and ``kd.<quantity>`` (PD holds) from 0 (the hold off) to ``GAIN_SPAN``
  times the model-derived starting value, and ``capture.<quantity>`` from ``1 / GAIN_SPAN`` to ``GAIN_SPAN``
  times it. The law's sign is the model's and is not searched: the model says which way the control acts.

The same Metropolis–Hastings sampler as the Negotiator's (`sampler.Sampler`) searches it on the reward of
rollouts through the generic executor (`cpqplan.execute.loop`): ``SUCCESS_BONUS`` for a success, plus, in
[0, ``PROGRESS``], the episode return as a share of the episode (a plant with a reward) or the share of the
plan's actions the rollout completed. Every trial starts from the plant's seeded initial state (seed 0 unless
the caller gives one), so a trial's reward depends on its parameters alone.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

from ..arguments import whole
from ..execute.setpoints import PlantPolicy, derive_plant_policy
from .result import LearnResult
from .sampler import STEP, TEMPERATURE, Evaluation, Sampler, Trial
from .space import MARGIN, Parameter, PolicySpace, hull, shrink, state_ranges

GAIN_SPAN = 4.0  # a gain ranges from its starting value / GAIN_SPAN to GAIN_SPAN times it
SUCCESS_BONUS = 100.0
PROGRESS = 60.0


class PlantSpace(PolicySpace):
    """Parameters of a `PlantPolicy` (module docstring); ``base`` is the derived policy the vectors modify."""

    def policy(self, x: Sequence[float]) -> PlantPolicy:
        if len(x) != len(self.parameters):
            raise ValueError(f"expected {len(self.parameters)} parameters, got {len(x)}")
        actions = list(self.base.actions)
        for p, v in zip(self.parameters, x, strict=True):
            act = actions[p.index]
            kind, name = p.field.split(".", 1)
            if kind == "setpoint":
                actions[p.index] = replace(act, setpoints={**act.setpoints, name: float(v)})
            else:
                actions[p.index] = replace(act, holds=[replace(h, **{kind: float(v)}) if h.quantity == name else h
                                                       for h in act.holds])
        return replace(self.base, actions=actions)


def plant_space(plan: Any, base: PlantPolicy, command_range: Callable[[str], tuple[float, float]], *,
                with_plan: bool = True, refinement: Any = None, margin: float = MARGIN) -> PlantSpace:
    """The `PlantSpace` of ``plan``'s policy ``base`` (module docstring)."""
    ranges = refinement.ranges if refinement is not None and getattr(refinement, "ranges", None) else \
        state_ranges(plan)
    params: list[Parameter] = []
    for i, act in enumerate(base.actions):
        for name, value in act.setpoints.items():
            physical = command_range(name)
            if with_plan:
                lo, hi = shrink(*hull([ranges[s][name] for s in range(act.start, act.end + 1)]), margin, physical)
                lo, hi = min(lo, value), max(hi, value)
            else:
                lo, hi = physical
            params.append(Parameter(i, f"setpoint.{name}", lo, hi, min(max(value, lo), hi)))
        for h in act.holds:
            for kind in ("kp", "kd", "capture"):
                value = getattr(h, kind)
                if value > 0:
                    low = value / GAIN_SPAN if kind == "capture" else 0.0
                    params.append(Parameter(i, f"{kind}.{h.quantity}", low, value * GAIN_SPAN, value))
    return PlantSpace(base, tuple(params), with_plan)


def _evaluate(ctx: dict[str, Any], x: Sequence[float]) -> Evaluation:
    """One trial on the worker's plant (built once per worker, reset to the same seed each trial)."""
    from ..execute.loop import run_plan
    from ..plant import build_plant

    if "plant" not in ctx:
        ctx["plant"] = build_plant(ctx["problem"].model, base=ctx["base"], seed=ctx["seed"],
                                  scenario=ctx["problem"].scenario)
        ctx["plant"].perturb(ctx["perturbation"])
    plant = ctx["plant"]
    plant.reset(ctx["seed"])
    space: PlantSpace = ctx["space"]
    began = time.perf_counter()
    rollout = run_plan(ctx["plan"], ctx["problem"], plant, policy=space.policy(x), max_time=ctx["max_time"],
                       success_return=ctx["success_return"])
    n = len(space.base.actions)
    if "episode_return" in rollout.metrics and plant.episode:
        progress = max(0.0, float(rollout.metrics["episode_return"])) / plant.episode
    else:
        progress = (rollout.last_action - 1) / (n - 1) if n > 1 else float(rollout.success)
    reward = SUCCESS_BONUS * rollout.success + PROGRESS * min(1.0, progress)
    return Evaluation(reward, bool(rollout.success), rollout.reason, int(rollout.last_action), 0.0,
                      rollout.time_to_goal, 0.0, 0.0, float(rollout.duration), time.perf_counter() - began)


def learn_plant(plan: Any, problem: Any, *, base: Path | None = None, policy: PlantPolicy | None = None,
                refinement: Any = None, values: Sequence[Mapping[str, float]] | None = None, budget: int = 200,
                chains: int = 4, seed: int = 0, plant_seed: int = 0, with_plan: bool = True, workers: int = 1,
                max_time: float = 60.0, perturbation: Any = None,
                on_trial: Callable[[Trial], None] | None = None) -> LearnResult:
    """Search ``plan``'s generic policy on ``problem``'s plant for a success (module docstring); ``base`` is the
    model file's folder (an MJCF beside it), ``plant_seed`` the plant's initial-state draw for every trial,
    ``perturbation`` a `cpqplan.plant.perturb.PlantPerturbation` every trial runs on."""
    from ..jobs import make_executor
    from ..plant import build_plant

    whole("budget", budget)
    plant = build_plant(problem.model, base=base, seed=plant_seed, scenario=problem.scenario)
    plant.perturb(perturbation)
    plant.reset(plant_seed)
    policy = policy or derive_plant_policy(plan, plant.command_range, values=values, periods=plant.periods)
    space = plant_space(plan, policy, plant.command_range, with_plan=with_plan, refinement=refinement)
    plant.close()
    sampler = Sampler(space, chains=chains, seed=seed, start="policy" if with_plan else "random",
                      temperature=TEMPERATURE, step=STEP)
    context = {"plan": plan, "problem": problem, "space": space, "base": base, "seed": plant_seed,
               "perturbation": perturbation,
               "max_time": max_time, "success_return": problem.model.spec.plant.success_return}
    jobs = make_executor("processes", workers=workers, context=context)
    try:
        sampler.run(lambda xs: jobs.map(_evaluate, [list(map(float, x)) for x in xs]), budget, on_trial)
    finally:
        jobs.close()
    return LearnResult.of(sampler, space, sampler.evaluations)

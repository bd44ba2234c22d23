"""Closed-loop execution of a plan on any plant (`cpqplan.plant.Plant`): observe, abstract, match, command, step.

Every control tick the executor

1. reads the plant's quantities, adds the control quantities as commanded and the quantities the model
   defines from them (`Abstraction.complete`), and abstracts the numbers onto the model's qualitative state;
2. checks failures: the plant's own (`Plant.failure`), a measured quantity beyond the outermost finite
   landmark of its space by more than a band (a qualitative state cannot leave its space: ``left the quantity
   space``), and the current action's time-out; then the problem's goal in the plan's last action;
3. moves through the current action's end condition, stage by stage (`setpoints.stages`, matched by
   `matching`), and starts the next action when the last stage is met, possibly several in one tick;
4. commands each control its set-point plus the laws of the action's engaged feedback holds (`setpoints.Hold`),
   within the plant's command range, and steps the plant.

Without an episode the run succeeds when the goal holds. With one (`Plant.episode` ticks) it goes on past the
goal in the last action, whose holds keep the goal, and succeeds when the goal holds at the episode's end (and
the plant's episode return reaches ``success_return`` where the plant declares one).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..arguments import positive
from ..errors import ArgumentError
from ..plant.protocol import Plant
from .abstraction import Abstraction
from .matching import goal_holds, unmet
from .rollout import Rollout
from .setpoints import PlantAction, PlantPolicy, derive_plant_policy

FRAME_PERIOD = 0.05  # s between the frames of a recording


def _space_limits(abstraction: Abstraction, names: Sequence[str]) -> dict[str, tuple[float, float]]:
    """Per measured quantity, the values beyond which it leaves its space (its end landmarks, a band out),
    where the space ends at a finite landmark."""
    out = {}
    for name in names:
        lms = abstraction.landmarks[name]
        lo = lms[0] - abstraction.bands[name] if math.isfinite(lms[0]) else -math.inf
        hi = lms[-1] + abstraction.bands[name] if math.isfinite(lms[-1]) else math.inf
        out[name] = (lo, hi)
    return out


def unwrap(value: float, previous: float | None, period: float, limits: tuple[float, float]) -> float:
    """A wrapped angle read continuously from ``previous`` while that stays within the quantity's space
    (``limits``): a pole held at +pi that wobbles past it reads pi + 0.001, not -pi + 0.001 (another landmark)."""
    if previous is None:
        return value
    near = previous + math.remainder(value - previous, period)
    return near if limits[0] <= near <= limits[1] else value


def commands(act: PlantAction, obs: Mapping[str, float], rates: Mapping[str, float]) -> tuple[str, dict[str, float]]:
    """(skill name, control -> command) of ``act`` for the observation: set-points plus engaged holds."""
    out = dict(act.setpoints)
    engaged = [h for h in act.holds if h.engaged(obs[h.quantity])]
    for h in engaged:
        out[h.control] += h.law(obs[h.quantity], rates.get(h.quantity, 0.0))
    skill = "hold " + ", ".join(sorted({h.quantity for h in engaged})) if engaged else "set-point"
    return skill, out


def run_plan(plan: Any, problem: Any, plant: Plant, *, policy: PlantPolicy | None = None,
             values: Sequence[Mapping[str, float]] | None = None, max_time: float = 60.0,
             success_return: float | None = None, record: str | Path | None = None,
             abstraction: Abstraction | None = None) -> Rollout:
    """Execute ``plan`` on ``plant`` (reset by the caller) and return the `Rollout` (module docstring);
    ``values`` (a refinement's per-state numbers) set the derived policy's set-points; ``record`` writes a
    GIF (``.png``: a still of six frames)."""
    if plan.model.name != problem.model.name:
        raise ArgumentError(f"the plan is for model {plan.model.name!r}, not {problem.model.name!r}", field="plan")
    positive("max_time", max_time)
    abstraction = abstraction or Abstraction(plan.model)
    policy = policy or derive_plant_policy(plan, plant.command_range, abstraction, values=values,
                                           periods=plant.periods)
    if not policy.actions:
        raise ArgumentError("the policy has no actions", field="policy")
    names = abstraction.names
    limits = _space_limits(abstraction, list(plant.units))
    cols: dict[str, list[float]] = {k: [] for k in ("t", *names, "action", "skill")}
    skills: list[str] = []
    observed: list[tuple[float, dict[str, str]]] = []
    switches = [(policy.actions[0].number, 0.0)]
    frames: list[np.ndarray] = []
    frame_every = max(1, round(FRAME_PERIOD / plant.tick))
    current, stage, started, last_mags = 0, 0, 0.0, None
    reached, reason, t_goal, ticks = False, "time-out", None, 0
    sent = dict(policy.actions[0].setpoints)
    wall0 = time.perf_counter()
    angles: dict[str, float] = {}
    while True:
        t = plant.time
        read = plant.read()
        for n, period in plant.periods.items():
            read[n] = angles[n] = unwrap(read[n], angles.get(n), period, limits[n])
        obs = abstraction.complete({**read, **sent})
        state = abstraction(t, obs)
        rates = {**abstraction.rates, **plant.rates()}
        mags = tuple(m for m, _ in state)
        if mags != last_mags:
            observed.append((t, abstraction.label(state)))
            last_mags = mags
        act = policy.actions[current]
        for k in ("t", *names):
            cols[k].append(t if k == "t" else obs[k])
        cols["action"].append(float(act.number))
        cols["skill"].append(float(len(skills) - 1))
        if record is not None and ticks % frame_every == 0:
            frames.append(plant.frame(480, 320))
        failure = plant.failure() or next((f"left the quantity space ({n} = {obs[n]:.4g} {plant.units[n]})"
                                          for n, (lo, hi) in limits.items() if not lo <= obs[n] <= hi), None)
        if failure is None and not reached and t - started > act.timeout:
            failure = f"action time-out (action {act.number})"
        if failure is not None:
            reason = failure
            break
        last = current == len(policy.actions) - 1
        holds_now = last and goal_holds(problem.goal, state)
        if holds_now and not reached:
            reached, t_goal = True, t
            if plant.episode is None:
                reason = "goal"
                break
        if plant.episode is not None and ticks >= plant.episode:
            reason = "goal held at the episode's end" if holds_now else "episode over"
            break
        if t >= max_time:
            break
        while current < len(policy.actions) - 1:
            todo = policy.actions[current].stages
            while stage < len(todo) and not unmet(todo[stage], state, None, abstraction.stale):
                stage += 1
            if stage < len(todo):
                break
            current, stage, started = current + 1, 0, t
            switches.append((policy.actions[current].number, t))
        skill, sent = commands(policy.actions[current], obs, rates)
        lo_hi = {c: plant.command_range(c) for c in sent}
        sent = {c: min(max(v, lo_hi[c][0]), lo_hi[c][1]) for c, v in sent.items()}
        if skill not in skills:
            skills.append(skill)
        cols["skill"][-1] = float(skills.index(skill))
        plant.command(sent)
        plant.step()
        ticks += 1
    metrics = plant.metrics()
    success = reason in ("goal", "goal held at the episode's end")
    if success and success_return is not None:
        success = metrics.get("episode_return", -math.inf) >= success_return
        reason = reason if success else f"episode return {metrics.get('episode_return')} < {success_return:g}"
    if record is not None and frames:
        from ..plant.render import write_gif, write_sheet

        write = write_sheet if Path(record).suffix.lower() == ".png" else write_gif
        write(record, frames, fps=1 / (plant.tick * frame_every))
    plant.close()
    return Rollout(
        success=success, reason=reason, duration=plant.time, time_to_goal=t_goal, switches=switches,
        plan_states=[{n: plan.label(i, k) for k, n in enumerate(names)} for i in range(len(plan.states))],
        observed_states=observed, series={k: np.asarray(v, dtype=float) for k, v in cols.items()},
        wall_time=time.perf_counter() - wall0, last_action=policy.actions[current].number, skills=skills,
        policy=policy, metrics=metrics)

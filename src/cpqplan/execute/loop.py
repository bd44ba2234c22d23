"""Closed-loop execution of a plan on any plant (`cpqplan.plant.Plant`): observe, abstract, match, command, step.

One loop (`run`) runs every plan on every plant; what the commands are and when an action is over comes from
a `Controller`: the generic one (`PlantController`, the policy `setpoints` derives from any model) or a
robot's own (the Negotiator's skills, `cpqplan.robot.executor`). Every control tick the loop

1. reads the plant's quantities (a wrapped angle continuously, `unwrap`), adds what the controller knows
   that the plant does not read (the commands in force) and the quantities the model defines from them
   (`Abstraction.complete`), and abstracts the numbers onto the model's qualitative state;
2. records the tick and checks failures: the plant's own (`Plant.failure`) and the controller's (the
   generic one's: a measured quantity beyond the outermost finite landmark of its space by more than a
   band, ``left the quantity space``, and the action's time-out); then the problem's goal where the
   controller lets it end the run (the plan's last action);
3. moves through the current action's end condition (`Controller.over`; the generic one's stage by stage,
   `setpoints.stages`, matched by `matching`) and starts the next action, possibly several in one tick;
4. sends the controller's commands (the generic one's: each control's set-point plus the laws of the
   action's engaged feedback holds, `setpoints.Hold`, within the plant's command range) and steps the plant.

Without an episode the run succeeds when the goal holds. With one (`Plant.episode` ticks) it goes on past the
goal in the last action, whose holds keep the goal, and succeeds when the goal holds at the episode's end (and
the plant's episode return reaches ``success_return`` where the plant declares one).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from ..arguments import positive
from ..errors import ArgumentError
from ..plant.protocol import Plant
from .abstraction import Abstraction, State
from .matching import goal_holds, unmet
from .rollout import Rollout
from .setpoints import PlantAction, PlantPolicy, derive_plant_policy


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


class Controller(Protocol):
    """What one run's commands come from (module docstring): a plan's policy for one plant, with the checks
    and figures of its own that the loop asks for each tick."""

    actions: Sequence[Any]  # the policy's actions (each with ``number``), in order
    columns: tuple[str, ...]  # extra series it records per tick, after the model's quantities

    def known(self) -> dict[str, float]:
        """Numbers the plant does not read that the abstraction needs (the commands in force)."""

    def row(self, obs: Mapping[str, float]) -> dict[str, float]:
        """This tick's values of ``columns``."""

    def failure(self, t: float, obs: Mapping[str, float], state: State, current: int, started: float) -> str | None:
        """The reason the run must stop now (besides the plant's own), or None."""

    def may_finish(self, current: int) -> bool:
        """Can the goal end the run during action ``current`` (the last, or any for a timed policy)?"""

    def exhausted(self, t: float, current: int, started: float) -> str | None:
        """The reason a run that has nothing left to do ends now (a timed policy's last segment), or None."""

    def over(self, t: float, state: State, obs: Mapping[str, float], current: int, started: float) -> bool:
        """Is action ``current`` done (its end condition met)?"""

    def begin(self, current: int, t: float) -> None:
        """Action ``current`` starts at ``t``."""

    def command(self, t: float, state: State, obs: Mapping[str, float], rates: Mapping[str, float],
                current: int) -> tuple[str, dict[str, float]]:
        """(skill name, the plant's commands) for this tick."""

    def outcome(self) -> dict[str, Any]:
        """`Rollout` fields of its own (impacts, peaks, references, panels, metrics)."""


def run(plan: Any, problem: Any, plant: Plant, controller: Controller, abstraction: Abstraction, *,
        max_time: float, success_return: float | None = None, record: str | Path | None = None) -> Rollout:
    """The control loop (module docstring) of ``controller`` on ``plant`` (reset by the caller)."""
    names = abstraction.names
    actions = controller.actions
    cols: dict[str, list[float]] = {k: [] for k in ("t", *names, *controller.columns, "action", "skill")}
    skills: list[str] = []
    observed: list[tuple[float, dict[str, str]]] = []
    switches = [(actions[0].number, 0.0)] if actions else []
    frames: list[np.ndarray] = []
    frame_every = max(1, round(plant.frame_period / plant.tick))
    limits = _space_limits(abstraction, list(plant.periods))
    current, started, last_mags, angles = 0, 0.0, None, {}
    reached, reason, t_goal, ticks = False, "time-out", None, 0
    wall0 = time.perf_counter()
    while True:
        t = plant.time
        read = plant.read()
        for n, period in plant.periods.items():
            read[n] = angles[n] = unwrap(read[n], angles.get(n), period, limits[n])
        obs = abstraction.complete({**read, **controller.known()})
        state = abstraction(t, obs)
        rates = {**abstraction.rates, **plant.rates()}
        mags = tuple(m for m, _ in state)
        if mags != last_mags:
            observed.append((t, abstraction.label(state)))
            last_mags = mags
        cols["t"].append(t)
        for k in names:
            cols[k].append(obs[k])
        for k, v in controller.row(obs).items():
            cols[k].append(v)
        cols["action"].append(float(actions[current].number) if actions else 0.0)
        cols["skill"].append(float(len(skills) - 1 if skills else -1))
        if record is not None and ticks % frame_every == 0:
            frames.append(plant.frame(480, 320))
        failure = plant.failure() or controller.failure(t, obs, state, current, started)
        if failure is not None:
            reason = failure
            break
        holds_now = controller.may_finish(current) and goal_holds(problem.goal, state)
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
        if (done := controller.exhausted(t, current, started)) is not None:
            reason = done
            break
        while current < len(actions) - 1 and controller.over(t, state, obs, current, started):
            current, started = current + 1, t
            controller.begin(current, t)
            switches.append((actions[current].number, t))
        skill, sent = controller.command(t, state, obs, rates, current)
        if skill not in skills:
            skills.append(skill)
        cols["skill"][-1] = float(skills.index(skill))
        plant.command(sent)
        plant.step()
        ticks += 1
    wall = time.perf_counter() - wall0
    own = controller.outcome()
    metrics = {**plant.metrics(), **own.pop("metrics", {})}
    success = reason in ("goal", "goal held at the episode's end")
    if success and success_return is not None:
        success = metrics.get("episode_return", -math.inf) >= success_return
        reason = reason if success else f"episode return {metrics.get('episode_return')} < {success_return:g}"
    if record is not None and frames:
        from ..plant.render import write_gif, write_mp4, write_sheet

        write = {".mp4": write_mp4, ".png": write_sheet}.get(Path(record).suffix.lower(), write_gif)
        write(record, frames, fps=1 / (plant.tick * frame_every))
    plant.close()
    return Rollout(
        success=success, reason=reason, duration=plant.time, time_to_goal=t_goal, switches=switches,
        plan_states=[{n: plan.label(i, k) for k, n in enumerate(names)} for i in range(len(plan.states))],
        observed_states=observed, series={k: np.asarray(v, dtype=float) for k, v in cols.items()},
        wall_time=wall, last_action=actions[current].number if actions else 0, skills=skills,
        metrics=metrics, **own)


class PlantController:
    """The generic policy's controller (`setpoints.PlantPolicy`): set-points and feedback holds, end conditions
    stage by stage, a measured quantity beyond its space's outermost finite landmark as a failure."""

    columns: tuple[str, ...] = ()

    def __init__(self, policy: PlantPolicy, plant: Plant, abstraction: Abstraction) -> None:
        self.policy, self.plant, self.abstraction = policy, plant, abstraction
        self.actions = policy.actions
        self.limits = _space_limits(abstraction, list(plant.units))
        self.stage = 0
        self.sent = dict(policy.actions[0].setpoints)

    def known(self) -> dict[str, float]:
        return self.sent

    def row(self, obs: Mapping[str, float]) -> dict[str, float]:
        return {}

    def failure(self, t: float, obs: Mapping[str, float], state: State, current: int, started: float) -> str | None:
        units = self.plant.units
        left = next((f"left the quantity space ({n} = {obs[n]:.4g} {units[n]})"
                     for n, (lo, hi) in self.limits.items() if not lo <= obs[n] <= hi), None)
        if left is None and t - started > self.actions[current].timeout:
            return f"action time-out (action {self.actions[current].number})"
        return left

    def may_finish(self, current: int) -> bool:
        return current == len(self.actions) - 1

    def exhausted(self, t: float, current: int, started: float) -> str | None:
        return None

    def over(self, t: float, state: State, obs: Mapping[str, float], current: int, started: float) -> bool:
        todo = self.actions[current].stages
        while self.stage < len(todo) and not unmet(todo[self.stage], state, None, self.abstraction.stale):
            self.stage += 1
        return self.stage >= len(todo)

    def begin(self, current: int, t: float) -> None:
        self.stage = 0

    def command(self, t: float, state: State, obs: Mapping[str, float], rates: Mapping[str, float],
                current: int) -> tuple[str, dict[str, float]]:
        skill, out = commands(self.actions[current], obs, rates)
        ranges = {c: self.plant.command_range(c) for c in out}
        self.sent = {c: min(max(v, ranges[c][0]), ranges[c][1]) for c, v in out.items()}
        return skill, self.sent

    def outcome(self) -> dict[str, Any]:
        return {"policy": self.policy}


def run_plan(plan: Any, problem: Any, plant: Plant, *, policy: PlantPolicy | None = None,
             values: Sequence[Mapping[str, float]] | None = None, max_time: float = 60.0,
             success_return: float | None = None, record: str | Path | None = None,
             abstraction: Abstraction | None = None) -> Rollout:
    """Execute ``plan`` on ``plant`` (reset by the caller) with its generic policy and return the `Rollout`
    (module docstring); ``values`` (a refinement's per-state numbers) set the derived policy's set-points;
    ``record`` writes a GIF (``.mp4``: an MP4; ``.png``: a still of six frames)."""
    if plan.model.name != problem.model.name:
        raise ArgumentError(f"the plan is for model {plan.model.name!r}, not {problem.model.name!r}", field="plan")
    positive("max_time", max_time)
    abstraction = abstraction or Abstraction(plan.model)
    policy = policy or derive_plant_policy(plan, plant.command_range, abstraction, values=values,
                                           periods=plant.periods)
    if not policy.actions:
        raise ArgumentError("the policy has no actions", field="policy")
    return run(plan, problem, plant, PlantController(policy, plant, abstraction), abstraction, max_time=max_time,
               success_return=success_return, record=record)

"""Closed-loop execution of a plan on the simulated Negotiator: observe, abstract, match, choose a skill, step.

Every control tick (``tick`` = 10 ms = 5 physics steps of 2 ms) the executor

1. observes the robot (`cpqplan.robot.observe`) and abstracts it onto the model's qualitative state;
2. checks failures (below) and the problem's goal (`problem.goal`, the planner's goal, magnitudes and
   directions within the abstraction's bands): success ends the rollout;
3. ends the current action when the observed state meets its end condition (`matching`), possibly several
   actions in one tick (a plan's instants), and starts the next;
4. runs the skill `skills.SkillChooser` picks for the current action and the observation.

Failures (each ends the rollout with ``reason``):

- ``tip-over``: |pitch| > 75 deg or |roll| > 35 deg;
- ``fall impact``: at a landing (a base contact begins) P came down faster than a free fall from the model's
  ``drop`` (sqrt(2 g drop): 0.99 m/s for 5 cm, the largest drop that does no harm), or the pitch rate just before
  exceeded 180 deg/s;
- ``stuck``: for ``STUCK_TIME`` (8 s) neither the observed magnitudes changed nor pos_x (1 cm), hd (3 deg),
  theta_b (2 deg) or theta_f (3 deg) moved;
- ``left the step``: P more than 1.2 m sideways from its start line or pos_x at the last landmark of its space;
- ``fell``: P or B lower by a whole landmark than in any plan state from the current action on;
- ``overshot``: pos_x more than 10 cm beyond the largest value any plan state allows;
- ``action time-out`` (the policy's per-action bound, counted from the last time an unmet target closed in by
  a band: witness distances are the model's, and a base end 0.4 cm from the face in the plan is 50 cm away
  on the robot) and ``time-out`` (``max_time``).

A *timed* policy (`policy.timed_segments`, the learner's no-plan baseline) switches segments when each one's
``hold`` runs out, succeeds when the goal holds during any segment, ends with ``segments over`` after the last,
and skips the two checks that read the plan's states (``fell``, ``overshot``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any, ClassVar

import mujoco
import numpy as np

from ..arguments import positive
from ..errors import ArgumentError
from ..execute.abstraction import Abstraction
from ..execute.loop import run
from ..execute.matching import unmet
from ..execute.rollout import Impact, Rollout
from .drive import Command, Drive
from .observe import observe
from .params import GRAVITY, TIP_PITCH, TIP_ROLL, RobotParams, simulated
from .policy import ActionPolicy, Policy, derive_policy
from .scenario import initial_pose
from .skills import FlipperServo, SkillChooser
from .world import CAMERA, build_world

TICK = 0.01  # s
HEADING_BAND = 2.0  # deg, the abstraction's band of the heading hd
SERVO_SHARE = 0.625  # the servo pushes with at most this share of the actuator's torque limit (50 of 80 N m)
HOLD_SHARE = 1.0  # and holds a set-point it has reached with all of it: the robot's weight on the flippers
# folds them at 50 N m (Approach 2's stance at 30 cm: from -123 to -170 deg)
IMPACT_PITCH_RATE = 180.0  # deg/s
STUCK_TIME = 8.0  # s
STALL_TIME = 2.0  # s without an unmet target closing in: anticipate the next action's flipper set-point
ANTICIPATE_RATE = 15.0  # deg/s
OVERSHOOT = 10.0  # cm beyond the largest position any plan state allows
LATERAL_LIMIT = 120.0  # cm
LANDING_CONTACTS = ("touch_base_top", "touch_base_ground", "touch_base_edge")
LANDING_WINDOW = 0.1  # s before a contact begins in which P's downward speed counts
CONTACT_CLEAR = 0.2  # s a contact must have been absent to count as beginning again
FALL_QUANTITIES = ("pos_y", "pos_by")
PANELS = (  # the rollout's plot: x, heights, pitch and flipper angle
    ("x (cm)", [("pos_x", "P"), ("pos_bx", "B"), ("pos_fx", "T")], [("x_step", "x_step"), ("x_goal", "x_goal")]),
    ("height (cm)", [("pos_y", "P"), ("pos_by", "B"), ("pos_fy", "T")], [("h_step", "h_step")]),
    ("pitch theta_b (deg)", [("theta_b", "theta_b")], []),
    ("flipper theta_f (deg)", [("theta_f", "theta_f"), ("flipper_cmd", "command")], []),
)
ROUNDED = ("pos_y", "pos_fy", "pos_by")  # heights measured r below a roller's centre (abstraction.py)


class _TargetWatch:
    """Are the current action's unmet targets still approaching? Measures how long none has closed in by a band.

    When the plan's numbers are off (the witnesses satisfy the model's piecewise-linear envelope of sin/cos, not
    the true geometry) a held set-point can leave a target short for good: e.g. a flipper held at the witness
    angle keeps the front 4 cm above the height the plan expects. Then the executor *anticipates* the next action:
    it ramps the flipper towards the next action's set-point (``ANTICIPATE_RATE``) until the action ends; when that
    set-point does not go on in the action's own flipper direction, it ramps on to the far end of the action's
    planned theta_f interval instead (a flipper pressing the front up until the COM passes the support).
    """

    def __init__(self) -> None:
        self.best: dict[str, float] = {}
        self.since = 0.0
        self.action = -1

    def update(self, t: float, act_index: int, targets: list, obs: dict[str, float],
               abstraction: Abstraction) -> float:
        if act_index != self.action:
            self.action, self.best, self.since = act_index, {}, t
        closed = False
        for tg in targets:
            lms = abstraction.landmarks[tg.name]
            grow = tg.magnitude > tg.before
            k = tg.magnitude // 2 if tg.magnitude % 2 == 0 else tg.magnitude // 2 + (0 if grow else 1)
            dist = (lms[k] - obs[tg.name]) * (1 if grow else -1)
            best = self.best.get(tg.name)
            if best is None or dist < best - abstraction.bands[tg.name]:
                self.best[tg.name] = dist
                closed = True
        if closed:
            self.since = t
        return t - self.since

    def last_progress(self, act_index: int, started: float) -> float:
        """When action ``act_index`` last closed in on a target (its start if it has not been watched): the
        action time-out counts from there, so a long climb that keeps closing in is not cut short."""
        return self.since if act_index == self.action else started

    def numbers(self, t: float, act_index: int, obs: dict[str, float]) -> dict[str, float] | None:
        """``obs`` while action ``act_index`` is still closing in on its targets, None once it has stalled: a
        refined position the robot cannot get to (a weaker robot stuck at the edge) does not hold the plan up."""
        stalled = act_index == self.action and t - self.since > STALL_TIME
        return None if stalled else obs


class _Progress:
    """Watches for any progress; ``stalled(t)`` is the time since the last."""

    def __init__(self) -> None:
        self.ref: dict[str, float] | None = None
        self.mags: tuple[int, ...] | None = None
        self.since = 0.0

    LIMITS: ClassVar[dict[str, float]] = {"pos_x": 1.0, "hd": 3.0, "theta_b": 2.0, "theta_f": 3.0}

    def update(self, t: float, obs: dict[str, float], mags: tuple[int, ...]) -> float:
        moved = self.ref is None or mags != self.mags or any(
            abs(obs[k] - self.ref[k]) > lim for k, lim in self.LIMITS.items())
        if moved:
            self.ref, self.mags, self.since = {k: obs[k] for k in self.LIMITS}, mags, t
        return t - self.since


def _check_arguments(plan: Any, problem: Any, *, values: Sequence[Mapping[str, float]] | None, tick: float,
                     max_time: float) -> None:
    """What `execute` cannot run, as an ArgumentError before the world is built: a model without a
    simulator, a plan of another model (or other parameters), unusable times or per-state values."""
    if not simulated(problem.model):
        raise ArgumentError(f"model {problem.model.name!r} has no simulator (the Negotiator models have one)",
                            field="problem")
    if plan.model.name != problem.model.name or plan.model.parameters != problem.model.parameters:
        what = "parameters" if plan.model.name == problem.model.name else f"model {plan.model.name!r}"
        raise ArgumentError(f"the plan is for {what}, not those of the problem's model {problem.model.name!r}",
                            field="plan")
    positive("tick", tick)
    positive("max_time", max_time)
    if values is not None:
        names = {q.name for q in plan.model.quantities}
        if len(values) != len(plan.states):
            raise ArgumentError(f"values has {len(values)} states, the plan {len(plan.states)}", field="values")
        for i, row in enumerate(values):
            missing = sorted(names - set(row))
            if missing:
                raise ArgumentError(f"values of state {i} lack {', '.join(missing)}", field="values")


def negotiator_abstraction(model: Any, radius: float) -> Abstraction:
    """The abstraction of the Negotiator's observations: the heading's wider band (a skid turn overshoots by
    about 1 deg), and heights read at rounded ends (``radius`` cm below a roller's centre) tilting with the
    pitch."""
    bands = {"hd": HEADING_BAND} if "hd" in model.index else {}
    return Abstraction(model, bands=bands, rounded={n: radius for n in ROUNDED if n in model.index},
                       pitch="theta_b")


def _impact_limit(problem: Any) -> float:
    drop = problem.model.parameters.get("drop")
    metres = float(drop.to("m").magnitude) if drop is not None else 0.05
    return math.sqrt(2 * GRAVITY * metres)


class NegotiatorPlant:
    """The simulated Negotiator as a `cpqplan.plant.Plant`: its world stepped ``tick`` at a time, read by
    `observe` (with P's vertical speed, ``vz_P``, for the landings), commanded on its own channels, the track
    speeds (cm/s) and the flipper servo's target (deg), which the skills set."""

    controls = ("left", "right", "flipper")
    episode = None
    periods: ClassVar[dict[str, float]] = {}
    frame_period = 0.1  # s: 10 frames a second (a frame costs about 0.1 s)

    def __init__(self, world: Any, params: RobotParams, tick: float, model: Any) -> None:
        self.world, self.params, self.tick = world, params, tick
        self.model = world.model
        self.data = world.data()
        self.drive = Drive(world)
        self.units = {q.name: q.unit for q in model.quantities}  # of the qualitative model's quantities
        self._substeps = max(1, round(tick / self.model.opt.timestep))
        self._vel = int(self.model.sensor("vel_P").adr[0])
        self._renderer: Any = None

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, seed: int | None = None) -> None:
        self.data = self.world.data()

    def read(self) -> dict[str, float]:
        return {**observe(self.model, self.data, self.params), "vz_P": float(self.data.sensordata[self._vel + 2])}

    def rates(self) -> dict[str, float]:
        return {}

    def command_range(self, control: str) -> tuple[float, float]:
        top = self.params.max_track_speed * 100
        return (-top, top) if control in ("left", "right") else (-math.inf, math.inf)

    def command(self, commands: Mapping[str, float]) -> None:
        self.drive.apply(self.data, Command(commands["left"], commands["right"], commands.get("flipper")))

    def step(self) -> None:
        for _ in range(self._substeps):
            mujoco.mj_step(self.model, self.data)

    def failure(self) -> str | None:
        return None

    def metrics(self) -> dict[str, Any]:
        return {}

    def frame(self, width: int, height: int) -> np.ndarray:
        if self._renderer is None:
            from ..plant.render import FrameRenderer

            self._renderer = FrameRenderer(self.model, CAMERA, width=width, height=height)
        return self._renderer.render(self.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


class NegotiatorController:
    """The Negotiator's skills and checks (module docstring) as a `cpqplan.execute.loop.Controller`."""

    columns = ("roll", "yaw", "com_x", "com_z", "vz_P", "pos_lateral", "flipper_cmd", "flipper_torque", "left",
               "right")

    def __init__(self, plan: Any, problem: Any, policy: Policy, plant: NegotiatorPlant,
                 abstraction: Abstraction) -> None:
        params = plant.params
        self.policy, self.plant, self.abstraction = policy, plant, abstraction
        self.actions = policy.actions
        self.servo = FlipperServo(kp=params.flipper_kp, torque_cap=params.flipper_torque * SERVO_SHARE,
                                  hold_cap=params.flipper_torque * HOLD_SHARE)
        self.chooser = SkillChooser(self.servo, heading_band=abstraction.bands.get("hd", 2.0))
        self.qidx = {n: i for i, n in enumerate(abstraction.names)}
        self.impact_limit = _impact_limit(problem)
        self.pos_lms = abstraction.landmarks[policy.position]
        self.timed = policy.timed  # no plan behind the policy: no plan-derived failure checks either
        self.fall_floor = [] if self.timed else _fall_floors(plan, policy, self.qidx)
        self.pos_limit = math.inf if self.timed else _position_limit(plan, policy.position, self.pos_lms) + OVERSHOOT
        self.impacts: list[Impact] = []
        self.recent: deque[tuple[float, float, float]] = deque()  # (t, P's downward speed m/s, |pitch rate| deg/s)
        self.contact_last = {k: -1e9 for k in LANDING_CONTACTS}
        self.progress, self.watch = _Progress(), _TargetWatch()
        self.anticipated: tuple[int, float] | None = None
        self.entry: tuple[int, float] | None = None
        self.peak_pitch = self.peak_roll = self.peak_drop = 0.0
        self.lateral0: float | None = None

    def known(self) -> dict[str, float]:
        return {}

    def row(self, obs: Mapping[str, float]) -> dict[str, float]:
        cmd = self.servo.command
        return {**{k: obs[k] for k in ("roll", "yaw", "com_x", "com_z", "vz_P", "pos_lateral", "flipper_torque")},
                "flipper_cmd": obs["theta_f"] if cmd is None else cmd, "left": self.plant.drive.left,
                "right": self.plant.drive.right}

    def _landings(self, t: float, obs: Mapping[str, float]) -> list[Impact]:
        """The impacts that begin now (a base contact after ``CONTACT_CLEAR`` without it)."""
        vz = obs["vz_P"]
        self.recent.append((t, max(0.0, -vz), abs(self.abstraction.rates.get("theta_b", 0.0))))
        while self.recent and t - self.recent[0][0] > LANDING_WINDOW:
            self.recent.popleft()
        new = []
        for key in LANDING_CONTACTS:
            if obs[key] > 0:
                if t - self.contact_last[key] > CONTACT_CLEAR and t > 0.05:
                    new.append(Impact(t, key.removeprefix("touch_"), max(s for _, s, _ in self.recent),
                                      max(r for _, _, r in self.recent)))
                self.contact_last[key] = t
        self.impacts += new
        return new

    def failure(self, t: float, obs: Mapping[str, float], state: tuple, current: int, started: float) -> str | None:
        if self.lateral0 is None:
            self.lateral0 = obs["pos_lateral"]
        self.peak_pitch = max(self.peak_pitch, abs(obs["theta_b"]))
        self.peak_roll = max(self.peak_roll, abs(obs["roll"]))
        self.peak_drop = max(self.peak_drop, -obs["vz_P"])
        new = self._landings(t, obs)
        failure = _failure(obs, state, new, self.impact_limit, self.qidx, self.pos_lms, self.lateral0,
                           self.fall_floor, current, self.abstraction)
        position = self.policy.position
        if failure is None and obs[position] > self.pos_limit:
            failure = f"overshot ({position} {obs[position]:.2f} > {self.pos_limit:.2f})"
        if failure is None and self.progress.update(t, obs, tuple(m for m, _ in state)) > STUCK_TIME:
            failure = "stuck"
        if failure is None and current < len(self.actions) and \
                t - self.watch.last_progress(current, started) > self.actions[current].timeout:
            failure = f"action time-out (action {self.actions[current].number})"
        return failure

    def may_finish(self, current: int) -> bool:
        return self.timed or current >= len(self.actions) - 1

    def exhausted(self, t: float, current: int, started: float) -> str | None:
        last = current == len(self.actions) - 1
        return "segments over" if self.timed and last and t - started >= self.actions[current].hold else None

    def over(self, t: float, state: tuple, obs: Mapping[str, float], current: int, started: float) -> bool:
        # a refined position (Target.reach) is asked for while the action makes progress; stalled, magnitudes do
        return _over(self.actions[current], state, self.watch.numbers(t, current, obs), self.abstraction.stale,
                     t - started)

    def begin(self, current: int, t: float) -> None:
        pass

    def command(self, t: float, state: tuple, obs: Mapping[str, float], rates: Mapping[str, float],
                current: int) -> tuple[str, dict[str, float]]:
        act = self.actions[current]
        if self.entry is None or self.entry[0] != current:  # the set-point, with the sums it enters in the plan
            self.entry = (current, act.flipper_target(act.flipper, obs))
        act = replace(act, flipper=self.entry[1])
        pending = unmet(act.targets, state, self.watch.numbers(t, current, obs), self.abstraction.stale)
        stalled = self.watch.update(t, current, pending, obs, self.abstraction) if pending else 0.0
        if self.anticipated is not None and self.anticipated[0] != current:
            self.anticipated = None
        if self.anticipated is not None or stalled > STALL_TIME:
            goal_f = _anticipated_flipper(self.policy, current)
            now = act.flipper if self.anticipated is None else self.anticipated[1]
            step_f = ANTICIPATE_RATE * self.plant.tick
            self.anticipated = (current, now + max(-step_f, min(step_f, goal_f - now)))
        if self.anticipated is not None:
            act = replace(act, flipper=self.anticipated[1])
        name, command = self.chooser(t, self.plant.tick, act, obs, rates)
        out = {"left": command.left, "right": command.right}
        if command.flipper is not None:
            out["flipper"] = command.flipper
        return name, out

    def outcome(self) -> dict[str, Any]:
        params = self.plant.params
        return {"impacts": self.impacts, "peak_pitch": self.peak_pitch, "peak_roll": self.peak_roll,
                "peak_drop_speed": self.peak_drop, "policy": self.policy, "panels": PANELS,
                "references": {k: getattr(params, k) * 100 for k in ("x_step", "h_step", "x_goal")},
                "metrics": {"peak_pitch_deg": round(self.peak_pitch, 2), "peak_roll_deg": round(self.peak_roll, 2),
                            "peak_impact_m_s": round(max((i.speed for i in self.impacts), default=0.0), 4),
                            "peak_drop_speed_m_s": round(self.peak_drop, 4)}}


def execute(plan: Any, problem: Any, *, params: RobotParams | None = None, max_time: float = 120.0,
            record: str | Path | None = None, policy: Policy | None = None, tick: float = TICK,
            abstraction: Abstraction | None = None, values: Sequence[Mapping[str, float]] | None = None) -> Rollout:
    """Run ``plan`` closed-loop from ``problem``'s initial state through the generic loop
    (`cpqplan.execute.loop.run`) and return the `Rollout`. ``record`` writes a GIF of it (``.mp4``: an MP4,
    with ffmpeg; ``.png``: a still of six frames; slow: ~0.1 s per frame at 10 fps); ``values`` (a
    refinement's per-state numbers) set the policy's set-points."""
    _check_arguments(plan, problem, values=values, tick=tick, max_time=max_time)
    params = params or RobotParams.from_model(problem.model)
    plant = NegotiatorPlant(build_world(params, initial_pose(problem, params)), params, tick, problem.model)
    abstraction = abstraction or negotiator_abstraction(plan.model, params.track_radius * 100)
    policy = policy or derive_policy(plan, abstraction, values=values)
    controller = NegotiatorController(plan, problem, policy, plant, abstraction)
    return run(plan, problem, plant, controller, abstraction, max_time=max_time, record=record)


def _anticipated_flipper(policy: Policy, current: int) -> float:
    """Where a stalled action ramps its flipper: to the next action's set-point, unless that does not go on in
    this action's flipper direction; then as far as this action's theta_f value lets it (``flipper_reach``)."""
    act = policy.actions[current]
    ahead = policy.actions[current + 1].flipper if current + 1 < len(policy.actions) else act.flipper
    reach = act.flipper if act.flipper_reach is None else act.flipper_reach
    if act.flipper_direction and (ahead - act.flipper) * act.flipper_direction <= 0:
        return reach
    return ahead


def _over(act: ActionPolicy, state: tuple, obs: Mapping[str, float] | None, stale: set[str], elapsed: float) -> bool:
    """Is the action done: a timed segment's hold has run out, or a plan action's end condition holds?"""
    return elapsed >= act.hold if act.hold is not None else not unmet(act.targets, state, obs, stale)


def _position_limit(plan: Any, position: str, lms: tuple[float, ...]) -> float:
    """The largest value of ``position`` any plan state allows (an interval's upper landmark)."""
    k = plan.model.index[position]
    top = max(s[k][0] for s in plan.states)
    value = lms[min(top // 2 + top % 2, len(lms) - 1)]
    return math.inf if math.isnan(value) else value


def _fall_floors(plan: Any, policy: Policy, qidx: dict[str, int]) -> list[dict[str, int]]:
    """Per action: the lowest magnitude each height quantity has in the plan from the state before it on."""
    floors = []
    for act in policy.actions:
        floors.append({n: min(s[qidx[n]][0] for s in plan.states[max(act.start - 1, 0):]) for n in FALL_QUANTITIES
                       if n in qidx})
    return floors


def _failure(obs: dict[str, float], state: tuple, new_impacts: list[Impact], impact_limit: float,
             qidx: dict[str, int], pos_lms: tuple[float, ...], lateral0: float, fall_floor: list[dict[str, int]],
             current: int, abstraction: Abstraction) -> str | None:
    if abs(obs["theta_b"]) > TIP_PITCH or abs(obs["roll"]) > TIP_ROLL:
        return f"tip-over (pitch {obs['theta_b']:.0f} deg, roll {obs['roll']:.0f} deg)"
    for hit in new_impacts:
        if hit.speed > impact_limit or hit.pitch_rate > IMPACT_PITCH_RATE:
            return (f"fall impact ({hit.contact} at {hit.t:.2f} s: P {hit.speed:.2f} m/s (limit {impact_limit:.2f}),"
                    f" pitch rate {hit.pitch_rate:.0f} deg/s (limit {IMPACT_PITCH_RATE:.0f}))")
    if abs(obs["pos_lateral"] - lateral0) > LATERAL_LIMIT:
        return "left the step (sideways)"
    finite = [v for v in pos_lms if not math.isnan(v)]
    if finite and (obs["pos_x"] >= finite[-1] or obs["pos_x"] <= finite[0]):
        return "left the step (pos_x at the end of its quantity space)"
    if fall_floor:
        for name, floor in fall_floor[current].items():
            if state[qidx[name]][0] < floor - 1:
                return f"fell ({name} {abstraction.model.quantity(name).label(state[qidx[name]][0])})"
    return None

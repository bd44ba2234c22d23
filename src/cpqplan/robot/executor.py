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
import time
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
from ..execute.matching import goal_holds, unmet
from ..execute.rollout import Impact, Rollout
from .drive import Drive
from .observe import observe
from .params import GRAVITY, RobotParams, simulated
from .policy import ActionPolicy, Policy, derive_policy
from .scenario import initial_pose
from .skills import FlipperServo, SkillChooser
from .world import CAMERA, build_world

TICK = 0.01  # s
HEADING_BAND = 2.0  # deg, the abstraction's band of the heading hd
SERVO_SHARE = 0.625  # the servo pushes with at most this share of the actuator's torque limit (50 of 80 N m)
HOLD_SHARE = 1.0  # and holds a set-point it has reached with all of it: the robot's weight on the flippers
# folds them at 50 N m (Approach 2's stance at 30 cm: from -123 to -170 deg)
TIP_PITCH = 75.0  # deg
TIP_ROLL = 35.0  # deg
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


def execute(plan: Any, problem: Any, *, params: RobotParams | None = None, max_time: float = 120.0,
            record: str | Path | None = None, policy: Policy | None = None, tick: float = TICK,
            abstraction: Abstraction | None = None, values: Sequence[Mapping[str, float]] | None = None) -> Rollout:
    """Run ``plan`` closed-loop from ``problem``'s initial state and return the `Rollout`. ``record`` writes a
    GIF of it (``.mp4``: an MP4, with ffmpeg; ``.png``: a still of six frames; slow: ~0.1 s per frame at
    10 fps); ``values`` (a refinement's per-state numbers) set the policy's set-points."""
    _check_arguments(plan, problem, values=values, tick=tick, max_time=max_time)
    params = params or RobotParams.from_model(problem.model)
    world = build_world(params, initial_pose(problem, params))
    model, data = world.model, world.data()
    drive = Drive(world)
    r_cm = params.track_radius * 100
    abstraction = abstraction or negotiator_abstraction(plan.model, r_cm)
    policy = policy or derive_policy(plan, abstraction, values=values)
    servo = FlipperServo(kp=params.flipper_kp, torque_cap=params.flipper_torque * SERVO_SHARE,
                         hold_cap=params.flipper_torque * HOLD_SHARE)
    chooser = SkillChooser(servo, heading_band=abstraction.bands.get("hd", 2.0))
    names = abstraction.names
    qidx = {n: i for i, n in enumerate(names)}
    n_sub = max(1, round(tick / model.opt.timestep))
    vel_adr = int(model.sensor("vel_P").adr[0])
    impact_limit = _impact_limit(problem)
    landmarks = abstraction.landmarks
    pos_lms = landmarks[policy.position]
    timed = policy.timed  # no plan behind the policy: no plan-derived failure checks either
    fall_floor = [] if timed else _fall_floors(plan, policy, qidx)
    pos_limit = math.inf if timed else _position_limit(plan, policy.position, pos_lms) + OVERSHOOT

    frames: list[np.ndarray] = []
    renderer = None
    if record is not None:
        from ..plant.render import FrameRenderer

        renderer = FrameRenderer(model, CAMERA, width=480, height=320)
    frame_every = max(1, round(0.1 / tick))

    skills: list[str] = []
    cols: dict[str, list[float]] = {k: [] for k in ["t", *names, "roll", "yaw", "com_x", "com_z", "vz_P",
                                                   "pos_lateral", "flipper_cmd", "flipper_torque", "left",
                                                   "right", "action", "skill"]}
    observed: list[tuple[float, dict[str, str]]] = []
    last_mags: tuple[int, ...] | None = None
    switches: list[tuple[int, float]] = [(policy.actions[0].number, 0.0)] if policy.actions else []
    current, action_started = 0, 0.0
    impacts: list[Impact] = []
    recent: deque[tuple[float, float, float]] = deque()  # (t, downward speed of P m/s, |pitch rate| deg/s)
    contact_last: dict[str, float] = {k: -1e9 for k in LANDING_CONTACTS}
    progress = _Progress()
    watch = _TargetWatch()
    anticipated: tuple[int, float] | None = None
    entry: tuple[int, float] | None = None
    success, reason, t_goal = False, "time-out", None
    peak_pitch = peak_roll = peak_drop = 0.0
    lateral0: float | None = None
    wall0 = time.perf_counter()
    t = 0.0
    step = 0
    while True:
        obs = abstraction.complete(observe(model, data, params))
        vz = float(data.sensordata[vel_adr + 2])
        state = abstraction(t, obs)
        mags = tuple(m for m, _ in state)
        pitch_rate = abstraction.rates.get("theta_b", 0.0)
        if mags != last_mags:
            observed.append((t, abstraction.label(state)))
            last_mags = mags
        if lateral0 is None:
            lateral0 = obs["pos_lateral"]
        peak_pitch = max(peak_pitch, abs(obs["theta_b"]))
        peak_roll = max(peak_roll, abs(obs["roll"]))
        peak_drop = max(peak_drop, -vz)
        # --- landings
        recent.append((t, max(0.0, -vz), abs(pitch_rate)))
        while recent and t - recent[0][0] > LANDING_WINDOW:
            recent.popleft()
        n_impacts = len(impacts)
        for key in LANDING_CONTACTS:
            if obs[key] > 0:
                if t - contact_last[key] > CONTACT_CLEAR and t > 0.05:
                    impacts.append(Impact(t, key.removeprefix("touch_"), max(s for _, s, _ in recent),
                                          max(r for _, _, r in recent)))
                contact_last[key] = t
        # --- record
        _row(cols, t, obs, names, vz, servo.command, drive, current, policy, len(skills) - 1 if skills else -1)
        if renderer is not None and step % frame_every == 0:
            frames.append(renderer.render(data))
        # --- failures, goal
        failure = _failure(obs, state, impacts[n_impacts:], impact_limit, qidx, pos_lms, lateral0, fall_floor, current,
                           abstraction)
        if failure is None and obs[policy.position] > pos_limit:
            failure = f"overshot ({policy.position} {obs[policy.position]:.2f} > {pos_limit:.2f})"
        if failure is None and progress.update(t, obs, mags) > STUCK_TIME:
            failure = "stuck"
        if failure is None and current < len(policy.actions) and \
                t - watch.last_progress(current, action_started) > policy.actions[current].timeout:
            failure = f"action time-out (action {policy.actions[current].number})"
        if failure is not None:
            reason = failure
            break
        if goal_holds(problem.goal, state) and (timed or current >= len(policy.actions) - 1):
            success, reason, t_goal = True, "goal", t
            break
        if t >= max_time:
            break
        if timed and current == len(policy.actions) - 1 and t - action_started >= policy.actions[current].hold:
            reason = "segments over"
            break
        # --- advance through the plan
        # a refined position (Target.reach) is asked for while the action makes progress; stalled, magnitudes do
        while current < len(policy.actions) - 1 and _over(policy.actions[current], state,
                                                          watch.numbers(t, current, obs), abstraction.stale,
                                                          t - action_started):
            current += 1
            action_started = t
            switches.append((policy.actions[current].number, t))
        act = policy.actions[current]
        if entry is None or entry[0] != current:  # the set-point, with the sums it enters where the plan has them
            entry = (current, act.flipper_target(act.flipper, obs))
        act = replace(act, flipper=entry[1])
        pending = unmet(act.targets, state, watch.numbers(t, current, obs), abstraction.stale)
        stalled = watch.update(t, current, pending, obs, abstraction) if pending else 0.0
        if anticipated is not None and anticipated[0] != current:
            anticipated = None
        if anticipated is not None or stalled > STALL_TIME:
            goal_f = _anticipated_flipper(policy, current)
            now = act.flipper if anticipated is None else anticipated[1]
            step_f = ANTICIPATE_RATE * tick
            anticipated = (current, now + max(-step_f, min(step_f, goal_f - now)))
        if anticipated is not None:
            act = replace(act, flipper=anticipated[1])
        name, command = chooser(t, tick, act, obs, abstraction.rates)
        if name not in skills:
            skills.append(name)
        cols["skill"][-1] = float(skills.index(name))
        drive.apply(data, command)
        for _ in range(n_sub):
            mujoco.mj_step(model, data)
        t = data.time
        step += 1
    wall = time.perf_counter() - wall0
    if renderer is not None:
        from ..plant.render import write_gif, write_mp4, write_sheet

        renderer.close()
        if frames:
            write = {".mp4": write_mp4, ".png": write_sheet}.get(Path(record).suffix.lower(), write_gif)
            write(record, frames, fps=1 / (tick * frame_every))
    ref = {k: getattr(params, k) * 100 for k in ("x_step", "h_step", "x_goal")}
    return Rollout(
        success=success, reason=reason, duration=t, time_to_goal=t_goal, switches=switches,
        plan_states=[{n: plan.label(i, k) for k, n in enumerate(names)} for i in range(len(plan.states))],
        observed_states=observed, series={k: np.asarray(v, dtype=float) for k, v in cols.items()},
        impacts=impacts, peak_pitch=peak_pitch, peak_roll=peak_roll, peak_drop_speed=peak_drop, wall_time=wall,
        references=ref, last_action=policy.actions[current].number if policy.actions else 0, skills=skills,
        policy=policy, panels=PANELS, metrics={
            "peak_pitch_deg": round(peak_pitch, 2), "peak_roll_deg": round(peak_roll, 2),
            "peak_impact_m_s": round(max((i.speed for i in impacts), default=0.0), 4),
            "peak_drop_speed_m_s": round(peak_drop, 4)})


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


def _row(cols: dict[str, list[float]], t: float, obs: dict[str, float], names: list[str], vz: float,
         cmd: float | None, drive: Drive, current: int, policy: Policy, skill: int) -> None:
    cols["t"].append(t)
    for n in names:
        cols[n].append(obs[n])
    for k in ("roll", "yaw", "com_x", "com_z", "pos_lateral", "flipper_torque"):
        cols[k].append(obs[k])
    cols["vz_P"].append(vz)
    cols["flipper_cmd"].append(obs["theta_f"] if cmd is None else cmd)
    cols["left"].append(drive.left)
    cols["right"].append(drive.right)
    cols["action"].append(float(policy.actions[current].number) if policy.actions else 0.0)
    cols["skill"].append(float(skill))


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

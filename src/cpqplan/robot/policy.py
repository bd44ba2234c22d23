"""Plan -> per-action set-points and end conditions (`Policy`), a plain record a refinement stage can improve.

For each action (a maximal run of constant control values, `Plan.actions`):

- **set-points** from the action's qualitative control values: the track speed from ``v`` (0 at ``zero``, the
  landmark value at ``vmax``/``vmin``, inside an interval the witness but at least a creep speed: CP-SAT picks
  the interval's smallest integer, 1 cm/s, which would make a 1 m approach last 100 s), the heading from ``hd``
  (a landmark's value; inside an interval the landmark its direction moves towards: a turn in place), the flipper
  angle from ``theta_f`` (the witness at the action's last state, else the landmark value, else a point of the
  interval on the side its direction moves to; kept 2 bands inside the interval so the abstraction sees it there;
  the executor then moves it where the plan has the sums of the flipper angle and a measured quantity: `FlipperLimit`);
- **end condition**: the plan's last state of the action, ``states[end]``, on the non-control quantities whose
  value differs from the state before the action (what the action is meant to achieve), and on the heading when
  the action changes it (the heading is a control the robot measures: a turn is over when the heading is
  reached, not when the projections it moves merely pass their landmarks for a moment); with refined numbers, a
  driving action's position target inside an interval also asks for the refined position (``Target.reach``);
- **arrive**: an action whose speed is zero but whose end condition needs the robot to move (a position target:
  the quantity ``v`` is the derivative of, or a sum containing it) is the instant the plan *comes to rest* at that
  condition: the executor creeps there, slowing down, and stops on arrival;
- **expected duration** from the distance (witnesses or landmark values of the position quantity), the speed,
  the flipper and heading changes at nominal rates, and a time-out of 3x that plus 10 s.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from ..errors import ArgumentError
from ..execute.abstraction import Abstraction, numeric_landmarks
from ..execute.targets import TIMEOUT_FACTOR, TIMEOUT_SLACK, Target, interval_point, plan_value
from ..model import constraints as C
from ..model.compiled import CompiledModel
from ..model.quantity import Quantity
from ..plan import Plan

CREEP = 5.0  # cm/s: inside an interval moving on (inc/std)
SLOW_CREEP = 3.0  # cm/s: inside an interval slowing down (dec): the plan is about to stop
FLIPPER_RATE = 90.0  # deg/s, nominal (the servo's rate limit in skills.py)
TURN_RATE = 25.0  # deg/s, measured skid turn rate at 25 cm/s differential (docs/robot.md: 28 deg/s)


@dataclass(frozen=True)
class Arrive:
    """A position quantity to reach with the robot coming to rest: distance left = (value - x) / per_cm."""

    name: str
    value: float
    per_cm: float  # how fast this quantity moves per cm of pos_x (c2x: 2)
    sign: int  # +1: the quantity must grow


@dataclass(frozen=True)
class FlipperLimit:
    """The plan keeps ``theta_f + addend`` (a sum of the model: phi = theta_f + theta_b) inside (lo, hi) at the
    action's end. A set-point from the witnesses can break it (they satisfy the piecewise-linear envelopes, not
    the sum's geometry): the flipper is held where the measured ``addend`` puts the sum inside."""

    addend: str
    lo: float
    hi: float

    def clamp(self, flipper: float, obs: Mapping[str, float]) -> float:
        return min(max(flipper, self.lo - obs[self.addend]), self.hi - obs[self.addend])


@dataclass
class ActionPolicy:
    """What the executor does during one action and when the action is over."""

    number: int
    start: int
    end: int
    controls: dict[str, str]
    speed: float  # cm/s, mean track speed along the robot (+ = forward), held during the action
    heading: float  # deg, target hd
    turn: int  # -1 / 0 / +1: the plan's hd direction (a turn in place towards ``heading``) or 0
    turning: bool  # the plan changes hd in this action: turn (in place) until the end condition holds
    flipper: float  # deg, target theta_f
    flipper_direction: int
    # how far the flipper may go on in its direction while the plan's theta_f value holds (an interval's far end,
    # 2 bands inside; a landmark's value): where a stalled action's anticipation may push it (executor.py)
    flipper_reach: float | None = None
    flipper_limits: list[FlipperLimit] = field(default_factory=list)
    targets: list[Target] = field(default_factory=list)
    arrive: list[Arrive] = field(default_factory=list)
    arrive_speed: float = 0.0  # cm/s, signed, the creep towards an arrive target
    expected_duration: float = 0.0  # s
    timeout: float = 0.0  # s
    hold: float | None = None  # s: a timed segment, over after this long whatever the state (no plan)

    @property
    def moving(self) -> bool:
        return abs(self.speed) > 0 or bool(self.arrive)

    def flipper_target(self, flipper: float, obs: Mapping[str, float]) -> float:
        """``flipper`` moved where every sum of the flipper angle and a measured quantity is in its planned interval.
        The executor asks once, as the action begins, and holds the answer: a flipper that keeps phi fixed while the
        pitch changes is not what the plan's relative set-point means (standing on the flippers, the base end rises
        because the tips swing under the body as the pitch falls)."""
        for limit in self.flipper_limits:
            flipper = limit.clamp(flipper, obs)
        return flipper


@dataclass
class Policy:
    """Per-action set-points of one plan (index i = action number i + 1)."""

    actions: list[ActionPolicy]
    position: str  # the quantity whose derivative is the speed (pos_x)
    speed_quantity: str  # v

    def __len__(self) -> int:
        return len(self.actions)

    @property
    def timed(self) -> bool:
        """Timed segments, not a plan's actions: each ends when its ``hold`` runs out, the goal may hold in any."""
        return bool(self.actions) and all(a.hold is not None for a in self.actions)


def timed_segments(model: CompiledModel, n: int) -> Policy:
    """``n`` timed segments at rest (speed 0, flipper 0, heading 0, hold 0): the no-plan baseline's layout, whose
    set-points and holds a learner fills in. Nothing in it comes from a plan's states."""
    actions = [ActionPolicy(number=i + 1, start=0, end=0, controls={}, speed=0.0, heading=0.0, turn=0,
                            turning=False, flipper=0.0, flipper_direction=0, timeout=math.inf, hold=0.0)
               for i in range(n)]
    return Policy(actions, *_deriv_pair(model))


def _deriv_pair(model: CompiledModel) -> tuple[str, str]:
    """(position, velocity) of the model's deriv constraint on a control quantity."""
    for rule in model.rules:
        for con in rule.constraints:
            if isinstance(con, C.Deriv) and model.quantities[con.y[1]].control:
                return model.quantities[con.x[1]].name, model.quantities[con.y[1]].name
    raise ArgumentError("the model has no deriv(position, control) constraint: nothing drives the robot")


SumOf = tuple[C.Rule, Quantity, Quantity, Quantity]  # (its rule, x, y, z) of a sum x + y = z


def _sums(model: CompiledModel) -> list[SumOf]:
    """Every sum constraint of the model's state rules, with the rule it belongs to."""
    return [(rule, *(model.quantities[ref[1]] for ref in (con.x, con.y, con.z)))
            for rule in model.rules for con in rule.constraints if isinstance(con, C.Sum)]


def _position_like(model: CompiledModel, position: str) -> dict[str, float]:
    """Quantities that move with the position, and how many cm per cm of it: itself (1) and, transitively, sums
    with a moving addend (x + y = z: z moves at x's rate plus y's; the base end and the tip move with the axle,
    P + B twice as fast, the COM = B + offset with B)."""
    sums = [(x.name, y.name, z.name) for _, x, y, z in _sums(model)]
    out = {position: 1.0}
    for _ in model.quantities:  # a chain is at most that long (and a cycle of sums cannot grow rates forever)
        grew = False
        for x, y, z in sums:
            rate = out.get(x, 0.0) + out.get(y, 0.0)
            if z != position and rate > out.get(z, 0.0):
                out[z] = rate
                grew = True
        if not grew:
            break
    return out


def _flipper_sums(model: CompiledModel, flipper: str) -> list[tuple[C.Rule, str, Quantity]]:
    """(rule, the other addend, the sum) of every sum with the flipper angle as an addend and a measured
    (non-control) other addend."""
    return [(rule, b.name, z) for rule, x, y, z in _sums(model) for a, b in ((x, y), (y, x))
            if a.name == flipper and not b.control and not z.control]


def _flipper_limits(sums: list[tuple[C.Rule, str, Quantity]], state: tuple, lms: dict[str, tuple[float, ...]],
                    bands: Mapping[str, float]) -> list[FlipperLimit]:
    """The limits of the sums whose rule holds in ``state`` and whose value there is an interval (2 bands inside)."""
    out = []
    for rule, addend, total in sums:
        m = state[total.index][0]
        if m % 2 == 0 or not rule.when.holds(lambda step, i: state[i]):
            continue
        lo, hi = lms[total.name][m // 2], lms[total.name][m // 2 + 1]
        margin = 2 * bands.get(total.name, 0.0)
        if math.isfinite(lo) and math.isfinite(hi) and lo + margin < hi - margin:
            out.append(FlipperLimit(addend, lo + margin, hi - margin))
    return out


def derive_policy(plan: Plan, abstraction: Abstraction | None = None, *, creep: float = CREEP,
                  slow_creep: float = SLOW_CREEP, values: Sequence[Mapping[str, float]] | None = None) -> Policy:
    """The `Policy` of ``plan`` (module docstring); ``abstraction`` supplies bands and landmark values;
    ``values`` (per state, per quantity: a refinement's, `cpqplan.refine`) replace the plan's witnesses."""
    model = plan.model
    numeric = values is not None or plan.witnesses is not None

    def num(state: int, name: str) -> float:
        return plan_value(plan, lms, state, name, values)

    abstraction = abstraction or Abstraction(model)
    lms = numeric_landmarks(model)
    position, vname = _deriv_pair(model)
    movers = _position_like(model, position)
    controls = set(model.controls)
    vq, hq, fq = (model.quantity(n) for n in (vname, "hd", "theta_f"))
    flipper_sums = _flipper_sums(model, fq.name)
    out: list[ActionPolicy] = []
    previous_speed = 0.0
    for action in plan.actions():
        s, e = action.start, action.end
        before = max(s - 1, 0)
        state_e, state_b = plan.states[e], plan.states[before]
        # --- heading
        hmag, hdir = state_e[hq.index]
        hvals = lms["hd"]
        if hmag % 2 == 0:
            heading = hvals[hmag // 2]
        else:
            lo_h, hi_h = hvals[hmag // 2], hvals[hmag // 2 + 1]
            heading = (hi_h if hdir > 0 else lo_h) if hdir else (lo_h + hi_h) / 2
        turn = hdir
        # --- speed (world-x v -> track speed along the robot: v = s cos(hd))
        vmag, vdir = state_e[vq.index]
        vvals = lms[vname]
        if vmag % 2 == 0:
            v = vvals[vmag // 2]
        else:
            lo, hi = vvals[vmag // 2], vvals[vmag // 2 + 1]
            sign = 1.0 if hi > 0 else -1.0
            floor = slow_creep if vdir == -sign else creep
            witness = abs(num(e, vname)) if numeric else 0.0
            v = sign * min(max(witness, floor), max(abs(lo), abs(hi)))
        cos_h = math.cos(math.radians(heading))
        speed = 0.0 if abs(cos_h) < 0.5 else v / cos_h
        # --- flipper
        fmag, fdir = state_e[fq.index]
        fvals = lms["theta_f"]
        margin = 2 * abstraction.bands["theta_f"]
        if fmag % 2 == 0:
            flipper = reach = fvals[fmag // 2]
        else:
            lo, hi = fvals[fmag // 2], fvals[fmag // 2 + 1]
            reach = {1: hi - margin, -1: lo + margin}.get(fdir, (lo + hi) / 2)
            if numeric:
                flipper = num(e, "theta_f")
                if fdir and e + 1 < len(plan.states):  # moving: aim where the plan's next state has it
                    ahead = num(e + 1, "theta_f")
                    if (ahead - flipper) * fdir > 0:
                        flipper = ahead
                flipper = min(max(flipper, lo + margin), hi - margin)
            else:
                flipper = interval_point(lo, hi, fdir, margin)
        # --- end condition
        targets = []
        for q in model.quantities:
            if q.index in controls and q.name != hq.name:
                continue
            (m, d), (mb, db) = state_e[q.index], state_b[q.index]
            if (m, d) != (mb, db):
                after = plan.states[e + 1][q.index][0] if e + 1 < len(plan.states) else None
                # with refined numbers, how far into the position's interval a driving action goes (far enough onto
                # the top for the next action to bring the COM over the edge): the magnitude ends it on entry
                drive_to = num(e, q.name) if values is not None and speed != 0.0 and q.name == position \
                    and m % 2 == 1 and m != mb else None
                targets.append(Target(q.name, q.index, m, d, mb, db, num(e, q.name), after, drive_to))
        # --- arrive: zero speed, but a position target to reach
        arrive: list[Arrive] = []
        arrive_speed = 0.0
        if speed == 0.0 and turn == 0 and previous_speed != 0.0:
            chosen = [t for t in targets if t.name == position and not t.direction_only]
            chosen = chosen or [t for t in targets if t.name in movers and not t.direction_only]
            for t in chosen[:1]:
                grow = 1 if t.magnitude > t.before else -1
                value = lms[t.name][t.magnitude // 2] if t.magnitude % 2 == 0 else t.value
                arrive.append(Arrive(t.name, value, movers[t.name], grow))
            if arrive:
                arrive_speed = math.copysign(min(abs(previous_speed), slow_creep), previous_speed)
        if speed == 0.0 and not arrive:
            # standing (or turning in place): the model turns about P, the robot about a point ~25 cm behind it,
            # so absolute positions are not what such an action achieves; its projections (sfx, sbx) are
            targets = [t for t in targets if t.name not in movers]
        # --- expected duration
        dist = abs(num(e, position) - num(before, position))
        moving_speed = abs(speed) or abs(arrive_speed)
        t_move = dist / moving_speed if moving_speed > 0 else 0.0
        t_flip = abs(num(e, "theta_f") - num(before, "theta_f")) / FLIPPER_RATE
        t_turn = abs(num(e, "hd") - num(before, "hd")) / TURN_RATE
        expected = t_move + t_flip + t_turn + 0.5
        out.append(ActionPolicy(
            number=action.number, start=s, end=e, controls=dict(action.controls), speed=speed, heading=heading,
            turn=turn, turning=bool(turn) or state_e[hq.index] != state_b[hq.index], flipper=flipper,
            flipper_direction=fdir, flipper_reach=reach,
            flipper_limits=_flipper_limits(flipper_sums, state_e, lms, abstraction.bands), targets=targets,
            arrive=arrive, arrive_speed=arrive_speed, expected_duration=expected,
            timeout=TIMEOUT_FACTOR * expected + TIMEOUT_SLACK))
        if speed != 0.0:
            previous_speed = speed
        elif not arrive:
            previous_speed = 0.0 if turn else previous_speed
    return Policy(out, position, vname)

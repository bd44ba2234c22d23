"""Generic low-level skills, driven only by observed quantities and sensed contact / pitch (never by a step
height or an approach name), and the per-tick choice of which one runs.

- ``turn``: the action does not drive and turns (hd changes in the plan) or hd is more than a band off its
  target: tracks opposite (in place), flippers held, slowing near the target;
- ``tip_wait``: the base touched an edge within 0.1 s and its leading end (the front driving forward, the base
  end in reverse) goes down faster than 3 deg/s of pitch, the pitch above 8 deg that way (the COM is over the
  edge and the base pivots on it): tracks stopped until the pitch stops moving that way for 0.2 s or is below
  8 deg. In reverse a falling pitch is the base end climbing a face, not a tip;
- ``arrive``: the action's speed is zero but its end condition needs the robot to move: creep, slowing with the
  distance left, stop on arrival;
- ``drive``: otherwise with a non-zero speed: that track speed with heading hold (differential speed against
  yaw drift);
- ``hold``: otherwise: the action's speed is zero, and in the model a zero ``v`` means pos_x stays put, so the
  tracks hold pos_x where the action began (P-control, a 0.3 cm dead band): with the rear track on the ground
  and the flippers pressing the front up, braked tracks would let the robot pivot about its rear end and P slide
  back 7 cm, where the plan has the base end dragged forward under a fixed P.

The flipper servo runs under every skill: it moves its command towards the target at a rate limit (90 deg/s)
and keeps the command within ``torque_cap / kp`` of the measured angle, so the position servo never pushes with
more than ``torque_cap`` (the executor sets it to 5/8 of the actuator's limit: 50 of 80 N m on the nominal robot, so
a weaker motor gives a weaker servo): lowering the flippers onto the top presses gently.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from .drive import Command
from .policy import ActionPolicy

TURN_SPEED = 25.0  # cm/s per track, opposite (docs/robot.md: 6.4 s per 180 deg)
TURN_MIN = 12.0  # cm/s near the target heading (at 5 cm/s a skid turn sticks)
TURN_GAIN = 1.0  # cm/s per deg of heading error
HEADING_GAIN = 0.6  # cm/s of differential speed per deg of yaw drift
HEADING_MAX = 3.0  # cm/s
ARRIVE_GAIN = 1.0  # 1/s: speed = gain * distance left
ARRIVE_MIN = 1.5  # cm/s: slower, a track pressed against an edge stalls (0.4 cm/s did)
TIP_PITCH = 8.0  # deg: below it the base is not tipping over anything
TIP_RATE = 3.0  # deg/s: the pitch falls faster than this while the base pivots
TIP_RELEASE = 0.2  # s the pitch must stop falling before the tracks run again
EDGE_MEMORY = 0.1  # s: contact flags flicker; an edge contact counts this long
HOLD_GAIN = 2.0  # cm/s of track speed per cm pos_x is off where a standing action began
HOLD_MAX = 5.0  # cm/s
HOLD_BAND = 0.3  # cm (the abstraction's length band)


def wrap(angle: float) -> float:
    """Angle in (-180, 180]."""
    return -math.remainder(-angle, 360.0)


@dataclass
class FlipperServo:
    """Rate-limited, torque-capped set-point for the flipper's position servo (deg)."""

    kp: float  # N m / rad of the simulated servo
    rate: float = 90.0  # deg/s
    torque_cap: float = 50.0  # N m
    hold_cap: float | None = None  # N m once the set-point is reached and a load pushes the flipper off it
    command: float | None = None
    _reached: float | None = field(default=None, init=False, repr=False)  # the set-point the command last got to

    def step(self, target: float, measured: float, dt: float) -> float:
        cmd = measured if self.command is None else self.command
        step = self.rate * dt
        cmd += max(-step, min(step, target - cmd))
        if abs(cmd - target) < 1e-9:
            self._reached = target
        held = self.hold_cap is not None and self._reached == target
        cap = math.degrees((self.hold_cap if held else self.torque_cap) / self.kp)
        cmd = max(measured - cap, min(measured + cap, cmd))
        self.command = cmd
        return cmd


@dataclass
class TipWatch:
    """Is the base pivoting forward over an edge? (sensed: edge contact, pitch and its rate)."""

    last_edge: float = -1e9
    tipping: bool = False
    calm_since: float | None = None

    def update(self, t: float, obs: Mapping[str, float], pitch_rate: float, lead: float = 1.0) -> bool:
        """``lead``: +1 driving forward, -1 in reverse. A base tips over an edge with its leading end going down
        (forward: the pitch falls; in reverse it rises); a pitch that falls in reverse is the base end climbing."""
        if obs.get("touch_base_edge", 0.0) > 0:
            self.last_edge = t
        on_edge = t - self.last_edge <= EDGE_MEMORY
        pitch = lead * obs["theta_b"]
        falling = lead * pitch_rate < -TIP_RATE
        if not self.tipping:
            self.tipping = on_edge and falling and pitch > TIP_PITCH
            self.calm_since = None
        elif pitch < TIP_PITCH:
            self.tipping = False
        elif not falling:
            self.calm_since = t if self.calm_since is None else self.calm_since
            if t - self.calm_since >= TIP_RELEASE:
                self.tipping = False
        else:
            self.calm_since = None
        return self.tipping


@dataclass
class SkillChooser:
    """Chooses and runs one skill per tick for the current action (see the module table)."""

    servo: FlipperServo
    heading_band: float = 2.0
    tip: TipWatch | None = None
    turn_sign: float = 0.0
    action: int = -1
    hold_x: float | None = None  # pos_x where the current standing action began

    def __post_init__(self) -> None:
        self.tip = self.tip or TipWatch()

    def _turn(self, act: ActionPolicy, obs: Mapping[str, float]) -> float:
        yaw = obs["yaw"]
        if self.turn_sign == 0.0:
            self.turn_sign = 1.0 if yaw >= 0 else -1.0  # keep the side of the turn: yaw flickers at +-180
        desired = self.turn_sign * act.heading
        err = wrap(desired - yaw)
        if act.turn and abs(err) <= self.heading_band:  # the plan's interval value: keep turning past it
            err = math.copysign(self.heading_band * 3, self.turn_sign * act.turn)
        return math.copysign(min(TURN_SPEED, max(TURN_MIN, TURN_GAIN * abs(err))), err)

    def _heading_hold(self, act: ActionPolicy, obs: Mapping[str, float]) -> float:
        sign = 1.0 if obs["yaw"] >= 0 else -1.0
        err = wrap(sign * act.heading - obs["yaw"])
        return max(-HEADING_MAX, min(HEADING_MAX, HEADING_GAIN * err))

    def __call__(self, t: float, dt: float, act: ActionPolicy, obs: Mapping[str, float],
                 rates: Mapping[str, float]) -> tuple[str, Command]:
        if act.number != self.action:
            self.action, self.turn_sign, self.hold_x = act.number, 0.0, None
        flipper = self.servo.step(act.flipper, obs["theta_f"], dt)
        lead = -1.0 if (act.speed or act.arrive_speed) < 0 else 1.0
        tipping = self.tip.update(t, obs, rates.get("theta_b", 0.0), lead)
        off_heading = abs(obs["hd"] - act.heading) > self.heading_band
        if not act.moving and (act.turning or off_heading):
            return "turn", Command.drive(0.0, self._turn(act, obs), flipper=flipper)
        if tipping and act.moving:
            return "tip_wait", Command.drive(0.0, 0.0, flipper=flipper)
        if act.arrive:
            left = min(a.sign * (a.value - obs[a.name]) / a.per_cm for a in act.arrive)
            if left <= 0:
                return "hold", Command.drive(0.0, 0.0, flipper=flipper)
            speed = math.copysign(max(ARRIVE_MIN, min(abs(act.arrive_speed), ARRIVE_GAIN * left)), act.arrive_speed)
            return "arrive", Command.drive(speed, self._heading_hold(act, obs), flipper=flipper)
        if act.speed != 0.0:
            return "drive", Command.drive(act.speed, self._heading_hold(act, obs), flipper=flipper)
        return "hold", Command.drive(self._position_hold(obs), 0.0, flipper=flipper)

    def _position_hold(self, obs: Mapping[str, float]) -> float:
        """Track speed that keeps pos_x where this standing action began (0 while facing sideways)."""
        if self.hold_x is None:
            self.hold_x = obs["pos_x"]
        err = self.hold_x - obs["pos_x"]
        cos_h = math.cos(math.radians(obs["hd"]))
        if abs(err) < HOLD_BAND or abs(cos_h) < 0.5:
            return 0.0
        return max(-HOLD_MAX, min(HOLD_MAX, HOLD_GAIN * err / cos_h))

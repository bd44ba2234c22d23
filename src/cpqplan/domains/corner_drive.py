"""Approach 1's drive up the corner: can the tracks push the base up the corner until the COM passes it?
(docs/models/negotiator-statics.md, "The drive up the corner").

Front first, the rear roller stands on the ground and the base rests on the step's corner K at pitch θ. The
tracks' belts slide over both contacts, so each pushes the robot with its full traction: μN₁ forward at the
ground, μN₂ up the base at the corner. With the rear roller's centre C at height r, K touches the belt's
bottom line at d = (h − r (1 − cos θ)) / sin θ along the base from C. The vertical balance and the moments about
C give the corner's normal force

    N₂ = W (a cos θ − e' sin θ − μ r) / (d + μ r (1 − cos θ − μ sin θ)),

with the COM a along the base from C and e' above the rollers' centre line, and the net push along the ground

    μ W − N₂ (1 + μ²) sin θ.

While it is positive the robot climbs on and the pitch grows. It *stalls* at the first pitch where it is not.
It *tips* at the first pitch where the COM is over the corner: its lead beyond the corner,
(a − d) cos θ − e sin θ with e its height above the belt's bottom line, turns positive (`statics`' condition (1)).
Whichever comes first decides: the COM gets over the corner only if it tips before it stalls. Low steps tip at
gentle pitches, where the corner carries little. On high ones the rear roller carries more of the weight. In
between lies a band of heights where the push runs out a degree or less before the COM gets there.

Both belts are taken to slip, which holds for μ up to about 1; with more grip the static problem has other
solutions and the formula no longer describes the robot.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import RobotParams
from ..robot.params import TIP_PITCH
from .statics import approach1_layout


@dataclass(frozen=True)
class CornerDrive:
    """Where, driving front first up the corner of a step, the COM passes it and where the tracks stall (deg)."""

    height: float  # m
    tip_pitch: float | None  # the first pitch with the COM over the corner (None: not below the tip-over pitch)
    stall_pitch: float | None  # the first pitch where the push along the ground is no longer positive
    lead: float  # m: the COM's largest lead beyond the corner before the stall (negative: it stays short)

    @property
    def stalls(self) -> bool:
        """The tracks stop pushing before the COM gets over the corner."""
        return self.stall_pitch is not None and (self.tip_pitch is None or self.stall_pitch < self.tip_pitch)


def corner_drive(robot: RobotParams, height: float, friction: float | None = None,
                 tip_pitch: float = TIP_PITCH) -> CornerDrive:
    """The drive up a corner ``height`` m high, the flippers level (φ = 0, as the plans hold them above the top)."""
    mu = robot.friction if friction is None else friction
    pitch = np.arange(1.0, tip_pitch, 0.05)
    th = np.radians(pitch)
    y, a, e = approach1_layout(robot, pitch)
    r = robot.track_radius
    up = e - r  # the COM's height above the rollers' centre line
    d = (height - y) / np.sin(th)
    lead = (a - d) * np.cos(th) - e * np.sin(th)  # the COM's horizontal lead beyond the corner
    normal = (a * np.cos(th) - up * np.sin(th) - mu * r) / (d + mu * r * (1 - np.cos(th) - mu * np.sin(th)))
    push = mu - normal * (1 + mu * mu) * np.sin(th)
    valid = d <= robot.b_length  # the corner under the base, not beyond its front

    def first(mask: np.ndarray) -> int | None:
        hits = np.flatnonzero(mask & valid)
        return int(hits[0]) if hits.size else None

    tip, stall = first(lead >= 0), first(push <= 0)
    before = valid & (np.arange(pitch.size) < (pitch.size if stall is None else stall))
    return CornerDrive(height, None if tip is None else float(pitch[tip]),
                       None if stall is None else float(pitch[stall]),
                       float(lead[before].max()) if before.any() else float(lead[valid].max()))


def stall_band(robot: RobotParams, lo: float = 0.05, hi: float | None = None, step: float = 0.005,
               friction: float | None = None) -> tuple[float, float] | None:
    """The lowest and highest step (m, on a ``step`` grid from ``lo`` to ``hi``, by default the flipper's reach)
    where the tracks stall before the COM passes the corner, or None where they never do."""
    top = robot.f_length if hi is None else hi
    stalled = [h for h in np.arange(lo, top + step / 2, step) if corner_drive(robot, float(h), friction).stalls]
    return (round(float(stalled[0]), 4), round(float(stalled[-1]), 4)) if stalled else None

"""Commands for the simulated robot: track speeds (moving contact surfaces) and the flipper servo's target.

A track has no joint: its speed is the `surfacevel` of its belt and roller geoms, which lives in the MjModel
(``model.geom_surfacevel``), so one MjModel drives one robot. The flipper tracks move with the main track of
their side, as on the Negotiator, where one motor per side drives both.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

from .world import FLIPPER_ACTUATOR, SIDES, World


@dataclass(frozen=True)
class Command:
    """What the executor sets each tick: track speeds in cm/s (the model's units) and a flipper target in deg.

    ``flipper=None`` leaves the servo's target where it is.
    """

    left: float = 0.0
    right: float = 0.0
    flipper: float | None = None

    @classmethod
    def drive(cls, speed: float, turn: float = 0.0, flipper: float | None = None) -> Command:
        """Mean track speed ``speed`` (cm/s, + = forward along the robot) and differential ``turn`` (cm/s, + = left).

        Turning in place is ``drive(0, turn)``: the left track runs at -turn, the right at +turn.
        """
        return cls(left=speed - turn, right=speed + turn, flipper=flipper)


class Drive:
    """Maps commands onto one world's track surfaces and flipper actuator (ids resolved once)."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.model = world.model
        self._ids: dict[str, np.ndarray] = {}
        self._unit: dict[str, np.ndarray] = {}
        for side in SIDES:
            ids = world.track_geoms[side]
            unit = np.zeros((len(ids), 6))
            for k, gid in enumerate(ids):
                # belts are boxes (axle = local y), rollers are cylinders (axle = local z): omega = speed / radius
                axis = 5 if self.model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_CYLINDER else 4
                unit[k, axis] = 1.0 / world.track_geom_radius[side][k]
            self._ids[side], self._unit[side] = ids, unit
        self._act = self.model.actuator(FLIPPER_ACTUATOR).id
        self.max_speed = world.params.max_track_speed
        self.left = 0.0
        self.right = 0.0

    def set_tracks(self, left: float, right: float) -> None:
        """Track speeds in cm/s (+ drives the robot forward), clipped to the motor limit."""
        lim = self.max_speed * 100
        self.left, self.right = float(np.clip(left, -lim, lim)), float(np.clip(right, -lim, lim))
        for side, speed in (("left", self.left), ("right", self.right)):
            self.model.geom_surfacevel[self._ids[side]] = (speed / 100) * self._unit[side]

    def set_flipper(self, data: mujoco.MjData, theta_f: float) -> None:
        """The flipper servo's target angle, deg relative to the base (+ raises the tip)."""
        data.ctrl[self._act] = math.radians(theta_f)

    def apply(self, data: mujoco.MjData, command: Command) -> None:
        self.set_tracks(command.left, command.right)
        if command.flipper is not None:
            self.set_flipper(data, command.flipper)


def set_tracks(world: World, left: float, right: float) -> None:
    """One-off form of `Drive.set_tracks` (builds the id tables each call; use a `Drive` in loops)."""
    Drive(world).set_tracks(left, right)

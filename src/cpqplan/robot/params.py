"""The simulated Negotiator's dimensions and physical constants, in SI units.

The dimensions (f_length, b_length, x0, x_step, x_goal, h_step) come from the qualitative model's parameters, so
the planner and the simulator share one source of truth; everything else is a physical property the side-view
model does not have, with a default a real robot could have (docs/robot.md explains each choice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any

#: The qualitative model's parameters that set the simulated world's dimensions.
MODEL_DIMENSIONS = ("x0", "x_step", "x_goal", "h_step", "f_length", "b_length", "v_max")
DRIVEN = ("pos_x", "pos_y", "v", "hd", "theta_f", "theta_b")  # what the executor observes and commands


GRAVITY = 9.81  # m/s^2: MuJoCo's default, which the world keeps
TIP_PITCH = 75.0  # deg: past this base pitch the robot is tipping over (the executor's failure; the steepest
# pitch a climb may use in the statics, the scripted stances and the reward's pitch penalty)
TIP_ROLL = 35.0  # deg: the same for roll

def simulated(model: Any) -> bool:
    """Can the simulator build a robot for ``model`` (a compiled model) and execute its plans? It needs the
    model's dimensions (``MODEL_DIMENSIONS``) and the quantities the executor observes and drives (``DRIVEN``)."""
    names = {q.name for q in model.quantities}
    return all(p in model.parameters for p in MODEL_DIMENSIONS) and all(q in names for q in DRIVEN)


@dataclass(frozen=True)
class MassPart:
    """A lump of mass rigidly fixed to the base: a box in the base frame (origin at the front axle, x forward)."""

    name: str
    mass: float  # kg
    pos: tuple[float, float, float]  # m, box centre
    half: tuple[float, float, float]  # m, box half sizes


@dataclass(frozen=True)
class RobotParams:
    """Everything `world.build` needs. Lengths in m, masses in kg, speeds in m/s, torques in N m."""

    # --- from the qualitative model -------------------------------------------------------------
    x0: float = 0.0  # where the front axle's contact point P starts
    x_step: float = 1.0  # the step's face
    x_goal: float = 2.0  # where P must end
    h_step: float = 0.20  # the step's height
    f_length: float = 0.30  # flipper length, axle P to tip T
    b_length: float = 0.60  # base length, front axle P to rear end B
    v_max: float = 0.10  # the planner's top track speed

    # --- physical: tracks -----------------------------------------------------------------------
    track_radius: float = 0.05  # roller radius = half the track height; P lies this far below the axle
    track_width: float = 0.12  # each track's width
    track_gauge: float = 0.34  # distance between the track centre lines (y = +-17 cm)
    track_rollers: int = 5  # rollers along each main track, both ends included (they carry the load)
    flipper_rollers: int = 2  # the flipper's axle pulley and tip pulley
    belt_recess: float = 0.0005  # the belt box is this much thinner than the rollers (2 mm made a bump at each roller)
    max_track_speed: float = 0.40  # motor limit; commands are clipped to it
    friction: float = 0.9  # sliding friction of every geom (rubber on concrete)

    # --- physical: flippers ---------------------------------------------------------------------
    flipper_width: float = 0.05
    flipper_gap: float = 0.01  # clearance between a flipper and its main track
    flipper_mass: float = 1.0  # each (two flippers)
    flipper_torque: float = 80.0  # actuator torque limit on the common axle (both flippers)
    flipper_kp: float = 2000.0  # position servo stiffness, N m / rad (80 N m saturates at 2.3 deg of error)
    flipper_armature: float = 0.05  # reflected gearbox inertia, kg m^2 (also keeps the servo stable at 2 ms)
    flipper_damping: float = 2.0  # joint damping, N m s / rad

    # --- physical: mass layout of the base (25 kg in total with the flippers) --------------------
    hull_mass: float = 8.0  # the collision box between the tracks
    drive_mass: float = 7.0  # motors and gearboxes, low in the hull
    battery_mass: float = 4.0  # low and ahead of the base centre, so the COM passes a step's edge sooner
    battery_ahead: float = 0.06  # battery centre ahead of the base centre
    track_mass: float = 2.0  # each (belt and rollers)
    hull_half_height: float = 0.04
    hull_drop: float = 0.005  # hull centre below the axle line (ground clearance = track_radius - 0.045 m)

    # --- simulation -----------------------------------------------------------------------------
    timestep: float = 0.002
    elliptic_cone: bool = True  # skid turns: 6.1 s per 180 deg against 8.1 s with pyramidal cones, same speed

    # --- construction ---------------------------------------------------------------------------
    @classmethod
    def from_model(cls, model: Any, **physical: Any) -> RobotParams:
        """Read the dimensions from a compiled qualitative model (its pint quantities), then apply overrides.

        ``model`` is a `cpqplan.model.compiled.CompiledModel` (``problem.model``) or anything with a
        ``parameters`` mapping of pint quantities; ``physical`` overrides any field (in SI units).
        """
        values: dict[str, float] = {}
        for name in MODEL_DIMENSIONS:
            if name in model.parameters:
                unit = "m/s" if name == "v_max" else "m"
                values[name] = float(model.parameters[name].to(unit).magnitude)
        unknown = set(physical) - {f.name for f in fields(cls)}
        if unknown:
            raise TypeError(f"unknown RobotParams field(s): {', '.join(sorted(unknown))}")
        return cls(**{**values, **physical})

    def with_(self, **changes: Any) -> RobotParams:
        return replace(self, **changes)

    # --- derived geometry -----------------------------------------------------------------------
    @property
    def track_y(self) -> float:
        """Track centre line's distance from the robot's centre plane."""
        return self.track_gauge / 2

    @property
    def flipper_y(self) -> float:
        """Flipper centre plane's distance from the robot's centre plane (outside the tracks)."""
        return self.track_y + self.track_width / 2 + self.flipper_gap + self.flipper_width / 2

    @property
    def hull_half_width(self) -> float:
        return self.track_y - self.track_width / 2

    @property
    def base_parts(self) -> tuple[MassPart, ...]:
        """The base's mass lumps; the tracks' own mass sits on their centre lines."""
        c = -self.b_length / 2
        hw = self.hull_half_width
        low = -self.hull_drop - self.hull_half_height + 0.01  # centre of the 2 cm thick layer at the hull's floor
        return (
            MassPart("hull", self.hull_mass, (c, 0.0, -self.hull_drop), (self.b_length / 2, hw, self.hull_half_height)),
            MassPart("drive", self.drive_mass, (c, 0.0, low), (self.b_length / 2 - 0.05, hw - 0.02, 0.01)),
            MassPart("battery", self.battery_mass, (c + self.battery_ahead, 0.0, low + 0.01), (0.06, hw - 0.03, 0.02)),
            MassPart("track_left", self.track_mass, (c, self.track_y, 0.0), (self.b_length / 2, self.track_width / 2,
                                                                              self.track_radius)),
            MassPart("track_right", self.track_mass, (c, -self.track_y, 0.0), (self.b_length / 2, self.track_width / 2,
                                                                                self.track_radius)),
        )

    @property
    def total_mass(self) -> float:
        return sum(p.mass for p in self.base_parts) + 2 * self.flipper_mass

    def com_offset(self, theta_f_deg: float = 0.0) -> tuple[float, float]:
        """The whole robot's COM relative to the base centre, in the base frame: (ahead, up) in m.

        The base centre is the midpoint of the two axles (on the axle line, track_radius above the ground when
        level); the midpoint of the model's P and B lies track_radius lower. The flippers' mass (uniform along
        their length) moves the COM with theta_f.
        """
        m = self.total_mass
        cx = -self.b_length / 2
        sx = sum(p.mass * (p.pos[0] - cx) for p in self.base_parts)
        sz = sum(p.mass * p.pos[2] for p in self.base_parts)
        a = math.radians(theta_f_deg)
        mf = 2 * self.flipper_mass
        sx += mf * (-cx + self.f_length / 2 * math.cos(a))
        sz += mf * self.f_length / 2 * math.sin(a)
        return sx / m, sz / m

    def pitch_inertia(self, theta_f_deg: float = 0.0) -> float:
        """The whole robot's moment of inertia about its COM for pitching (kg m^2): the base's boxes and
        the flippers as uniform rods, in the same frame as `com_offset`."""
        ahead, up = self.com_offset(theta_f_deg)
        com = (ahead - self.b_length / 2, up)  # from the front axle
        total = 0.0
        for p in self.base_parts:
            total += p.mass * ((2 * p.half[0]) ** 2 + (2 * p.half[2]) ** 2) / 12
            total += p.mass * ((p.pos[0] - com[0]) ** 2 + (p.pos[2] - com[1]) ** 2)
        a, mf, half = math.radians(theta_f_deg), 2 * self.flipper_mass, self.f_length / 2
        total += mf * self.f_length ** 2 / 12
        total += mf * ((half * math.cos(a) - com[0]) ** 2 + (half * math.sin(a) - com[1]) ** 2)
        return total

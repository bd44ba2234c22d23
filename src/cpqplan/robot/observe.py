"""Map the simulated state onto the qualitative model's quantities, in the model's units (cm, deg, cm/s).

Everything is read from sensors that mj_step already computed (positions, axes, velocity, joint angle, COM and
contact counts), so one call is a handful of numpy slices: the closed-loop executor calls it every tick.

Definitions (docs/robot.md has the figure):
- P (pos_x, pos_y): the point track_radius below the front axle, perpendicular to the base: the bottom of the
  track under the axle. On flat ground it touches the ground, so pos_y = 0 there, as in the model.
- B (pos_bx, pos_by): the same point under the rear roller, b_length behind P along the base.
- T (pos_fx, pos_fy): the flipper tip's centre shifted by the same -track_radius along the base normal, so
  T - P = f_length * (cos phi, sin phi) exactly (mirrored in x when facing away), as the model's geometry says.
- theta_b: base pitch, + = front axle above the rear end (whatever the heading); theta_f: the flipper joint
  angle wrapped to (-180, 180], + raises the tip; phi = theta_f + theta_b.
- hd: heading in [0, 180] deg, |yaw|: 0 faces +x (the step), 180 faces away; the model's side view cannot tell
  a left turn from a right one, ``yaw`` keeps the sign (+ = counter-clockwise seen from above).
- v: P's world-x velocity.
"""

from __future__ import annotations

import math

import mujoco

from .params import RobotParams

_CONTACTS = ("flipper", "flipper_ground", "flipper_step", "flipper_top", "flipper_edge",
             "base_ground", "base_step", "base_top", "base_face", "base_edge")
_DEG = 180.0 / math.pi


class Observer:
    """Sensor addresses of one model, resolved once."""

    def __init__(self, model: mujoco.MjModel, params: RobotParams) -> None:
        self.model = model
        self.radius = params.track_radius

        def adr(name: str) -> int:
            return int(model.sensor(name).adr[0])

        self.P, self.B, self.tip = adr("pos_P"), adr("pos_B"), adr("pos_tip")
        self.xa, self.ya, self.za = adr("xaxis"), adr("yaxis"), adr("zaxis")
        self.vel, self.com = adr("vel_P"), adr("com")
        self.flip, self.torque = adr("flipper_angle"), adr("flipper_torque")
        self.contacts = [(f"touch_{name}", adr(f"c_{name}")) for name in _CONTACTS]

    def __call__(self, data: mujoco.MjData) -> dict[str, float]:
        sd = data.sensordata.tolist()  # one copy into Python floats: cheaper than many numpy element reads
        r = self.radius
        px, py, pz = sd[self.P:self.P + 3]
        bx, bz = sd[self.B], sd[self.B + 2]
        xa0, xa1, xa2 = sd[self.xa:self.xa + 3]
        ya2, za0, za2 = sd[self.ya + 2], sd[self.za], sd[self.za + 2]
        tx, tz = sd[self.tip] - r * za0, sd[self.tip + 2] - r * za2  # T = tip centre - r * base normal
        theta_b = math.asin(max(-1.0, min(1.0, xa2))) * _DEG
        theta_f = math.remainder(sd[self.flip], 2 * math.pi) * _DEG
        yaw = math.atan2(xa1, xa0) * _DEG
        c = self.com
        out = {
            "pos_x": px * 100, "pos_y": pz * 100,
            "pos_fx": tx * 100, "pos_fy": tz * 100,
            "pos_bx": bx * 100, "pos_by": bz * 100,
            "theta_b": theta_b, "theta_f": theta_f, "phi": theta_f + theta_b,
            "hd": abs(yaw), "yaw": yaw,
            "v": sd[self.vel] * 100,
            "sfx": (tx - px) * 100, "sfy": (tz - pz) * 100,
            "sbx": (bx - px) * 100, "sby": (bz - pz) * 100,
            "c2x": (px + bx) * 100, "c2y": (pz + bz) * 100,
            "roll": math.atan2(ya2, za2) * _DEG,
            "com_x": sd[c] * 100, "com_y": sd[c + 1] * 100, "com_z": sd[c + 2] * 100,
            "pos_lateral": py * 100,
            "flipper_torque": sd[self.torque],
        }
        for key, a in self.contacts:
            out[key] = 1.0 if sd[a] > 0 else 0.0
        return out


_CACHE: dict[int, Observer] = {}


def observe(model: mujoco.MjModel, data: mujoco.MjData, params: RobotParams) -> dict[str, float]:
    """The model's quantities now (see the module docstring); the Observer for ``model`` is cached."""
    obs = _CACHE.get(id(model))
    if obs is None or obs.model is not model:
        obs = _CACHE[id(model)] = Observer(model, params)
    return obs(data)

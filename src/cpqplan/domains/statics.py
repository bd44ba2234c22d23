"""The statics thresholds of the Negotiator's two approaches, from the robot's mass layout
(docs/models/negotiator-statics.md derives them).

The kinematic model (``negotiator.Thresholds``) asks whether the *midpoint* of the base can pass over the
step's corner; the robot tips over the corner only when its *centre of mass* does, and the COM sits off the
midpoint (ahead of it, by the battery and the flippers, and above the track's bottom line), while the pitch
is limited. In the side view, with the base resting on the corner at pitch θ and one end's roller on its
support at height ``y(θ)``, the COM is past the corner when

    h  <=  y(θ) + sin θ · (a − e · tan θ)

where ``a`` is the COM's distance along the base from that end and ``e`` its height above the track's
bottom line. The highest step an approach can tip over is the maximum of the right side over 0 < θ <= the
tip-over pitch:

- **Approach 1** (front first; the rear roller on the ground, the flippers lying on the top): the rear
  roller's lowest point touches the ground, so ``y = r (1 − cos θ)``; ``a`` = L/2 + the COM's lead. The
  flippers must also reach the top, so h <= F as in the kinematic model.
- **Approach 2** (base end first, the robot standing on its flipper tips, flippers vertical): the axle is
  F + r above the ground, so ``y = F + r (1 − cos θ)``; ``a`` = L/2 − the COM's lead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..robot import RobotParams
from ..robot.params import TIP_PITCH
from .negotiator import Thresholds


@dataclass(frozen=True)
class Tipping:
    """The highest corner the COM can pass for one approach, and the pitch where it does (the optimum)."""

    height: float  # m above the ground
    pitch: float  # deg
    lever: float  # m: a, the COM's distance along the base from the supporting end
    above: float  # m: e, the COM's height above the track's bottom line


def _best(support: np.ndarray, lever: np.ndarray, above: np.ndarray, pitch: np.ndarray) -> Tipping:
    th = np.radians(pitch)
    reach = support + np.sin(th) * (lever - above * np.tan(th))
    k = int(np.argmax(reach))
    return Tipping(float(reach[k]), float(pitch[k]), float(lever[k]), float(above[k]))


def approach1_layout(robot: RobotParams, pitch: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Front first, at each pitch (deg): the rear roller's lowest point ``y``, and the COM's distance ``a`` along
    the base from it and height ``e`` above the track's bottom line, with the flippers level (φ = 0, θ_f = −θ)."""
    ahead, up = np.array([robot.com_offset(-p) for p in pitch]).T
    r = robot.track_radius
    return r * (1 - np.cos(np.radians(pitch))), robot.b_length / 2 + ahead, r + up


def approach1_tipping(robot: RobotParams, tip_pitch: float = TIP_PITCH) -> Tipping:
    """Front first: the rear roller on the ground; the flippers lie on the top (φ = 0, so θ_f = −θ)."""
    pitch = np.linspace(0.5, tip_pitch, 2000)
    return _best(*approach1_layout(robot, pitch), pitch)


def approach2_tipping(robot: RobotParams, tip_pitch: float = TIP_PITCH) -> Tipping:
    """Base end first, facing away: the axle on vertical flippers (φ = −90°, so θ_f = −90° − θ)."""
    pitch = np.linspace(0.5, tip_pitch, 2000)
    lead, up = np.array([robot.com_offset(-90.0 - p) for p in pitch]).T
    r = robot.track_radius
    return _best(robot.f_length + r * (1 - np.cos(np.radians(pitch))), robot.b_length / 2 - lead, r + up, pitch)


@dataclass(frozen=True)
class StaticsThresholds:
    """The kinematic thresholds tightened by the COM: each approach up to the lower of the two (cm)."""

    kinematic: Thresholds
    approach1_com: float  # cm: the highest corner the COM passes front first
    approach2_com: float  # cm: ... base end first, standing on the flippers
    approach1_pitch: float  # deg, where it does
    approach2_pitch: float

    @classmethod
    def of(cls, robot: RobotParams, drop: float = 5.0, tip_pitch: float = TIP_PITCH) -> StaticsThresholds:
        """For ``robot`` (dimensions in m) and the model's tolerated drop (cm)."""
        one, two = approach1_tipping(robot, tip_pitch), approach2_tipping(robot, tip_pitch)
        kin = Thresholds.of(robot.f_length * 100, robot.b_length * 100, drop)
        return cls(kin, 100 * one.height, 100 * two.height, one.pitch, two.pitch)

    @property
    def approach1_up_to(self) -> float:
        return min(self.kinematic.approach1_up_to, self.approach1_com)

    @property
    def approach2_up_to(self) -> float:
        return min(self.kinematic.approach2_up_to, self.approach2_com)

    def possible(self, approach: int, height: float) -> bool:
        """Can ``approach`` climb a step of ``height`` cm by statics and kinematics?"""
        limit = self.approach1_up_to if approach == 1 else self.approach2_up_to
        return height <= limit

    def expected(self, height: float) -> int | None:
        """The approach the statics say climbs (1 before 2, the cheaper), or None."""
        return next((a for a in (1, 2) if self.possible(a, height)), None)

    def as_dict(self) -> dict[str, float]:
        return {"kinematic_approach1": self.kinematic.approach1_up_to,
                "kinematic_approach2": self.kinematic.approach2_up_to,
                "approach1_com": round(self.approach1_com, 2), "approach2_com": round(self.approach2_com, 2),
                "approach1_pitch": round(self.approach1_pitch, 1), "approach2_pitch": round(self.approach2_pitch, 1),
                "approach1_up_to": round(self.approach1_up_to, 2), "approach2_up_to": round(self.approach2_up_to, 2)}


FLIPPERS_DOWN = -90.0  # deg: the flipper angle the statics model's COM is taken at (docs/models/negotiator-statics.md)


def statics_overrides(robot: RobotParams) -> dict[str, str]:
    """The statics-aware model's COM parameters for ``robot``: the lead ahead of the base centre and the
    height above the track's bottom line, with the flippers at -90 deg."""
    lead, up = robot.com_offset(FLIPPERS_DOWN)
    return {"com_lead": f"{100 * lead:.2f} cm", "com_height": f"{100 * (robot.track_radius + up):.2f} cm"}


def com_shifted(robot: RobotParams, shift: float) -> RobotParams:
    """``robot`` with its COM ``shift`` m further forward (the battery moves shift · total / battery mass)."""
    return robot.with_(battery_ahead=robot.battery_ahead + shift * robot.total_mass / robot.battery_mass)


def describe(t: StaticsThresholds) -> str:
    return (f"Approach 1 up to {t.approach1_up_to:.1f} cm (COM {t.approach1_com:.1f} at {t.approach1_pitch:.0f} deg, "
            f"kinematic {t.kinematic.approach1_up_to:g}); Approach 2 up to {t.approach2_up_to:.1f} cm "
            f"(COM {t.approach2_com:.1f} at {t.approach2_pitch:.0f} deg, kinematic {t.kinematic.approach2_up_to:g})")



def model_limits(f_length: float, b_length: float, com_lead: float, com_height: float,
                 tip_pitch: float = TIP_PITCH) -> tuple[float, float]:
    """The statics-aware model's own thresholds (cm, from its parameters in cm): the highest step each
    approach can tip over when the base's line itself rests on the corner (no roller under it, so y = 0
    front first and y = F on the flippers) and the COM is ``com_lead`` ahead of the midpoint and
    ``com_height`` above that line, whatever the flipper angle. Approach 1 is also bounded by the flipper's
    reach (F) and Approach 2 by the kinematic F + L/2 (models/negotiator_statics.yaml)."""
    pitch = np.linspace(0.5, tip_pitch, 2000)
    ones = np.ones_like(pitch)
    one = _best(0 * ones, (b_length / 2 + com_lead) * ones, com_height * ones, pitch)
    two = _best(f_length * ones, (b_length / 2 - com_lead) * ones, com_height * ones, pitch)
    return min(one.height, f_length, b_length / 2), min(two.height, f_length + b_length / 2)

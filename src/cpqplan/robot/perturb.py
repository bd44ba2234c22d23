"""Robot perturbations within documented ranges (docs/learning.md), applied to `RobotParams`.

| perturbation | range | how |
|---|---|---|
| friction | ±20 % | ``friction`` (every geom) scaled by 1 + δ |
| COM | ±2 cm along the base | the battery moved by δ·total_mass / battery_mass (4 of 25 kg: 12.5 cm per 2 cm) |
| flipper torque limit | ±20 % | ``flipper_torque`` (the actuator's force range) scaled by 1 + δ |

The executor's flipper servo pushes with at most 5/8 of the actuator's limit (``executor.SERVO_SHARE``: 50 of
80 N·m), so the torque perturbation scales the servo too (40..60 N·m): with friction −20 %, the centre of mass
1 cm back and the torque −20 %, the refined 20 cm policy times out (tests/test_pipeline.py) and the learner
finds one that climbs.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np

from ..arguments import within
from ..errors import ArgumentError
from .params import RobotParams

FRICTION = 0.20  # relative
COM = 0.02  # m
TORQUE = 0.20  # relative


@dataclass(frozen=True)
class Perturbation:
    """Relative friction change, COM shift (m, + = ahead) and relative flipper torque change."""

    friction: float = 0.0
    com: float = 0.0
    torque: float = 0.0

    def __post_init__(self) -> None:
        for name, value, limit in (("friction", self.friction, FRICTION), ("com", self.com, COM),
                                   ("torque", self.torque, TORQUE)):
            within(name, value, -limit, limit, f"{name} perturbation")

    def apply(self, params: RobotParams) -> RobotParams:
        """``params`` with the perturbation: the battery moves so the COM moves by ``com``."""
        battery = params.battery_ahead + self.com * params.total_mass / params.battery_mass
        return replace(params, friction=params.friction * (1 + self.friction),
                       flipper_torque=params.flipper_torque * (1 + self.torque), battery_ahead=battery)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def sample_perturbation(seed: int | np.random.Generator, *, scale: float = 1.0) -> Perturbation:
    """A perturbation drawn uniformly from the ranges (times ``scale`` ≤ 1), reproducible from ``seed``."""
    if not 0 <= scale <= 1:
        raise ArgumentError(f"scale must be within [0, 1], not {scale!r}", field="scale")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    f, c, t = rng.uniform(-1, 1, 3) * scale
    return Perturbation(float(f * FRICTION), float(c * COM), float(t * TORQUE))


def perturb(params: RobotParams, seed: int | np.random.Generator, *, scale: float = 1.0) -> RobotParams:
    """``params`` with a perturbation sampled from ``seed``."""
    return sample_perturbation(seed, scale=scale).apply(params)

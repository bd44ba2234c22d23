"""Perturbations of a MuJoCo plant within documented ranges: the simulated system is not the planner's model.

| perturbation | range | how |
|---|---|---|
| masses | ±10 % | every body's mass (and inertia) scaled by 1 + δ |
| damping | ±20 % | every joint's damping scaled by 1 + δ |
| force limit | −20 % .. 0 | every command range scaled by 1 + δ (a weaker motor, never a stronger one) |

`MujocoPlant.perturb` applies one after every reset (a suite task rebuilds its physics on reset), so every
trial of a learner runs on the same perturbed plant.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..arguments import within

MASS = 0.10  # relative
DAMPING = 0.20  # relative
FORCE = 0.20  # relative, downwards only


@dataclass(frozen=True)
class PlantPerturbation:
    """Relative changes of the masses, the damping and the force limit."""

    mass: float = 0.0
    damping: float = 0.0
    force: float = 0.0

    def __post_init__(self) -> None:
        for name, value, low, high in (("mass", self.mass, -MASS, MASS), ("damping", self.damping, -DAMPING, DAMPING),
                                       ("force", self.force, -FORCE, 0.0)):
            within(name, value, low, high, f"{name} perturbation")

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def sample_plant_perturbation(seed: int) -> PlantPerturbation:
    """A perturbation drawn uniformly from the ranges, reproducible from ``seed``."""
    m, d, f = np.random.default_rng(seed).uniform(0, 1, 3)
    return PlantPerturbation(float((2 * m - 1) * MASS), float((2 * d - 1) * DAMPING), float(-f * FORCE))

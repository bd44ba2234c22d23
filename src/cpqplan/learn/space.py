"""The parameter space of a plan's policy: a box of named parameters the sampler moves in (docs/learning.md).

A `Parameter` is one coordinate (a field of one action) with its range and starting value; a `PolicySpace` is
their box with what the sampler needs (bounds, widths, a uniform draw, reflection at the bounds). A subclass
turns a point back into a policy (``policy(x)``): `cpqplan.robot.policy_space` for the Negotiator's policies,
`plant_learning.PlantSpace` for the generic executor's.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..execute.abstraction import numeric_landmarks

MARGIN = 0.02  # fraction of a range's width cut off each end


@dataclass(frozen=True)
class Parameter:
    """One coordinate of the space: ``field`` of action ``index`` (0-based; action number ``index + 1``)."""

    index: int
    field: str  # what of the action it sets
    low: float
    high: float
    initial: float  # the derived policy's value (the box holds it)

    @property
    def name(self) -> str:
        return f"a{self.index + 1}.{self.field}"

    @property
    def width(self) -> float:
        return self.high - self.low

    @property
    def free(self) -> bool:
        return self.width > 0


@dataclass
class PolicySpace:
    """Parameters of one plan's policy; ``base`` is the derived policy the vectors modify."""

    base: Any
    parameters: tuple[Parameter, ...]
    with_plan: bool

    def __len__(self) -> int:
        return len(self.parameters)

    @property
    def names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def low(self) -> np.ndarray:
        return np.array([p.low for p in self.parameters])

    @property
    def high(self) -> np.ndarray:
        return np.array([p.high for p in self.parameters])

    @property
    def width(self) -> np.ndarray:
        return self.high - self.low

    @property
    def free(self) -> np.ndarray:
        return self.width > 0

    def initial(self) -> np.ndarray:
        """The derived (refined) policy's point (inside the box by construction)."""
        return np.array([p.initial for p in self.parameters])

    def centre(self) -> np.ndarray:
        return (self.low + self.high) / 2

    def uniform(self, rng: np.random.Generator) -> np.ndarray:
        """A point drawn uniformly from the space (one draw per parameter, fixed ones included)."""
        return self.low + rng.random(len(self)) * self.width

    def clip(self, x: Sequence[float]) -> np.ndarray:
        return np.clip(np.asarray(x, dtype=float), self.low, self.high)

    def reflect(self, x: Sequence[float]) -> np.ndarray:
        """Fold a point back into the box, mirroring at each bound (any distance outside)."""
        x = np.asarray(x, dtype=float)
        w = self.width
        out = self.low.copy()
        free = w > 0
        z = np.mod(x[free] - self.low[free], 2 * w[free])
        out[free] = self.low[free] + np.where(z > w[free], 2 * w[free] - z, z)
        return out

    def contains(self, x: Sequence[float]) -> bool:
        x = np.asarray(x, dtype=float)
        return bool(np.all(x >= self.low - 1e-9) and np.all(x <= self.high + 1e-9))

    def as_dict(self, x: Sequence[float]) -> dict[str, float]:
        return {p.name: float(v) for p, v in zip(self.parameters, x, strict=True)}

    def policy(self, x: Sequence[float]) -> Any:
        """The base policy changed by the point ``x`` (each kind of policy's subclass says how)."""
        raise NotImplementedError


def hull(ranges: Sequence[tuple[float, float]]) -> tuple[float, float]:
    return min(r[0] for r in ranges), max(r[1] for r in ranges)


def shrink(lo: float, hi: float, margin: float, physical: tuple[float, float]) -> tuple[float, float]:
    lo, hi = max(lo, physical[0]), min(hi, physical[1])  # an unbounded side: the physical limit
    if hi <= lo:
        return lo, lo
    cut = margin * (hi - lo)
    return lo + cut, hi - cut


def state_ranges(plan: Any) -> list[dict[str, tuple[float, float]]]:
    """Per state, per quantity: the numeric interval of the plan's magnitude (a landmark: (value, value)), as
    `Refinement.ranges`; landmark values from `numeric_landmarks`."""
    lms = numeric_landmarks(plan.model)
    out = []
    for state in plan.states:
        row = {}
        for q in plan.model.quantities:
            mag = state[q.index][0]
            vals = lms[q.name]
            row[q.name] = (vals[mag // 2],) * 2 if mag % 2 == 0 else (vals[mag // 2], vals[mag // 2 + 1])
        out.append(row)
    return out



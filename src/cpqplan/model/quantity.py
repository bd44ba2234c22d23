"""A compiled quantity: its quantity space, numeric landmark values and the integer witness grid.

Magnitude index ``q`` runs over ``0 .. 2n-2``: ``q = 2k`` is "at landmark k", ``q = 2k+1`` is the open
interval between landmarks k and k+1. Landmarks named ``minf``/``inf`` (or valued ±infinity) are never
reached.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

INFINITE_NAMES = {"inf", "minf", "-inf", "+inf"}
ZERO_NAMES = {"zero", "0"}
UNBOUNDED = math.inf
# the largest grid value (landmark value / resolution) a model may have: the engines extend an unbounded side by
# ten spans and multiply witnesses (mult), which stays within 64-bit integers below about 3e9 per witness
MAX_GRID = 10**8


@dataclass(frozen=True)
class Quantity:
    name: str
    landmarks: tuple[str, ...]
    values: tuple[float | None, ...]  # in ``unit``; None where unknown
    unit: str = "1"
    resolution: float = 1.0  # in ``unit``
    control: bool = False
    discrete: bool = False
    index: int = 0
    _lookup: dict[str, int] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        self._lookup.update({name: k for k, name in enumerate(self.landmarks)})

    # --- quantity space ---------------------------------------------------------------------
    @property
    def n_landmarks(self) -> int:
        return len(self.landmarks)

    @property
    def top(self) -> int:
        """Largest magnitude index."""
        return 2 * len(self.landmarks) - 2

    def landmark_index(self, name: str) -> int:
        return self._lookup[name]

    def has_landmark(self, name: str) -> bool:
        return name in self._lookup

    def infinite(self, k: int) -> bool:
        value = self.values[k]
        return self.landmarks[k] in INFINITE_NAMES or (value is not None and math.isinf(value))

    def reachable(self, q: int) -> bool:
        """False for the magnitudes of infinite landmarks (and, if discrete, for every interval)."""
        if q % 2 == 1:
            return not self.discrete
        return not self.infinite(q // 2)

    @property
    def magnitudes(self) -> tuple[int, ...]:
        return tuple(q for q in range(self.top + 1) if self.reachable(q))

    @property
    def zero(self) -> int | None:
        """Index of the zero landmark (valued 0, or named ``zero``/``0``), or None."""
        for k, (name, value) in enumerate(zip(self.landmarks, self.values, strict=True)):
            if value == 0 or (value is None and name in ZERO_NAMES):
                return k
        return None

    def label(self, q: int) -> str:
        """``top`` for a landmark, ``zero..top`` for an interval."""
        if q % 2 == 0:
            return self.landmarks[q // 2]
        return f"{self.landmarks[q // 2]}..{self.landmarks[q // 2 + 1]}"

    # --- numeric layer ----------------------------------------------------------------------
    def grid(self, k: int) -> int | None:
        """Landmark k's value as an integer number of resolution units, rounded to the nearest with
        halves away from zero (None if unknown/infinite)."""
        value = self.values[k]
        if value is None or math.isinf(value):
            return None
        units = value / self.resolution
        return int(math.copysign(math.floor(abs(units) + 0.5 + 1e-9), units))  # half away from zero

    def bounds(self, q: int) -> tuple[float, float]:
        """Inclusive integer bounds of a witness in magnitude q (±inf where nothing is known)."""
        if q % 2 == 0:
            exact = self.grid(q // 2)
            if exact is not None:
                return (exact, exact)
            below, above = q // 2 - 1, q // 2 + 1
        else:
            below, above = q // 2, q // 2 + 1
        lo, hi = -UNBOUNDED, UNBOUNDED
        for k in range(below, -1, -1):
            g = self.grid(k)
            if g is not None:
                lo = g + 1
                break
        for k in range(above, self.n_landmarks):
            g = self.grid(k)
            if g is not None:
                hi = g - 1
                break
        return (lo, hi)

    def to_value(self, witness: int) -> float:
        return witness * self.resolution

"""Observation -> qualitative state: magnitudes from numeric landmark values with tolerance bands, directions
from a short finite-difference rate with a dead band.

Why bands: a simulated quantity never sits *exactly* on a landmark (the contact is soft, the servo sags), so
"at landmark k" means "within ``band`` of its value". The bands (in the quantity's unit) are

- lengths (cm): 0.3 cm, a few mm: the robot's contact softness is ~0.002 cm, its chatter in skid turns ~0.02 cm,
  and at the top track speed (10 cm/s) P moves 0.1 cm per 10 ms control tick, so a band is never jumped over;
- angles (deg): 1.5 deg (pitch chatter is ±0.03 deg; the flipper servo sags ~1 deg under load);
- velocity v (cm/s): 0.5 cm/s (5% of v_max).

A quantity that a model function ties to another measured one (sby = -L sin(theta_b)) gets, at each landmark
of the function's points, at least the band its input's band maps to there (``function_widths``: 60 cm *
sin 1.5 deg = 1.6 cm for sby at zero): otherwise a pitch of 0.8 deg reads level while the base end's height
over the axle (-0.8 cm) does not, and no observed state has both where the plan has them together.

Directions come from the rate over the last ``window`` seconds (0.1 s) with a dead band of ``rate_band``
(band per second times ``RATE_FACTOR``: 1 cm/s for lengths, 3 deg/s for angles, 5 cm/s² for v): below it the
quantity is ``std``.

Heights measured at a rounded end (P under the front roller, B under the rear one, T under the flipper tip,
each r below its roller's centre along the *base* normal) sit r(1 - cos theta_b) above the contact point when
the base is pitched (1.2 cm at 40 deg): ``rounded`` names them with r, and a landmark's band grows upwards by
that much, so a flipper tip resting on the top reads "at h" whatever the pitch.

A qualitative-only plan's model may lack landmark values; the robot's world always has numbers, so such a
landmark takes the value of the same-named landmark of the model compiled (quantitatively) with the same
parameters (`numeric_landmarks`).
"""

from __future__ import annotations

import itertools
import math
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..model import constraints as C
from ..model.compiled import CompiledModel, compile_model
from ..model.quantity import Quantity
from ..units import registry, unit
from .derived import Derived

State = tuple[tuple[int, int], ...]

LENGTH_BAND = 0.3  # cm
ANGLE_BAND = 1.5  # deg
SPEED_BAND = 0.5  # cm/s
RATE_FACTOR = 3.0  # rate dead band = RATE_FACTOR * band per second (lengths: 0.9 cm/s)
WINDOW = 0.1  # s, finite-difference window for directions
LENGTH_BAND_Q = registry().Quantity(LENGTH_BAND, "cm")
SPEED_BAND_Q = registry().Quantity(SPEED_BAND, "cm/s")
ANGLE_BAND_Q = registry().Quantity(ANGLE_BAND, "deg")
ANGULAR_SPEED_BAND_Q = registry().Quantity(SPEED_BAND, "deg/s")
COARSE_SHARE = 8  # a band from the resolution is at most this share of the narrowest interval between landmarks
DERIVED_BAND = 1e-6  # in the quantity's unit: a quantity computed from snapped inputs (derived.py) is exact


def default_band(qty: Quantity) -> float:
    """The tolerance band of a quantity from its unit (module docstring), in that unit: a length's, a speed's or
    an angle's band converted; any other kind three resolution steps, but at most an eighth of the narrowest
    interval (a coarse resolution must not swallow an interval)."""
    try:
        own = unit(qty.unit)
    except ValueError:
        own = None
    if own is not None:
        for band in (LENGTH_BAND_Q, SPEED_BAND_Q, ANGLE_BAND_Q, ANGULAR_SPEED_BAND_Q):
            if own.dimensionality == band.units.dimensionality and _is_angle(own) == _is_angle(band.units):
                return float(band.to(own).magnitude)
    gaps = [b - a for a, b in itertools.pairwise(v for v in qty.values if v is not None and math.isfinite(v))]
    return min([max(qty.resolution, 1e-6) * 3, *(g / COARSE_SHARE for g in gaps if g > 0)])


def _is_angle(u: Any) -> bool:
    """pint counts angles as dimensionless: tell them apart by the unit's name."""
    return any(name in str(u) for name in ("radian", "degree", "turn", "revolution"))


def numeric_landmarks(model: CompiledModel) -> dict[str, tuple[float, ...]]:
    """Every quantity's landmark values; unknown ones from the same model compiled with the same parameters.

    Infinite landmarks stay infinite (they are never reached).
    """
    missing = [q for q in model.quantities if any(v is None for v in q.values)]
    reference: CompiledModel | None = None
    if missing:
        overrides = {name: f"{value.magnitude} {value.units:~}" for name, value in model.parameters.items()}
        reference = compile_model(model.spec, overrides, source=model.source)
    out: dict[str, tuple[float, ...]] = {}
    for q in model.quantities:
        values: list[float] = []
        for name, value in zip(q.landmarks, q.values, strict=True):
            if value is None and reference is not None and reference.quantity(q.name).has_landmark(name):
                ref = reference.quantity(q.name)
                value = ref.values[ref.landmark_index(name)]
            if value is None and q.infinite(len(values)):
                value = -math.inf if len(values) == 0 else math.inf  # minf first, inf last
            values.append(math.nan if value is None else float(value))
        out[q.name] = tuple(values)
    return out


def magnitude_index(value: float, landmarks: Sequence[float], band: float, slack: float = 0.0,
                    widths: Mapping[int, float] | None = None) -> int:
    """q = 2k when ``value`` is within ``band`` (``widths[k]`` where given) of landmark k (``+ slack`` above it),
    else the interval (2k+1) that holds it.

    Landmarks without a value (nan) are skipped; below the first / above the last landmark gives that landmark
    (a qualitative state cannot leave its quantity space).
    """
    known = [(k, lv) for k, lv in enumerate(landmarks) if not math.isnan(lv)]
    for k, lv in known:
        b = widths.get(k, band) if widths else band
        if -b <= value - lv <= b + slack:
            return 2 * k
    if not known or value < known[0][1]:
        return 2 * known[0][0] if known else 0
    for (k, lv), (_, lv2) in itertools.pairwise(known):
        if lv < value < lv2:
            return 2 * k + 1  # with unknown landmarks in between: the first interval after landmark k
    return 2 * known[-1][0]


def function_widths(model: CompiledModel, landmarks: Mapping[str, Sequence[float]],
                    bands: Mapping[str, float]) -> dict[str, dict[int, float]]:
    """Per quantity y of a function y = f(x) with an expression: landmark k of a point (x_l, y_k) -> the band
    x's band maps to there, max |f(x_l +- band_x) - y_k|, where that is wider than y's own band."""
    out: dict[str, dict[int, float]] = {}
    for rule in model.rules:
        for con in rule.constraints:
            if not isinstance(con, C.Function) or con.fn is None:
                continue
            qx, qy = model.quantities[con.x[1]], model.quantities[con.y[1]]
            for kx, ky in con.points:  # landmark indices
                xl, yl = landmarks[qx.name][kx], landmarks[qy.name][ky]
                if not (math.isfinite(xl) and math.isfinite(yl)):
                    continue
                spread = max(abs(con.fn(xl + d) - yl) for d in (-bands[qx.name], bands[qx.name]))
                if spread > max(bands[qy.name], out.get(qy.name, {}).get(ky, 0.0)):
                    out.setdefault(qy.name, {})[ky] = spread
    return out


def direction(rate: float, dead_band: float) -> int:
    """-1 / 0 / +1 from a rate with a dead band."""
    if rate > dead_band:
        return 1
    if rate < -dead_band:
        return -1
    return 0


@dataclass
class RateEstimator:
    """Finite difference over the last ``window`` seconds of one quantity's samples."""

    window: float = WINDOW
    samples: deque[tuple[float, float]] = field(default_factory=deque)

    def update(self, t: float, value: float) -> float:
        self.samples.append((t, value))
        while len(self.samples) > 2 and t - self.samples[1][0] >= self.window:
            self.samples.popleft()
        t0, v0 = self.samples[0]
        return 0.0 if t <= t0 else (value - v0) / (t - t0)


@dataclass
class Abstraction:
    """Maps observations (model units) onto qualitative states of one compiled model, tick after tick."""

    model: CompiledModel
    bands: dict[str, float] = field(default_factory=dict)
    rate_bands: dict[str, float] = field(default_factory=dict)
    window: float = WINDOW
    landmarks: dict[str, tuple[float, ...]] = field(default_factory=dict)
    rounded: dict[str, float] = field(default_factory=dict)  # height quantity -> radius of its rounded end (cm)
    widths: dict[str, dict[int, float]] = field(default_factory=dict)  # wider bands at some landmarks (module doc)
    pitch: str | None = None  # the quantity a rounded end's reading tilts with (module docstring)
    _rates: dict[str, RateEstimator] = field(default_factory=dict, repr=False)
    _derived: Derived | None = field(default=None, repr=False)
    rates: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.landmarks = {**numeric_landmarks(self.model), **self.landmarks}
        for q in self.model.quantities:
            self.bands.setdefault(q.name, default_band(q))
            self.rate_bands.setdefault(q.name, RATE_FACTOR * self.bands[q.name])
            self._rates[q.name] = RateEstimator(self.window)
        self.widths = {**function_widths(self.model, self.landmarks, self.bands), **self.widths}

    @property
    def names(self) -> list[str]:
        return [q.name for q in self.model.quantities]

    def magnitude(self, name: str, value: float, slack: float = 0.0) -> int:
        return magnitude_index(value, self.landmarks[name], self.bands[name], slack, self.widths.get(name))

    def value_of(self, name: str, q: int) -> float:
        """A representative value of magnitude q (the landmark, or an interval's midpoint)."""
        lms = self.landmarks[name]
        if q % 2 == 0:
            return lms[q // 2]
        return (lms[q // 2] + lms[q // 2 + 1]) / 2

    def complete(self, obs: Mapping[str, float]) -> dict[str, float]:
        """``obs`` with values for the model's quantities the robot does not measure (``derived``); the first
        call fixes which names are measured."""
        if self._derived is None:
            self._derived = Derived(self.model, set(obs))
            for name in self._derived.derived_names:  # exact values of snapped inputs (derived.py)
                self.bands[name] = min(self.bands[name], DERIVED_BAND)
                self.widths.pop(name, None)
        tilt = self._tilt(obs)

        def snap(name: str, value: float) -> float:  # the landmark's value where the value reads at one
            q = self.magnitude(name, value, self.rounded.get(name, 0.0) * tilt)
            return self.landmarks[name][q // 2] if q % 2 == 0 and math.isfinite(self.landmarks[name][q // 2]) \
                else value

        return self._derived.fill(obs, lambda name, value: (
            self.magnitude(name, value), direction(self.rates.get(name, 0.0), self.rate_bands[name])), snap)

    @property
    def stale(self) -> set[str]:
        """Derived quantities no rule of the model defined on the last tick (they keep their last value)."""
        return self._derived.stale if self._derived is not None else set()

    def _tilt(self, obs: Mapping[str, float]) -> float:
        """1 - cos(pitch): how far a rounded end's reading sits above its contact, per cm of radius."""
        return 0.0 if self.pitch is None else 1.0 - math.cos(math.radians(obs.get(self.pitch, 0.0)))

    def reset(self) -> None:
        for est in self._rates.values():
            est.samples.clear()
        self.rates.clear()

    def __call__(self, t: float, obs: Mapping[str, float]) -> State:
        """The qualitative state of ``obs`` at time ``t`` (updates the rate estimates: call once per tick)."""
        out = []
        tilt = self._tilt(obs)
        for q in self.model.quantities:
            value = obs[q.name]
            rate = self._rates[q.name].update(t, value)
            self.rates[q.name] = rate
            slack = self.rounded.get(q.name, 0.0) * tilt
            out.append((self.magnitude(q.name, value, slack), direction(rate, self.rate_bands[q.name])))
        return tuple(out)

    def label(self, state: State) -> dict[str, str]:
        names = {-1: "dec", 0: "std", 1: "inc"}
        return {q.name: f"{q.label(m)}/{names[d]}" for q, (m, d) in zip(self.model.quantities, state, strict=True)}

"""The refinement's variables and parameters.

Variables: ``x[t, q]`` (the value of quantity q in state t, in q's unit), one duration per transition
(seconds) and one margin. Every number that comes from the model or from the caller (landmark values,
interval widths, envelope coefficients, speed bounds, rate limits, the minimum duration, the margin floor,
the objective weights) is a ``cp.Parameter``: the problem is built once and re-solved with new values
without recompiling (DPP). ``Layout`` also fixes, from the plan's states alone, which constraints are
enforced where; ``assign`` fills the parameters from a compiled model, so a model recompiled with other
parameter values but the same structure can be swapped in.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from ..errors import ArgumentError
from ..model import constraints as C
from ..model.compiled import CompiledModel
from ..model.quantity import Quantity
from ..plan import State
from ..units import unit

Key = tuple[str, int, int]  # ("rule" | "transition", rule index, constraint index): a constraint's identity
PairKey = tuple  # identity of a constraint for "enforced in both states" (kind and quantities)


@dataclass(frozen=True)
class Limits:
    """Caller-chosen numbers: the margin floor (a fraction of each interval's width), the shortest duration
    of a transition (s), and rate limits per quantity name (|change| per second, in the quantity's unit)."""

    margin_floor: float = 0.01
    t_min: float = 0.1
    rates: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Span:
    """Where a value may lie for one magnitude: a known landmark (``exact``), or strictly between the nearest
    known landmarks below and above (``lo``/``hi``, None where nothing bounds it)."""

    exact: int | None
    lo: int | None
    hi: int | None


def span(q: Quantity, mag: int) -> Span:
    """The numeric span of magnitude ``mag`` (landmark indices; mirrors ``Quantity.bounds``)."""
    if mag % 2 == 0 and _known(q, mag // 2):
        return Span(mag // 2, None, None)
    below, above = (mag // 2 - 1, mag // 2 + 1) if mag % 2 == 0 else (mag // 2, mag // 2 + 1)
    lo = next((k for k in range(below, -1, -1) if _known(q, k)), None)
    hi = next((k for k in range(above, q.n_landmarks) if _known(q, k)), None)
    return Span(None, lo, hi)


def _known(q: Quantity, k: int) -> bool:
    value = q.values[k]
    return value is not None and not math.isinf(value)


def pair_key(con: C.Constraint) -> PairKey | None:
    """The constraints that relate two consecutive states when enforced in both."""
    if isinstance(con, C.Monotone):
        return ("M", con.x[1], con.y[1], con.sign)
    if isinstance(con, C.Constant):
        return ("C", con.x[1])
    if isinstance(con, C.Deriv):
        return ("D", con.x[1], con.y[1])
    return None


def enforced(model: CompiledModel, states: list[State]) -> list[list[tuple[Key, C.Constraint]]]:
    """Per state, the constraints enforced there (docs/semantics.md section 6): those of the state rules whose
    precondition holds, plus those of the active transition rules whose arguments all name ``next.``."""
    out = []
    for i, state in enumerate(states):
        prev = states[i - 1] if i > 0 else None
        active = [(("rule", r, c), con) for r, rule in enumerate(model.rules)
                  if rule.when.holds(lambda step, q, s=state: s[q])
                  for c, con in enumerate(rule.constraints)]
        if prev is not None:
            both = lambda step, q, s=state, p=prev: (s if step == 0 else p)[q]  # noqa: E731
            active += [(("transition", r, c), con) for r, rule in enumerate(model.transition_rules)
                       if rule.when.holds(both)
                       for c, con in enumerate(rule.constraints) if all(step == 0 for step, _ in con.refs)]
        out.append(active)
    return out


class Layout:
    """Variables, parameters and the structural facts (spans, enforced constraints) of one plan."""

    def __init__(self, model: CompiledModel, states: list[State], limits: Limits) -> None:
        self.model, self.states, self.limits = model, states, limits
        self.n_states, self.n_q = len(states), len(model.quantities)
        self.n_trans = self.n_states - 1
        self.x = cp.Variable((self.n_states, self.n_q), name="x")
        self.duration = cp.Variable(self.n_trans, name="duration") if self.n_trans else None
        self.margin = cp.Variable(name="margin")
        self.active = enforced(model, states)
        self.pairs = [self._pairs(t) for t in range(self.n_trans)]
        # landmark values: one entry per known finite landmark
        self.lm_index = {(q.index, k): i for i, (q, k) in enumerate(
            (q, k) for q in model.quantities for k in range(q.n_landmarks) if _known(q, k))}
        self.landmarks = cp.Parameter(len(self.lm_index), name="landmarks")
        # interval widths that normalise the margin: one per open (quantity, magnitude) used by the plan
        opens = sorted({(qi, mag) for state in states for qi, (mag, _) in enumerate(state)
                        if span(model.quantities[qi], mag).exact is None})
        self.width_index = {key: i for i, key in enumerate(opens)}
        self.widths = cp.Parameter(len(opens), nonneg=True, name="widths")
        # function envelopes: per (state, constraint) the rows a*x + b*y <= c of x's magnitude
        self.envelope_index: dict[tuple[int, Key], tuple[int, int]] = {}
        count = 0
        for t, active in enumerate(self.active):
            for key, con in active:
                if isinstance(con, C.Function):
                    forms = con.envelope_at(states[t][con.x[1]][0])
                    if forms:
                        self.envelope_index[(t, key)] = (count, count + len(forms))
                        count += len(forms)
        self.env_a, self.env_b, self.env_c = (cp.Parameter(count, name=f"envelope_{n}") for n in "abc")
        # speed bounds of deriv(x, y) per transition: the hull of y's spans in both states (section "Dynamics")
        self.speed_index: dict[tuple[int, PairKey], int] = {}
        for t, pairs in enumerate(self.pairs):
            for pk, con in pairs.items():
                if isinstance(con, C.Deriv):
                    self.speed_index[(t, pk)] = len(self.speed_index)
        self.speed_finite = {key: tuple(math.isfinite(v) for v in self.speed_bounds(key[0], key[1][2], 0.0))
                             for key in self.speed_index}
        self.speed_lo = cp.Parameter(len(self.speed_index), name="speed_lo")
        self.speed_hi = cp.Parameter(len(self.speed_index), name="speed_hi")
        self.rated = tuple(model.index[name] for name in limits.rates)
        self.rates = cp.Parameter(len(self.rated), nonneg=True, name="rates")
        self.fixed_duration = cp.Parameter(self.n_trans, nonneg=True, name="fixed_duration") if self.n_trans else None
        self.t_min = cp.Parameter(nonneg=True, name="t_min")
        self.floor = cp.Parameter(name="margin_floor")
        self.w_time = cp.Parameter(nonneg=True, name="w_time")
        self.w_margin = cp.Parameter(nonneg=True, name="w_margin")

    def _pairs(self, t: int) -> dict[PairKey, C.Constraint]:
        before = {pair_key(con) for _, con in self.active[t]} - {None}
        return {pk: con for _, con in self.active[t + 1] if (pk := pair_key(con)) in before}

    # --- numbers -------------------------------------------------------------------------------
    def assign(self, model: CompiledModel, floor: float | None = None, limits: Limits | None = None) -> None:
        """Fill every parameter from ``model`` (same structure as the layout's) and the limits."""
        if [(q.name, q.n_landmarks) for q in model.quantities] != \
                [(q.name, q.n_landmarks) for q in self.model.quantities]:
            raise ArgumentError("the model's quantities differ from those the refinement was built for")
        if {(q.index, k) for q in model.quantities for k in range(q.n_landmarks) if _known(q, k)} != \
                set(self.lm_index):
            raise ArgumentError("the model's known landmarks differ from those the refinement was built for")
        self.model = model
        self.limits = limits or self.limits
        floor = self.limits.margin_floor if floor is None else floor
        values = np.zeros(len(self.lm_index))
        for (qi, k), i in self.lm_index.items():
            values[i] = model.quantities[qi].values[k]
        self.landmarks.value = values
        self.widths.value = np.array([self.width(qi, mag) for qi, mag in self.width_index]) \
            if self.width_index else np.zeros(0)
        self._assign_envelopes(model)
        lo, hi = np.zeros(len(self.speed_index)), np.zeros(len(self.speed_index))
        for (t, pk), i in self.speed_index.items():
            a, b = self.speed_bounds(t, pk[2], floor)
            lo[i], hi[i] = (a if math.isfinite(a) else 0.0), (b if math.isfinite(b) else 0.0)
        self.speed_lo.value, self.speed_hi.value = lo, hi
        if set(self.limits.rates) != {model.quantities[q].name for q in self.rated}:
            raise ArgumentError("rate limits can change value but not which quantities they limit")
        self.rates.value = np.array([float(self.limits.rates[model.quantities[q].name]) for q in self.rated])
        self.t_min.value = float(self.limits.t_min)
        self.floor.value = float(floor)

    def _assign_envelopes(self, model: CompiledModel) -> None:
        a, b, c = (np.zeros(self.env_a.size) for _ in range(3))
        for (t, (kind, r, ci)), (i0, i1) in self.envelope_index.items():
            con = (model.rules if kind == "rule" else model.transition_rules)[r].constraints[ci]
            forms = con.envelope_at(self.states[t][con.x[1]][0])
            if len(forms) != i1 - i0:
                raise ArgumentError(f"{con.text}: the envelope has a different shape in the new model")
            rx, ry = model.quantities[con.x[1]].resolution, model.quantities[con.y[1]].resolution
            for i, (fa, fb, fc) in enumerate(forms, start=i0):  # a*wx + b*wy <= c, with w = value / resolution
                a[i], b[i], c[i] = fa / rx, fb / ry, fc
        self.env_a.value, self.env_b.value, self.env_c.value = a, b, c

    def value_of(self, qi: int, k: int) -> float:
        return float(self.model.quantities[qi].values[k])

    def scale(self, qi: int) -> float:
        """The normaliser of a half-bounded interval: the quantity's landmark span, else the largest span among
        quantities of the same unit dimension (converted), else one unit."""
        own = self._span_of(qi)
        if own > 0:
            return own
        si = self.model.si_factors
        dimension = unit(self.model.quantities[qi].unit).dimensionality
        others = [self._span_of(j) * si[j] / si[qi] for j, q in enumerate(self.model.quantities)
                  if unit(q.unit).dimensionality == dimension]
        best = max(others, default=0.0)
        return best if best > 0 else 1.0

    def _span_of(self, qi: int) -> float:
        q = self.model.quantities[qi]
        vals = [q.values[k] for k in range(q.n_landmarks) if _known(q, k)]
        return max(vals) - min(vals) if len(vals) >= 2 else 0.0

    def width(self, qi: int, mag: int) -> float:
        """Normaliser of the margin inside an open magnitude: its width, or the scale if half-bounded."""
        s = span(self.model.quantities[qi], mag)
        if s.lo is not None and s.hi is not None:
            return self.value_of(qi, s.hi) - self.value_of(qi, s.lo)
        return self.scale(qi)

    def interval(self, qi: int, mag: int, floor: float = 0.0) -> tuple[float, float]:
        """Numeric [lo, hi] of a magnitude, shrunk inside open spans by ``floor`` times the normaliser."""
        s = span(self.model.quantities[qi], mag)
        if s.exact is not None:
            v = self.value_of(qi, s.exact)
            return (v, v)
        pad = floor * self.width(qi, mag)
        lo = self.value_of(qi, s.lo) + pad if s.lo is not None else -math.inf
        hi = self.value_of(qi, s.hi) - pad if s.hi is not None else math.inf
        return (lo, hi)

    def speed_bounds(self, t: int, rate_q: int, floor: float) -> tuple[float, float]:
        """Bounds of the rate quantity over transition t: the hull of its (margin-shrunk) spans at t and t+1."""
        a = self.interval(rate_q, self.states[t][rate_q][0], floor)
        b = self.interval(rate_q, self.states[t + 1][rate_q][0], floor)
        return (min(a[0], b[0]), max(a[1], b[1]))

    def speed_factor(self, con: C.Deriv) -> float:
        """Converts (rate unit) * seconds into the integrated quantity's unit."""
        si = self.model.si_factors
        return si[con.y[1]] / si[con.x[1]]


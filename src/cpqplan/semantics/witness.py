"""The quantitative layer's integer forms: what a witness must satisfy, on each quantity's grid.

A witness is an integer number of resolution units. ``sum``/``minus`` become ``|Σ c_i w_i| <= tol``
with integer coefficients (the resolutions expressed on a common grid) and a tolerance of one unit
per operand; ``mult`` is ``|a wz - b wx wy| <= b (|wx| + |wy|) + a``. Consecutive witnesses are
ordered by the two states' directions. The CP-SAT encoding, the interval propagation and the
validator all read these definitions (docs/semantics.md, "Witness semantics").
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

from ..model import constraints as C
from ..model.compiled import CompiledModel


@dataclass(frozen=True)
class LinearForm:
    """``|Σ coefs[q] * w[q]| <= tol`` over the quantities of one state."""

    coefs: tuple[tuple[int, int], ...]  # (quantity index, integer coefficient)
    tol: int

    @property
    def reads(self) -> tuple[int, ...]:
        return tuple(q for q, _ in self.coefs)


@dataclass(frozen=True)
class ProductForm:
    """``|a*wz - b*wx*wy| <= b*(|wx| + |wy|) + a``."""

    x: int
    y: int
    z: int
    a: int
    b: int

    @property
    def reads(self) -> tuple[int, ...]:
        """z is narrowed from x and y, never the other way (intervals.py)."""
        return (self.x, self.y)


def _resolution(model: CompiledModel, qty: int) -> Fraction:
    q = model.quantities[qty]
    return Fraction(q.resolution * model.si_factors[qty]).limit_denominator(10**9)


def _integers(values: list[Fraction]) -> list[int]:
    """The values as integer multiples of their greatest common divisor.

    They are compared as ratios to the first, each the nearest fraction with a denominator of at most
    10^6: resolutions in one unit scaled by an irrational SI factor (degrees to radians) are rational
    multiples of each other, which their float products only approximate."""
    values = [Fraction(float(v / values[0])).limit_denominator(10**6) for v in values]
    num = math.gcd(*(v.numerator for v in values))
    den = math.lcm(*(v.denominator for v in values))
    base = Fraction(num, den)
    return [int(v / base) for v in values]


def linear_form(model: CompiledModel, con: C.Sum | C.Minus) -> LinearForm:
    if isinstance(con, C.Sum):
        qs = (con.x[1], con.y[1], con.z[1])
        cx, cy, cz = _integers([_resolution(model, q) for q in qs])
        return LinearForm(((qs[0], cx), (qs[1], cy), (qs[2], -cz)), cx + cy)
    qs = (con.x[1], con.y[1])
    cx, cy = _integers([_resolution(model, q) for q in qs])
    return LinearForm(((qs[0], cx), (qs[1], cy)), cx)


def product_form(model: CompiledModel, con: C.Mult) -> ProductForm:
    rx, ry, rz = (_resolution(model, r[1]) for r in (con.x, con.y, con.z))
    a, b = _integers([rz, rx * ry])
    return ProductForm(con.x[1], con.y[1], con.z[1], a, b)


def order(d_prev: int, d_next: int) -> str:
    """How the witness may change between two states: '=', '>=', '<=' or 'free'."""
    dirs = {d_prev, d_next}
    if dirs == {0}:
        return "="
    if 1 in dirs and -1 not in dirs:
        return ">="
    if -1 in dirs and 1 not in dirs:
        return "<="
    return "free"


def pair_key(con: C.Constraint) -> tuple | None:
    """Identity of a constraint for "enforced in both states" (corresponding values do not matter)."""
    if isinstance(con, C.Monotone):
        return ("M", con.x[1], con.y[1], con.sign)
    if isinstance(con, C.Constant):
        return ("C", con.x[1])
    return None

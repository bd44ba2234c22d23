"""Piecewise-linear envelopes of a declared function y = f(x), on the witness grid.

Over each x-interval between two landmarks with known values (inside the function's points), f is
sampled. Where it is concave the chord bounds y from below and tangents at TANGENTS evenly spaced
points (both ends included) bound it from above (mirrored where convex); where it changes curvature,
the sampled range (widened by the largest step between samples) bounds y. At a landmark with a known
value y is within the tolerance of f there. Each bound is one integer inequality
``a*w_x + b*w_y <= c``, loosened by one grid unit of y, by the steepest slope times one grid unit of
x, and by the rounding of its rational slope, so it contains f's graph (docs/semantics.md, "Function
envelopes").
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from fractions import Fraction

from .quantity import Quantity

SAMPLES = 64
TANGENTS = 9
Form = tuple[int, int, int]


def _upper(slope: float, at: float, value: float, qx: Quantity, qy: Quantity, xs: tuple[int, int],
           tol: float) -> Form:
    """y <= value + slope*(x - at) + tol, as q*w_y - p*w_x <= c over w_x in [xs]."""
    m = slope * qx.resolution / qy.resolution  # in grid units
    frac = Fraction(m).limit_denominator(1000)
    err = abs(m - float(frac)) * max(abs(xs[0]), abs(xs[1]))
    c0 = (value - slope * at) / qy.resolution + tol / qy.resolution + err + 1
    p, q = frac.numerator, frac.denominator
    return (-p, q, math.ceil(q * c0 + 1e-9))


def _lower(slope: float, at: float, value: float, qx: Quantity, qy: Quantity, xs: tuple[int, int],
           tol: float) -> Form:
    """y >= value + slope*(x - at) - tol, written as an upper bound of -y."""
    a, b, c = _upper(-slope, at, -value, qx, qy, xs, tol)
    return (a, -b, c)


def envelope_forms(f: Callable[[float], float], qx: Quantity, qy: Quantity, x_lo: int, x_hi: int
                   ) -> tuple[tuple[int, tuple[Form, ...]], ...]:
    """Forms per magnitude of x between landmark indices x_lo and x_hi (the function's first and last point)."""
    out = []
    for k in range(x_lo, x_hi + 1):
        xa = qx.values[k]
        if xa is None or math.isinf(xa):
            continue
        ga = qx.grid(k)
        tol = qy.resolution + abs(_slope(f, xa, qx.resolution)) * qx.resolution
        out.append((2 * k, (_upper(0.0, xa, f(xa), qx, qy, (ga, ga), tol),
                            _lower(0.0, xa, f(xa), qx, qy, (ga, ga), tol))))
        if k == x_hi or qx.values[k + 1] is None:
            continue
        xb, gb = qx.values[k + 1], qx.grid(k + 1)
        xs = [xa + (xb - xa) * i / SAMPLES for i in range(SAMPLES + 1)]
        ys = [f(x) for x in xs]
        second = [ys[i - 1] - 2 * ys[i] + ys[i + 1] for i in range(1, SAMPLES)]
        scale = max(1e-12, max(abs(y) for y in ys))
        concave = all(s <= 1e-9 * scale for s in second)
        convex = all(s >= -1e-9 * scale for s in second)
        chord = (ys[-1] - ys[0]) / (xb - xa)
        steepest = max(abs(_slope(f, x, xb - xa)) for x in xs)
        tol = qy.resolution + max(steepest, abs(chord)) * qx.resolution
        grid = (ga, gb)
        touch = [xa + (xb - xa) * i / (TANGENTS - 1) for i in range(TANGENTS)]
        if concave and not convex:
            forms = (_lower(chord, xa, ys[0], qx, qy, grid, tol),
                     *(_upper(_slope(f, t, xb - xa), t, f(t), qx, qy, grid, tol) for t in touch))
        elif convex and not concave:
            forms = (_upper(chord, xa, ys[0], qx, qy, grid, tol),
                     *(_lower(_slope(f, t, xb - xa), t, f(t), qx, qy, grid, tol) for t in touch))
        else:  # linear (both) or curvature changes inside: chord for linear, else the sampled range
            if concave and convex:
                forms = (_upper(chord, xa, ys[0], qx, qy, grid, tol), _lower(chord, xa, ys[0], qx, qy, grid, tol))
            else:
                widen = max(abs(b - a) for a, b in itertools.pairwise(ys))
                forms = (_upper(0.0, xa, max(ys) + widen, qx, qy, grid, tol),
                         _lower(0.0, xa, min(ys) - widen, qx, qy, grid, tol))
        out.append((2 * k + 1, forms))
    return tuple(out)


def _slope(f: Callable[[float], float], x: float, h: float) -> float:
    h = max(abs(h), 1e-9) * 1e-3
    return (f(x + h) - f(x - h)) / (2 * h)


def holds(forms: tuple[Form, ...], wx: int, wy: int) -> bool:
    return all(a * wx + b * wy <= c for a, b, c in forms)

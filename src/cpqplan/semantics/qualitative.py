"""Qualitative checks of each constraint kind on (magnitude, direction) values.

``rel(q, k)`` is the sign of magnitude ``q`` relative to landmark ``k``. Qualitative addition of
signs: ``s + 0 = s``, ``s + s = s``, ``+ + -`` is any sign.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import singledispatch

from ..model import constraints as C

Getter = Callable[[int, int], tuple[int, int]]
ANY = frozenset({-1, 0, 1})


def rel(q: int, k: int) -> int:
    return (q > 2 * k) - (q < 2 * k)


def sign_add(a: int, b: int) -> frozenset[int]:
    if a == 0 or a == b:
        return frozenset({b if a == 0 else a})
    if b == 0:
        return frozenset({a})
    return ANY


def product_dir(sx: int, dx: int, sy: int, dy: int) -> frozenset[int]:
    """Direction of x*y from signs and directions: d(xy) = dx*sy + sx*dy."""
    return sign_add(dx * sy, sx * dy)


@singledispatch
def holds(con: C.Constraint, get: Getter) -> bool:
    raise TypeError(f"no qualitative check for {type(con).__name__}")


@holds.register
def _(con: C.Monotone, get: Getter) -> bool:
    (qx, dx), (qy, dy) = get(*con.x), get(*con.y)
    if dy != con.sign * dx:
        return False
    return all(rel(qy, b) == con.sign * rel(qx, a) for a, b in con.corr)


@holds.register
def _(con: C.Minus, get: Getter) -> bool:
    (qx, dx), (qy, dy) = get(*con.x), get(*con.y)
    return dy == -dx and all(rel(qy, b) == -rel(qx, a) for a, b in con.corr)


@holds.register
def _(con: C.Sum, get: Getter) -> bool:
    (qx, dx), (qy, dy), (qz, dz) = get(*con.x), get(*con.y), get(*con.z)
    if dz not in sign_add(dx, dy):
        return False
    return all(rel(qz, c) in sign_add(rel(qx, a), rel(qy, b)) for a, b, c in con.corr)


@holds.register
def _(con: C.Mult, get: Getter) -> bool:
    (qx, dx), (qy, dy), (qz, dz) = get(*con.x), get(*con.y), get(*con.z)
    zx, zy, zz = con.zeros
    sx, sy, sz = rel(qx, zx), rel(qy, zy), rel(qz, zz)
    if sz != sx * sy or dz not in product_dir(sx, dx, sy, dy):
        return False
    for a, b, c in con.corr:
        rx, ry, rz = rel(qx, a), rel(qy, b), rel(qz, c)
        if rx == 0 and ry == 0 and rz != 0:
            return False
        # on the open positive quadrant x*y grows strictly with x and with y
        if sx > 0 and sy > 0 and a >= zx and b >= zy and rz not in sign_add(rx, ry):
            return False
    return True


@holds.register
def _(con: C.Deriv, get: Getter) -> bool:
    (_, dx), (qy, _) = get(*con.x), get(*con.y)
    return rel(qy, con.zero) == dx


@holds.register
def _(con: C.Constant, get: Getter) -> bool:
    q, d = get(*con.x)
    return d == 0 and (con.landmark is None or q == 2 * con.landmark)


@holds.register
def _(con: C.Function, get: Getter) -> bool:
    (qx, dx), (qy, dy) = get(*con.x), get(*con.y)
    points, shapes = con.points, con.shapes
    for i, (xa, ya) in enumerate(points):
        if qx == 2 * xa:  # at a point: y at its value; std at a turning point
            if qy != 2 * ya:
                return False
            if con.turning(i) or dx == 0:
                return dy == 0
            side = i if dx > 0 else i - 1  # the segment x is moving into
            side = min(max(side, 0), len(shapes) - 1)
            return dy == shapes[side] * dx
    for i, shape in enumerate(shapes):
        (xa, ya), (xb, yb) = points[i], points[i + 1]
        if 2 * xa < qx < 2 * xb:  # inside a segment: y strictly between, monotone
            if shape == 0:
                return qy == 2 * ya and dy == 0
            lo, hi = sorted((2 * ya, 2 * yb))
            return lo < qy < hi and dy == shape * dx
    return True  # outside the points' span the function says nothing


@holds.register
def _(con: C.Require, get: Getter) -> bool:
    return con.condition.holds(get)

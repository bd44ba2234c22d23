"""Compiled constraints: quantity references and landmark indices, no names.

A reference is ``(step, quantity index)`` with step 0 for the state being checked and -1 for its
predecessor (only in transition rules).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from .conditions import Condition

Ref = tuple[int, int]


@dataclass(frozen=True)
class Constraint:
    text: str

    @property
    def refs(self) -> tuple[Ref, ...]:
        raise NotImplementedError


@dataclass(frozen=True)
class Monotone(Constraint):
    """M+ (sign=+1) or M- (sign=-1) between x and y, with corresponding landmark pairs."""

    x: Ref
    y: Ref
    sign: int
    corr: tuple[tuple[int, int], ...] = ()

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Minus(Constraint):
    """y = -x; corr holds landmark pairs (a, b) with b = -a (the zero pair is added when both have zero)."""

    x: Ref
    y: Ref
    corr: tuple[tuple[int, int], ...] = ()

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Sum(Constraint):
    """x + y = z; corr holds landmark triples (a, b, c) with a + b = c."""

    x: Ref
    y: Ref
    z: Ref
    corr: tuple[tuple[int, int, int], ...] = ()

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y, self.z)


@dataclass(frozen=True)
class Mult(Constraint):
    """x * y = z; zero landmarks on all three (``zeros``) give the sign rules."""

    x: Ref
    y: Ref
    z: Ref
    zeros: tuple[int, int, int]
    corr: tuple[tuple[int, int, int], ...] = ()

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y, self.z)


@dataclass(frozen=True)
class Deriv(Constraint):
    """y = dx/dt: the sign of y relative to its zero landmark equals the direction of x."""

    x: Ref
    y: Ref
    zero: int

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Constant(Constraint):
    """x is steady (and at ``landmark`` when given)."""

    x: Ref
    landmark: int | None = None

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x,)


@dataclass(frozen=True)
class Function(Constraint):
    """y = f(x) through the landmark points (x_k, y_k); monotone between points, std at turning points."""

    x: Ref
    y: Ref
    points: tuple[tuple[int, int], ...]
    envelope: tuple[tuple[int, tuple[tuple[int, int, int], ...]], ...] = ()  # per x magnitude: a*wx + b*wy <= c
    # the declared expression as a float function (x in x's unit -> y in y's unit), None without one; the
    # executor derives unobserved quantities with it (cpqplan.execute.derived)
    fn: Callable[[float], float] | None = field(default=None, compare=False, repr=False)

    def envelope_at(self, q: int) -> tuple[tuple[int, int, int], ...]:
        """The envelope inequalities that hold while x is at magnitude q (none if not declared)."""
        for mag, forms in self.envelope:
            if mag == q:
                return forms
        return ()

    @property
    def shapes(self) -> tuple[int, ...]:
        """+1, -1 or 0 for each segment between consecutive points."""
        return tuple((b[1] > a[1]) - (b[1] < a[1]) for a, b in zip(self.points, self.points[1:], strict=False))

    def turning(self, i: int) -> bool:
        """Point i is a turning point: the segments either side change monotonicity sign."""
        shapes = self.shapes
        return 0 < i < len(self.points) - 1 and shapes[i - 1] * shapes[i] < 0

    @property
    def refs(self) -> tuple[Ref, ...]:
        return (self.x, self.y)


@dataclass(frozen=True)
class Require(Constraint):
    """A condition that must hold."""

    condition: Condition

    @property
    def refs(self) -> tuple[Ref, ...]:
        return tuple(sorted(self.condition.refs()))


@dataclass(frozen=True)
class Rule:
    name: str
    when: Condition
    constraints: tuple[Constraint, ...]
    transition: bool = False


@dataclass(frozen=True)
class Forbidden:
    name: str
    when: Condition


@dataclass(frozen=True)
class StateCost:
    name: str
    when: Condition
    cost: int

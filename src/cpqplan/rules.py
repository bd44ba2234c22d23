"""Constructors for constraints in the Python API: ``rules.mplus("x", "y", corr=[("zero", "zero")])``.

They build the same records a YAML file does, so a model built in Python round-trips to YAML.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

from .model.spec import Constraint, Rule

Corr = Iterable[Sequence[str]]


def _make(kind: str, args: Sequence[str], corr: Corr = ()) -> Constraint:
    return Constraint(kind=kind, args=tuple(args), corr=tuple(tuple(c) for c in corr))


def mplus(x: str, y: str, *, corr: Corr = ()) -> Constraint:
    """M+(x, y): y rises and falls with x; ``corr`` lists corresponding landmark pairs, e.g. ("zero", "zero")."""
    return _make("M+", (x, y), corr)


def mminus(x: str, y: str, *, corr: Corr = ()) -> Constraint:
    """M-(x, y): y falls as x rises; ``corr`` lists corresponding landmark pairs."""
    return _make("M-", (x, y), corr)


def add(x: str, y: str, z: str, *, corr: Corr = ()) -> Constraint:
    """sum(x, y, z): x + y = z."""
    return _make("sum", (x, y, z), corr)


def minus(x: str, y: str, *, corr: Corr = ()) -> Constraint:
    """minus(x, y): y = -x."""
    return _make("minus", (x, y), corr)


def mult(x: str, y: str, z: str, *, corr: Corr = ()) -> Constraint:
    """mult(x, y, z): x * y = z; ``corr`` lists corresponding landmark triples."""
    return _make("mult", (x, y, z), corr)


def deriv(x: str, y: str) -> Constraint:
    """deriv(x, y): y is the rate of change of x (its sign is x's direction)."""
    return _make("deriv", (x, y))


def constant(x: str, landmark: str | None = None) -> Constraint:
    """constant(x): x is steady; with ``landmark``, steady at that landmark."""
    return _make("constant", (x,) if landmark is None else (x, landmark))


def function(x: str, y: str, points: Iterable[Sequence[str]], expr: str | None = None) -> Constraint:
    """y = f(x) through landmark points; ``expr`` (e.g. ``"f_length * sin(phi)"``) adds numeric envelopes."""
    return Constraint(kind="function", args=(x, y), points=tuple((a, b) for a, b in points), expr=expr)


def require(condition: str) -> Constraint:
    """A condition the state (or, in a transition rule, the pair prev/next) must satisfy."""
    return Constraint(kind="require", condition=condition)


def rule(name: str, *constraints: Constraint, when: str = "true", transition: bool = False,
         doc: str = "") -> Rule:
    """A rule: its constraints hold in every state where ``when`` holds (between two states if
    ``transition``)."""
    return Rule(name=name, when=when, transition=transition, constraints=list(constraints), doc=doc)

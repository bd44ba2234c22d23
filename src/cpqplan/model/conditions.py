"""Preconditions, goals and path conditions: the condition language and its compiled form.

Syntax (see docs/semantics.md):  ``true``, ``false``, ``x in [la, lb)``, ``x = lk``, ``x != lk``,
``x < lk`` (also ``<=``, ``>``, ``>=``), ``dir(x) in {inc, std}``, ``dir(x) = dec``, combined with
``and``, ``or``, ``not`` and parentheses. In transition rules a quantity is written ``prev.x`` or
``next.x``. A bare name that is not a quantity refers to one of the model's named conditions
(``prev.name`` in a transition rule evaluates it on the previous state). Every magnitude atom
compiles to a range of magnitude indices, every direction atom to a set of directions, so
evaluation is integer comparisons only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache

from lark import Lark, Token, Transformer, UnexpectedInput
from lark.exceptions import VisitError

from .spec import NAME

GRAMMAR = r"""
?start: disj
?disj: conj ("or" conj)*
?conj: neg ("and" neg)*
?neg: "not" neg -> not_
    | atom
?atom: "true" -> true
     | "false" -> false
     | "(" disj ")"
     | ref "in" lbracket lm "," lm rbracket -> mag_range
     | ref CMP lm -> mag_cmp
     | "dir" "(" ref ")" "in" "{" DIRNAME ("," DIRNAME)* "}" -> dir_in
     | "dir" "(" ref ")" DIRCMP DIRNAME -> dir_cmp
     | ref -> named
ref: (SEL ".")? NAME
lm: NAME | SIGNED_NUMBER
SEL.2: "prev" | "next"
DIRNAME.2: "inc" | "std" | "dec"
lbracket: "[" -> closed
        | "(" -> open
rbracket: "]" -> closed
        | ")" -> open
CMP: "<=" | ">=" | "!=" | "=" | "<" | ">"
DIRCMP: "!=" | "="
NAME: /""" + NAME + r"""/
%import common.SIGNED_NUMBER
%import common.WS
%ignore WS
"""

DIRECTIONS = {"dec": -1, "std": 0, "inc": 1}
DIR_NAMES = {v: k for k, v in DIRECTIONS.items()}

# A state accessor: (step, quantity index) -> (magnitude index, direction); step 0 = this state, -1 = prev.
Getter = Callable[[int, int], tuple[int, int]]
# Domains accessor for 3-valued evaluation: (step, quantity) -> candidate (magnitude, direction) pairs.
DomainGetter = Callable[[int, int], Sequence[tuple[int, int]]]


class Condition:
    """Compiled condition node."""

    text: str = ""

    def holds(self, get: Getter) -> bool:
        raise NotImplementedError

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        """(can be true, can be false) over all combinations of candidate values."""
        raise NotImplementedError

    def refs(self) -> frozenset[tuple[int, int]]:
        raise NotImplementedError


@dataclass(frozen=True)
class Const(Condition):
    value: bool

    def holds(self, get: Getter) -> bool:
        return self.value

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        return (self.value, not self.value)

    def refs(self) -> frozenset[tuple[int, int]]:
        return frozenset()


@dataclass(frozen=True)
class MagIn(Condition):
    """Magnitude index of ``qty`` (at ``step``) lies in ``lo..hi`` (inclusive)."""

    step: int
    qty: int
    lo: int
    hi: int

    def holds(self, get: Getter) -> bool:
        return self.lo <= get(self.step, self.qty)[0] <= self.hi

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        inside = [self.lo <= q <= self.hi for q, _ in dom(self.step, self.qty)]
        return (any(inside), not all(inside))

    def refs(self) -> frozenset[tuple[int, int]]:
        return frozenset({(self.step, self.qty)})


@dataclass(frozen=True)
class DirIn(Condition):
    step: int
    qty: int
    dirs: frozenset[int]

    def holds(self, get: Getter) -> bool:
        return get(self.step, self.qty)[1] in self.dirs

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        inside = [d in self.dirs for _, d in dom(self.step, self.qty)]
        return (any(inside), not all(inside))

    def refs(self) -> frozenset[tuple[int, int]]:
        return frozenset({(self.step, self.qty)})


@dataclass(frozen=True)
class Not(Condition):
    item: Condition

    def holds(self, get: Getter) -> bool:
        return not self.item.holds(get)

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        t, f = self.item.possible(dom)
        return (f, t)

    def refs(self) -> frozenset[tuple[int, int]]:
        return self.item.refs()


@dataclass(frozen=True)
class And(Condition):
    items: tuple[Condition, ...]

    def holds(self, get: Getter) -> bool:
        return all(c.holds(get) for c in self.items)

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        parts = [c.possible(dom) for c in self.items]
        return (all(t for t, _ in parts), any(f for _, f in parts))

    def refs(self) -> frozenset[tuple[int, int]]:
        return frozenset().union(*(c.refs() for c in self.items))


@dataclass(frozen=True)
class Or(Condition):
    items: tuple[Condition, ...]

    def holds(self, get: Getter) -> bool:
        return any(c.holds(get) for c in self.items)

    def possible(self, dom: DomainGetter) -> tuple[bool, bool]:
        parts = [c.possible(dom) for c in self.items]
        return (any(t for t, _ in parts), all(f for _, f in parts))

    def refs(self) -> frozenset[tuple[int, int]]:
        return frozenset().union(*(c.refs() for c in self.items))


TRUE = Const(True)


class Resolver:
    """What a condition needs from the model: quantity and landmark indices."""

    def quantity(self, name: str) -> tuple[int, int]:  # (index, number of landmarks)
        raise NotImplementedError

    def landmark(self, qty: int, name: str) -> int:
        raise NotImplementedError

    def definition(self, name: str) -> str | None:
        """The text of the named condition ``name``, or None."""
        return None


@cache
def _parser() -> Lark:
    return Lark(GRAMMAR, parser="lalr")


class ConditionSyntaxError(ValueError):
    pass


def parse(text: str, resolver: Resolver, *, transition: bool = False) -> Condition:
    """Parse and compile ``text``; raises ValueError with the reason (syntax, unknown name, misuse)."""
    try:
        tree = _parser().parse(str(text))
    except UnexpectedInput as exc:
        raise ConditionSyntaxError(f"cannot parse condition {text!r} at column {exc.column}") from exc
    try:
        node = _Compiler(resolver, transition).transform(tree)
    except Exception as exc:  # lark wraps errors raised inside the transformer
        cause = getattr(exc, "orig_exc", exc)
        raise ValueError(f"in condition {text!r}: {cause}") from cause
    object.__setattr__(node, "text", str(text)) if not isinstance(node, Const) else None
    return node


class _Compiler(Transformer):
    def __init__(self, resolver: Resolver, transition: bool, step: int | None = None,
                 using: tuple[str, ...] = ()) -> None:
        super().__init__()
        self.resolver = resolver
        self.transition = transition
        self.step = step  # inside a named condition: the state its bare names refer to
        self.using = using  # named conditions being expanded (to report cycles)

    def true(self, _):
        return Const(True)

    def false(self, _):
        return Const(False)

    def closed(self, _):
        return False

    def open(self, _):
        return True

    def not_(self, items):
        return Not(items[0])

    def disj(self, items):
        return Or(tuple(items))

    def conj(self, items):
        return And(tuple(items))

    def ref(self, items):
        if self.step is not None:
            if len(items) == 2:
                raise ValueError(f"a named condition names bare quantities, not '{items[0]}.{items[1]}'")
            return (self.step, str(items[0]))
        if len(items) == 2:
            if not self.transition:
                raise ValueError(f"'{items[0]}.{items[1]}' is only allowed in a transition rule")
            step = -1 if str(items[0]) == "prev" else 0
            name = str(items[1])
        else:
            if self.transition:
                raise ValueError(f"write prev.{items[0]} or next.{items[0]} in a transition rule")
            step, name = 0, str(items[0])
        return (step, name)

    def _quantity(self, ref: tuple[int, str]) -> tuple[int, int, int]:
        step, name = ref
        index, count = self.resolver.quantity(name)
        return (step, index, count)

    def named(self, items):
        step, name = items[0]
        text = self.resolver.definition(name)
        if text is None:
            try:
                self.resolver.quantity(name)
            except ValueError:
                raise ValueError(f"unknown quantity or named condition {name!r}") from None
            raise ValueError(f"{name!r} is a quantity, not a condition (compare it to a landmark)")
        if name in self.using:
            raise ValueError("named conditions form a cycle: " + " -> ".join((*self.using, name)))
        try:
            tree = _parser().parse(text)
        except UnexpectedInput as exc:
            raise ConditionSyntaxError(f"cannot parse condition {name} = {text!r} at column {exc.column}") from exc
        try:
            return _Compiler(self.resolver, False, step, (*self.using, name)).transform(tree)
        except VisitError as exc:  # report the inner reason, not lark's wrapper
            raise exc.orig_exc from None

    def lm(self, items):
        return str(items[0])

    def mag_range(self, items):
        (step, qty, _), open_, lo, hi, close = self._quantity(items[0]), *items[1:]
        klo, khi = self.resolver.landmark(qty, lo), self.resolver.landmark(qty, hi)
        qlo = 2 * klo + (1 if open_ else 0)
        qhi = 2 * khi - (1 if close else 0)
        if qlo > qhi:
            raise ValueError(f"the range from {lo} to {hi} is empty")
        return MagIn(step, qty, qlo, qhi)

    def mag_cmp(self, items):
        (step, qty, count), op, name = self._quantity(items[0]), *items[1:]
        k, top = 2 * self.resolver.landmark(qty, name), 2 * count - 2
        ranges = {"=": (k, k), "<": (0, k - 1), "<=": (0, k), ">": (k + 1, top), ">=": (k, top)}
        if str(op) == "!=":
            return Not(MagIn(step, qty, k, k))
        lo, hi = ranges[str(op)]
        return MagIn(step, qty, lo, hi) if lo <= hi else Const(False)

    def dir_in(self, items):
        (step, qty, _), names = self._quantity(items[0]), items[1:]
        return DirIn(step, qty, frozenset(DIRECTIONS[str(n)] for n in names))

    def dir_cmp(self, items):
        (step, qty, _), op, name = self._quantity(items[0]), *items[1:]
        dirs = frozenset({DIRECTIONS[str(name)]})
        if isinstance(op, Token) and str(op) == "!=":
            dirs = frozenset(DIRECTIONS.values()) - dirs
        return DirIn(step, qty, dirs)

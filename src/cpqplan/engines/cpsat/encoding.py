"""Static tables for the CP-SAT compilation, derived from the shared semantics.

Each quantity's (magnitude, direction) pairs are numbered; transitions and constraints become sets
of allowed index tuples, computed once per model by asking ``semantics.transitions`` and
``semantics.qualitative`` — so the CP-SAT engine and the explicit engine cannot drift apart.
"""

from __future__ import annotations

import itertools
from functools import cached_property

from ...model import constraints as C
from ...model.compiled import CompiledModel
from ...semantics import transitions
from ...semantics.qualitative import holds

Value = tuple[int, int]
# which values of one quantity a literal stands for: ("mag", lo, hi) magnitudes lo..hi, ("dir", dirs), or
# ("in", ValueSet); hashable, so the indices are worked out once per model, not once per step and horizon
ValueTest = tuple
DEC: ValueTest = ("dir", frozenset({-1}))
INC: ValueTest = ("dir", frozenset({1}))


def admits(test: ValueTest, value: Value) -> bool:
    match test:
        case ("mag", lo, hi):
            return lo <= value[0] <= hi
        case ("dir", dirs):
            return value[1] in dirs
        case ("in", allowed):
            return allowed.contains(*value)
    raise ValueError(f"unknown value test {test!r}")


class Encoding:
    def __init__(self, model: CompiledModel, semantics: str) -> None:
        self.model = model
        self.semantics = semantics
        self.values: list[list[Value]] = []
        for q in model.quantities:
            dirs = (0,) if q.discrete else (-1, 0, 1)
            self.values.append([(m, d) for m in q.magnitudes for d in dirs])
        self.index = [{v: i for i, v in enumerate(vals)} for vals in self.values]
        self._tables: dict[tuple, list[tuple[int, ...]]] = {}

    def value_indices(self, qty: int, test: ValueTest) -> tuple[int, ...]:
        """The indices of the values of ``qty`` that ``test`` admits."""
        key = ("V", qty, test)
        if key not in self._tables:
            self._tables[key] = tuple(k for k, value in enumerate(self.values[qty]) if admits(test, value))
        return self._tables[key]

    def transition_pairs(self, qty: int, parity: int) -> list[tuple[int, int]]:
        """Allowed (index now, index next) for one quantity after a state of the given parity."""
        key = ("T", qty, parity)
        if key not in self._tables:
            q = self.model.quantities[qty]
            pairs = []
            for i, value in enumerate(self.values[qty]):
                for nxt in transitions.successors(value, q.top, self.semantics, parity, q.discrete):
                    if nxt in self.index[qty]:
                        pairs.append((i, self.index[qty][nxt]))
            self._tables[key] = pairs
        return self._tables[key]

    @cached_property
    def parities(self) -> tuple[int, ...]:
        return (0, 1) if self.semantics == "kuipers" else (0,)

    def quantities_of(self, con: C.Constraint) -> list[int]:
        """The distinct quantities a (single-state) constraint reads, in a fixed order."""
        return sorted({q for _, q in con.refs})

    def constraint_tuples(self, con: C.Constraint) -> list[tuple[int, ...]]:
        """Allowed value-index tuples over ``quantities_of(con)`` (all refs read one state)."""
        key = ("C", con)
        if key not in self._tables:
            qs = self.quantities_of(con)
            position = {q: i for i, q in enumerate(qs)}
            allowed = []
            for combo in itertools.product(*(range(len(self.values[q])) for q in qs)):
                def get(step: int, q: int, combo=combo) -> Value:
                    return self.values[q][combo[position[q]]]
                if holds(con, get):
                    allowed.append(combo)
            self._tables[key] = allowed
        return self._tables[key]

    def factored_tuples(self, con: C.Constraint) -> tuple[list[tuple[int, ...]], list[tuple[int, ...]]] | None:
        """The constraint's table as (magnitude tuples, direction tuples) when it is exactly their
        product — a combination holds iff its magnitudes and its directions each do — else None (also
        when factoring would not shrink it).

        QSIM's sum holds this way (magnitudes with corresponding values; derivatives by sign addition):
        on the Negotiator one 3341-row table becomes 257 + 13 rows. The test is exact, so the factored
        encoding allows the same states as the table it replaces."""
        key = ("F", con)
        if key not in self._tables:
            qs = self.quantities_of(con)
            allowed = self.constraint_tuples(con)
            mags = {tuple(self.values[q][k][0] for q, k in zip(qs, combo, strict=True)) for combo in allowed}
            dirs = {tuple(self.values[q][k][1] for q, k in zip(qs, combo, strict=True)) for combo in allowed}
            product = sum(1 for combo in itertools.product(*(self.values[q] for q in qs))
                          if tuple(m for m, _ in combo) in mags and tuple(d for _, d in combo) in dirs)
            exact = product == len(allowed) and len(mags) + len(dirs) < len(allowed)
            self._tables[key] = (sorted(mags), sorted(dirs)) if exact else None
        return self._tables[key]

"""Transition tables: which (magnitude, direction) a quantity may take in the next state.

``bratko`` is one successor relation between consecutive states (the seed paper's Prolog QSIM).
``kuipers`` alternates time-point and interval states: from a point the P-table applies, from an
interval the I-table (Kuipers 1986, without landmark creation). Discrete quantities take landmark
values only, are always std, and step to an adjacent landmark. docs/semantics.md has the tables.
"""

from __future__ import annotations

from functools import cache

INC, STD, DEC = 1, 0, -1
Value = tuple[int, int]


def _landmark(q: int) -> bool:
    return q % 2 == 0


@cache
def bratko(q: int, d: int, top: int) -> tuple[Value, ...]:
    if _landmark(q):
        moves = {STD: [(q, STD), (q + 1, INC), (q - 1, DEC)], INC: [(q + 1, INC)], DEC: [(q - 1, DEC)]}[d]
    else:
        moves = {
            INC: [(q, INC), (q, STD), (q + 1, INC), (q + 1, STD)],
            DEC: [(q, DEC), (q, STD), (q - 1, DEC), (q - 1, STD)],
            STD: [(q, STD), (q, INC), (q, DEC)],
        }[d]
    return tuple((m, e) for m, e in moves if 0 <= m <= top)


@cache
def kuipers_from_point(q: int, d: int, top: int) -> tuple[Value, ...]:
    """P1-P7, plus steady inside an interval may start to move."""
    if _landmark(q):
        moves = {STD: [(q, STD), (q + 1, INC), (q - 1, DEC)], INC: [(q + 1, INC)], DEC: [(q - 1, DEC)]}[d]
    else:
        moves = {INC: [(q, INC)], DEC: [(q, DEC)], STD: [(q, STD), (q, INC), (q, DEC)]}[d]
    return tuple((m, e) for m, e in moves if 0 <= m <= top)


@cache
def kuipers_from_interval(q: int, d: int, top: int) -> tuple[Value, ...]:
    """I1-I7; I8/I9 without landmark creation become "steady inside the interval"."""
    if _landmark(q):
        moves = [(q, STD)] if d == STD else []
    else:
        moves = {
            INC: [(q + 1, STD), (q + 1, INC), (q, INC), (q, STD)],
            DEC: [(q - 1, STD), (q - 1, DEC), (q, DEC), (q, STD)],
            STD: [(q, STD)],
        }[d]
    return tuple((m, e) for m, e in moves if 0 <= m <= top)


@cache
def discrete(q: int, top: int) -> tuple[Value, ...]:
    """Stay, or step to an adjacent landmark (always std)."""
    moves = [(q, STD), (q + 2, STD), (q - 2, STD)]
    return tuple((m, e) for m, e in moves if 0 <= m <= top)


def successors(value: Value, top: int, semantics: str, depth: int, is_discrete: bool) -> tuple[Value, ...]:
    """Candidate next values of one quantity after the state at ``depth`` (reachability not applied).

    Under ``kuipers`` even depths are time-points and odd depths intervals. A discrete quantity may
    step to an adjacent landmark on every transition, under either semantics (as ASPQSIM does).
    """
    q, d = value
    if is_discrete:
        return discrete(q, top)
    if semantics == "bratko":
        return bratko(q, d, top)
    return kuipers_from_point(q, d, top) if depth % 2 == 0 else kuipers_from_interval(q, d, top)

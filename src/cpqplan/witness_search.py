"""The validator's own search for witness values of a fixed state sequence (docs/semantics.md, section 15).

A plan for a quantitative problem is valid only if witnesses exist (section 9). A plan file may carry them
(the CP-SAT engine's plans do) or not (the explicit engine's boxes, or a hand-made plan): then the validator
looks for them itself, with a small CP-SAT model written here from section 9 — not the engine's
compilation — and judges what it finds with its exact integer check. The search is over a bounded range
(``search_bounds``), so "none found" is "none within that range", which the validator reports as such.
"""

from __future__ import annotations

import math
from fractions import Fraction

from ortools.sat.python import cp_model

from .model import constraints as C
from .model.compiled import CompiledModel
from .model.quantity import Quantity

V = tuple[int, int]
REACH = 1000  # an unbounded side extends this many spans of the known values (at least MIN_REACH units) ...
MIN_REACH = 10**6
LIMIT = 2**31  # ... and no witness is searched beyond +-LIMIT units, so products stay within 64 bits
SECONDS = 10.0  # the search's time limit; a fixed sequence's model is small


class Undecided(Exception):
    """The search ran out of time: neither witnesses nor their absence is shown."""


def search_bounds(q: Quantity) -> tuple[int, int]:
    """The range the validator searches a witness of ``q`` in, in grid units."""
    known = [g for g in (q.grid(k) for k in range(q.n_landmarks)) if g is not None]
    if not known:
        return -MIN_REACH, MIN_REACH
    reach = max(REACH * (max(known) - min(known)), MIN_REACH)
    return max(min(known) - reach, -LIMIT), min(max(known) + reach, LIMIT)


def _integers(*parts: Fraction) -> list[int]:
    """The fractions scaled to the smallest integers in the same ratio."""
    scale = math.lcm(*(p.denominator for p in parts))
    ints = [int(p * scale) for p in parts]
    common = math.gcd(*ints) or 1
    return [i // common for i in ints]


def find_witnesses(model: CompiledModel, states: list[tuple[V, ...]], active: list[list[C.Constraint]],
                   resolutions: list[Fraction]) -> list[tuple[int, ...]] | None:
    """Witnesses for ``states`` (``active[i]``: the constraints enforced in state i; ``resolutions``: each
    quantity's resolution in SI units, exact), or None if none exist within ``search_bounds``."""
    m = cp_model.CpModel()
    w: list[list[cp_model.IntVar]] = []
    for i, state in enumerate(states):
        row = []
        for q in model.quantities:
            lo, hi = q.bounds(state[q.index][0])
            slo, shi = search_bounds(q)
            lo, hi = max(int(lo) if lo != -math.inf else slo, slo), min(int(hi) if hi != math.inf else shi, shi)
            if lo > hi:
                return None
            row.append(m.new_int_var(lo, hi, f"w{i}_{q.name}"))
        w.append(row)
    magnitudes: list[cp_model.IntVar] = []  # |w| of the mult operands
    for i, state in enumerate(states):
        for con in active[i]:
            _add_state_form(m, con, w[i], state, resolutions, magnitudes)
        if i == 0:
            continue
        for q in model.quantities:
            add_direction_order(m, w[i - 1][q.index], w[i][q.index], states[i - 1][q.index][1], state[q.index][1])
        for con in active[i]:
            if isinstance(con, C.Constant) and any(isinstance(o, C.Constant) and o.x[1] == con.x[1]
                                                   for o in active[i - 1]):
                m.add(w[i][con.x[1]] == w[i - 1][con.x[1]])
            elif isinstance(con, C.Monotone) and any(
                    isinstance(o, C.Monotone) and (o.x[1], o.y[1], o.sign) == (con.x[1], con.y[1], con.sign)
                    for o in active[i - 1]):
                dx = w[i][con.x[1]] - w[i - 1][con.x[1]]
                dy = con.sign * (w[i][con.y[1]] - w[i - 1][con.y[1]])
                up = m.new_bool_var("")  # (dx)(dy) >= 0: both >= 0, or both <= 0
                m.add(dx >= 0).only_enforce_if(up)
                m.add(dy >= 0).only_enforce_if(up)
                m.add(dx <= 0).only_enforce_if(~up)
                m.add(dy <= 0).only_enforce_if(~up)
    # the search halves domains, the mult operands' magnitudes first, as the engine's does (docs/cpsat.md,
    # "Fixing the witnesses"): CP-SAT's own search tries each open integer at its lower bound and crept
    # through 10^6-unit domains here, past the time limit (tests/corpus/validator_witness_stall*.yaml)
    m.add_decision_strategy(magnitudes, cp_model.CHOOSE_FIRST, cp_model.SELECT_LOWER_HALF)
    m.add_decision_strategy([v for row in w for v in row], cp_model.CHOOSE_FIRST, cp_model.SELECT_LOWER_HALF)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    solver.parameters.search_branching = cp_model.FIXED_SEARCH  # the strategy above, not CP-SAT's own
    solver.parameters.max_time_in_seconds = SECONDS
    status = solver.solve(m)
    if status == cp_model.UNKNOWN:
        raise Undecided(f"the witness search did not finish within {SECONDS:g} s")
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    return [tuple(solver.value(v) for v in row) for row in w]


def add_direction_order(m: cp_model.CpModel, a: cp_model.IntVar, b: cp_model.IntVar, before: int,
                        after: int) -> None:
    """Section 9.3: consecutive witnesses ``a``, ``b`` of a quantity with directions ``before``, ``after``."""
    dirs = {before, after}
    if dirs == {0}:
        m.add(b == a)
    elif 1 in dirs and -1 not in dirs:
        m.add(b >= a)
    elif -1 in dirs and 1 not in dirs:
        m.add(b <= a)


def _add_state_form(m: cp_model.CpModel, con: C.Constraint, w: list[cp_model.IntVar], state: tuple[V, ...],
                    res: list[Fraction], magnitudes: list[cp_model.IntVar]) -> None:
    """The integer form of one enforced constraint in one state (section 9.2, 9.4)."""
    if isinstance(con, C.Sum):
        cx, cy, cz = _integers(*(res[r[1]] for r in (con.x, con.y, con.z)))
        expr = cx * w[con.x[1]] + cy * w[con.y[1]] - cz * w[con.z[1]]
        m.add(expr <= cx + cy)
        m.add(expr >= -(cx + cy))
    elif isinstance(con, C.Minus):
        cx, cy = _integers(res[con.x[1]], res[con.y[1]])
        expr = cx * w[con.x[1]] + cy * w[con.y[1]]
        m.add(expr <= cx)
        m.add(expr >= -cx)
    elif isinstance(con, C.Function):
        for a, b, c in con.envelope_at(state[con.x[1]][0]):
            m.add(a * w[con.x[1]] + b * w[con.y[1]] <= c)
    elif isinstance(con, C.Mult):
        wx, wy, wz = (w[r[1]] for r in (con.x, con.y, con.z))
        a, b = _integers(res[con.z[1]], res[con.x[1]] * res[con.y[1]])
        # the domains' ends, from a list: the ortools 9.15 proto wrapper answers domain[-1] with 0
        # (tests/corpus/mult_caps_witnesses.yaml), which capped the product at 0
        dx, dy = list(wx.proto.domain), list(wy.proto.domain)
        ends = [p * q for p in (dx[0], dx[-1]) for q in (dy[0], dy[-1])]
        prod = m.new_int_var(min(ends), max(ends), "")
        ax, ay = m.new_int_var(0, LIMIT, ""), m.new_int_var(0, LIMIT, "")
        m.add_multiplication_equality(prod, [wx, wy])
        m.add_abs_equality(ax, wx)
        m.add_abs_equality(ay, wy)
        magnitudes += [ax, ay]
        m.add(a * wz - b * prod <= b * (ax + ay) + a)
        m.add(b * prod - a * wz <= b * (ax + ay) + a)

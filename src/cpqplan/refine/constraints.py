"""The refinement's constraints, one function per constraint group (docs/refinement.md).

Every group is a ``Block``: affine expressions that must be ``>= 0`` (``ge``) or ``== 0`` (``eq``), with a
label that names it in a diagnosis ("sum pos_fx = pos_x + sfx at state 7"). The solved problem imposes them
as written; the diagnosis adds one slack per block (``elastic``) and reports the blocks whose slack is
non-zero.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cvxpy as cp

from ..model import constraints as C
from ..model.conditions import DIR_NAMES
from ..semantics.witness import order
from .variables import Layout, span

PLAN_WEIGHT = 10.0  # the plan's own values (landmark bounds, directions) are blamed last in a diagnosis
MODEL_WEIGHT = 1.0


@dataclass(frozen=True)
class Group:
    """A named constraint group: ``kind`` plus the state or transition it applies to."""

    kind: str
    label: str
    state: int | None = None
    transition: int | None = None


@dataclass
class Block:
    group: Group
    ge: list[cp.Expression] = field(default_factory=list)
    eq: list[cp.Expression] = field(default_factory=list)
    weight: float = MODEL_WEIGHT

    def constraints(self, slack: cp.Expression | None = None) -> list[cp.Constraint]:
        """The block's constraints, each loosened by ``slack`` when given (|eq| <= slack, ge + slack >= 0)."""
        if slack is None:
            return [e >= 0 for e in self.ge] + [e == 0 for e in self.eq]
        return [e + slack >= 0 for e in self.ge] + [c for e in self.eq for c in (e + slack >= 0, slack - e >= 0)]


def landmark_bounds(L: Layout) -> list[Block]:
    """(1) Each value in its magnitude: equal to a known landmark, or inside the open span with the margin
    (a fraction of the span's width) to each finite end."""
    out = []
    for t, state in enumerate(L.states):
        for qi, (mag, _) in enumerate(state):
            q, s = L.model.quantities[qi], span(L.model.quantities[qi], mag)
            x = L.x[t, qi]
            block = Block(Group("landmark bounds", f"landmark bounds at state {t} ({q.name} in {q.label(mag)})",
                                state=t), weight=PLAN_WEIGHT)
            if s.exact is not None:
                block.eq.append(x - L.landmarks[L.lm_index[(qi, s.exact)]])
            else:
                pad = L.widths[L.width_index[(qi, mag)]] * L.margin
                if s.lo is not None:
                    block.ge.append(x - L.landmarks[L.lm_index[(qi, s.lo)]] - pad)
                if s.hi is not None:
                    block.ge.append(L.landmarks[L.lm_index[(qi, s.hi)]] - x - pad)
            if block.ge or block.eq:
                out.append(block)
    return out


def directions(L: Layout) -> list[Block]:
    """(2) Consecutive values ordered by the two states' directions (the witness order, semantics.md 9.3)."""
    out = []
    for t in range(L.n_trans):
        for qi, q in enumerate(L.model.quantities):
            d0, d1 = L.states[t][qi][1], L.states[t + 1][qi][1]
            rel = order(d0, d1)
            if rel == "free":
                continue
            step = L.x[t + 1, qi] - L.x[t, qi]
            block = Block(Group("direction", f"direction of {q.name} on transition {t} "
                                             f"({DIR_NAMES[d0]}, {DIR_NAMES[d1]})", transition=t),
                          weight=PLAN_WEIGHT)
            {"=": block.eq, ">=": block.ge, "<=": block.ge}[rel].append(-step if rel == "<=" else step)
            out.append(block)
    return out


def relations(L: Layout) -> list[Block]:
    """(3) The enforced sum and minus constraints as linear equalities within the witness tolerance (in SI,
    scaled), the function envelopes
    as linear inequalities. ``mult``, ``deriv`` (see ``dynamics``), ``require`` and correspondences add
    nothing here: mult's sign rule is already in the magnitudes (docs/refinement.md, "mult")."""
    out = []
    si = L.model.si_factors
    names = [q.name for q in L.model.quantities]
    for t, active in enumerate(L.active):
        seen = set()
        for key, con in active:
            if con in seen:
                continue
            seen.add(con)
            if isinstance(con, C.Sum):
                (x, y, z), scale = (con.x[1], con.y[1], con.z[1]), max(si[con.x[1]], si[con.y[1]], si[con.z[1]])
                expr = (si[x] * L.x[t, x] + si[y] * L.x[t, y] - si[z] * L.x[t, z]) / scale
                tol = _tolerance(L, (x, y)) / scale
                out.append(Block(Group("sum", f"sum {names[z]} = {names[x]} + {names[y]} at state {t}", state=t),
                                 ge=[tol - expr, tol + expr]))
            elif isinstance(con, C.Minus):
                x, y = con.x[1], con.y[1]
                expr = (si[x] * L.x[t, x] + si[y] * L.x[t, y]) / max(si[x], si[y])
                tol = _tolerance(L, (x,)) / max(si[x], si[y])
                out.append(Block(Group("minus", f"minus {names[y]} = -{names[x]} at state {t}", state=t),
                                 ge=[tol - expr, tol + expr]))
            elif isinstance(con, C.Function) and (t, key) in L.envelope_index:
                i0, i1 = L.envelope_index[(t, key)]
                expr = L.env_c[i0:i1] - L.env_a[i0:i1] * L.x[t, con.x[1]] - L.env_b[i0:i1] * L.x[t, con.y[1]]
                out.append(Block(Group("function", f"function {names[con.y[1]]} = f({names[con.x[1]]}) envelope "
                                                   f"at state {t}", state=t), ge=[expr]))
    return out


def _tolerance(L: Layout, operands: tuple[int, ...]) -> float:
    """The witness semantics' slack of a sum or minus: one resolution unit per operand, in SI
    (docs/semantics.md, "Witness semantics"). Landmark values rounded to the grid need it: without it a
    plan whose witnesses are valid can be numerically infeasible here."""
    qs, si = L.model.quantities, L.model.si_factors
    return float(sum(qs[i].resolution * si[i] for i in operands))


def pairs(L: Layout) -> list[Block]:
    """(3) M+/M- enforced in both states: both quantities change in the sign their directions give (and
    in the sign relation of the constraint); constant(x) enforced in both: x keeps its value."""
    out = []
    names = [q.name for q in L.model.quantities]
    for t, active in enumerate(L.pairs):
        for con in active.values():
            if isinstance(con, C.Constant):
                q = con.x[1]
                out.append(Block(Group("constant", f"constant {names[q]} on transition {t}", transition=t),
                                 eq=[L.x[t + 1, q] - L.x[t, q]]))
            elif isinstance(con, C.Monotone):
                x, y = con.x[1], con.y[1]
                rel = order(L.states[t][x][1], L.states[t + 1][x][1])
                if rel == "free":
                    continue
                dx, dy = L.x[t + 1, x] - L.x[t, x], con.sign * (L.x[t + 1, y] - L.x[t, y])
                block = Block(Group("monotone", f"{'M+' if con.sign > 0 else 'M-'}({names[x]}, {names[y]}) "
                                                f"on transition {t}", transition=t))
                if rel == "=":
                    block.eq += [dx, dy]
                else:
                    sign = 1 if rel == ">=" else -1
                    block.ge += [sign * dx, sign * dy]
                out.append(block)
    return out


def dynamics(L: Layout) -> list[Block]:
    """(4) Per transition: a duration of at least t_min; for deriv(x, y) enforced in both states the distance
    d = x[t+1] - x[t] between lo*T and hi*T, lo/hi the hull of y's (margin-shrunk) spans in the two states
    (linear: lo, hi are parameters); |change| <= rate*T for rate-limited quantities."""
    if L.duration is None:
        return []
    out = []
    names = [q.name for q in L.model.quantities]
    for t in range(L.n_trans):
        T = L.duration[t]
        out.append(Block(Group("duration", f"minimum duration of transition {t}", transition=t), ge=[T - L.t_min]))
        for pk, con in L.pairs[t].items():
            if not isinstance(con, C.Deriv):
                continue
            i, f = L.speed_index[(t, pk)], L.speed_factor(con)
            d = L.x[t + 1, con.x[1]] - L.x[t, con.x[1]]
            lo_ok, hi_ok = L.speed_finite[(t, pk)]
            block = Block(Group("speed", f"speed limit on transition {t} (d{names[con.x[1]]}/dt = "
                                         f"{names[con.y[1]]})", transition=t))
            if lo_ok:
                block.ge.append(d - f * L.speed_lo[i] * T)
            if hi_ok:
                block.ge.append(f * L.speed_hi[i] * T - d)
            if block.ge:
                out.append(block)
        for j, qi in enumerate(L.rated):
            step = L.x[t + 1, qi] - L.x[t, qi]
            out.append(Block(Group("rate", f"rate limit of {names[qi]} on transition {t}", transition=t),
                             ge=[L.rates[j] * T - step, L.rates[j] * T + step]))
    return out


def rate_consistency(L: Layout) -> list[Block]:
    """The second stage: with the durations fixed (parameters), the exact average-rate relation of every
    deriv(x, y) enforced in both states, d = f * y_avg * T with y_avg between y[t] and y[t+1], ordered by
    y's directions (linear, as T is a parameter)."""
    if L.fixed_duration is None:
        return []
    out = []
    names = [q.name for q in L.model.quantities]
    for t in range(L.n_trans):
        T = L.fixed_duration[t]
        for con in L.pairs[t].values():
            if not isinstance(con, C.Deriv):
                continue
            y, f = con.y[1], L.speed_factor(con)
            rel = order(L.states[t][y][1], L.states[t + 1][y][1])
            if rel == "free":
                continue
            d = L.x[t + 1, con.x[1]] - L.x[t, con.x[1]]
            first, second = f * L.x[t, y] * T, f * L.x[t + 1, y] * T
            block = Block(Group("average rate", f"average rate on transition {t} (d{names[con.x[1]]}/dt = "
                                                f"{names[y]})", transition=t))
            if rel == "=":
                block.eq.append(d - first)
            else:
                low, high = (first, second) if rel == ">=" else (second, first)
                block.ge += [d - low, high - d]
            out.append(block)
    return out


def all_blocks(L: Layout) -> list[Block]:
    return landmark_bounds(L) + directions(L) + relations(L) + pairs(L) + dynamics(L)

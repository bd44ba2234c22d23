"""Compile a planning problem over a bounded horizon H into one CP-SAT model.

Per step t and quantity x: a value index v[t][x] with its one-hot literals (each literal one
(magnitude, direction) pair), and with the quantitative layer an integer witness w[t][x].
Transitions, constraints and correspondences are allowed-tuple tables from ``encoding``; rule
preconditions, goals and path conditions are reified literals. The goal latch is absorbing
(``done[t]``: the goal held at some step <= t; from then on every state copies its predecessor), so the
model at H contains every plan of length <= H and minimising sum(not done[t]) gives the shortest.
docs/semantics.md states the semantics; docs/cpsat.md the encoding choices and their measurements.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, replace
from typing import Literal, TypeVar

from ortools.sat.python import cp_model

from ...model import conditions as K
from ...model import constraints as C
from ...model.problem import Problem
from ...semantics.witness import linear_form, pair_key, product_form
from ..explicit.heuristics import qmd
from .deadline import NO_DEADLINE, Deadline
from .encoding import DEC, INC, Encoding, ValueTest
from .reach import Reachability

TransitionEncoding = Literal["table", "clauses"]
# Support clauses (a value at t implies one of its successors at t+1) rather than allowed-pairs tables: the
# Negotiator's solves mostly run 1.1-1.6x faster (its face-climb rows up to 4x), tanks_N's about 1.15x slower
# (docs/cpsat.md, "Measured").
DEFAULT_TRANSITIONS: TransitionEncoding = "clauses"
DEFAULT_CAP = 10**6  # witness bound in grid units where no landmark value bounds a quantity
Item = TypeVar("Item")


@dataclass(frozen=True)
class Objective:
    """What to minimise after the plan length (lexicographically, in a second solve)."""

    qmd: Literal["none", "max", "total"] = "none"
    actions: bool = False
    closest: bool = False  # the goal need not be reached: minimise the QMD at the horizon instead
    gentle: bool = False  # last: the controls' total distance from their initial values, step by step


Element = tuple[str, str | int]  # ("rule", name), ("forbidden", name), ("initial", x), ("goal", x), ...


class Compilation:
    """The CP-SAT model for one problem and horizon, with handles to read a plan back.

    ``with_elements`` gives each element of the problem (a rule, a forbidden region, a path condition, an
    initial or a goal term) an assumption literal (``elements``) that its constraints hold under, for an
    explanation of infeasibility (`explain`); it is built without the reachability layers, which assume
    every rule."""

    def __init__(self, problem: Problem, horizon: int, *, encoding: Encoding | None = None,
                 transitions: TransitionEncoding = DEFAULT_TRANSITIONS, closest: bool = False,
                 reach: Reachability | None = None, deadline: Deadline = NO_DEADLINE,
                 with_elements: bool = False) -> None:
        if with_elements and reach is not None:
            raise ValueError("an explanation's model takes no reachability layers: they assume every rule")
        self.problem = problem
        self.with_elements = with_elements
        self.elements: dict[Element, cp_model.IntVar] = {}
        self.deadline = deadline
        self.compiled = problem.model
        self.H = horizon
        self.enc = encoding or Encoding(problem.model, problem.semantics)
        self.m = cp_model.CpModel()
        self.transition_encoding = transitions
        self.closest = closest
        self._lits: dict[tuple, cp_model.IntVar] = {}
        self._true = self.m.new_constant(1)
        nq = len(self.compiled.quantities)
        # v[t][x] ranges over the values the reachability layers allow at step t; b[t][x][k] is "v == k"
        # (the constant false literal for an unreachable value). The link is one half-reified equality
        # per value: linking by v == sum(k * b[k]) instead triggers an ortools 9.15 presolve bug that
        # declares feasible models infeasible (tests/corpus/presolve_drops_function_plan.yaml).
        self.v, self.b = [], []
        false = self._false = self._true.Not()
        window = None if reach is None else [reach.layer(t) for t in range(horizon + 1)] if closest \
            else reach.window(horizon)
        for t in self._ticking(range(horizon + 1)):
            layer = window[t] if window is not None else None
            vrow, brow = [], []
            for x in self._ticking(range(nq)):
                ks = [k for k, value in enumerate(self.enc.values[x]) if layer is None or value in layer[x]]
                var = self.m.new_int_var_from_domain(cp_model.Domain.from_values(ks), f"v{t}_{x}")
                lits = [false] * len(self.enc.values[x])
                for k in ks:
                    lits[k] = self.m.new_bool_var(f"b{t}_{x}_{k}")
                    self.m.add(var == k).only_enforce_if(lits[k])
                self.m.add_exactly_one([lits[k] for k in ks])
                vrow.append(var)
                brow.append(lits)
            self.v.append(vrow)
            self.b.append(brow)
        self.done: list[cp_model.IntVar] = []
        self.reached: list[cp_model.IntVar] = []
        self.w: list[list[cp_model.IntVar]] | None = None
        self._magnitudes: dict[tuple[int, int], cp_model.IntVar] = {}  # |w[t][x]| of the mult operands
        self._add_initial()
        self._add_goal_latch()
        self._add_transitions()
        self._active_keys: list[dict[tuple, list]] = [dict() for _ in range(horizon + 1)]
        for t in self._ticking(range(horizon + 1)):
            self._add_state_rules(t)
        for t in self._ticking(range(1, horizon + 1)):
            self._add_transition_rules(t)
        if problem.quantitative:
            self._add_witnesses()

    def _ticking(self, items: Iterable[Item]) -> Iterator[Item]:
        """``items``, with the deadline checked before each: building grows with steps x quantities x rules,
        and on a long horizon can take longer than the whole time limit (raises OutOfTime)."""
        for item in items:
            self.deadline.check()
            yield item

    # --- literals ---------------------------------------------------------------------------
    def value_lit(self, t: int, x: int, allowed: ValueTest) -> cp_model.IntVar:
        """A literal true iff quantity x at step t takes one of the values ``allowed`` admits."""
        ks = self.enc.value_indices(x, allowed)
        key = ("val", t, x, ks)
        if key not in self._lits:
            if len(ks) == len(self.enc.values[x]):
                lit = self._true
            elif len(ks) == 1:
                lit = self.b[t][x][ks[0]]
            else:
                lit = self.m.new_bool_var(f"in{t}_{x}")
                self.m.add(lit == sum(self.b[t][x][k] for k in ks))
            self._lits[key] = lit
        return self._lits[key]

    def parts(self, t: int, x: int) -> tuple[cp_model.IntVar, cp_model.IntVar]:
        """Integer variables for the magnitude and the direction of quantity x at step t, each fixed by
        the one-hot literal that holds (made on first use, for factored constraint tables)."""
        key = ("parts", t, x)
        if key not in self._lits:
            ks = [k for k, lit in enumerate(self.b[t][x]) if lit is not self._false]
            vals = [self.enc.values[x][k] for k in ks]
            mag = self.m.new_int_var_from_domain(cp_model.Domain.from_values(sorted({m for m, _ in vals})), f"m{t}_{x}")
            drn = self.m.new_int_var_from_domain(cp_model.Domain.from_values(sorted({d for _, d in vals})), f"d{t}_{x}")
            for k, (m, d) in zip(ks, vals, strict=True):
                self.m.add(mag == m).only_enforce_if(self.b[t][x][k])
                self.m.add(drn == d).only_enforce_if(self.b[t][x][k])
            self._lits[key] = (mag, drn)
        return self._lits[key]

    def cond_lit(self, cond: K.Condition, t: int) -> cp_model.IntVar:
        """A literal equivalent to ``cond`` with step 0 at t and step -1 at t - 1."""
        match cond:
            case K.Const(value=True):
                return self._true
            case K.Const(value=False):
                return self._true.Not()
            case K.MagIn(step=s, qty=x, lo=lo, hi=hi):
                return self.value_lit(t + s, x, ("mag", lo, hi))
            case K.DirIn(step=s, qty=x, dirs=dirs):
                return self.value_lit(t + s, x, ("dir", dirs))
            case K.Not(item=item):
                return self.cond_lit(item, t).Not()
            case K.And(items=items) | K.Or(items=items):
                # one literal per (condition, step): named conditions recur in many rules
                key = ("cond", t, cond)
                if key not in self._lits:
                    parts = [self.cond_lit(i, t) for i in items]
                    lit = self.m.new_bool_var("cond")
                    if isinstance(cond, K.And):
                        self.m.add_bool_and(parts).only_enforce_if(lit)
                        self.m.add_bool_or([p.Not() for p in parts]).only_enforce_if(lit.Not())
                    else:
                        self.m.add_bool_or(parts).only_enforce_if(lit)
                        self.m.add_bool_and([p.Not() for p in parts]).only_enforce_if(lit.Not())
                    self._lits[key] = lit
                return self._lits[key]
        raise TypeError(f"cannot compile condition {cond!r}")

    def and_lit(self, parts: list) -> cp_model.IntVar:
        lit = self.m.new_bool_var("and")
        self.m.add_bool_and(parts).only_enforce_if(lit)
        self.m.add_bool_or([p.Not() for p in parts]).only_enforce_if(lit.Not())
        return lit

    # --- structure --------------------------------------------------------------------------
    def _element(self, key: Element) -> list[cp_model.IntVar]:
        """The enforcement literals of an element: its assumption literal with ``with_elements``, else none."""
        if not self.with_elements:
            return []
        if key not in self.elements:
            self.elements[key] = self.m.new_bool_var(f"element_{key[0]}_{key[1]}")
        return [self.elements[key]]

    def _relaxed(self, lit: cp_model.IntVar, key: Element) -> cp_model.IntVar:
        """``lit``, or true where the element ``key`` is assumed away (a goal term an explanation drops)."""
        element = self._element(key)
        if not element:
            return lit
        either = self.m.new_bool_var(f"relaxed_{key[0]}_{key[1]}")
        self.m.add_bool_or([lit, element[0].Not()]).only_enforce_if(either)
        self.m.add_bool_and([lit.Not(), element[0]]).only_enforce_if(either.Not())
        return either

    def _add_initial(self) -> None:
        for x, allowed in self.problem.initial.items():
            self.m.add_bool_or([self.value_lit(0, x, ("in", allowed))]).only_enforce_if(
                self._element(("initial", x)))

    def _add_goal_latch(self) -> None:
        p = self.problem
        goal_parts = lambda t: [self._relaxed(self.value_lit(t, x, ("in", vs)), ("goal", x))  # noqa: E731
                                for x, vs in p.goal.items()]
        seen = [None] * len(p.sometime)
        for t in self._ticking(range(self.H + 1)):
            for i, cond in enumerate(p.sometime):
                now = self.cond_lit(cond, t)
                if seen[i] is None:
                    seen[i] = now
                else:
                    lit = self.m.new_bool_var(f"seen{t}_{i}")
                    self.m.add_bool_or([seen[i], now]).only_enforce_if(lit)
                    self.m.add_bool_and([seen[i].Not(), now.Not()]).only_enforce_if(lit.Not())
                    seen[i] = lit
            if p.semantics == "kuipers" and t % 2 == 1:
                reached = self._true.Not()
            else:
                reached = self.and_lit(goal_parts(t) + [self._relaxed(s, ("sometime", i))
                                                        for i, s in enumerate(seen) if s is not None])
            self.reached.append(reached)
            if t == 0:
                self.done.append(reached)
            else:
                lit = self.m.new_bool_var(f"done{t}")
                self.m.add_bool_or([self.done[-1], reached]).only_enforce_if(lit)
                self.m.add_bool_and([self.done[-1].Not(), reached.Not()]).only_enforce_if(lit.Not())
                self.done.append(lit)
        if not self.closest:
            self.m.add(self.done[self.H] == 1)

    def _add_transitions(self) -> None:
        nq = len(self.compiled.quantities)
        for t in self._ticking(range(self.H)):
            moving = self.done[t].Not()
            parity = t % 2 if self.problem.semantics == "kuipers" else 0
            for x in self._ticking(range(nq)):
                pairs = self.enc.transition_pairs(x, parity)
                if self.transition_encoding == "table":
                    self.m.add_allowed_assignments([self.v[t][x], self.v[t + 1][x]], pairs).only_enforce_if(moving)
                else:
                    succ: dict[int, list[int]] = {}
                    for i, j in pairs:
                        succ.setdefault(i, []).append(j)
                    for i in range(len(self.enc.values[x])):
                        nxt = [self.b[t + 1][x][j] for j in succ.get(i, [])]
                        if nxt:
                            self.m.add_bool_or(nxt).only_enforce_if([self.b[t][x][i], moving])
                        else:
                            self.m.add_bool_or([self.b[t][x][i].Not(), self.done[t]])
                self.m.add(self.v[t + 1][x] == self.v[t][x]).only_enforce_if(self.done[t])
            if self.problem.semantics == "bratko":
                changed = []
                for x in range(nq):
                    lit = self.m.new_bool_var(f"chg{t}_{x}")
                    self.m.add(self.v[t + 1][x] != self.v[t][x]).only_enforce_if(lit)
                    self.m.add(self.v[t + 1][x] == self.v[t][x]).only_enforce_if(lit.Not())
                    changed.append(lit)
                self.m.add_bool_or(changed).only_enforce_if(moving)

    def _enforce(self, con: C.Constraint, t: int, enforce: list) -> None:
        """Constraint ``con`` (refs relative to step t) holds wherever all of ``enforce`` hold."""
        if isinstance(con, C.Require):
            self.m.add_bool_or([self.cond_lit(con.condition, t)]).only_enforce_if(enforce)
            return
        step = con.refs[0][0]
        qs = self.enc.quantities_of(con)
        factored = self.enc.factored_tuples(_at_step_zero(con))
        if factored is None:
            self.m.add_allowed_assignments([self.v[t + step][q] for q in qs],
                                           self.enc.constraint_tuples(_at_step_zero(con))).only_enforce_if(enforce)
        else:
            mags, dirs = factored
            parts = [self.parts(t + step, q) for q in qs]
            self.m.add_allowed_assignments([m for m, _ in parts], mags).only_enforce_if(enforce)
            self.m.add_allowed_assignments([d for _, d in parts], dirs).only_enforce_if(enforce)
        if step == 0:
            key = pair_key(con)
            numeric = isinstance(con, C.Sum | C.Minus | C.Mult) or (isinstance(con, C.Function) and con.envelope)
            if key is not None or numeric:
                self._active_keys[t].setdefault(key or ("F", con), []).append((con, enforce))

    def _add_state_rules(self, t: int) -> None:
        p = self.problem
        for rule in self._ticking(self.compiled.rules):
            active = self.cond_lit(rule.when, t)
            for con in rule.constraints:
                self._enforce(con, t, [active, *self._element(("rule", rule.name))])
        for region in self.compiled.forbidden:
            self.m.add_bool_or([self.cond_lit(region.when, t).Not()]).only_enforce_if(
                self._element(("forbidden", region.name)))
        for i, cond in enumerate(p.never):
            self.m.add_bool_or([self.cond_lit(cond, t).Not()]).only_enforce_if(self._element(("never", i)))
        for i, cond in enumerate(p.always):
            self.m.add_bool_or([self.cond_lit(cond, t)]).only_enforce_if(self._element(("always", i)))

    def _add_transition_rules(self, t: int) -> None:
        for rule in self._ticking(self.compiled.transition_rules):
            active = self.cond_lit(rule.when, t)
            for con in rule.constraints:
                self._enforce(con, t, [active, self.done[t - 1].Not(), *self._element(("rule", rule.name))])

    # --- the quantitative layer -------------------------------------------------------------
    def _add_witnesses(self) -> None:
        qs = self.compiled.quantities
        self.w = []
        for t in self._ticking(range(self.H + 1)):
            row = []
            for q in qs:
                lo, hi = _domain(q)
                row.append(self.m.new_int_var(lo, hi, f"w{t}_{q.index}"))
            self.w.append(row)
        for t in self._ticking(range(self.H + 1)):
            for q in self._ticking(qs):
                for mag in q.magnitudes:
                    lo, hi = q.bounds(mag)
                    lit = self.value_lit(t, q.index, ("mag", mag, mag))
                    if lo == hi:
                        self.m.add(self.w[t][q.index] == int(lo)).only_enforce_if(lit)
                        continue
                    if lo != float("-inf"):
                        self.m.add(self.w[t][q.index] >= int(lo)).only_enforce_if(lit)
                    if hi != float("inf"):
                        self.m.add(self.w[t][q.index] <= int(hi)).only_enforce_if(lit)
            for entries in self._active_keys[t].values():
                for con, enforce in entries:
                    self._numeric(con, t, enforce)
        for t in self._ticking(range(self.H)):
            for q in self._ticking(qs):
                x = q.index
                dec0 = self.value_lit(t, x, DEC)
                dec1 = self.value_lit(t + 1, x, DEC)
                inc0 = self.value_lit(t, x, INC)
                inc1 = self.value_lit(t + 1, x, INC)
                self.m.add(self.w[t + 1][x] >= self.w[t][x]).only_enforce_if([dec0.Not(), dec1.Not()])
                self.m.add(self.w[t + 1][x] <= self.w[t][x]).only_enforce_if([inc0.Not(), inc1.Not()])
                self.m.add(self.w[t + 1][x] == self.w[t][x]).only_enforce_if(self.done[t])
            for key in [k for k in self._active_keys[t] if k in self._active_keys[t + 1]]:  # a fixed order
                if key[0] not in ("M", "C"):
                    continue
                both = self.and_lit([self._any(self._active_keys[t][key]), self._any(self._active_keys[t + 1][key])])
                if key[0] == "C":
                    self.m.add(self.w[t + 1][key[1]] == self.w[t][key[1]]).only_enforce_if(both)
                    continue
                _, x, y, sign = key
                for a, b_, s in ((x, y, sign), (y, x, sign)):
                    up, down = self._moved(t, a)
                    if s > 0:
                        self.m.add(self.w[t + 1][b_] >= self.w[t][b_]).only_enforce_if([both, up])
                        self.m.add(self.w[t + 1][b_] <= self.w[t][b_]).only_enforce_if([both, down])
                    else:
                        self.m.add(self.w[t + 1][b_] <= self.w[t][b_]).only_enforce_if([both, up])
                        self.m.add(self.w[t + 1][b_] >= self.w[t][b_]).only_enforce_if([both, down])
        self._branch_on_witnesses()

    def _branch_on_witnesses(self) -> None:
        """How the search fixes the witnesses once its Boolean search has fixed the states: by halving
        domains, the mult operands' magnitudes first, rather than CP-SAT's default of trying each open
        integer at its lower bound (``w <= lb``), which refutes one value per conflict and took minutes
        on +-10^6 domains. Small magnitudes first, because mult's form propagates only once |w| is
        narrowly known (its slack grows with |w|): halving w itself towards -10^6 put the products at
        10^12, where bounds crept through a propagation loop (docs/cpsat.md, "Fixing the witnesses")."""
        self.m.add_decision_strategy(list(self._magnitudes.values()), cp_model.CHOOSE_FIRST,
                                     cp_model.SELECT_LOWER_HALF)
        self.m.add_decision_strategy([w for row in self.w for w in row], cp_model.CHOOSE_FIRST,
                                     cp_model.SELECT_LOWER_HALF)

    def _magnitude(self, t: int, x: int) -> cp_model.IntVar:
        """|w[t][x]|, one variable per witness: CP-SAT's presolve merges duplicate abs definitions and
        then drops a decision strategy on the duplicate (ortools 9.15), so every form shares this one."""
        if (t, x) not in self._magnitudes:
            bound = max(abs(b) for b in _domain(self.compiled.quantities[x]))
            self._magnitudes[t, x] = self.m.new_int_var(0, bound, f"abs{t}_{x}")
            self.m.add_abs_equality(self._magnitudes[t, x], self.w[t][x])
        return self._magnitudes[t, x]

    def _any(self, entries: list) -> cp_model.IntVar:
        lits = [self.and_lit(enf) if len(enf) > 1 else enf[0] for _, enf in entries]
        if len(lits) == 1:
            return lits[0]
        lit = self.m.new_bool_var("any")
        self.m.add_bool_or(lits).only_enforce_if(lit)
        self.m.add_bool_and([x.Not() for x in lits]).only_enforce_if(lit.Not())
        return lit

    def _moved(self, t: int, x: int) -> tuple[cp_model.IntVar, cp_model.IntVar]:
        """Literals implied by w[t+1][x] > w[t][x] and by w[t+1][x] < w[t][x]."""
        key = ("moved", t, x)
        if key not in self._lits:
            up, down = self.m.new_bool_var(f"up{t}_{x}"), self.m.new_bool_var(f"down{t}_{x}")
            self.m.add(self.w[t + 1][x] <= self.w[t][x]).only_enforce_if(up.Not())
            self.m.add(self.w[t + 1][x] >= self.w[t][x]).only_enforce_if(down.Not())
            self._lits[key] = (up, down)
        return self._lits[key]

    def _numeric(self, con: C.Constraint, t: int, enforce: list) -> None:
        w = self.w[t]
        if isinstance(con, C.Sum | C.Minus):
            form = linear_form(self.compiled, con)
            expr = sum(c * w[q] for q, c in form.coefs)
            self.m.add(expr <= form.tol).only_enforce_if(enforce)
            self.m.add(expr >= -form.tol).only_enforce_if(enforce)
        elif isinstance(con, C.Function):
            x, y = con.x[1], con.y[1]
            for mag, forms in con.envelope:
                at = self.value_lit(t, x, ("mag", mag, mag))
                for a, b, c in forms:
                    self.m.add(a * w[x] + b * w[y] <= c).only_enforce_if([*enforce, at])
        elif isinstance(con, C.Mult):
            f = product_form(self.compiled, con)
            wx, wy, wz = w[f.x], w[f.y], w[f.z]
            qs = self.compiled.quantities
            bx, by = (max(abs(b) for b in _domain(qs[i])) for i in (f.x, f.y))
            prod = self.m.new_int_var(-bx * by, bx * by, f"prod{t}")
            self.m.add_multiplication_equality(prod, [wx, wy])
            slack = f.b * (self._magnitude(t, f.x) + self._magnitude(t, f.y)) + f.a
            self.m.add(f.a * wz - f.b * prod <= slack).only_enforce_if(enforce)
            self.m.add(f.b * prod - f.a * wz <= slack).only_enforce_if(enforce)

    # --- objective terms --------------------------------------------------------------------
    def length_expr(self):
        return sum(d.Not() for d in self.done[: self.H])

    def cost_expr(self):
        """The model's state costs over the states up to the goal (0 for a model without costs)."""
        terms = []
        for t in self._ticking(range(self.H + 1)):
            for item in self.compiled.costs:
                lit = self.cond_lit(item.when, t)
                terms.append(item.cost * (lit if t == 0 else self.and_lit([lit, self.done[t - 1].Not()])))
        return sum(terms)

    def plan_cost_expr(self):
        """The primary objective: transitions plus state costs."""
        return self.length_expr() + self.cost_expr() if self.compiled.costs else self.length_expr()

    def qmd_terms(self, kind: str) -> list:
        """Per step before the goal (or only at the horizon when ``closest``): MaxQMD or TotalQMD."""
        qs = self.compiled.quantities
        steps = [self.H] if self.closest else range(self.H + 1)
        terms = []
        for t in self._ticking(steps):
            per = []
            for x, vs in self.problem.goal.items():
                costs = [qmd(q, d, vs, qs[x]) for q, d in self.enc.values[x]]
                per.append(sum(c * lit for c, lit in zip(costs, self.b[t][x], strict=True) if c))
            if not per:
                continue
            tops = [max(qmd(q, d, vs, qs[x]) for q, d in self.enc.values[x]) for x, vs in self.problem.goal.items()]
            if kind == "total":
                top = sum(tops)
                value = sum(per)
            else:
                top = max(tops)
                value = self.m.new_int_var(0, top, f"maxqmd{t}")
                self.m.add_max_equality(value, per)
            if self.closest:
                terms.append(value)
            else:
                gated = self.m.new_int_var(0, top, f"qmd{t}")
                self.m.add(gated == value).only_enforce_if(self.done[t].Not())
                self.m.add(gated == 0).only_enforce_if(self.done[t])
                terms.append(gated)
        return terms

    @staticmethod
    def upper_bound(term: cp_model.IntVar) -> int:
        """The largest value an objective term (a literal or an integer variable) can take."""
        return int(term.domain.max())

    def effort_terms(self) -> list:
        """Per state after the initial one and before the goal: how far (in magnitude steps: a landmark
        and the interval beside it are one apart) each control is from its initial magnitude. The last
        tie-break: among equally cheap plans with as few actions, the gentlest set-points."""
        terms = []
        for c in self.compiled.controls:
            start = self.problem.initial.get(c)
            if start is None or len(start.mags) != 1:
                continue
            m0 = next(iter(start.mags))
            costs = [abs(m - m0) for m, _ in self.enc.values[c]]
            top = max(costs)
            for t in self._ticking(range(1, self.H + 1)):
                value = sum(k * lit for k, lit in zip(costs, self.b[t][c], strict=True) if k)
                gated = self.m.new_int_var(0, top, f"effort{t}_{c}")
                self.m.add(gated == value).only_enforce_if(self.done[t - 1].Not())
                self.m.add(gated == 0).only_enforce_if(self.done[t - 1])
                terms.append(gated)
        return terms

    def action_changes(self) -> list:
        """Literals, one per step, implied by a change of any control value (before the goal)."""
        out = []
        for t in self._ticking(range(self.H)):
            lit = self.m.new_bool_var(f"act{t}")
            for c in self.compiled.controls:
                self.m.add(self.v[t + 1][c] == self.v[t][c]).only_enforce_if(lit.Not())
            out.append(lit)
        return out


def _at_step_zero(con: C.Constraint) -> C.Constraint:
    """The same constraint with its quantity references moved to step 0 (its table is step-independent)."""
    refs = {name: (0, getattr(con, name)[1]) for name in ("x", "y", "z") if hasattr(con, name)}
    return replace(con, **refs)


def _domain(q) -> tuple[int, int]:
    """Finite witness bounds: the known grid values, extended by ten spans where unbounded."""
    known = [g for g in (q.grid(k) for k in range(q.n_landmarks)) if g is not None]
    if not known:
        return -DEFAULT_CAP, DEFAULT_CAP
    lo, hi = min(known), max(known)
    span = max(hi - lo, 1000)
    first_inf = q.grid(0) is None
    last_inf = q.grid(q.n_landmarks - 1) is None
    return (lo - 10 * span if first_inf else lo, hi + 10 * span if last_inf else hi)

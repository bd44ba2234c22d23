"""Consistent states and their successors, by constraint propagation and then assembly.

Each quantity starts with its candidate values (from the transition table, or every value for an
initial state). Constraints whose precondition is decided by the candidates filter them (every kept
value has a support among the others'); preconditions are re-decided as candidates shrink, to a
fixpoint. Only then are full states assembled, by backtracking in which every remaining rule is
checked as soon as all its quantities have values. The cross product is never built.
"""

from __future__ import annotations

import itertools
import operator
from collections.abc import Sequence

from ...model import constraints as C
from ...model.conditions import TRUE, Condition
from ...model.problem import Problem
from ...semantics import transitions
from ...semantics.qualitative import holds

Value = tuple[int, int]
State = tuple[Value, ...]
MAX_FILTER_PRODUCT = 343


class _Memo:
    """A check's verdicts by the values it reads: the search asks the same few combinations of a rule's
    quantities again and again (in every successor of every state), and each answer is a pure function
    of the values at its references (``now[q]`` for step 0, ``prev[q]`` for step -1)."""

    __slots__ = ("check", "now", "prev", "verdicts")

    def __init__(self, check, refs) -> None:
        self.check = check
        self.now = _getter(sorted(q for step, q in refs if step == 0))
        self.prev = _getter(sorted(q for step, q in refs if step != 0))
        self.verdicts: dict[tuple, bool] = {}

    def __call__(self, now: Sequence[Value], prev: State | None) -> bool:
        key = (self.now(now), self.prev(prev) if prev is not None else None)
        verdict = self.verdicts.get(key)
        if verdict is None:
            def get(step: int, q: int) -> Value:
                return now[q] if step == 0 else prev[q]  # type: ignore[index]
            verdict = self.verdicts[key] = self.check(get)
        return verdict


def _getter(qs: list[int]):
    """The values at ``qs`` of a state, as one hashable key (C speed: this runs millions of times)."""
    return operator.itemgetter(*qs) if qs else (lambda _values: ())


class _Item:
    """A guarded check: where ``guard`` holds, ``con`` must hold (``con`` None: the guard is forbidden)."""

    __slots__ = ("con", "con_holds", "guard", "holds", "name", "vars")

    def __init__(self, guard: Condition, con: C.Constraint | None, name: str) -> None:
        self.guard, self.con, self.name = guard, con, name
        refs = set(guard.refs()) | (set(con.refs) if con is not None else set())
        self.vars = tuple(sorted({q for step, q in refs if step == 0}))
        self.holds = _Memo(lambda get: not guard.holds(get) or (con is not None and holds(con, get)), refs)
        self.con_holds = None if con is None else _Memo(lambda get: holds(con, get), con.refs)


class StateSpace:
    """Successor generation for one problem (qualitative part; the quantitative check is separate)."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        self.model = problem.model
        self.quantities = self.model.quantities
        items = []
        for rule in self.model.rules:
            items += [_Item(rule.when, con, rule.name) for con in rule.constraints]
        items += [_Item(f.when, None, f"forbidden {f.name}") for f in self.model.forbidden]
        items += [_Item(c, None, f"never {c.text}") for c in problem.never]
        items += [_Item(TRUE, C.Require(c.text, c), f"always {c.text}") for c in problem.always]
        self.state_items = items
        self.transition_items = [
            _Item(rule.when, con, rule.name) for rule in self.model.transition_rules for con in rule.constraints
        ]
        self._cache: dict[tuple[State, int], list[State]] = {}

    # --- public -----------------------------------------------------------------------------
    def initial_states(self) -> list[State]:
        """Every consistent completion of the (possibly partial) initial state."""
        return self.solve(self.initial_domains(), None, self.state_items)

    def initial_domains(self) -> list[list[Value]]:
        domains = []
        for q in self.quantities:
            allowed = self.problem.initial.get(q.index)
            dirs = (0,) if q.discrete else (-1, 0, 1)
            domains.append([(m, d) for m in q.magnitudes for d in dirs
                            if allowed is None or allowed.contains(m, d)])
        return domains

    def explain_initial(self) -> str:
        """Why the initial state has no consistent completion: the first rule it breaks on its own."""
        domains = self.initial_domains()
        for item in self.state_items:
            if not self.solve(domains, None, [item]):
                what = f"rule {item.name!r}: {item.con.text}" if item.con is not None else item.name
                return f"the initial state is inconsistent: it breaks {what}"
        return "the initial state is inconsistent: no completion satisfies all rules together"

    def successors(self, state: State, depth: int, fixed: dict[int, Value] | None = None) -> list[State]:
        """All consistent successors of the state at ``depth`` (fixed: control values held)."""
        key = (state, depth % 2 if self.problem.semantics == "kuipers" else 0)
        if fixed is None and key in self._cache:
            return self._cache[key]
        domains = []
        for q in self.quantities:
            cands = transitions.successors(state[q.index], q.top, self.problem.semantics, depth, q.discrete)
            cands = [v for v in cands if q.reachable(v[0])]
            if fixed and q.index in fixed:
                cands = [v for v in cands if v == fixed[q.index]]
            domains.append(cands)
        result = self.solve(domains, state, self.state_items + self.transition_items)
        if self.problem.semantics == "bratko":
            result = [s for s in result if s != state]
        if fixed is None:
            self._cache[key] = result
        return result

    def active(self, state: State, prev: State | None = None) -> list[C.Constraint]:
        """The constraints enforced in ``state`` (transition rules' next-state ones too, given prev)."""
        def get(step: int, q: int) -> Value:
            return state[q] if step == 0 else prev[q]  # type: ignore[index]

        out = [con for rule in self.model.rules if rule.when.holds(get) for con in rule.constraints]
        if prev is not None:
            out += [con for rule in self.model.transition_rules if rule.when.holds(get)
                    for con in rule.constraints if all(step == 0 for step, _ in con.refs)]
        return out

    def is_quiescent(self, state: State) -> bool:
        return all(d == 0 for _, d in state)

    # --- the solver -------------------------------------------------------------------------
    def solve(self, domains: Sequence[list[Value]], prev: State | None, items: Sequence[_Item]) -> list[State]:
        doms = [list(d) for d in domains]
        pending = self.propagate(doms, prev, items)
        if pending is None:
            return []
        return self._assemble(doms, prev, pending)

    def propagate(self, doms: list[list[Value]], prev: State | None, items: Sequence[_Item]) -> list[_Item] | None:
        """Filter ``doms`` in place to a fixpoint; the items still undecided, or None if a domain empties."""
        if any(not d for d in doms):
            return None

        def dom(step: int, q: int) -> Sequence[Value]:
            return doms[q] if step == 0 else (prev[q],)  # type: ignore[index]

        pending = list(items)
        changed = True
        while changed:
            changed = False
            undecided = []
            for item in pending:
                can_true, can_false = item.guard.possible(dom)
                if not can_true:
                    continue
                if not can_false and item.con is None:
                    return None
                # with the guard decided only the constraint is checked, else the whole implication
                outcome = self._filter(item, doms, prev, whole=can_false)
                if outcome is None:
                    return None
                narrowed, enforced = outcome
                changed |= narrowed
                if not enforced:
                    undecided.append(item)
            pending = undecided
        return pending

    def _filter(self, item: _Item, doms: list[list[Value]], prev: State | None, *, whole: bool
                ) -> tuple[bool, bool] | None:
        """Keep only supported values of the quantities of a whole guarded item (``whole``), or of its
        constraint alone once the guard is decided true.

        Returns (narrowed, enforced) — enforced when every remaining combination now satisfies it (it
        reads at most one quantity of this state), so it need not be checked again — or None when no
        combination satisfies it.
        """
        if whole:
            vars_ = list(item.vars)
            satisfied = item.holds
        else:
            vars_ = sorted({q for step, q in item.con.refs if step == 0})
            satisfied = item.con_holds
        size = 1
        for q in vars_:
            size *= len(doms[q])
        if size > MAX_FILTER_PRODUCT:
            return (False, False)
        supported: list[set[Value]] = [set() for _ in vars_]
        now: list[Value] = [(0, 0)] * len(doms)
        satisfiable = False
        for combo in itertools.product(*(doms[q] for q in vars_)):
            for q, v in zip(vars_, combo, strict=True):
                now[q] = v
            if satisfied(now, prev):
                satisfiable = True
                for i, v in enumerate(combo):
                    supported[i].add(v)
        if not satisfiable:
            return None
        changed = False
        for i, q in enumerate(vars_):
            if len(supported[i]) < len(doms[q]):
                doms[q] = [v for v in doms[q] if v in supported[i]]
                changed = True
        return (changed, len(vars_) <= 1)

    def _assemble(self, doms: list[list[Value]], prev: State | None, items: Sequence[_Item]) -> list[State]:
        order = sorted(range(len(doms)), key=lambda q: (len(doms[q]) > 1, len(doms[q])))
        rank = {q: i for i, q in enumerate(order)}
        checks: list[list[_Item]] = [[] for _ in order]
        for item in items:
            last = max((rank[q] for q in item.vars), default=0)
            checks[last].append(item)
        values: list[Value] = [(0, 0)] * len(doms)
        out: list[State] = []

        def extend(i: int) -> None:
            if i == len(order):
                out.append(tuple(values))
                return
            q = order[i]
            for v in doms[q]:
                values[q] = v
                if all(item.holds(values, prev) for item in checks[i]):
                    extend(i + 1)

        extend(0)
        return out

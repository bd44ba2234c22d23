"""Why no plan of length <= H exists: an irreducible set of the problem's elements that rule every plan out.

Each element of the problem — a rule, a forbidden region, a path condition, a term of the initial state or of
the goal — gets an assumption literal in one CP-SAT model of the horizon (`Compilation` with ``elements``:
its constraints hold only where the literal does; the semantics' continuity and the quantity spaces are not
elements and always hold). The model is solved under all the assumptions; when it is infeasible, CP-SAT's
``sufficient_assumptions_for_infeasibility`` gives a first core. The core is checked by a solve of its own
(the call can return a literal outside the assumptions with presolve on: or-tools issue 5141, so nothing is
taken on trust) and then shrunk by deletion: each element in turn is left out, and where the rest is still
infeasible it goes (the rest's own core replacing the candidate); where the rest has a plan it stays. What
is left is irreducible: leave out any one element and a plan of length <= H exists. A test that runs out of
time keeps its element and marks the core as not proven irreducible.

The other direction, per element of the core: does leaving out that element alone give a plan, and how long
is it (a correction of one element; leaving out two may be needed where none of one does)?
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

from ortools.sat.python import cp_model

from ...arguments import positive, whole
from ...model.problem import Problem
from .compile import Compilation, Element
from .deadline import Deadline
from .solve import SolverOptions, _solver

DEFAULT_TIMEOUT = 60.0  # s for the whole explanation


@dataclass
class Core:
    """The outcome of `explain_core` (module docstring)."""

    horizon: int
    feasible: bool  # a plan of length <= horizon exists with every element: nothing to explain
    elements: list[Element] = field(default_factory=list)  # the core, in the problem's order of elements
    irreducible: bool = False  # every element of it was tested and is needed
    corrections: dict[Element, int | None] = field(default_factory=dict)  # element -> plan length without it
    solves: int = 0
    seconds: float = 0.0
    stopped: bool = False  # the time limit ended the search (the core holds, irreducible or not)


class _Solver:
    """One model, solved under different subsets of its assumptions (one worker: assumptions need it)."""

    def __init__(self, comp: Compilation, deadline: Deadline, options: SolverOptions) -> None:
        self.comp, self.deadline, self.options = comp, deadline, options
        self.index = {lit.Index(): key for key, lit in comp.elements.items()}
        self.solves = 0

    def __call__(self, keys: Sequence[Element]) -> tuple[str, list[Element] | None, Any]:
        """("infeasible", its core within ``keys``), ("plan", None, solver) or ("unknown", None, None)."""
        left = self.deadline.left()
        if left is not None and left <= 0:
            return "unknown", None, None
        m = self.comp.m
        m.clear_assumptions()
        m.add_assumptions([self.comp.elements[k] for k in keys])
        solver = _solver(self.options, left)
        status = solver.solve(m)
        self.solves += 1
        if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            return "plan", None, solver
        if status == cp_model.INFEASIBLE:
            given = set(keys)
            found = [self.index[i] for i in solver.sufficient_assumptions_for_infeasibility() if i in self.index]
            return "infeasible", [k for k in keys if k in set(found) & given], solver
        return "unknown", None, None


def _expired(deadline: Deadline) -> bool:
    left = deadline.left()
    return left is not None and left <= 0


def _plan_length(comp: Compilation, solver: Any) -> int:
    return next(t for t in range(comp.H + 1) if solver.BooleanValue(comp.reached[t]))


def explain_core(problem: Problem, horizon: int, *, timeout: float | None = DEFAULT_TIMEOUT, seed: int = 0,
                 corrections: bool = True) -> Core:
    """An irreducible core of ``problem``'s elements at ``horizon`` (module docstring), and with
    ``corrections`` the plan each of its elements' removal alone gives."""
    whole("horizon", horizon, least=0)
    if timeout is not None:
        positive("timeout", timeout)
    began = time.perf_counter()
    deadline = Deadline(timeout)
    comp = Compilation(problem, horizon, with_elements=True, deadline=deadline)
    solve = _Solver(comp, deadline, SolverOptions(workers=1, seed=seed))
    everything = list(comp.elements)
    out = Core(horizon, feasible=False)
    verdict, core, _ = solve(everything)
    if verdict != "infeasible":
        out.feasible, out.stopped = verdict == "plan", verdict == "unknown"
        out.solves, out.seconds = solve.solves, time.perf_counter() - began
        return out
    if core != everything:  # check the first core: a core the solver returned is not taken on trust
        checked, smaller, _ = solve(core)
        core = (smaller or core) if checked == "infeasible" else everything
    kept, proven, i = list(core), True, 0
    while i < len(kept):
        rest = kept[:i] + kept[i + 1:]
        verdict, smaller, _ = solve(rest)
        if verdict == "infeasible":
            kept = smaller if smaller is not None and len(smaller) < len(rest) else rest
            kept = [k for k in everything if k in set(kept)]
            i = min(i, len(kept))
            continue
        if verdict == "unknown":
            proven = False
        i += 1
    out.elements, out.irreducible = kept, proven and not _expired(deadline)
    if corrections:
        for key in kept:
            verdict, _, solver = solve([k for k in everything if k != key])
            out.corrections[key] = _plan_length(comp, solver) if verdict == "plan" else None
    out.solves, out.seconds, out.stopped = solve.solves, time.perf_counter() - began, _expired(deadline)
    return out

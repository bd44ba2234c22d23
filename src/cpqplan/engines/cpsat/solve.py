"""Solving the bounded-horizon model: one horizon, growing horizons, and enumeration.

``plan`` solves at a fixed horizon H (the absorbing goal latch makes the shortest plan of length <= H
the optimum), with any secondary terms weighted below one unit of the length (a lexicographic
objective in one solve). ``plan_auto`` grows H until a plan appears (``linear``: H = 1, 2, ...; every smaller
H proven infeasible, so the first plan is optimal; ``geometric``: H doubles, and the final solve
minimises the length, which proves optimality the same way; the doubling is anchored at the
horizon bound, e.g. 5, 10, 20, 40 for a bound of 40). ``options.timeout`` bounds each call as a whole:
building the models as well as solving them (``deadline``).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any, Literal, NamedTuple

from ortools.sat.python import cp_model

from ...model.problem import Problem
from ...plan import Plan
from ...status import Status
from ..explicit.planner import PlanResult
from ..explicit.states import StateSpace
from .compile import DEFAULT_TRANSITIONS, Compilation, Objective, TransitionEncoding
from .deadline import NO_DEADLINE, Deadline, OutOfTime
from .encoding import Encoding
from .reach import Reachability

DEFAULT_OBJECTIVE = Objective()


@dataclass
class SolverOptions:
    workers: int = 1  # one worker: the same plan on any machine (more search in parallel, in any order)
    timeout: float | None = None
    seed: int = 0
    verbose: bool = False
    transitions: TransitionEncoding = DEFAULT_TRANSITIONS
    # CP-SAT's presolve probing level (its own default is 2). Probing the one-hot literals of a long
    # horizon costs more than it saves, with the transitions as tables or as clauses: docs/cpsat.md,
    # "Solver settings".
    probing: int = 0
    # CP-SAT's in-search clause vivification and probing (on by default). On the Negotiator's long
    # horizons it spent most of each solve re-probing at the root: docs/cpsat.md, "Solver settings".
    inprocessing: bool = False
    # Presolve rounds (CP-SAT's default 3) and symmetry detection (its default 2): one round and none
    # leave these models as small, in a fraction of the presolve's time.
    presolve_iterations: int = 1
    symmetry: int = 0
    # CP-SAT's LP relaxation (linearization level, its default 1). Off: the Negotiator's climbs spend their
    # time proving that no shorter plan exists, and plan a little faster without it (Table 2 is unchanged):
    # docs/cpsat.md, "Solver settings".
    linearization: int = 0
    # The complete searches of a two-worker solve. CP-SAT's own two-worker portfolio runs one and
    # shares the other worker among local search and LNS, which help little where most of a solve is
    # proving that no shorter plan exists: docs/cpsat.md, "Solver settings". None: CP-SAT's portfolio.
    pair: tuple[str, str] | None = ("objective_lb_search", "no_lp")


def _solver(opts: SolverOptions, remaining: float | None) -> cp_model.CpSolver:
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = opts.workers
    solver.parameters.random_seed = opts.seed
    solver.parameters.cp_model_probing_level = opts.probing
    solver.parameters.use_sat_inprocessing = opts.inprocessing
    solver.parameters.max_presolve_iterations = opts.presolve_iterations
    solver.parameters.symmetry_level = opts.symmetry
    solver.parameters.linearization_level = opts.linearization
    if opts.workers == 1:
        solver.parameters.search_branching = cp_model.AUTOMATIC_SEARCH
    if opts.workers == 2 and opts.pair is not None:
        solver.parameters.subsolvers.extend(opts.pair)
        solver.parameters.num_full_subsolvers = 2
    if remaining is not None:
        solver.parameters.max_time_in_seconds = max(remaining, 0.001)
    solver.parameters.log_search_progress = opts.verbose
    if opts.verbose:  # the log goes to stderr, so that stdout stays the result (--json)
        solver.parameters.log_to_stdout = False
        solver.log_callback = _log_line
    return solver


def _log_line(line: str) -> None:
    print(line, file=sys.stderr)


def _extract(comp: Compilation, solver: cp_model.CpSolver) -> Plan:
    p = comp.problem
    enc = comp.enc
    n = comp.H
    for t in range(comp.H + 1):
        if solver.BooleanValue(comp.reached[t]) or (comp.closest and t == comp.H):
            n = t
            break
    states = [tuple(enc.values[x][solver.Value(comp.v[t][x])] for x in range(len(enc.values)))
              for t in range(n + 1)]
    witnesses = None
    if comp.w is not None:
        witnesses = [tuple(solver.Value(w) for w in comp.w[t]) for t in range(n + 1)]
    return Plan(p.model, states, p.semantics, p.quantitative, p.scenario, dict(p.overrides), witnesses=witnesses)


def _stats(solver: cp_model.CpSolver, seconds: float, horizon: int) -> dict[str, Any]:
    return {"seconds": round(seconds, 6), "horizon": horizon, "branches": solver.NumBranches(),
            "conflicts": solver.NumConflicts(), "wall_time": round(solver.WallTime(), 6)}


def plan(problem: Problem, horizon: int, *, objective: Objective = DEFAULT_OBJECTIVE,
         options: SolverOptions | None = None, encoding: Encoding | None = None,
         reach: Reachability | None = None, min_length: int = 0, max_cost: int | None = None) -> PlanResult:
    """Shortest plan of length <= horizon, then the secondary objective terms (among the plans of at
    least ``min_length`` transitions costing at most ``max_cost``, when given). ``options.timeout`` covers
    the reachability layers and building the model as well as the solve."""
    opts = options or SolverOptions()
    start = time.perf_counter()
    deadline = Deadline(opts.timeout)
    try:
        reach = reach or Reachability(problem)
        reach.deadline = deadline
        return _plan(problem, horizon, objective, opts, encoding, reach, min_length, max_cost, start, deadline)
    except OutOfTime as exc:
        return PlanResult(Status.TIMEOUT, None, "cpsat", {"engine": "cpsat", "horizon": horizon,
                                                          "seconds": round(time.perf_counter() - start, 6)},
                          str(exc))


def _plan(problem: Problem, horizon: int, objective: Objective, opts: SolverOptions, encoding: Encoding | None,
          reach: Reachability, min_length: int, max_cost: int | None, start: float, deadline: Deadline
          ) -> PlanResult:
    """``plan``'s work; raises OutOfTime when the deadline passes before the solve starts."""
    if not objective.closest and (reach.first_goal_layer(horizon) is None or not reach.window_possible(horizon)):
        check_initial(problem, encoding=encoding, deadline=deadline)
        proven = reach.unreachable(horizon)
        return PlanResult(Status.UNSOLVABLE_PROVEN if proven else Status.UNSOLVABLE_INCOMPLETELY, None, "cpsat",
                          {"engine": "cpsat", "seconds": round(time.perf_counter() - start, 6), "horizon": horizon},
                          "the goal is unreachable from the initial state (reachability fixpoint)" if proven
                          else f"no plan of length <= {horizon} (reachability bound)")
    comp = Compilation(problem, horizon, encoding=encoding, transitions=opts.transitions, closest=objective.closest,
                       reach=reach, deadline=deadline)
    build = time.perf_counter() - start
    # a closest approach minimises the distance to the goal: TotalQMD unless the objective names MaxQMD
    distance = objective.qmd if objective.qmd != "none" else "total" if objective.closest else "none"
    secondary = comp.qmd_terms(distance) if distance != "none" else []
    changes = comp.action_changes() if objective.actions else []
    effort = comp.effort_terms() if objective.gentle else []
    cost = None if objective.closest else comp.plan_cost_expr()
    if min_length:
        comp.m.add(comp.length_expr() >= min_length)
    if max_cost is not None and cost is not None:
        comp.m.add(cost <= max_cost)
    if objective.closest:
        comp.m.minimize(sum(secondary))
    else:
        # lexicographic in one solve: one unit of the primary outweighs every secondary total
        rest = secondary + changes
        last = 1 + sum(comp.upper_bound(term) for term in effort)
        weight = last * (1 + sum(comp.upper_bound(term) for term in rest))
        comp.m.minimize(weight * cost + last * sum(rest) + sum(effort))
    deadline.check()
    solver = _solver(opts, deadline.left())
    status = solver.Solve(comp.m)
    stats = {"engine": "cpsat", "build_seconds": round(build, 6),
             **_stats(solver, time.perf_counter() - start, horizon)}
    if status == cp_model.INFEASIBLE:
        check_initial(problem, encoding=comp.enc, deadline=deadline)
        return PlanResult(Status.UNSOLVABLE_INCOMPLETELY, None, "cpsat", stats, f"no plan of length <= {horizon}")
    if status == cp_model.MODEL_INVALID:
        return PlanResult(Status.INTERNAL_ERROR, None, "cpsat", stats, comp.m.Validate())
    if status == cp_model.UNKNOWN:
        return PlanResult(Status.TIMEOUT, None, "cpsat", stats, f"no answer within {opts.timeout:g} s")
    optimal = status == cp_model.OPTIMAL
    parts: dict[str, Any] = {"length": int(solver.Value(comp.length_expr()))}
    if problem.model.costs and not objective.closest:
        parts["cost"] = int(solver.Value(cost))
    if secondary:
        parts["qmd_" + distance] = int(sum(solver.Value(s) for s in secondary))
    if changes:
        parts["control_changes"] = int(sum(solver.Value(c) for c in changes))
    if effort:
        parts["effort"] = int(sum(solver.Value(e) for e in effort))
    stats["objective"] = parts
    found = _extract(comp, solver)
    if objective.closest:
        reached = problem.goal_holds(found.states[-1])
        stats["closest_approach"] = not reached
        return PlanResult(Status.SOLVED_OPTIMALLY if reached and optimal else Status.SOLVED_SATISFICING,
                          found, "cpsat", stats, "" if reached else "goal not reached: closest approach")
    return PlanResult(Status.SOLVED_OPTIMALLY if optimal else Status.SOLVED_SATISFICING, found, "cpsat", stats)


def check_initial(problem: Problem, *, encoding: Encoding | None = None, deadline: Deadline = NO_DEADLINE) -> None:
    """Raise ProblemError if no state satisfies the initial values and the model (qualitatively, then
    with witnesses), naming the rule the initial values break on their own; OutOfTime if the deadline
    passes first (then neither is known)."""
    probe = Compilation(problem, 0, encoding=encoding, closest=True, deadline=deadline)
    deadline.check()
    solver = _solver(SolverOptions(workers=1), deadline.left())
    status = solver.Solve(probe.m)
    if status == cp_model.UNKNOWN:
        raise OutOfTime(f"no answer within {deadline.seconds:g} s: the time ran out checking the initial state")
    if status != cp_model.INFEASIBLE:
        return
    space = StateSpace(problem)
    raise problem.initial_error(None if space.initial_states() else space.explain_initial())


def plan_auto(problem: Problem, *, max_horizon: int = 256, growth: Literal["linear", "geometric"] = "geometric",
              start: int | None = None, objective: Objective = DEFAULT_OBJECTIVE, options: SolverOptions | None = None,
              progress: Callable[[dict[str, Any]], None] | None = None) -> PlanResult:
    """Grow the horizon until a plan is found or ``max_horizon`` is passed; ``progress`` is told each solve
    of the schedule as it ends (its ``horizons`` entry).

    The first horizon is ``start``, by default the reachability bound (no plan can be shorter; it is
    never below the initial state's MaxQMD, since a layer grows by one table step), so no solve is
    spent on horizons that cannot hold a plan.
    """
    opts = options or SolverOptions()
    began = time.perf_counter()
    deadline = Deadline(opts.timeout)
    tried: list[dict[str, Any]] = []
    try:
        encoding = Encoding(problem.model, problem.semantics)
        reach = Reachability(problem)
        reach.deadline = deadline
        if start is None:
            first = reach.first_goal_layer(max_horizon)
            if first is None and reach.unreachable(max_horizon) and not objective.closest:
                # proven without a solve: report no horizon as tried
                check_initial(problem, encoding=encoding, deadline=deadline)
                return PlanResult(Status.UNSOLVABLE_PROVEN, None, "cpsat",
                                  {"engine": "cpsat", "horizons": [], "seconds": round(time.perf_counter() - began, 6)},
                                  "the goal is unreachable from the initial state (reachability fixpoint)")
            start = first if first is not None else max_horizon
    except OutOfTime as exc:
        return PlanResult(Status.TIMEOUT, None, "cpsat", {"engine": "cpsat", "horizons": tried,
                                                          "seconds": round(time.perf_counter() - began, 6)}, str(exc))
    horizon = min(max_horizon, max(start, 0))
    while True:
        left = deadline.left()
        if left is not None and left <= 0:
            return PlanResult(Status.TIMEOUT, None, "cpsat", {"engine": "cpsat", "horizons": tried,
                                                              "seconds": round(time.perf_counter() - began, 6)},
                              f"no plan within {opts.timeout:g} s")
        step_opts = replace(opts, timeout=left)
        result = plan(problem, horizon, objective=objective, options=step_opts, encoding=encoding, reach=reach)
        tried.append({"horizon": horizon, "status": result.status.value, "seconds": result.stats.get("seconds")})
        if progress is not None:
            progress(tried[-1])
        cost = result.stats.get("objective", {}).get("cost")
        if result.plan is not None and cost is not None and cost - 1 > horizon:
            # A plan as cheap has at most `cost - 1` transitions (each costs at least 1) and, the plans
            # up to `horizon` being settled, more than `horizon`: one solve over just those settles it.
            # It admits equal cost, so the fewest-actions tie-break also sees the longer plans.
            step_opts.timeout = deadline.left()
            wider = plan(problem, cost - 1, objective=objective, options=step_opts, encoding=encoding, reach=reach,
                         min_length=horizon + 1, max_cost=cost)
            tried.append({"horizon": cost - 1, "status": wider.status.value, "seconds": wider.stats.get("seconds"),
                          "min_length": horizon + 1, "max_cost": cost})
            if progress is not None:
                progress(tried[-1])
            if wider.plan is not None and wider.status == Status.SOLVED_OPTIMALLY:
                if _rank(wider) < _rank(result):
                    result = wider
            elif wider.status != Status.UNSOLVABLE_INCOMPLETELY:
                # the wider solve did not finish: the plan in hand is not proven cheapest
                if wider.plan is not None and _rank(wider) < _rank(result):
                    result = wider
                result.status = Status.SOLVED_SATISFICING
        if result.plan is not None or result.status in (Status.TIMEOUT, Status.INTERNAL_ERROR,
                                                        Status.UNSOLVABLE_PROVEN):
            # the model at this horizon contains every shorter plan, so its optimum is the shortest
            if result.status == Status.TIMEOUT:  # its own limit was what was left of the run's
                result.reason = f"no plan within {opts.timeout:g} s (stopped at horizon {horizon})"
            result.stats["horizons"] = tried
            result.stats["seconds"] = round(time.perf_counter() - began, 6)
            return result
        if horizon >= max_horizon:
            return PlanResult(Status.UNSOLVABLE_INCOMPLETELY, None, "cpsat",
                              {"engine": "cpsat", "horizons": tried,
                               "seconds": round(time.perf_counter() - began, 6)},
                              f"no plan of length <= {max_horizon}")
        horizon = horizon + 1 if growth == "linear" else _doubling_step(horizon, max_horizon)


def _rank(result: PlanResult) -> tuple[int, int, int]:
    """A plan's place in the lexicographic objective: its cost, its secondary terms' total, its effort."""
    parts = result.stats["objective"]
    return (parts["cost"], sum(v for k, v in parts.items() if k not in ("length", "cost", "effort")),
            parts.get("effort", 0))


def _doubling_step(horizon: int, max_horizon: int) -> int:
    """The next horizon of the geometric schedule: the smallest of max_horizon, ceil(max_horizon / 2),
    ceil(max_horizon / 4), ... above ``horizon``. Anchored at the bound, the last solve is max_horizon itself
    (a no-plan answer costs one solve there, not one at nearly the bound and one at it)."""
    steps = [max_horizon]
    while steps[-1] > 1 and -(-steps[-1] // 2) > horizon:
        steps.append(-(-steps[-1] // 2))
    return steps[-1]


class PlanCount(NamedTuple):
    """How many plans of one length there are; ``complete`` False when the count stopped early (the
    time-out or ``limit``), so ``number`` is a lower bound."""

    number: int
    plans: list[Plan]
    complete: bool


def count_plans(problem: Problem, length: int, *, options: SolverOptions | None = None,
                limit: int | None = None, collect: bool = False) -> PlanCount:
    """The number of distinct state sequences that are plans of exactly ``length`` transitions, within
    ``options.timeout`` in all.

    Qualitative problems enumerate all solutions directly (every auxiliary literal is a function of
    the states); with witnesses, each found sequence is excluded by a no-good and the model is solved
    again, so different witness values never count as different plans.
    """
    opts = options or SolverOptions()
    deadline = Deadline(opts.timeout)
    try:
        reach = Reachability(problem)
        reach.deadline = deadline
        comp = Compilation(problem, length, transitions=opts.transitions, reach=reach, deadline=deadline)
    except OutOfTime:
        return PlanCount(0, [], False)
    comp.m.add(comp.length_expr() == length)
    variables = [var for row in comp.v for var in row]
    width = len(comp.v[0])
    seen: set[tuple[int, ...]] = set()
    plans: list[Plan] = []

    def record(key: tuple[int, ...]) -> None:
        seen.add(key)
        if collect:
            states = [tuple(comp.enc.values[x][key[t * width + x]] for x in range(width)) for t in range(length + 1)]
            plans.append(Plan(problem.model, states, problem.semantics, problem.quantitative,
                              problem.scenario, dict(problem.overrides)))

    def full() -> bool:
        return limit is not None and len(seen) >= limit

    if comp.w is None:
        class Collector(cp_model.CpSolverSolutionCallback):
            def on_solution_callback(self) -> None:
                key = tuple(self.Value(v) for v in variables)
                if key not in seen:
                    record(key)
                if full():
                    self.StopSearch()

        solver = _solver(replace(opts, workers=1), deadline.left())
        solver.parameters.enumerate_all_solutions = True
        status = solver.Solve(comp.m, Collector())
        return PlanCount(len(seen), plans, status in (cp_model.OPTIMAL, cp_model.INFEASIBLE) and not full())
    while not full():
        solver = _solver(opts, deadline.left())
        status = solver.Solve(comp.m)
        if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            return PlanCount(len(seen), plans, status == cp_model.INFEASIBLE)
        key = tuple(solver.Value(v) for v in variables)
        record(key)
        chosen = [comp.b[t][x][key[t * width + x]] for t in range(length + 1) for x in range(width)]
        comp.m.add_bool_or([lit.Not() for lit in chosen])
    return PlanCount(len(seen), plans, False)

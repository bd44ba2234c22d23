"""Build the refinement problem once, solve it for an objective, and diagnose infeasibility.

``Refiner`` owns one ``cp.Problem`` whose numbers are all parameters (``variables.Layout``), so ``update``
plus ``solve`` re-solves without recompiling (DPP). The objective is ``w_time * sum(T) - w_margin * margin``:
``margin`` first maximises the margin and then, with the margin held at its optimum, minimises the total
duration; ``time`` minimises the total duration above the margin floor. A second problem then holds those
durations fixed and imposes the exact average-rate relation of every ``deriv`` (linear once T is a
parameter), maximising the margin again, so the rates' values agree with distance / duration. An
infeasible first problem is diagnosed
by an elastic copy (one non-negative slack per constraint group, weighted sum minimised) that reports the
groups whose slack is non-zero.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any, Literal

import cvxpy as cp
import numpy as np

from ..arguments import positive
from ..errors import ArgumentError
from ..model.compiled import CompiledModel
from ..model.problem import Problem
from ..plan import Plan
from .constraints import Block, Group, all_blocks, rate_consistency
from .policy import Policy, build_policy
from .variables import Layout, Limits, span

Objective = Literal["margin", "time"]
MARGIN_CAP = 0.5  # no value can be further than half its interval's width from both ends
HOLDS = (1e-3, 1e-2)  # "margin" then minimises time with the margin within this relative amount of its optimum
# (the first that Clarabel solves: holding the margin at its exact optimum leaves an almost empty feasible set)
SLACK_TOL = 1e-6
FALLBACK = cp.SCIPY  # scipy's HiGHS, for the LPs Clarabel stops on without a verdict


@dataclass(frozen=True)
class Violation:
    """A constraint group the diagnosis had to relax, and by how much (in the group's own units)."""

    group: Group
    slack: float


@dataclass
class Refinement:
    """Numbers for a plan: per state a value of every quantity (model units), per transition a duration (s)."""

    status: Literal["optimal", "infeasible"]
    objective: Objective
    quantities: tuple[str, ...]
    units: tuple[str, ...]
    ranges: list[dict[str, tuple[float, float]]]  # per state: the planned magnitude's numeric interval
    values: list[dict[str, float]] | None = None
    durations: list[float] | None = None
    margin: float | None = None  # achieved minimum normalised distance to an open interval's ends
    policy: Policy | None = None
    infeasible: list[Violation] = field(default_factory=list)
    rates_consistent: bool = False  # the second stage held: deriv rates agree with distance / duration
    solve_time: float = 0.0

    @property
    def total_duration(self) -> float | None:
        return None if self.durations is None else float(sum(self.durations))

    def value(self, state: int, name: str) -> float:
        if self.values is None:
            raise ArgumentError("an infeasible refinement has no values")
        if name not in self.quantities or not 0 <= state < len(self.values):
            raise ArgumentError(f"no value of {name!r} at state {state}: the quantities are "
                                f"{', '.join(self.quantities)}, the states 0..{len(self.values) - 1}", field="name")
        return self.values[state][name]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: status, per-state values, durations and the per-action policy (inf as null)."""

        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        policy = None
        if self.policy is not None:
            policy = [{"action": a.number, "states": [a.start, a.end], "controls": a.controls,
                       "setpoints": {k: {"value": num(s.value), "unit": s.unit, "low": num(s.low), "high": num(s.high),
                                         "average": None if s.average is None else num(s.average)}
                                     for k, s in a.setpoints.items()},
                       "duration_s": num(a.duration), "duration_range_s": [num(v) for v in a.duration_range],
                       "until": a.until, "targets": {k: num(v) for k, v in a.targets.items()}}
                      for a in self.policy.actions]
        return {"format": "cpqplan.refinement", "status": self.status, "objective": self.objective,
                "margin": self.margin, "total_duration_s": self.total_duration,
                "rates_consistent": self.rates_consistent, "solve_time_s": round(self.solve_time, 4),
                "units": dict(zip(self.quantities, self.units, strict=True)),
                "values": None if self.values is None else [{k: num(v) for k, v in row.items()} for row in self.values],
                "durations_s": self.durations, "policy": policy,
                "infeasible": [{"group": v.group.label, "slack": v.slack} for v in self.infeasible]}


def _check_arguments(plan: Plan, problem: Problem, limits: Limits, solver: str) -> None:
    """ArgumentError for what the refinement cannot take, before cvxpy sees it."""
    names = [q.name for q in problem.model.quantities]
    if [q.name for q in plan.model.quantities] != names:
        raise ArgumentError(f"the plan is for model {plan.model.name!r}, whose quantities are not those of "
                            f"{problem.model.name!r}", field="plan")
    if not plan.states:
        raise ArgumentError("the plan has no states", field="plan")
    positive("margin_floor", limits.margin_floor, zero=True)
    positive("t_min", limits.t_min, zero=True)
    for name, rate in limits.rates.items():
        if name not in names:
            raise ArgumentError(f"rates: {problem.model.name!r} has no quantity {name!r}", field="rates")
        positive(f"{name}'s rate", rate, field="rates")
    if solver not in cp.installed_solvers():
        raise ArgumentError(f"unknown or missing solver {solver!r} (installed: {', '.join(cp.installed_solvers())})",
                            field="solver")


class Refiner:
    """One plan's refinement problem, built once; ``update`` changes its numbers, ``solve`` re-solves."""

    def __init__(self, plan: Plan, problem: Problem, *, limits: Limits | None = None,
                 solver: str = cp.CLARABEL) -> None:
        model = problem.model
        _check_arguments(plan, problem, limits or Limits(), solver)
        started = time.perf_counter()
        self.states = plan.states
        self.solver = solver
        self.layout = L = Layout(model, plan.states, limits or Limits())
        self.blocks: list[Block] = all_blocks(L)
        constraints = [c for b in self.blocks for c in b.constraints()]
        constraints += [L.margin >= L.floor, L.margin <= MARGIN_CAP]
        time_term = L.w_time * cp.sum(L.duration) if L.duration is not None else 0
        self.problem = cp.Problem(cp.Minimize(time_term - L.w_margin * L.margin), constraints)
        self.consistency: list[Block] = rate_consistency(L)
        second = [c for b in self.consistency for c in b.constraints()]
        if L.duration is not None:
            second.append(L.duration == L.fixed_duration)
        self.consistent = cp.Problem(cp.Maximize(L.margin), constraints + second) if self.consistency else None
        self._elastic: tuple[cp.Problem, cp.Variable] | None = None
        L.assign(model)
        self.build_time = time.perf_counter() - started

    def update(self, model: CompiledModel | None = None, *, limits: Limits | None = None) -> None:
        """New numbers (a model recompiled with other parameter values, other limits), same structure."""
        self.layout.assign(model or self.layout.model, limits=limits)

    def solve(self, objective: Objective = "margin") -> Refinement:
        L = self.layout
        started = time.perf_counter()
        L.assign(L.model)
        if objective == "margin":
            L.w_time.value, L.w_margin.value = 0.0, 1.0
            if not self._solve():
                return self._infeasible(objective, started)
            if L.duration is not None:
                best = float(L.margin.value)
                for hold in HOLDS:
                    L.assign(L.model, floor=max(L.limits.margin_floor, best * (1 - hold)))
                    L.w_time.value, L.w_margin.value = 1.0, 0.0
                    if self._solve():
                        break
                else:
                    return self._infeasible(objective, started)
        elif objective == "time":
            L.w_time.value, L.w_margin.value = 1.0, 0.0
            if not self._solve():
                return self._infeasible(objective, started)
        else:
            raise ArgumentError(f"unknown objective {objective!r} (use margin or time)", field="objective")
        first = (np.asarray(L.x.value), np.atleast_1d(L.duration.value) if L.duration is not None else None)
        consistent = False
        if self.consistent is not None:
            L.fixed_duration.value = np.maximum(first[1], 0.0)
            consistent = self._solve(self.consistent)
        x, durations = (np.asarray(L.x.value), first[1]) if consistent else first
        return self._result(objective, started, x, durations, consistent)

    def _solve(self, problem: cp.Problem | None = None) -> bool:
        """Solve a problem as parametrised now; True when optimal. Clarabel sometimes stops without a
        verdict (``SolverError``), on infeasible and on feasible LPs alike: HiGHS then solves it again, and
        if it fails too, that counts as not optimal and the diagnosis decides."""
        problem = problem or self.problem
        try:
            problem.solve(solver=self.solver)
        except cp.error.SolverError:
            # the problem is a linear program: HiGHS (through scipy) settles what the interior point could not
            if self.solver == FALLBACK:
                return False
            try:
                problem.solve(solver=FALLBACK)
            except cp.error.SolverError:
                return False
        status = problem.status
        if status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            return True
        if status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return False
        raise RuntimeError(f"the refinement solver returned {status!r}")

    # --- results -------------------------------------------------------------------------------
    def _ranges(self) -> list[dict[str, tuple[float, float]]]:
        L = self.layout
        return [{q.name: L.interval(q.index, state[q.index][0]) for q in L.model.quantities} for state in self.states]

    def _base(self, objective: Objective, status: Literal["optimal", "infeasible"]) -> Refinement:
        qs = self.layout.model.quantities
        return Refinement(status, objective, tuple(q.name for q in qs), tuple(q.unit for q in qs), self._ranges())

    def _result(self, objective: Objective, started: float, x: np.ndarray, durations: np.ndarray | None,
                consistent: bool) -> Refinement:
        L = self.layout
        out = self._base(objective, "optimal")
        out.values = [{q.name: float(x[t, q.index]) for q in L.model.quantities} for t in range(L.n_states)]
        out.durations = [float(v) for v in durations] if durations is not None else []
        out.margin = self._achieved_margin(x)
        out.policy = build_policy(L, x, out.durations)
        out.rates_consistent = consistent
        out.solve_time = time.perf_counter() - started
        return out

    def _achieved_margin(self, x: np.ndarray) -> float | None:
        """The smallest distance of a value to a finite end of its open span, over the span's normaliser."""
        L, best = self.layout, math.inf
        for t, state in enumerate(self.states):
            for qi, (mag, _) in enumerate(state):
                s = span(L.model.quantities[qi], mag)
                if s.exact is not None:
                    continue
                w = L.width(qi, mag)
                if s.lo is not None:
                    best = min(best, (x[t, qi] - L.value_of(qi, s.lo)) / w)
                if s.hi is not None:
                    best = min(best, (L.value_of(qi, s.hi) - x[t, qi]) / w)
        return None if math.isinf(best) else float(best)

    def _infeasible(self, objective: Objective, started: float) -> Refinement:
        out = self._base(objective, "infeasible")
        out.infeasible = self.diagnose()
        if not out.infeasible:
            raise RuntimeError("the refinement solver failed, but the diagnosis relaxes nothing")
        out.solve_time = time.perf_counter() - started
        return out

    def diagnose(self) -> list[Violation]:
        """The groups an elastic copy of the problem must relax (non-zero slack), largest first.

        First, whether the margin floor alone is the reason: if the plan's values fit with a smaller margin,
        the one violation is the floor, by how much the largest margin falls short of it. Otherwise each group
        gets one slack s_g >= 0 added to its inequalities (and |eq| <= s_g), the margin is held at the floor,
        and sum(w_g * s_g) is minimised, the plan's own values (landmark bounds, directions) weighted ten
        times the model's relations and limits, so a contradiction between the two is blamed on the relation."""
        L = self.layout
        floor = L.limits.margin_floor
        if floor > 0:
            L.assign(L.model, floor=0.0)
            L.w_time.value, L.w_margin.value = 0.0, 1.0
            fits = self._solve()
            best = float(L.margin.value) if fits else None
            L.assign(L.model)
            if best is not None and best < floor:
                group = Group("margin floor", f"margin floor {floor:g}: the values keep at most {best:.3g} of "
                                              "an interval's width from its ends")
                return [Violation(group, floor - best)]
        if self._elastic is None:
            slack = cp.Variable(len(self.blocks), nonneg=True, name="slack")
            weights = np.array([b.weight for b in self.blocks])
            L = self.layout
            constraints = [c for i, b in enumerate(self.blocks) for c in b.constraints(slack[i])]
            constraints.append(L.margin == L.floor)
            self._elastic = (cp.Problem(cp.Minimize(weights @ slack), constraints), slack)
        elastic, slack = self._elastic
        elastic.solve(solver=self.solver)
        if elastic.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE):
            raise RuntimeError(f"the diagnosis solver returned {elastic.status!r}")
        values = np.asarray(slack.value)
        found = [Violation(b.group, float(v)) for b, v in zip(self.blocks, values, strict=True) if v > SLACK_TOL]
        return sorted(found, key=lambda v: -v.slack)


def refine(plan: Plan, problem: Problem, *, objective: Objective = "margin", margin_floor: float = 0.01,
           t_min: float = 0.1, rates: dict[str, float] | None = None, solver: str = cp.CLARABEL) -> Refinement:
    """Refine ``plan`` (with or without witnesses) against ``problem``'s model: values, durations, policy."""
    limits = Limits(margin_floor=margin_floor, t_min=t_min, rates=dict(rates or {}))
    return Refiner(plan, problem, limits=limits, solver=solver).solve(objective)


def refine_or_reason(plan: Plan, problem: Problem) -> tuple[Refinement | None, str]:
    """``refine``, or (None, why) when no solver gives a verdict (the plan's witnesses still give set-points)."""
    try:
        return refine(plan, problem), ""
    except RuntimeError as exc:
        return None, str(exc)


def optimal_values(refinement: Refinement | None) -> list[dict[str, float]] | None:
    """The per-state numbers of an optimal refinement, else None (the executor then uses the plan's own)."""
    return refinement.values if refinement is not None and refinement.status == "optimal" else None


"""One entry point for every engine: ``solve(problem, engine=...)``.

``cpsat`` (default) compiles the problem over a bounded horizon (``horizon="auto"`` grows it);
``astar`` and ``bfs`` search the explicit state space. All return a ``PlanResult``.
"""

from __future__ import annotations

from typing import Literal

from .engines import cpsat
from .engines.explicit import plan as explicit_plan
from .engines.explicit.planner import PlanResult
from .model.problem import Problem

Engine = Literal["cpsat", "astar", "bfs"]


def solve(problem: Problem, *, engine: Engine = "cpsat", horizon: int | Literal["auto"] | None = None,
          max_horizon: int = 256, growth: Literal["linear", "geometric"] = "geometric",
          heuristic: str = "max", qmd: Literal["none", "max", "total"] = "none", min_actions: bool = False,
          gentle: bool = False,
          closest: bool = False, workers: int | None = None, seed: int = 0, timeout: float | None = None,
          max_expansions: int | None = None, max_memory_mb: float | None = None, verbose: bool = False,
          transitions: Literal["table", "clauses"] = "table") -> PlanResult:
    """Plan with the chosen engine. ``horizon`` None means the problem's own, else ``auto``."""
    if horizon is None:
        horizon = problem.horizon if problem.horizon is not None else "auto"
    if engine in ("astar", "bfs"):
        return explicit_plan(problem, search=engine, heuristic=heuristic, timeout=timeout,
                             max_expansions=max_expansions, max_depth=None if horizon == "auto" else horizon,
                             max_memory_mb=max_memory_mb)
    options = cpsat.SolverOptions(timeout=timeout, seed=seed, verbose=verbose, transitions=transitions)
    if workers is not None:
        options.workers = workers
    objective = cpsat.Objective(qmd=qmd, actions=min_actions, closest=closest, gentle=gentle)
    if horizon == "auto":
        if closest:
            raise ValueError("closest approach needs a fixed horizon")
        return cpsat.plan_auto(problem, max_horizon=max_horizon, growth=growth, objective=objective, options=options)
    return cpsat.plan(problem, int(horizon), objective=objective, options=options)

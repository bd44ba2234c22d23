"""One entry point for every engine: ``solve(problem, engine=...)``.

``cpsat`` (default) compiles the problem over a bounded horizon (``horizon="auto"`` grows it);
``astar`` and ``bfs`` search the explicit state space. All return a ``PlanResult``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Literal, get_args

from . import arguments
from .engines import cpsat
from .engines.explicit import plan as explicit_plan
from .engines.explicit.planner import PlanResult
from .errors import ArgumentError
from .model.problem import PROBLEM, Problem

Engine = Literal["cpsat", "astar", "bfs"]
CHOICES: dict[str, tuple[str, ...]] = {"engine": get_args(Engine), "growth": ("linear", "geometric"),
                                       "heuristic": ("max", "total", "zero"), "qmd": ("none", "max", "total"),
                                       "transitions": get_args(cpsat.TransitionEncoding)}


def check_arguments(problem: Any, horizon: Any, workers: Any, max_horizon: Any = 0, seed: Any = 0,
                    timeout: Any = None, max_expansions: Any = None, max_memory_mb: Any = None,
                    **choices: str) -> None:
    """Raise ArgumentError for an argument ``solve`` cannot take, before any work is done."""
    arguments.instance("problem", problem, Problem, PROBLEM)
    for name, value in choices.items():
        arguments.choice(name, value, CHOICES[name])
    arguments.horizon("horizon", horizon)
    arguments.horizon("max_horizon", max_horizon, auto=False)
    arguments.seed(seed)
    arguments.limits(timeout, max_expansions, max_memory_mb)
    if workers is not None:
        arguments.whole("workers", workers, least=0)  # 0: CP-SAT chooses


def solve(problem: Problem, *, engine: Engine = "cpsat", horizon: int | Literal["auto"] | None = None,
          max_horizon: int = 256, growth: Literal["linear", "geometric"] = "geometric",
          heuristic: str = "max", qmd: Literal["none", "max", "total"] = "none", min_actions: bool = False,
          gentle: bool = False,
          closest: bool = False, workers: int | None = None, seed: int = 0, timeout: float | None = None,
          max_expansions: int | None = None, max_memory_mb: float | None = None, verbose: bool = False,
          transitions: cpsat.TransitionEncoding = cpsat.DEFAULT_TRANSITIONS,
          progress: Callable[[dict[str, Any]], None] | None = None) -> PlanResult:
    """Plan with the chosen engine. ``horizon`` None means the problem's own, else ``auto`` (whose solves
    ``progress`` is told of as they end); an argument it cannot take raises ArgumentError (a ValueError)."""
    check_arguments(problem, horizon, workers, max_horizon, seed, timeout, max_expansions, max_memory_mb,
                    engine=engine, growth=growth, heuristic=heuristic, qmd=qmd, transitions=transitions)
    if closest and engine == "cpsat" and (horizon if horizon is not None else problem.horizon) in (None, "auto"):
        raise ArgumentError("closest approach needs a fixed horizon", field="horizon")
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
        result = cpsat.plan_auto(problem, max_horizon=max_horizon, growth=growth, objective=objective,
                                 options=options, progress=progress)
    else:
        result = cpsat.plan(problem, int(horizon), objective=objective, options=options)
    result.stats.update(workers=options.workers, seed=options.seed)
    return result

"""The seed paper's Table 5 reproduced: planning effort against goal variables, heuristic and mode.

The paper's grid: five goal-variable sets, the MaxQMD and TotalQMD heuristics, the qualitative-only
and the quantitative planner, a 10 cm step (Approach 1) and one Approach 2 height. Its measure is
Prolog inferences of an A* planner; ours are the explicit A*'s states expanded and wall time (within a
budget) and CP-SAT's wall time to the proven optimum, with the heuristic's QMD as the secondary
objective. The goal values of pos_fx, pos_bx and theta_f are those of the final state of the
shortest quantitative {v, pos_x} plan at 10 cm (choosing them is itself domain knowledge, as the paper
notes); docs/experiments/table5.md discusses the outcome.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

from ..domains.negotiator import Thresholds, classify
from ..errors import ArgumentError
from ..model.loader import load_spec
from ..model.problem import Problem, build_problem, load_problem, select_scenario
from ..shipped import negotiator_model
from ..solve import solve
from ..validate import validate_plan

Heuristic = Literal["max", "total"]
Engine = Literal["cpsat", "astar"]

BASE_GOAL = ("v", "pos_x")  # as the scenario states them: stopped at x_goal
EXTRA_GOAL = ("pos_fx", "pos_bx", "theta_f")  # valued from the reference plan's final state
GOAL_SETS: tuple[tuple[str, ...], ...] = (
    BASE_GOAL, (*BASE_GOAL, "pos_fx"), (*BASE_GOAL, "pos_bx"), (*BASE_GOAL, "theta_f"), (*BASE_GOAL, *EXTRA_GOAL))
APPROACH1_HEIGHT = "10 cm"  # the paper's

# The paper's Table 5: Prolog inferences per (goal set, approach) for qual/quant x MaxQMD/TotalQMD
# (None: ran out of memory).
PAPER: dict[tuple[tuple[str, ...], int], dict[str, float | None]] = {
    (GOAL_SETS[0], 1): {"qual-max": 4.17e7, "qual-total": 1.48e8, "quant-max": 1.28e9, "quant-total": 1.47e9},
    (GOAL_SETS[1], 1): {"qual-max": 4.18e7, "qual-total": 1.51e8, "quant-max": 1.15e9, "quant-total": 3.17e8},
    (GOAL_SETS[2], 1): {"qual-max": 9.25e8, "qual-total": 1.99e8, "quant-max": 3.80e8, "quant-total": 2.03e8},
    (GOAL_SETS[3], 1): {"qual-max": 4.83e7, "qual-total": 9.78e7, "quant-max": 1.70e9, "quant-total": 1.35e9},
    (GOAL_SETS[4], 1): {"qual-max": 9.26e8, "qual-total": 1.37e8, "quant-max": 3.71e8, "quant-total": 1.05e8},
    (GOAL_SETS[0], 2): {"qual-max": None, "qual-total": None, "quant-max": 1.80e9, "quant-total": 2.19e9},
}
PROLOG_LIPS = 12e6  # SWI-Prolog's inferences per second, measured on these machines


@dataclass(frozen=True)
class Row:
    goal: tuple[str, ...]
    approach: int  # the approach the paper's row is about
    step_height: str

    @property
    def name(self) -> str:
        return f"{'+'.join(self.goal)} @ {self.step_height.replace(' ', '')}"


@dataclass
class Cell:
    row: Row
    quantitative: bool
    heuristic: Heuristic
    engine: Engine
    status: str
    length: int | None
    seconds: float
    expanded: int | None  # explicit A* only
    approach: str  # what the found plan does (classify's label), "-" without a plan
    valid: bool | None
    reason: str = ""

    @staticmethod
    def key_of(quantitative: bool, heuristic: str) -> str:
        return f"{'quant' if quantitative else 'qual'}-{heuristic}"

    @property
    def key(self) -> str:
        return self.key_of(self.quantitative, self.heuristic)

    def as_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in asdict(self).items() if k != "row"}
        known = (self.row.goal, self.row.approach) in PAPER
        return {"goal": list(self.row.goal), "row_approach": self.row.approach, "step_height": self.row.step_height,
                **out, "paper_inferences": paper_value(self.row, self.quantitative, self.heuristic) if known else None}


@dataclass
class Table5:
    rows: list[Row]
    goal_values: dict[str, str]  # every goal variable's value, as written in a scenario
    cells: list[Cell]
    astar_budget: dict[str, float]

    def cell(self, row: Row, quantitative: bool, heuristic: str, engine: str) -> Cell | None:
        return next((c for c in self.cells if (c.row, c.quantitative, c.heuristic, c.engine)
                     == (row, quantitative, heuristic, engine)), None)

    def as_dict(self) -> dict[str, Any]:
        return {"format": "cpqplan.table5", "goal_values": self.goal_values, "astar_budget": self.astar_budget,
                "cells": [c.as_dict() for c in self.cells]}


def approach2_height(model: str | Path | None = None) -> str:
    """An Approach 2 step height for the model's robot: halfway between the two derived thresholds."""
    compiled = load_problem(negotiator_model(model), "forward").model
    t = Thresholds.of_model(compiled.parameters, compiled.source)
    return f"{round((t.approach1_up_to + t.approach2_up_to) / 2)} cm"


def table_rows(model: str | Path | None = None) -> list[Row]:
    return [Row(goal, 1, APPROACH1_HEIGHT) for goal in GOAL_SETS] + [Row(BASE_GOAL, 2, approach2_height(model))]


def reference_goal(model: str | Path | None = None, *, workers: int = 1) -> dict[str, str]:
    """The goal of every variable in the grid: the scenario's v and pos_x, and the magnitudes of
    pos_fx, pos_bx and theta_f in the final state of the shortest quantitative {v, pos_x} plan at 10 cm
    (their directions are left free: that plan need not end with them steady)."""
    problem = problem_for(Row(BASE_GOAL, 1, APPROACH1_HEIGHT), True, {}, model)
    result = solve(problem, engine="cpsat", workers=workers, max_horizon=40)
    if result.plan is None:
        raise RuntimeError(f"no reference plan for Table 5's goal values: {result.status} {result.reason}")
    final, model_ = result.plan.states[-1], problem.model
    scenario_goal = select_scenario(load_spec(negotiator_model(model)), "forward").goal
    return {**{x: scenario_goal[x] for x in BASE_GOAL},
            **{x: model_.quantity(x).label(final[model_.index[x]][0]) for x in EXTRA_GOAL}}


def problem_for(row: Row, quantitative: bool, goal_values: dict[str, str], model: str | Path | None = None
                ) -> Problem:
    """The forward start with the row's goal variables only (the scenario's goal values for v, pos_x)."""
    path = negotiator_model(model)
    base = load_problem(path, "forward", overrides={"h_step": row.step_height}, quantitative=quantitative)
    scenario = select_scenario(load_spec(path), "forward")
    goal = {x: goal_values.get(x, scenario.goal.get(x, "*")) for x in row.goal}
    return build_problem(base.model, scenario.model_copy(update={"goal": goal}), quantitative=quantitative)


def run_cell(row: Row, quantitative: bool, heuristic: Heuristic, engine: Engine, goal_values: dict[str, str], *,
             model: str | Path | None = None, workers: int = 2, max_horizon: int = 40,
             astar_timeout: float = 20.0, astar_memory_mb: float = 2048.0) -> Cell:
    if engine not in ("cpsat", "astar"):
        raise ArgumentError(f"{engine!r}: Table 5's engines are cpsat and astar", field="engine")
    problem = problem_for(row, quantitative, goal_values, model)
    began = time.perf_counter()
    if engine == "cpsat":
        result = solve(problem, engine="cpsat", qmd=heuristic, workers=workers, max_horizon=max_horizon)
    else:
        result = solve(problem, engine="astar", heuristic=heuristic, timeout=astar_timeout,
                       max_memory_mb=astar_memory_mb)
    seconds = time.perf_counter() - began
    plan = result.plan
    return Cell(row, quantitative, heuristic, engine, result.status.value, plan.length if plan else None, seconds,
                result.stats.get("expanded"), classify(plan).label if plan else "-",
                validate_plan(problem, plan).valid if plan else None, result.reason)


def run_table5(*, model: str | Path | None = None, engines: Sequence[Engine] = ("cpsat", "astar"),
               rows: Sequence[Row] | None = None, modes: Sequence[bool] = (False, True),
               heuristics: Sequence[Heuristic] = ("max", "total"), workers: int = 2, max_horizon: int = 40,
               astar_timeout: float = 20.0, astar_memory_mb: float = 2048.0,
               on_cell: Callable[[Cell], None] | None = None) -> Table5:
    goal_values = reference_goal(model)
    chosen = list(rows) if rows is not None else table_rows(model)
    cells = []
    for row in chosen:
        for quantitative in modes:
            for heuristic in heuristics:
                for engine in engines:
                    cells.append(run_cell(row, quantitative, heuristic, engine, goal_values, model=model,
                                          workers=workers, max_horizon=max_horizon, astar_timeout=astar_timeout,
                                          astar_memory_mb=astar_memory_mb))
                    if on_cell is not None:
                        on_cell(cells[-1])
    return Table5(chosen, goal_values, cells, {"seconds": astar_timeout, "memory_mb": astar_memory_mb})


def cell_text(cell: Cell | None) -> str:
    """One cell as the tables show it: CP-SAT seconds, or A* expansions and seconds (or where it stopped)."""
    if cell is None:
        return "-"
    if cell.engine == "cpsat":
        done = cell.status == "SOLVED_OPTIMALLY"
        return f"{cell.seconds:.1f} s ({cell.length})" if done else f"{cell.status} {cell.seconds:.0f} s"
    if cell.length is None:
        return f"{cell.status} at {cell.expanded} exp."
    return f"{cell.expanded} exp., {cell.seconds:.1f} s ({cell.length})"


def paper_value(row: Row, quantitative: bool, heuristic: str) -> float | None:
    """The paper's inference count for a cell (None where it ran out of memory)."""
    return PAPER[(row.goal, row.approach)][Cell.key_of(quantitative, heuristic)]


def paper_text(row: Row, quantitative: bool, heuristic: str) -> str:
    if (row.goal, row.approach) not in PAPER:
        return "-"
    value = paper_value(row, quantitative, heuristic)
    return "out of memory" if value is None else f"{value:.2g} (~{value / PROLOG_LIPS:.0f} s)"


def markdown(table: Table5) -> str:
    lines = ["Goal values: " + ", ".join(f"`{k}: {v}`" for k, v in table.goal_values.items()),
             f"A* budget: {table.astar_budget['seconds']:g} s, {table.astar_budget['memory_mb']:g} MiB.", "",
             "| goal variables | step | approach | mode | heuristic | paper (inferences) | CP-SAT (length) | "
             "A* | plan's approach |", "|---|---|---|---|---|---|---|---|---|"]
    for row in table.rows:
        for quantitative in (False, True):
            for heuristic in ("max", "total"):
                cp = table.cell(row, quantitative, heuristic, "cpsat")
                star = table.cell(row, quantitative, heuristic, "astar")
                if cp is None and star is None:
                    continue
                found = next((c.approach for c in (cp, star) if c is not None and c.length is not None), "-")
                mode = "quantitative" if quantitative else "qualitative"
                name = "MaxQMD" if heuristic == "max" else "TotalQMD"
                lines.append(f"| {', '.join(row.goal)} | {row.step_height} | {row.approach} | {mode} | {name} | "
                             f"{paper_text(row, quantitative, heuristic)} | {cell_text(cp)} | {cell_text(star)} | "
                             f"{found} |")
    cp_total = sum(c.seconds for c in table.cells if c.engine == "cpsat")
    lines += ["", f"CP-SAT total: {cp_total:.1f} s over {sum(c.engine == 'cpsat' for c in table.cells)} cells."]
    return "\n".join(lines) + "\n"


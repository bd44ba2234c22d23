"""Refinement timing: build the cvxpy problem, first solve (compiles it), re-solve with a changed parameter.

    python benchmarks/bench_refine.py [--repeats 5] [--json out.json]

For the Negotiator 20 cm plan (forward, CP-SAT, fewest actions) and bathtub ``fill``: the time to build the
refinement (``Refiner``), the first ``solve`` (cvxpy compiles the DPP problem), and the median of
``--repeats`` re-solves after ``update`` with a recompiled model (h_step 20 -> 21 -> 20 cm; tub_height
50 -> 40 -> 50 cm), each for both objectives. Planning time is not counted.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

import cpqplan
from cpqplan.model.problem import load_problem
from cpqplan.refine import Limits, Refiner
from cpqplan.shipped import shipped_model

CASES = {
    "negotiator_step 20 cm": ("negotiator_step", "forward", "h_step", ("20 cm", "21 cm"),
                              {"workers": 2, "min_actions": True, "max_horizon": 40}, {"theta_f": 45.0}),
    "bathtub fill": ("bathtub", "fill", "tub_height", ("50 cm", "40 cm"), {}, {}),
}


def bench(name: str, repeats: int) -> dict:
    model, scenario, parameter, values, options, rates = CASES[name]
    problems = [load_problem(shipped_model(model), scenario, overrides={parameter: v}) for v in values]
    plan = cpqplan.solve(problems[0], engine="cpsat", **options).plan
    started = time.perf_counter()
    refiner = Refiner(plan, problems[0], limits=Limits(rates=rates))
    build = time.perf_counter() - started
    row = {"case": name, "states": len(plan.states), "groups": len(refiner.blocks), "build_s": build}
    for objective in ("margin", "time"):
        started = time.perf_counter()
        result = refiner.solve(objective)
        row[f"{objective}_first_s"] = time.perf_counter() - started
        row[f"{objective}_status"] = result.status
        times = []
        for i in range(repeats):
            refiner.update(problems[(i + 1) % 2].model)
            started = time.perf_counter()
            refiner.solve(objective)
            times.append(time.perf_counter() - started)
        row[f"{objective}_resolve_s"] = statistics.median(times)
    refiner.update(problems[0].model)
    row["dpp"] = refiner.problem.is_dpp()
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--json", type=Path, help="write the rows as JSON")
    args = parser.parse_args()
    rows = [bench(name, args.repeats) for name in CASES]
    table = Table(title=f"refinement (median of {args.repeats} re-solves)")
    for column in ("case", "states", "groups", "build s", "margin: first s", "margin: re-solve s",
                   "time: first s", "time: re-solve s", "DPP"):
        table.add_column(column, justify="left" if column == "case" else "right")
    for r in rows:
        table.add_row(r["case"], str(r["states"]), str(r["groups"]), f"{r['build_s']:.3f}",
                      f"{r['margin_first_s']:.3f}", f"{r['margin_resolve_s']:.3f}",
                      f"{r['time_first_s']:.3f}", f"{r['time_resolve_s']:.3f}", str(r["dpp"]))
    Console(width=140).print(table)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()

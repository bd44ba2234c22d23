"""Time qualitative simulation and A* on every shipped model (in-process, median of repeats).

    python benchmarks/bench_explicit.py [--repeats 5] [--depth 20] [--json out.json]

Prints one row per model and scenario: simulation time, behaviours and states generated per second,
A* time, expansions per second, plan length. The ratio column compares A* with MaxQMD to uniform-cost
search (heuristic zero) run in the same process.
"""

from __future__ import annotations

import argparse
import json

from rich.console import Console
from rich.table import Table
from timing import median_time  # benchmarks/timing.py (the script folder is on sys.path)

import cpqplan


def run(repeats: int, depth: int) -> list[dict]:
    rows = []
    for name, path in cpqplan.shipped_models().items():
        spec = cpqplan.load_spec(path)
        for scenario in spec.scenarios:
            t_load, problem = median_time(lambda p=path, s=scenario: cpqplan.load_problem(p, s), repeats)
            # every simulate/plan call builds its own state space, so no cached successors carry over
            t_sim, simulation = median_time(lambda p=problem: cpqplan.simulate(p, depth), repeats)
            t_plan, result = median_time(lambda p=problem: cpqplan.plan(p, heuristic="max"), repeats)
            t_blind, _ = median_time(lambda p=problem: cpqplan.plan(p, heuristic="zero"), repeats)
            rows.append({
                "model": name, "scenario": scenario, "load_s": t_load,
                "sim_s": t_sim, "behaviours": len(simulation.behaviours),
                "sim_states_per_s": simulation.states_generated / t_sim if t_sim else None,
                "plan_s": t_plan, "status": result.status.value,
                "length": result.plan.length if result.plan else None,
                "expanded": result.stats["expanded"], "generated": result.stats["generated"],
                "expansions_per_s": result.stats["expanded"] / t_plan if t_plan else None,
                "astar_vs_uniform": t_plan / t_blind if t_blind else None,
            })
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--depth", type=int, default=20)
    parser.add_argument("--json", dest="json_out")
    args = parser.parse_args()
    rows = run(args.repeats, args.depth)
    table = Table(title=f"explicit engine, median of {args.repeats} (simulation depth {args.depth})")
    for col in ("model", "scenario", "load ms", "sim ms", "behaviours", "states/s", "A* ms", "status", "length",
                "expanded", "expansions/s", "A*/uniform"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["model"], r["scenario"], f"{1e3 * r['load_s']:.2f}", f"{1e3 * r['sim_s']:.2f}",
                      str(r["behaviours"]),
                      f"{r['sim_states_per_s']:.0f}", f"{1e3 * r['plan_s']:.2f}", r["status"], str(r["length"]),
                      str(r["expanded"]), f"{r['expansions_per_s']:.0f}", f"{r['astar_vs_uniform']:.2f}")
    Console(width=180).print(table)
    if args.json_out:
        with open(args.json_out, "w") as fh:
            json.dump(rows, fh, indent=2)


if __name__ == "__main__":
    main()

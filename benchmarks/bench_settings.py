"""CP-SAT's own presolve and search settings against the engine's, on the same problems in one process.

The engine turns off in-search inprocessing (clause vivification and probing), runs one presolve
round, skips symmetry detection and the LP relaxation, and with two workers runs two complete searches
(``SolverOptions``; docs/cpsat.md, "Solver settings"). This script times ``plan_auto`` each way, the
variants in turn — the Negotiator's Table 2 rows (shortest plan, then fewest actions, as ``cpqplan
experiment table2``) and tanks_N — and prints the medians and their ratios (``lp_speed_up``: the engine's
settings with the LP relaxation on, over the engine's; ``probing_speed_up``: the engine's settings with
presolve probing at CP-SAT's level 2, over the engine's; ``table_speed_up``: the engine's settings with the
transitions as allowed-pairs tables instead of support clauses, over the engine's). With ``--workers 2`` it
also times the engine's settings with CP-SAT's own two-worker portfolio (``pair_speed_up``: that time over
the engine's).

    python benchmarks/bench_settings.py [--repeats 3] [--workers 1] [--quick] [--json out.json]
"""

from __future__ import annotations

import argparse
from dataclasses import replace

from timing import alternating_medians, report  # benchmarks/timing.py (the script folder is on sys.path)

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.experiments.table2 import CONFIGURATIONS
from cpqplan.generators import tanks
from cpqplan.shipped import shipped_model

# CP-SAT's defaults for the six settings the engine changes (probing included, for the record).
CPSAT_DEFAULTS = {"inprocessing": True, "presolve_iterations": 3, "symmetry": 2, "probing": 2, "pair": None,
                  "linearization": 1}


def problems(quick: bool) -> list[tuple[str, cpqplan.Problem, cpsat.Objective, int]]:
    out = []
    for config in CONFIGURATIONS[:2] if quick else CONFIGURATIONS:
        overrides = {"h_step": config.step_height} if config.step_height else {}
        problem = cpqplan.load_problem(shipped_model("negotiator_step"), config.start, overrides=overrides,
                                       quantitative=config.quantitative)
        out.append((f"negotiator {config.name}", problem, cpsat.Objective(actions=True), 40))
    for n in (5,) if quick else (5, 10, 20):
        spec = tanks(n)
        problem = cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])
        out.append((f"tanks_{n}", problem, cpsat.Objective(), 4 * n + 8))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--quick", action="store_true", help="two Negotiator rows and tanks_5 only")
    parser.add_argument("--json", dest="json_out", help="write the rows as JSON here")
    args = parser.parse_args()
    ours = cpsat.SolverOptions(workers=args.workers)
    theirs = replace(ours, **CPSAT_DEFAULTS)
    variants = {"cpsat_defaults": theirs, "engine": ours, "with_lp": replace(ours, linearization=1),
                "with_probing": replace(ours, probing=2),
                "tables": replace(ours, transitions="table")}
    if args.workers == 2:
        variants["cpsat_pair"] = replace(ours, pair=None)
    rows = []
    for label, problem, objective, bound in problems(args.quick):
        timed = alternating_medians({name: lambda p=problem, o=opts, b=bound, j=objective: cpsat.plan_auto(
            p, max_horizon=b, objective=j, options=o) for name, opts in variants.items()}, args.repeats)
        t_engine, r_engine = timed["engine"]
        lengths = {r.plan.length if r.plan else None for _, r in timed.values()}
        row = {"problem": label, "status": r_engine.status.value,
               "length": r_engine.plan.length if r_engine.plan else None, "same_length": len(lengths) == 1}
        row.update({f"{name}_s": round(seconds, 3) for name, (seconds, _) in timed.items()})
        row["speed_up"] = round(timed["cpsat_defaults"][0] / t_engine, 2)
        row["lp_speed_up"] = round(timed["with_lp"][0] / t_engine, 2)
        row["probing_speed_up"] = round(timed["with_probing"][0] / t_engine, 2)
        row["table_speed_up"] = round(timed["tables"][0] / t_engine, 2)
        if "cpsat_pair" in timed:
            row["pair_speed_up"] = round(timed["cpsat_pair"][0] / t_engine, 2)
        rows.append(row)
    report(rows, f"CP-SAT settings: its defaults vs the engine's ({args.workers} workers, "
           f"median of {args.repeats})", args.json_out)


if __name__ == "__main__":
    main()

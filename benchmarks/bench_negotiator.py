"""The Negotiator model's planning times: every configuration of the paper's Table 2, in-process.

For each row: the plan's status, length and approach, the median wall time over ``--repeats`` runs
(CP-SAT with ``--workers``, shortest plan then fewest actions, the same call as
``cpqplan experiment table2``) and the process's peak resident memory afterwards. The design
prototype took 9-45 s per configuration; the target is under 2 s each.

``--floor`` also times what a perfect horizon schedule would cost: the same solve started at the
answer's own horizon (the plan's length, or the horizon bound for no plan), so that the one solve there
is the last and still proves the optimum. What is left is the solver's work at that horizon (the model
loaded beforehand; ``median_s`` includes loading).

    python benchmarks/bench_negotiator.py [--repeats 3] [--workers 1] [--floor] [--json out.json]
"""

from __future__ import annotations

import argparse
import resource

from timing import median_time, report  # benchmarks/timing.py (the script folder is on sys.path)

from cpqplan.engines import cpsat
from cpqplan.engines.explicit.planner import PlanResult
from cpqplan.experiments.table2 import CONFIGURATIONS, problem_of, run_row
from cpqplan.model.problem import Problem


def floor_solve(problem: Problem, start: int, workers: int, max_horizon: int) -> PlanResult:
    """The row's solve (shortest, then fewest actions) with the horizon schedule started at ``start``."""
    return cpsat.plan_auto(problem, max_horizon=max_horizon, start=start,
                           objective=cpsat.Objective(actions=True), options=cpsat.SolverOptions(workers=workers))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--max-horizon", type=int, default=40)
    parser.add_argument("--floor", action="store_true",
                        help="also time the solve started at the answer's own horizon")
    parser.add_argument("--json", dest="json_out", help="write the rows as JSON here")
    args = parser.parse_args()
    rows = []
    for config in CONFIGURATIONS:
        seconds, row = median_time(lambda c=config: run_row(c, workers=args.workers, max_horizon=args.max_horizon),
                                   args.repeats)
        out = {"configuration": config.name, "status": row.status, "length": row.length,
               "approach": row.classification.label, "agrees": row.agrees, "median_s": round(seconds, 3)}
        if args.floor:
            problem = problem_of(config)
            start = row.length or args.max_horizon  # the answer's own horizon: the plan's length, or the bound
            floor, result = median_time(lambda p=problem, s=start: floor_solve(p, s, args.workers, args.max_horizon),
                                        args.repeats)
            out |= {"floor_s": round(floor, 3), "floor_length": result.plan.length if result.plan else None}
        rows.append(out | {"peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)})
    report(rows, f"Negotiator, Table 2 configurations (CP-SAT, {args.workers} workers, "
           f"median of {args.repeats})", args.json_out)


if __name__ == "__main__":
    main()

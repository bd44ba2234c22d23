"""The Negotiator model's planning times: every configuration of the paper's Table 2, in-process.

For each row: the plan's status, length and approach, the median wall time over ``--repeats`` runs
(CP-SAT with ``--workers``, shortest plan then fewest actions, the same call as
``cpqplan experiment table2``) and the process's peak resident memory afterwards. The design
prototype took 9-45 s per configuration; the target is under 2 s each.

    python benchmarks/bench_negotiator.py [--repeats 3] [--workers 1] [--json out.json]
"""

from __future__ import annotations

import argparse
import resource

from timing import median_time, report  # benchmarks/timing.py (the script folder is on sys.path)

from cpqplan.experiments.table2 import CONFIGURATIONS, run_row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--max-horizon", type=int, default=40)
    parser.add_argument("--json", dest="json_out", help="write the rows as JSON here")
    args = parser.parse_args()
    rows = []
    for config in CONFIGURATIONS:
        seconds, row = median_time(lambda c=config: run_row(c, workers=args.workers, max_horizon=args.max_horizon),
                                   args.repeats)
        rows.append({"configuration": config.name, "status": row.status, "length": row.length,
                     "approach": row.classification.label, "agrees": row.agrees, "median_s": round(seconds, 3),
                     "peak_rss_mb": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)})
    report(rows, f"Negotiator, Table 2 configurations (CP-SAT, {args.workers} workers, "
           f"median of {args.repeats})", args.json_out)


if __name__ == "__main__":
    main()

"""Planning time of the statics-aware Negotiator model against the kinematic one, in one process.

For each step height (forward start; "qual" is the qualitative-only row): both models' answers and the
median wall time of ``--repeats`` CP-SAT runs (one worker unless ``--workers``, shortest plan then fewest
actions, as ``cpqplan experiment agreement``), and their ratio. The target is under 2x slower. ``--statics-model
negotiator_face`` times the face-climb sibling instead; a YAML path times a variant (one that ``extends``
a shipped model with a rule left out, say, to see what the rule costs).

    python benchmarks/bench_statics.py [--heights qual,10,20,30,40,50,100] [--repeats 3] [--workers 1]
        [--statics-model negotiator_statics|negotiator_face|VARIANT.yaml] [--json out.json]
"""

from __future__ import annotations

import argparse
import statistics

from timing import median_time, report  # benchmarks/timing.py (the script folder is on sys.path)

import cpqplan
from cpqplan.domains.negotiator import classify
from cpqplan.engines.explicit.planner import PlanResult
from cpqplan.shipped import resolve_model


def run(model: str, height: str, workers: int) -> PlanResult:
    overrides = {} if height == "qual" else {"h_step": f"{height} cm"}
    problem = cpqplan.load_problem(resolve_model(model)[0], "forward", overrides=overrides,
                                   quantitative=height != "qual")
    return cpqplan.solve(problem, workers=workers, min_actions=True, max_horizon=40)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--heights", default="qual,10,20,30,40,50,100")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, default=1, help="CP-SAT workers per plan (default 1)")
    parser.add_argument("--statics-model", default="negotiator_statics",
                        help="a shipped model's name or a model file (default: negotiator_statics)")
    parser.add_argument("--json", dest="json_out", help="write the rows as JSON here")
    args = parser.parse_args()
    rows = []
    for height in [h.strip() for h in args.heights.split(",") if h.strip()]:
        timed = {m: median_time(lambda m=m, h=height: run(m, h, args.workers), args.repeats)
                 for m in ("negotiator_step", args.statics_model)}
        (t_kin, r_kin), (t_sta, r_sta) = timed["negotiator_step"], timed[args.statics_model]
        rows.append({"height": height, "kinematic": classify(r_kin.plan).label, "statics": classify(r_sta.plan).label,
                     "kinematic_s": round(t_kin, 3), "statics_s": round(t_sta, 3),
                     "statics_over_kinematic": round(t_sta / t_kin, 2)})
    ratios = [r["statics_over_kinematic"] for r in rows]
    report(rows, f"{args.statics_model} vs the kinematic model (forward, {args.workers} workers, "
           f"median of {args.repeats}); median ratio {statistics.median(ratios):.2f}", args.json_out)


if __name__ == "__main__":
    main()

"""CP-SAT engine benchmarks: against the explicit A*, scaling in model size and horizon, encodings.

    python benchmarks/bench_cpsat.py [--repeats 3] [--workers 2] [--quick] [--json out.json]

Sections (medians of ``--repeats`` runs, in-process; ratios against a baseline run in the same process):
1. every shipped model and every ASPQSIM example (when ../shared is present): CP-SAT with a growing
   horizon vs explicit A* with MaxQMD, time to the proven shortest plan;
2. tanks_N for N = 3, 5, 10, 20, 40 with ``horizon auto``;
3. tanks_10 at fixed horizons 1..60;
4. transition encodings (table vs clauses);
5. the whole ``cpqplan plan`` process on a small model, imports included.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table
from timing import median_time  # benchmarks/timing.py (the script folder is on sys.path)

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.generators import tanks
from cpqplan.importers.aspqsim import import_aspqsim

REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "aspqsim"
console = Console(width=160)


def problems() -> list[tuple[str, cpqplan.Problem]]:
    out = []
    for name, path in cpqplan.shipped_models().items():
        for scenario in cpqplan.load_spec(path).scenarios:
            out.append((f"{name}/{scenario}", cpqplan.load_problem(path, scenario)))
    if REFERENCE.is_dir():
        folder = Path(tempfile.mkdtemp())
        for db in sorted(REFERENCE.glob("db_*.lp")):
            name = db.stem.removeprefix("db_")
            path = folder / f"{name}.yaml"
            path.write_text(cpqplan.dump_yaml(import_aspqsim(db, REFERENCE / f"goals_{name}.lp")))
            out.append((f"aspqsim {name}", cpqplan.load_problem(path)))
    return out


def tanks_problem(n: int) -> cpqplan.Problem:
    spec = tanks(n)
    return cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])


def section_models(repeats: int, opts: cpsat.SolverOptions) -> list[dict]:
    rows = []
    for label, problem in problems():
        t_cp, r_cp = median_time(lambda p=problem: cpsat.plan_auto(p, options=opts), repeats)
        t_ex, r_ex = median_time(lambda p=problem: cpqplan.plan(p, heuristic="max", timeout=60), repeats)
        rows.append({"model": label, "semantics": problem.semantics, "quantitative": problem.quantitative,
                     "cpsat_s": t_cp, "cpsat_status": r_cp.status.value,
                     "length": r_cp.plan.length if r_cp.plan else None,
                     "astar_s": t_ex, "astar_length": r_ex.plan.length if r_ex.plan else None,
                     "astar_expanded": r_ex.stats["expanded"], "cpsat_over_astar": t_cp / t_ex})
    table = Table(title="1. CP-SAT (horizon auto) vs explicit A* (MaxQMD)", header_style="bold")
    for col in ("model", "sem", "quant", "CP-SAT ms", "status", "length", "A* ms", "A* length", "expanded",
                "CP-SAT / A*"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["model"], r["semantics"], str(r["quantitative"]), f"{1e3 * r['cpsat_s']:.1f}",
                      r["cpsat_status"], str(r["length"]), f"{1e3 * r['astar_s']:.1f}", str(r["astar_length"]),
                      str(r["astar_expanded"]), f"{r['cpsat_over_astar']:.1f}")
    console.print(table)
    return rows


def section_tanks(repeats: int, opts: cpsat.SolverOptions, sizes: list[int]) -> list[dict]:
    rows = []
    for n in sizes:
        problem = tanks_problem(n)
        t_cp, r = median_time(lambda p=problem, n=n: cpsat.plan_auto(p, max_horizon=4 * n + 8, options=opts), repeats)
        row = {"n": n, "quantities": len(problem.model.quantities), "cpsat_s": t_cp, "status": r.status.value,
               "length": r.plan.length if r.plan else None, "horizons": [h["horizon"] for h in r.stats["horizons"]],
               "build_s": r.stats.get("build_seconds")}
        if n <= 10:
            t_ex, r_ex = median_time(lambda p=problem: cpqplan.plan(p, timeout=60), 1)
            row.update(astar_s=t_ex, astar_status=r_ex.status.value, astar_expanded=r_ex.stats["expanded"])
        rows.append(row)
    table = Table(title="2. tanks_N, horizon auto (first horizon = reachability bound)", header_style="bold")
    for col in ("N", "quantities", "CP-SAT s", "status", "length", "horizons", "build s", "A* s", "A* expanded"):
        table.add_column(col)
    for r in rows:
        table.add_row(str(r["n"]), str(r["quantities"]), f"{r['cpsat_s']:.2f}", r["status"], str(r["length"]),
                      str(r["horizons"]), f"{r['build_s']:.2f}", f"{r['astar_s']:.2f}" if "astar_s" in r else "-",
                      str(r.get("astar_expanded", "-")))
    console.print(table)
    return rows


def section_horizons(opts: cpsat.SolverOptions, horizons: list[int]) -> list[dict]:
    problem = tanks_problem(10)
    rows = []
    for h in horizons:
        start = time.perf_counter()
        r = cpsat.plan(problem, h, options=opts)
        rows.append({"horizon": h, "seconds": time.perf_counter() - start, "status": r.status.value,
                     "length": r.plan.length if r.plan else None})
    table = Table(title="3. tanks_10 at fixed horizons", header_style="bold")
    for col in ("H", "s", "status", "length"):
        table.add_column(col)
    for r in rows:
        table.add_row(str(r["horizon"]), f"{r['seconds']:.3f}", r["status"], str(r["length"]))
    console.print(table)
    return rows


def section_encodings(repeats: int, workers: int) -> list[dict]:
    rows = []
    for label, problem in [("tanks_10", tanks_problem(10)), ("tanks_20", tanks_problem(20))] + [
            p for p in problems() if p[0].startswith("aspqsim pole")]:
        times = {}
        for enc in ("table", "clauses"):
            opts = cpsat.SolverOptions(workers=workers, transitions=enc)
            times[enc], _ = median_time(lambda p=problem, o=opts: cpsat.plan_auto(p, options=o), repeats)
        rows.append({"model": label, **times, "clauses_over_table": times["clauses"] / times["table"]})
    table = Table(title="4. transition encodings", header_style="bold")
    for col in ("model", "table s", "clauses s", "clauses / table"):
        table.add_column(col)
    for r in rows:
        table.add_row(r["model"], f"{r['table']:.3f}", f"{r['clauses']:.3f}", f"{r['clauses_over_table']:.2f}")
    console.print(table)
    return rows


def section_process(repeats: int) -> dict:
    exe = Path(sys.executable).parent / "cpqplan"
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([str(exe), "plan", "bathtub", "--workers", "2"], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    result = {"command": "cpqplan plan bathtub --workers 2", "median_s": statistics.median(times)}
    console.print(f"5. whole process `{result['command']}`: median {result['median_s']:.2f} s over {repeats}")
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="smaller tanks sizes and horizons")
    parser.add_argument("--json", dest="json_out")
    args = parser.parse_args()
    opts = cpsat.SolverOptions(workers=args.workers)
    sizes = [3, 5, 10] if args.quick else [3, 5, 10, 20, 40]
    horizons = list(range(1, 31, 3)) if args.quick else list(range(1, 61))
    out = {"workers": args.workers, "repeats": args.repeats,
           "models": section_models(args.repeats, opts),
           "tanks": section_tanks(1 if not args.quick else args.repeats, opts, sizes),
           "horizons": section_horizons(opts, horizons),
           "encodings": section_encodings(args.repeats, args.workers),
           "process": section_process(5)}
    if args.json_out:
        Path(args.json_out).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()

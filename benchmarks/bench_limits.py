"""Limits that hold and stalls that are gone: the time from start to answer.

    python benchmarks/bench_limits.py [--repeats 3] [--cap 10] [--quick] [--out docs/results]

1. deadlines while building the model, in-process (``cpqplan.solve``, the problem already loaded) and as the
   whole ``cpqplan plan`` process: tanks_40 at H = 200 with a 1 s limit, bathtub at H = 4096 with 5 s,
   tanks_1000 (3,001 quantities, the generator's largest) at H = 200 with 10 s. ``over`` is the answer time
   over the limit; the process's leaves out ``startup_s``, the time of ``cpqplan plan bathtub --horizon 0``
   (Python's start and the imports, which come before the CLI's clock starts, and a trivial answer). A last row
   is what the engine cannot bound: CP-SAT's own limit, 2 s, on the tanks_40 H = 200 model already built
   (its presolve checks the limit only between its stages);
2. the stall models of tests/corpus/stalls, every scenario, one CP-SAT worker: the engine's witness branching
   against CP-SAT's default (each open integer tried at its lower bound) and against halving the witnesses
   alone (the first fix tried), those two capped at ``--cap`` seconds (a capped time is a lower bound, and so
   is its ratio). Each variant's answer is recorded;
3. why: the initial-state check (horizon 0) of initial_witnesses_creep/bratko and halving_towards_the_cap/bratko
   with the witness cap (``compile.DEFAULT_CAP``) at 10^3..10^6, per variant: seconds, conflicts, the Booleans
   after the search (CP-SAT's default adds one per conflict: it refutes one value at a time) and integer
   propagations (halving alone creeps through a propagation loop instead).

Medians of ``--repeats`` runs (the variants in turn). Writes docs/results/limits-YYYY-MM-DD.json with the
rows, the machine, the versions and the commit.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from ortools.sat.python import cp_model
from timing import (  # benchmarks/timing.py (the script folder is on sys.path)
    alternating_medians,
    provenance,
    report,
    write_record,
)

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.engines.cpsat import compile as compilation
from cpqplan.engines.cpsat.compile import Compilation
from cpqplan.engines.cpsat.reach import Reachability
from cpqplan.engines.cpsat.solve import SolverOptions, _solver
from cpqplan.generators import tanks
from cpqplan.status import Status

ROOT = Path(__file__).resolve().parents[1]
STALLS = ROOT / "tests" / "corpus" / "stalls"
CLI = Path(sys.executable).parent / "cpqplan"


def generated(n: int) -> tuple[cpqplan.Model, cpqplan.Problem]:
    spec = tanks(n)
    return spec, cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])


def limit_cases(quick: bool) -> list[tuple[str, Any, cpqplan.Problem, int, float]]:
    """(label, the model for the CLI: a shipped name or a spec, the problem, horizon, time limit)."""
    tub = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    cases = [("tanks_40", *generated(40), 200, 1.0), ("bathtub", "bathtub", tub, 4096, 5.0)]
    if not quick:
        cases.append(("tanks_1000", *generated(1000), 200, 10.0))
    return cases


def process_seconds(model: Any, horizon: int, timeout: float, folder: Path) -> tuple[float, int]:
    """Wall time and exit code of ``cpqplan plan MODEL --horizon H --timeout T`` in a fresh process."""
    if not isinstance(model, str):
        path = folder / f"{model.name}.yaml"
        if not path.exists():
            path.write_text(cpqplan.dump_yaml(model))
        model = str(path)
    start = time.perf_counter()
    proc = subprocess.run([str(CLI), "plan", model, "--horizon", str(horizon), "--timeout", str(timeout)],
                          capture_output=True, text=True)
    return time.perf_counter() - start, proc.returncode


def section_limits(repeats: int, quick: bool) -> list[dict[str, Any]]:
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        startup = statistics.median(process_seconds("bathtub", 0, 5.0, Path(tmp))[0] for _ in range(repeats))
        for label, model, problem, horizon, timeout in limit_cases(quick):
            engine, result = alternating_medians(
                {"engine": lambda p=problem, h=horizon, t=timeout: cpqplan.solve(p, horizon=h, timeout=t)},
                repeats)["engine"]
            runs = [process_seconds(model, horizon, timeout, Path(tmp)) for _ in range(repeats)]
            whole = statistics.median(s for s, _ in runs)
            rows.append({"case": f"{label} H={horizon} --timeout {timeout:g}", "status": result.status.value,
                         "engine_s": round(engine, 3), "engine_over": round(engine / timeout, 2),
                         "process_s": round(whole, 3), "startup_s": round(startup, 3),
                         "process_over": round((whole - startup) / timeout, 2),
                         "exit_codes": sorted({code for _, code in runs})})
    return [*rows, {**dict.fromkeys(rows[0], ""), **cpsat_overrun(repeats)}]


def cpsat_overrun(repeats: int, limit: float = 2.0) -> dict[str, Any]:
    """How long CP-SAT's solve call takes, given ``limit`` seconds, on a large model built beforehand."""
    _, problem = generated(40)
    comp = Compilation(problem, 200, reach=Reachability(problem))
    comp.m.minimize(comp.length_expr())

    def solve() -> str:
        solver = _solver(SolverOptions(workers=2), limit)
        return solver.status_name(solver.solve(comp.m))

    seconds, status = alternating_medians({"solve": solve}, repeats)["solve"]
    return {"case": f"tanks_40 H=200 built, CP-SAT solve only, limit {limit:g}", "status": status,
            "engine_s": round(seconds, 3), "engine_over": round(seconds / limit, 2)}


def halve_witnesses_alone(comp: Compilation) -> None:
    """The first fix tried: halve every witness's domain, lower half first, with no magnitudes first."""
    comp.m.add_decision_strategy([w for row in comp.w for w in row], cp_model.CHOOSE_FIRST, cp_model.SELECT_LOWER_HALF)


BRANCHING: dict[str, Callable[[Compilation], None]] = {
    "engine": Compilation._branch_on_witnesses,
    "cp_sat_default": lambda comp: None,
    "halving_alone": halve_witnesses_alone,
}


@contextmanager
def branching(variant: str, cap: int = compilation.DEFAULT_CAP) -> Iterator[None]:
    """Models built inside use the witness branching ``variant`` and the witness cap ``cap``."""
    saved = compilation.DEFAULT_CAP
    Compilation._branch_on_witnesses, compilation.DEFAULT_CAP = BRANCHING[variant], cap
    try:
        yield
    finally:
        Compilation._branch_on_witnesses, compilation.DEFAULT_CAP = BRANCHING["engine"], saved


def stall_solve(problem: cpqplan.Problem, variant: str, cap: float) -> str:
    """One solve of the stall model with the witness branching ``variant``: its answer."""
    with branching(variant):
        result = cpsat.plan(problem, problem.horizon, options=cpsat.SolverOptions(workers=1, timeout=cap))
    if result.plan is not None:
        return f"length {result.plan.length}"
    no_plan = result.status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY)
    return "no plan" if no_plan else result.status.value


def section_stalls(repeats: int, cap: float) -> list[dict[str, Any]]:
    rows = []
    for path in sorted(STALLS.glob("*.yaml")):
        for scenario in cpqplan.load_spec(path).scenarios:
            problem = cpqplan.load_problem(path, scenario)
            timed = alternating_medians({v: lambda v=v, p=problem: stall_solve(p, v, cap) for v in BRANCHING}, repeats)
            engine = timed["engine"][0]
            row: dict[str, Any] = {"model": f"{path.stem}/{scenario}", "answer": timed["engine"][1]}
            for variant, (seconds, answer) in timed.items():
                row[f"{variant}_s"] = round(seconds, 3)
                if variant != "engine":
                    row[f"{variant}_ratio"] = round(seconds / engine, 1)
                    row[f"{variant}_answer"] = answer
            rows.append(row)
    return rows


def initial_check(problem: cpqplan.Problem, variant: str, cap: int) -> dict[str, Any]:
    """One solve of the horizon-0 initial-state model with witness cap ``cap`` and branching ``variant``."""
    with branching(variant, cap):
        probe = Compilation(problem, 0, closest=True)
    solver = _solver(SolverOptions(workers=1), 60)
    start = time.perf_counter()
    status = solver.solve(probe.m)
    response = solver.response_proto
    return {"status": solver.status_name(status), "seconds": round(time.perf_counter() - start, 3),
            "conflicts": response.num_conflicts, "booleans": response.num_booleans,
            "integer_propagations": response.num_integer_propagations}


def section_caps() -> list[dict[str, Any]]:
    rows = []
    for stem in ("initial_witnesses_creep", "halving_towards_the_cap"):
        problem = cpqplan.load_problem(STALLS / f"{stem}.yaml", "bratko")
        for cap in (10**3, 10**4, 10**5, 10**6):
            rows += [{"model": stem, "cap": cap, "variant": variant, **initial_check(problem, variant, cap)}
                     for variant in BRANCHING]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--cap", type=float, default=10.0, help="seconds per solve without the engine's branching")
    parser.add_argument("--quick", action="store_true", help="leave out tanks_1000")
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results")
    args = parser.parse_args()
    record = {**provenance(), "repeats": args.repeats, "cap_s": args.cap,
              "limits": section_limits(args.repeats, args.quick), "stalls": section_stalls(args.repeats, args.cap),
              "caps": section_caps()}
    report(record["limits"], "1. time limits while building (seconds; over = time / limit)")
    report(record["stalls"], f"2. stall models (seconds; ratio = variant / engine; capped at {args.cap:g} s)")
    report(record["caps"], "3. the initial-state check against the witness cap (one worker, at most 60 s)")
    write_record(args.out, "limits", record)


if __name__ == "__main__":
    main()

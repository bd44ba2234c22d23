"""How fast the command line starts: whole-process times against a bare CP-SAT import, and where they go.

    python benchmarks/bench_startup.py [--repeats 7] [--out docs/results]

Medians of ``--repeats`` runs, taken in turn (so that the machine's drift weighs on each alike), of
``python -c pass``, ``python -c "import ortools.sat.python.cp_model"`` (the floor: planning needs CP-SAT),
``cpqplan --help`` and ``cpqplan plan bathtub --quiet``, with the two ratios the CLI is held to: ``plan
bathtub`` over the bare import (target 1.5) and ``--help`` in seconds (target 0.3 s). Then the modules that
``plan bathtub`` spends most import time in (``python -X importtime``, cumulative, top level of cpqplan's own
imports and the libraries). Writes docs/results/startup-YYYY-MM-DD.json with the machine, versions, commit.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

from timing import ROOT, provenance, report, write_record

PYTHON = sys.executable
CLI = str(Path(sys.executable).parent / "cpqplan")
COMMANDS = {
    "python": [PYTHON, "-c", "pass"],
    "import cp_model": [PYTHON, "-c", "import ortools.sat.python.cp_model"],
    "cpqplan --help": [CLI, "--help"],
    "cpqplan plan bathtub": [CLI, "plan", "bathtub", "--quiet"],
}
TARGET_PLAN_RATIO = 1.5
TARGET_HELP_S = 0.3
PLAN_ARGV = "import sys; sys.argv = ['cpqplan', 'plan', 'bathtub', '--quiet']; from cpqplan_cli.app import main; main()"


def timed(argv: list[str]) -> float:
    began = time.perf_counter()
    subprocess.run(argv, capture_output=True, check=False)
    return time.perf_counter() - began


def imports() -> list[dict[str, object]]:
    """The heaviest imports of ``plan bathtub``: each top-level library, and cpqplan's own modules."""
    err = subprocess.run([PYTHON, "-X", "importtime", "-c", PLAN_ARGV], capture_output=True, text=True).stderr
    rows = []
    for line in err.splitlines():
        match = re.match(r"import time:\s+\d+ \|\s+(\d+) \|( *)(\S+)", line)
        if match:
            depth = len(match[2])
            name = match[3]
            if depth <= 2 or name.startswith("cpqplan"):
                rows.append({"module": name, "cumulative_s": round(int(match[1]) / 1e6, 3)})
    best: dict[str, dict[str, object]] = {}
    for r in rows:
        if r["module"] not in best or r["cumulative_s"] > best[r["module"]]["cumulative_s"]:
            best[r["module"]] = r
    return sorted(best.values(), key=lambda r: -r["cumulative_s"])[:15]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "results")
    args = parser.parse_args()
    times: dict[str, list[float]] = {name: [] for name in COMMANDS}
    for _ in range(args.repeats):
        for name, argv in COMMANDS.items():
            times[name].append(timed(argv))
    medians = {name: statistics.median(ts) for name, ts in times.items()}
    rows = [{"command": name, "median_s": round(m, 3), "min_s": round(min(times[name]), 3)}
            for name, m in medians.items()]
    ratios = {"plan_bathtub_over_cp_model": round(medians["cpqplan plan bathtub"] / medians["import cp_model"], 2),
              "target_plan_ratio": TARGET_PLAN_RATIO, "help_s": round(medians["cpqplan --help"], 3),
              "target_help_s": TARGET_HELP_S}
    record = {**provenance(), "repeats": args.repeats, "rows": rows, "ratios": ratios, "imports": imports()}
    report(rows, "whole-process start-up (s)")
    report([ratios], "ratios")
    report(record["imports"], "plan bathtub: heaviest imports (cumulative s)")
    write_record(args.out, "startup", record)


if __name__ == "__main__":
    main()

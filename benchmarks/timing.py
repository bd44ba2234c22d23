"""Shared by the benchmark scripts: the median wall time of repeated runs, and their report."""

from __future__ import annotations

import datetime
import os
import platform
import statistics
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

import cpqplan
from cpqplan.writing import write_json

ROOT = Path(__file__).resolve().parents[1]


def median_time(fn: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median seconds over ``repeats`` calls, and the last call's result."""
    return alternating_medians({"only": fn}, repeats)["only"]


def alternating_medians(fns: dict[str, Callable[[], Any]], repeats: int) -> dict[str, tuple[float, Any]]:
    """Several variants, run in turn (A, B, A, B, ...) so that the machine's drift over the run weighs
    on each alike: per variant its median seconds over ``repeats`` calls and its last call's result."""
    times: dict[str, list[float]] = {name: [] for name in fns}
    values: dict[str, Any] = {}
    for _ in range(repeats):
        for name, fn in fns.items():
            start = time.perf_counter()
            values[name] = fn()
            times[name].append(time.perf_counter() - start)
    return {name: (statistics.median(times[name]), values[name]) for name in fns}


def report(rows: list[dict[str, Any]], title: str, json_out: str | None = None) -> None:
    """Print the rows (dicts with the same keys) as a table and, if asked, write them as JSON."""
    table = Table(title=title, header_style="bold")
    for col in rows[0]:
        table.add_column(col)
    for r in rows:
        table.add_row(*(str(v) for v in r.values()))
    Console(width=200).print(table)
    if json_out:
        write_json(json_out, rows)


def provenance() -> dict[str, Any]:
    """Where the figures come from: the machine, the versions and the commit (with uncommitted changes or not)."""
    def git(*args: str) -> str:
        return subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True).stdout.strip()

    import ortools

    return {"date": datetime.date.today().isoformat(),
            "machine": {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
                        "cpus": os.cpu_count(), "load_average": [round(x, 2) for x in os.getloadavg()]},
            "versions": {"python": platform.python_version(), "ortools": ortools.__version__,
                         "cpqplan": cpqplan.__version__},
            "commit": git("rev-parse", "HEAD"), "uncommitted_changes": bool(git("status", "--porcelain"))}


def write_record(folder: Path, name: str, record: dict[str, Any]) -> Path:
    """Write ``record`` as ``folder``/NAME-DATE.json (a dated record of docs/results) and say where."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}-{record['date']}.json"
    write_json(path, record)
    print(f"wrote {path}")
    return path

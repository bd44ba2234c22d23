"""Sweep a model over horizons and parameter values, one row per configuration and horizon.

One solve per job (CP-SAT with an explicit worker count) through a `cpqplan.jobs` executor (local processes
by default, or Dask), reported through a progress bar; the rows come back in a fixed order whatever order
the jobs finish in.
"""

from __future__ import annotations

import csv
import itertools
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

from ..errors import ArgumentError
from ..jobs import make_executor
from ..writing import atomic, save_figure


@dataclass
class SweepRow:
    config: dict[str, str]
    horizon: int
    engine: str
    status: str
    length: int | None
    seconds: float
    objective: dict[str, int] = field(default_factory=dict)
    branches: int | None = None
    conflicts: int | None = None
    expanded: int | None = None
    error: str = ""

    def flat(self) -> dict[str, Any]:
        out = {f"set:{k}": v for k, v in self.config.items()}
        row = asdict(self)
        row.pop("config")
        objective = row.pop("objective")
        out.update(row)
        out.update({f"objective:{k}": v for k, v in objective.items()})
        return out


def parse_horizons(text: str) -> list[int]:
    """``1:40`` (inclusive), ``0:60:5`` (with a step), or ``4,8,16``."""
    text = text.strip()
    try:
        if ":" in text:
            parts = [int(p) for p in text.split(":")]
            if len(parts) not in (2, 3) or (len(parts) == 3 and parts[2] <= 0):
                raise ValueError
            start, stop = parts[0], parts[1]
            step = parts[2] if len(parts) == 3 else 1
            values = list(range(start, stop + 1, step))
        else:
            values = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise ArgumentError(f"{text!r} is not START:STOP[:STEP] or a comma-separated list of horizons",
                            field="horizons") from None
    if not values or min(values) < 0:
        raise ArgumentError(f"{text!r} gives no non-negative horizons", field="horizons")
    return values


def _job(_context: Any, task: tuple) -> SweepRow:
    """One solve (a `cpqplan.jobs` job): (model, scenario, config, horizon, engine, workers, timeout,
    semantics, quantitative)."""
    from ..model.problem import load_problem
    from ..solve import solve

    model, scenario, config, horizon, engine, workers, timeout, semantics, quantitative = task
    start = time.perf_counter()
    try:
        problem = load_problem(model, scenario, overrides=config, semantics=semantics, quantitative=quantitative)
        result = solve(problem, engine=engine, horizon=horizon, workers=workers, timeout=timeout)
    except Exception as exc:
        return SweepRow(config, horizon, engine, "ERROR", None, time.perf_counter() - start, error=str(exc))
    stats = result.stats
    return SweepRow(config, horizon, engine, result.status.value, result.plan.length if result.plan else None,
                    round(time.perf_counter() - start, 6), dict(stats.get("objective", {})), stats.get("branches"),
                    stats.get("conflicts"), stats.get("expanded"))


def sweep(model: str | Path, horizons: Sequence[int], *, sets: Mapping[str, Sequence[str]] | None = None,
          scenario: str | None = None, engine: str = "cpsat", jobs: int | None = None, workers: int = 1,
          timeout: float | None = None, semantics: str | None = None, quantitative: bool | None = None,
          progress: bool = True, executor: str = "processes", scheduler: str | None = None) -> list[SweepRow]:
    """Solve every (parameter configuration, horizon) pair through a `cpqplan.jobs` executor (``jobs`` local
    processes, default all cores, or Dask at ``scheduler``); rows ordered by configuration, then horizon."""
    sets = sets or {}
    for name, values in sets.items():
        if isinstance(values, str) or not isinstance(values, Sequence) or not values:
            raise ArgumentError(f"the values of {name} must be a non-empty list (e.g. [\"20 cm\", \"30 cm\"]), "
                                f"not {values!r}", field="sets")
    names = list(sets)
    configs = [dict(zip(names, values, strict=True)) for values in itertools.product(*(sets[n] for n in names))]
    tasks = [(str(model), scenario, c, h, engine, workers, timeout, semantics, quantitative)
             for c in configs for h in horizons]
    rows: list[SweepRow | None] = [None] * len(tasks)
    jobs = max(1, min(jobs or os.cpu_count() or 1, len(tasks)))
    columns = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, disable=not progress, transient=True) as bar, \
            make_executor(executor, workers=jobs, scheduler=scheduler) as ex:
        done = bar.add_task("sweep", total=len(tasks))
        for i, row in ex.as_completed(_job, tasks):
            rows[i] = row
            bar.advance(done)
    return [r for r in rows if r is not None]


def write_csv(rows: Sequence[SweepRow], path: str | Path) -> None:
    flat = [r.flat() for r in rows]
    fields: list[str] = []
    for row in flat:
        fields += [k for k in row if k not in fields]
    with atomic(path) as tmp, tmp.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=fields)
        writer.writeheader()
        writer.writerows(flat)


def plot(rows: Sequence[SweepRow], path: str | Path, title: str = "") -> None:
    """Solve time against horizon, one line per configuration, markers by status."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 4.5))
    markers = {"SOLVED_OPTIMALLY": "o", "SOLVED_SATISFICING": "s", "UNSOLVABLE_INCOMPLETELY": "x",
               "UNSOLVABLE_PROVEN": "X", "TIMEOUT": "^"}
    groups: dict[str, list[SweepRow]] = {}
    for r in rows:
        groups.setdefault(", ".join(f"{k}={v}" for k, v in r.config.items()) or "default", []).append(r)
    for label, group in groups.items():
        group = sorted(group, key=lambda r: r.horizon)
        line, = ax.plot([r.horizon for r in group], [r.seconds for r in group], "-", alpha=0.5, label=label)
        for status, marker in markers.items():
            pts = [r for r in group if r.status == status]
            if pts:
                ax.scatter([r.horizon for r in pts], [r.seconds for r in pts], marker=marker, color=line.get_color())
    for status, marker in markers.items():
        if any(r.status == status for r in rows):
            ax.scatter([], [], marker=marker, color="gray", label=status.lower().replace("_", " "))
    ax.set_xlabel("horizon (transitions)")
    ax.set_ylabel("wall time (s)")
    ax.set_title(title or "sweep")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)

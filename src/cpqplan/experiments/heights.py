"""The Negotiator's answer against the step height: the outcome must change only at the thresholds
docs/models/negotiator.md derives from the dimensions (``domains.negotiator.Thresholds``).

Each height is planned from the forward start with the same model file (only ``h_step`` and,
for other robots, the flipper and base lengths change), shortest and cheapest plan first, and the
plan is read back by ``classify``.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from ..domains.negotiator import Thresholds, classify
from ..jobs import make_executor
from ..model.problem import load_problem
from ..shipped import negotiator_model
from ..solve import solve
from ..validate import validate_plan
from ..writing import save_figure
from .grid import even_grid


@dataclass(frozen=True)
class Geometry:
    """A robot: flipper and base lengths and the tolerated drop, in cm (the model's defaults if None)."""

    f_length: float = 30.0
    b_length: float = 60.0
    drop: float = 5.0

    @property
    def thresholds(self) -> Thresholds:
        return Thresholds.of(self.f_length, self.b_length, self.drop)

    def overrides(self, height: float) -> dict[str, str]:
        return {"h_step": f"{height:g} cm", "f_length": f"{self.f_length:g} cm", "b_length": f"{self.b_length:g} cm",
                "drop": f"{self.drop:g} cm"}


@dataclass
class HeightRow:
    height: float
    status: str
    length: int | None
    approach: int | None
    fall_prevention: bool
    expected_approach: int | None
    expected_fall_prevention: bool
    valid: bool | None
    seconds: float

    @property
    def agrees(self) -> bool:
        return (self.approach, self.fall_prevention) == (self.expected_approach, self.expected_fall_prevention)

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "agrees": self.agrees}


def grid(start: float, stop: float, step: float, geometry: Geometry, *, either_side: float = 1.0) -> list[float]:
    """Heights start..stop every step, plus ``either_side`` below and above each derived threshold."""
    heights = set(even_grid(start, stop, step))
    t = geometry.thresholds
    for at in (t.fall_prevention_above, t.approach1_up_to, t.approach2_up_to):
        heights |= {at - either_side, at + either_side}
    return sorted(h for h in heights if h > 0)


def plan_height(height: float, geometry: Geometry, *, model: str | Path | None = None, workers: int = 1,
                max_horizon: int = 40) -> HeightRow:
    path = negotiator_model(model)
    problem = load_problem(path, "forward", overrides=geometry.overrides(height))
    began = time.perf_counter()
    result = solve(problem, engine="cpsat", workers=workers, max_horizon=max_horizon)
    seconds = time.perf_counter() - began
    got = classify(result.plan)
    want_approach, want_fp = geometry.thresholds.expected(height)
    return HeightRow(height, result.status.value, result.plan.length if result.plan else None, got.approach,
                     got.fall_prevention, want_approach, want_fp,
                     validate_plan(problem, result.plan).valid if result.plan else None, seconds)


def _job(context: dict[str, Any], height: float) -> HeightRow:
    """One height (a `cpqplan.jobs` job)."""
    return plan_height(height, context["geometry"], model=context["model"], workers=context["workers"],
                       max_horizon=context["max_horizon"])


def sweep(heights: Iterable[float], geometry: Geometry = Geometry(), *, model: str | Path | None = None,
          workers: int = 1, max_horizon: int = 40, on_row: Callable[[HeightRow], None] | None = None,
          executor: str = "serial", jobs: int = 1, scheduler: str | None = None) -> list[HeightRow]:
    """Plan every height (``workers`` CP-SAT workers each) through a `cpqplan.jobs` executor: ``serial``
    (the default, in this process), ``processes`` (``jobs`` local processes) or ``dask`` (at ``scheduler``);
    rows in height order."""
    heights = list(heights)
    context = {"geometry": geometry, "model": model, "workers": workers, "max_horizon": max_horizon}
    rows: list[HeightRow | None] = [None] * len(heights)
    with make_executor(executor, workers=jobs, scheduler=scheduler, context=context) as ex:
        for i, row in ex.as_completed(_job, heights):
            rows[i] = row
            if on_row is not None:
                on_row(row)
    return [r for r in rows if r is not None]


def changes(rows: Sequence[HeightRow]) -> list[tuple[float, float]]:
    """Consecutive heights (in sweep order) between which the outcome changes."""
    return [(a.height, b.height) for a, b in itertools.pairwise(rows)
            if (a.approach, a.fall_prevention) != (b.approach, b.fall_prevention)]


def csv_text(rows: Sequence[HeightRow]) -> str:
    header = list(rows[0].as_dict()) if rows else []
    lines = [",".join(header)]
    lines += [",".join("" if v is None else str(v) for v in r.as_dict().values()) for r in rows]
    return "\n".join(lines) + "\n"


def plot(rows: Sequence[HeightRow], geometry: Geometry, path: Path) -> None:
    """The approach against the step height, with the derived thresholds as vertical lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    level = {(None, False): 0, (1, False): 1, (1, True): 2, (2, False): 3, (2, True): 3}
    names = ["no plan", "Approach 1", "Approach 1 + fall prevention", "Approach 2"]
    fig, ax = plt.subplots(figsize=(8, 3.2))
    xs = [r.height for r in rows]
    ax.step(xs, [level[(r.approach, r.fall_prevention)] for r in rows], where="mid", color="tab:blue")
    ax.scatter(xs, [level[(r.approach, r.fall_prevention)] for r in rows],
               c=["tab:green" if r.agrees else "tab:red" for r in rows], zorder=3, s=18)
    t = geometry.thresholds
    for at, label in ((t.fall_prevention_above, "drop"), (t.approach1_up_to, "min(F, L/2)"),
                      (t.approach2_up_to, "F + L/2")):
        ax.axvline(at, color="grey", linestyle="--", linewidth=0.8)
        ax.text(at, 3.3, label, rotation=0, fontsize=8, ha="center", color="grey")
    ax.set_yticks(range(4), names)
    ax.set_ylim(-0.4, 3.6)
    ax.set_xlabel("step height (cm)")
    ax.set_title(f"Negotiator: F = {geometry.f_length:g} cm, L = {geometry.b_length:g} cm "
                 "(green: as the thresholds say)")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)

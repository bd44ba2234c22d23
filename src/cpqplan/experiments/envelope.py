"""Where the simulated robot really climbs: per approach and robot, the step heights a climb succeeds at,
directly from the refined policy or within the learner's trial budget (docs/experiments/envelope.md).

A plan of a given approach comes from the planner with the model's path-constrained scenarios
(``forward_approach1``: never turning, so the front goes first; ``forward_approach2``: the base end over the
top before the axle reaches the edge); nothing is written by hand. Robots are variants of the default one:
another flipper length (a model override, so the planner sees it too) or the centre of mass moved along the
base (the kinematic model cannot see it, so those robots share the default geometry's plans; the
statics-aware model sees it, so there each robot is planned with its own COM).

One job plans one (plan group, approach, height) and executes the plan on every robot of that group; jobs
go through `cpqplan.jobs`. With ``probe``, a height the planner cannot plan an approach at is still executed: the
approach's plan from the highest height below it that has one, on this step (``probe_job``), so "no plan" becomes
a simulated outcome rather than a gap. The executor's skills and the budget are frozen before a run: the output records
the source commit and the budget.
"""

from __future__ import annotations

import csv
import functools
import io
import itertools
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

from ..arguments import positive, whole
from ..climb import plan_climb
from ..domains.face_climb import fold_window
from ..domains.negotiator import classify
from ..domains.statics import StaticsThresholds, com_shifted, statics_overrides
from ..errors import ArgumentError
from ..jobs import make_executor
from ..model.loader import load_model
from ..model.problem import load_problem
from ..robot import RobotParams
from ..shipped import negotiator_model
from ..writing import save_figure, write_text
from .grid import even_grid
from .learning import commit

APPROACHES = (1, 2)
SCENARIO = {1: "forward_approach1", 2: "forward_approach2"}
BUDGET = 30  # learner trials per cell after the refined policy fails (frozen for a run: recorded in the output)


@dataclass(frozen=True)
class Robot:
    """A robot variant: a flipper length (cm; None: the model's) and a COM shift along the base (m, + ahead)."""

    name: str
    f_length: float | None = None
    com_shift: float = 0.0

    @property
    def geometry(self) -> str:
        return "default" if self.f_length is None else f"F{self.f_length:g}"

    def overrides(self) -> dict[str, str]:
        """The model parameters this robot changes (the step height is the cell's)."""
        return {} if self.f_length is None else {"f_length": f"{self.f_length:g} cm"}

    def params(self, model: Any) -> RobotParams:
        base = RobotParams.from_model(model)
        return com_shifted(base, self.com_shift) if self.com_shift else base

    def plan_overrides(self, model: str | Path, height: float) -> dict[str, str]:
        """The parameters a plan for this robot sets in ``model``: the flipper length; where the model
        declares the COM (the statics-aware one) the COM's lead and height from this robot's mass layout; and
        where it declares the face climb's window, the window for this robot and a step of ``height`` cm."""
        overrides = self.overrides()
        if not com_aware(model):
            return overrides
        params = self.params(load_model(model, {**overrides, "h_step": f"{height:g} cm"}))
        overrides.update(statics_overrides(params))
        if declares(model, "fold_from"):  # the face-climb model, which extends the statics-aware one
            overrides.update(fold_window(params).overrides())
        return overrides

    def plan_group(self, model: str | Path) -> str:
        """Robots of one group share a plan: one geometry, unless the model sees the COM too."""
        return self.name if com_aware(model) else self.geometry


@functools.cache
def declares(model: str | Path, parameter: str) -> bool:
    return parameter in load_model(model).parameters


def com_aware(model: str | Path) -> bool:
    """Does ``model`` declare the COM's position (com_lead), so each robot's COM changes its plans?"""
    return declares(model, "com_lead")


ROBOTS = (Robot("default"), Robot("flipper 45 cm", f_length=45.0), Robot("COM +5 cm", com_shift=0.05),
          Robot("COM -5 cm", com_shift=-0.05))


@dataclass
class Cell:
    robot: str
    approach: int
    height: float
    plan: str  # "plan" (of the asked approach), "no plan", "other approach" (the path constraint let one through),
    # or "probe" (no plan here: the plan of ``probe_from`` cm executed on this step)
    transitions: int | None
    direct: bool | None  # the refined policy climbed at once (None: nothing executed)
    learnt: bool | None  # the learner found a climbing policy within the budget (None: not needed / not run)
    trials: int | None  # trials to the first success, the refined policy's being trial 1
    reason: str  # the last failure reason ("" on success)
    statics: bool  # the statics thresholds say this approach climbs this height for this robot
    kinematic: bool  # the kinematic thresholds say so
    plan_seconds: float
    wall_seconds: float
    probe_from: float | None = None  # the height whose plan a probe executed (cm)

    @property
    def climbed(self) -> bool:
        return bool(self.direct or self.learnt)

    @property
    def executed(self) -> bool:
        """Was this approach executed here (its own plan, or a probe)?"""
        return self.plan in ("plan", "probe")


def _job(context: dict[str, Any], key: tuple[str, int, float]) -> list[Cell]:
    """Plan one (plan group, approach, height) and try it on each robot of that group."""
    group, approach, height = key
    model = context["model"]
    robots = [r for r in context["robots"] if r.plan_group(model) == group]
    report = plan_climb(f"{height:g}", start=SCENARIO[approach], model=model, max_horizon=context["max_horizon"],
                        overrides=robots[0].plan_overrides(model, height))
    found = classify(report.plan).approach
    kind = "no plan" if report.plan is None else ("plan" if found == approach else "other approach")
    return _try(context, robots, approach, height, kind, report)


def source_job(context: dict[str, Any], key: tuple[str, int, float, float]) -> float | None:
    """The highest height ``below - k step`` (k = 1, 2, ...; positive) at which the planner plans ``approach``
    for the plan group: where a probe's plan comes from when the run has none below (None: no height has one)."""
    group, approach, below, step = key
    model = context["model"]
    robot = next(r for r in context["robots"] if r.plan_group(model) == group)
    height = round(below - step, 6)
    while height > 0:
        report = plan_climb(f"{height:g}", start=SCENARIO[approach], model=model, refine_plan=False,
                            max_horizon=context["max_horizon"], overrides=robot.plan_overrides(model, height))
        if classify(report.plan).approach == approach:
            return height
        height = round(height - step, 6)
    return None


def probe_job(context: dict[str, Any], key: tuple[str, int, float, tuple[float, ...]]) -> list[Cell]:
    """Execute the approach's plan of ``source`` cm on steps of each of ``heights`` cm, where the planner has
    none (planned once for them all): the plan's qualitative states are read against each step's landmarks (the
    goal included), its refined numbers are the learner's starting point, and the learner gets the run's
    budget as for any cell."""
    group, approach, source, heights = key
    model = context["model"]
    robots = [r for r in context["robots"] if r.plan_group(model) == group]
    report = plan_climb(f"{source:g}", start=SCENARIO[approach], model=model, max_horizon=context["max_horizon"],
                        overrides=robots[0].plan_overrides(model, source))
    if classify(report.plan).approach != approach:
        raise RuntimeError(f"{group}, Approach {approach}: the plan of {source:g} cm is gone")
    cells = []
    for height in heights:
        overrides = {**robots[0].plan_overrides(model, height), "h_step": f"{height:g} cm"}
        problem = load_problem(model, SCENARIO[approach], overrides=overrides)
        plan = replace(report.plan, model=problem.model, overrides=dict(problem.overrides), bounds=None,
                       witnesses=None)
        cells += _try(context, robots, approach, height, "probe", replace(report, problem=problem, plan=plan),
                      probe_from=source)
    return cells


def _try(context: dict[str, Any], robots: Sequence[Robot], approach: int, height: float, kind: str, report: Any,
         probe_from: float | None = None) -> list[Cell]:
    """The cells of one plan (``report``, a `ClimbReport`) tried on each robot: the refined policy, then the
    learner within the budget."""
    from ..robot.learning import learn

    problem, plan = report.problem, report.plan
    seconds = report.plan_seconds
    cells = []
    for robot in robots:
        params = robot.params(problem.model)
        statics = thresholds(params, problem.model)
        direct = learnt = trials = None
        reason = "no plan" if plan is None else ""
        t0 = time.perf_counter()
        if kind in ("plan", "probe"):  # the learner's trial 1 is the refined policy itself (start="policy")
            result = learn(plan, problem, refinement=report.refinement, values=report.refined_values, robot=params,
                           budget=context["budget"], chains=4, seed=0, max_time=context["max_time"])
            direct = result.trials == 1
            learnt = result.success if not direct else None
            trials = result.trials
            reason = "" if result.success else max(result.records, key=lambda t: t.reward).reason
        cells.append(Cell(robot.name, approach, height, kind, plan.length if plan else None, direct, learnt, trials,
                          reason, statics.possible(approach, height), height <= _kinematic_limit(statics, approach),
                          round(seconds, 2), round(seconds + time.perf_counter() - t0, 2), probe_from))
    return cells


def _kinematic_limit(t: StaticsThresholds, approach: int) -> float:
    return t.kinematic.approach1_up_to if approach == 1 else t.kinematic.approach2_up_to


def thresholds(params: RobotParams, model: Any) -> StaticsThresholds:
    """The statics and kinematic thresholds (cm) of the robot ``params`` on a compiled Negotiator ``model``."""
    return StaticsThresholds.of(params, float(model.parameters["drop"].to("cm").magnitude))


def limits(robot: Robot, approach: int, model: str | Path | None = None) -> tuple[float, float]:
    """The highest step ``approach`` can climb for ``robot`` (cm): by statics (and kinematics), and by
    kinematics alone."""
    compiled = load_model(negotiator_model(model), robot.overrides())
    t = thresholds(robot.params(compiled), compiled)
    return (t.approach1_up_to if approach == 1 else t.approach2_up_to), _kinematic_limit(t, approach)


def coarse_grid(start: float = 5.0, stop: float = 100.0, step: float = 5.0) -> list[float]:
    return even_grid(start, stop, step)


def boundaries(cells: Sequence[Cell]) -> dict[tuple[str, int], list[tuple[float, float]]]:
    """Per (robot, approach): consecutive grid heights between which 'climbed' changes."""
    out: dict[tuple[str, int], list[tuple[float, float]]] = {}
    groups: dict[tuple[str, int], list[Cell]] = {}
    for c in cells:
        groups.setdefault((c.robot, c.approach), []).append(c)
    for key, group in groups.items():
        group = sorted(group, key=lambda c: c.height)
        out[key] = [(a.height, b.height) for a, b in itertools.pairwise(group) if a.climbed != b.climbed]
    return out


def refinement_heights(cells: Sequence[Cell], robots: Sequence[Robot], fine: float = 1.0,
                       model: str | Path | None = None) -> dict[tuple[str, int], list[float]]:
    """Per (plan group, approach): the heights ``fine`` apart strictly between each boundary pair not yet run."""
    geometry = {r.name: r.plan_group(negotiator_model(model)) for r in robots}
    done = {(geometry[c.robot], c.approach, c.height) for c in cells}
    out: dict[tuple[str, int], set[float]] = {}
    for (robot, approach), pairs in boundaries(cells).items():
        for lo, hi in pairs:
            steps = round((hi - lo) / fine)
            for k in range(1, steps):
                h = round(lo + k * fine, 6)
                if (geometry[robot], approach, h) not in done:
                    out.setdefault((geometry[robot], approach), set()).add(h)
    return {k: sorted(v) for k, v in out.items()}


def run(heights: Sequence[float], *, robots: Sequence[Robot] = ROBOTS, approaches: Sequence[int] = APPROACHES,
        budget: int = BUDGET, refine_boundaries: bool = True, fine: float = 1.0, model: str | Path | None = None,
        max_horizon: int = 40, max_time: float = 120.0, probe: bool = False, probe_step: float = 5.0,
        executor: str = "processes", workers: int = 2, scheduler: str | None = None,
        on_cell: Callable[[Cell], None] | None = None) -> list[Cell]:
    """The envelope over ``heights`` (then, with ``refine_boundaries``, ``fine`` cm steps between each pair of
    grid heights where the outcome changes); with ``probe``, every cell without a plan of its approach is then
    probed (``probe_job``) with the plan of the highest height below it that has one, looked for ``probe_step``
    cm apart when the run holds none. Cells sorted by robot, approach and height. What it cannot take (no
    heights, a height that is not a positive number, a budget below 1, a ``fine`` or ``probe_step`` that is not
    positive, a time limit that is not positive) is an ArgumentError before anything runs."""
    if not heights:
        raise ArgumentError("no heights given", field="heights")
    for h in heights:
        positive("heights", h)
    whole("budget", budget)
    positive("max_time", max_time)
    if refine_boundaries:
        positive("fine", fine)
    if probe:
        positive("probe_step", probe_step)
    path = negotiator_model(model)
    context = {"robots": list(robots), "model": path, "max_horizon": max_horizon, "max_time": max_time,
               "budget": budget}
    groups = list(dict.fromkeys(r.plan_group(path) for r in robots))
    cells: list[Cell] = []
    with make_executor(executor, workers=workers, scheduler=scheduler, context=context) as ex:
        def sweep(job: Callable[..., list[Cell]], keys: list[tuple[Any, ...]]) -> None:
            for _, group in ex.as_completed(job, keys):
                cells.extend(group)
                if on_cell is not None:
                    for c in group:
                        on_cell(c)

        sweep(_job, [(g, a, h) for g in groups for a in approaches for h in heights])
        if refine_boundaries:
            extra = refinement_heights(cells, robots, fine, path)
            sweep(_job, [(g, a, h) for (g, a), hs in extra.items() for h in hs])
        if probe:
            keys = probe_keys(cells, robots, path, probe_step, lambda ks: ex.map(source_job, ks))
            probed = {(r.name, a, h) for g, a, h, _ in keys for r in robots if r.plan_group(path) == g}
            cells[:] = [c for c in cells if (c.robot, c.approach, c.height) not in probed]
            batches: dict[tuple[str, int, float], list[float]] = {}
            for g, a, h, source in keys:  # one job per source plan, planned once for all its heights
                batches.setdefault((g, a, source), []).append(h)
            sweep(probe_job, [(g, a, source, tuple(hs)) for (g, a, source), hs in batches.items()])
    order = {r.name: i for i, r in enumerate(robots)}
    return sorted(cells, key=lambda c: (order[c.robot], c.approach, c.height))


def probe_keys(cells: Sequence[Cell], robots: Sequence[Robot], model: str | Path, step: float,
               find: Callable[[list[tuple[str, int, float, float]]], list[float | None]]
               ) -> list[tuple[str, int, float, float]]:
    """(plan group, approach, height, source height) for every cell not executed: the source is the highest
    height below it that has a plan of that approach, in ``cells`` or, where they hold none, the one ``find``
    returns for ``source_job``'s keys (descending from the lowest such height). A cell with no source stays."""
    group = {r.name: r.plan_group(model) for r in robots}
    planned: dict[tuple[str, int], set[float]] = {}
    missing: dict[tuple[str, int], set[float]] = {}
    for c in cells:
        into = planned if c.plan == "plan" else missing if not c.executed else None
        if into is not None:
            into.setdefault((group[c.robot], c.approach), set()).add(c.height)
    lowest = {k: min(hs) for k, hs in missing.items() if not any(p < min(hs) for p in planned.get(k, ()))}
    searches = [(g, a, h, step) for (g, a), h in lowest.items()]
    for (g, a, _, _), found in zip(searches, find(searches), strict=True):
        if found is not None:
            planned.setdefault((g, a), set()).add(found)
    keys = []
    for (g, a), hs in missing.items():
        for h in sorted(hs):
            below = [p for p in planned.get((g, a), ()) if p < h]
            if below:
                keys.append((g, a, h, max(below)))
    return keys


def csv_text(cells: Sequence[Cell]) -> str:
    """One row per cell (reasons hold commas: the csv module quotes them)."""
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=[*Cell.__dataclass_fields__, "climbed"], lineterminator="\n")
    writer.writeheader()
    for c in cells:
        writer.writerow({k: "" if v is None else v for k, v in {**asdict(c), "climbed": c.climbed}.items()})
    return out.getvalue()


def plot(cells: Sequence[Cell], path: Path) -> None:
    """Height on the x axis, one band per (robot, approach): climbed (green), not climbed (red), no plan
    (grey), a probe as a diamond; the statics limit as a black tick."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    bands = list(dict.fromkeys((c.robot, c.approach) for c in cells))
    fig, ax = plt.subplots(figsize=(9, 0.45 * len(bands) + 1.4))
    for y, (robot, approach) in enumerate(bands):
        group = sorted((c for c in cells if (c.robot, c.approach) == (robot, approach)), key=lambda c: c.height)
        for c in group:
            colour = "tab:green" if c.climbed else ("tab:red" if c.executed else "0.75")
            marker = "D" if c.plan == "probe" else "s" if c.direct else "o"
            ax.scatter([c.height], [y], color=colour, s=30, marker=marker, zorder=3)
        limit = max((c.height for c in group if c.statics), default=None)
        if limit is not None:
            ax.plot([limit, limit], [y - 0.35, y + 0.35], color="black", linewidth=1.2)
    ax.set_yticks(range(len(bands)), [f"{r}: Approach {a}" for r, a in bands], fontsize=8)
    ax.set_xlabel("step height (cm)")
    ax.set_title("Simulated envelope: green climbed (square: at once, circle: learnt, diamond: probe),\n"
                 "red failed, grey no plan; black: statics limit", fontsize=9)
    ax.grid(axis="x", color="0.9")
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def write(out: Path, cells: Sequence[Cell], config: dict[str, Any], source_commit: str | None = None) -> None:
    """envelope.csv, envelope.json and envelope.png into ``out``; ``source_commit``: the commit the skills
    and budget were frozen at (default: the current one)."""
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "envelope.csv", csv_text(cells))
    write_text(out / "envelope.json", json.dumps({
        "format": "cpqplan.envelope", "commit": source_commit or commit(), **config,
        "boundaries": {f"{r}|{a}": pairs for (r, a), pairs in boundaries(cells).items()},
        "cells": [{**asdict(c), "climbed": c.climbed} for c in cells]}, indent=1) + "\n")
    plot(cells, out / "envelope.png")

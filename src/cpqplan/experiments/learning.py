"""How much the plan helps the learner: trials to the first success with the plan's ranges against the same
sampler over the full physical ranges without a plan (docs/experiments/learning.md).

For each step height (and the Approach 2 plan at the lowest height where the model gives it) the climb is
planned and refined once; then for each seed ``s`` the robot is perturbed by ``sample_perturbation(s)`` and
both arms run `cpqplan.learn.learn` with seed ``s`` and the same budget:

- ``plan``: the refined policy's parameters within the ranges the plan allows, starting at the refined point;
- ``none``: as many timed segments as the plan has actions, each control and duration over its full physical
  range, from a uniform random start (`segment_space`).

One job per (height, arm, seed) goes through a `cpqplan.jobs` executor; finished jobs are appended to
``runs.jsonl`` so an interrupted experiment resumes where it stopped.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import statistics
import subprocess
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from ..climb import ClimbReport, plan_climb
from ..domains.negotiator import Thresholds, classify
from ..errors import ArgumentError, DataFileError
from ..jobs import make_executor
from ..jsonfile import MAX_JSON_BYTES, read_text
from ..robot import RobotParams
from ..robot.learning import learn
from ..robot.perturb import sample_perturbation
from ..writing import save_figure, write_text

ARMS = ("plan", "none")
HEIGHTS = ("10", "15", "20")
TARGET_PLAN_MEDIAN = 5  # trials, with the plan, on every Approach 1 height
TARGET_RATIO = 10  # without the plan: at least this many times more trials, or failure within the budget


@dataclass(frozen=True)
class Config:
    heights: tuple[str, ...] = HEIGHTS
    approach2: bool = True  # add the lowest height where the model gives Approach 2
    seeds: int = 20
    budget: int = 200
    chains: int = 4
    max_time: float = 60.0  # s of simulated time per trial, both arms


@dataclass
class Run:
    """One learner run: (height, arm, seed)."""

    height: str
    approach: str
    arm: str
    seed: int
    perturbation: dict[str, float]
    success: bool
    trials: int | None
    count: int
    best_reward: float
    curve: list[float]  # best reward so far, per counted trial
    reasons: dict[str, int]  # how the counted trials ended
    wall_time: float
    evaluations: int
    # what the run was made with (`settings`): a resumed experiment reruns a run whose settings differ
    settings: dict[str, Any] = field(default_factory=dict)

    @property
    def key(self) -> tuple[str, str, int]:
        return self.height, self.arm, self.seed


def settings(config: Config, report: ClimbReport) -> dict[str, Any]:
    """What a run's outcome depends on besides its key: the learner's budget, chains and rollout time, and
    the plan it learns on (model, every parameter value, states, the refined values it starts from)."""
    plan = report.plan
    values = report.refined_values or []
    digest = hashlib.sha256(json.dumps([
        plan.model.name, sorted((k, str(v)) for k, v in plan.model.parameters.items()),
        [list(map(list, s)) for s in plan.states],
        [sorted((k, round(float(v), 9)) for k, v in row.items()) for row in values],
    ]).encode()).hexdigest()[:16]
    return {"budget": config.budget, "chains": config.chains, "max_time": config.max_time, "plan": digest}


@dataclass
class Summary:
    """One (height, arm) cell over its seeds."""

    height: str
    approach: str
    arm: str
    seeds: int
    successes: int
    median_trials: float | None  # None: a failure is (part of) the median: half the seeds or more failed
    trials: list[int | None]
    trials_per_second: float
    wall_time: float
    reasons: dict[str, int] = field(default_factory=dict)

    @property
    def success_rate(self) -> float:
        return self.successes / self.seeds if self.seeds else 0.0


def lowest_approach2(report_of: Callable[[str], ClimbReport], model_parameters: dict[str, Any]) -> ClimbReport:
    """The planned climb at the lowest whole-cm height where the model gives Approach 2, found by planning
    upwards from the derived Approach 1 limit (``Thresholds``) until the plan is Approach 2."""
    t = Thresholds.of_model(model_parameters)
    height = math.floor(t.approach1_up_to) + 1
    while height <= t.approach2_up_to:
        report = report_of(f"{height:g}")
        if classify(report.plan).approach == 2:
            return report
        height += 1
    raise RuntimeError(f"the model gives no Approach 2 plan between {t.approach1_up_to:g} and "
                       f"{t.approach2_up_to:g} cm")


def prepare(config: Config, *, model: str | Path | None = None,
            on_plan: Callable[[ClimbReport], None] | None = None) -> dict[str, ClimbReport]:
    """Plan and refine every height once (one CP-SAT worker: the same plans every run)."""

    def report_of(height: str) -> ClimbReport:
        return plan_climb(height, model=model, workers=1)

    reports: dict[str, ClimbReport] = {}
    for height in config.heights:
        reports[height] = report_of(height)
        if on_plan is not None:
            on_plan(reports[height])
    if config.approach2:
        first = next(iter(reports.values()), None) or report_of(HEIGHTS[0])
        a2 = lowest_approach2(report_of, first.problem.model.parameters)
        reports[_height_key(a2)] = a2
        if on_plan is not None:
            on_plan(a2)
    missing = [h for h, r in reports.items() if r.plan is None]
    if missing:
        raise RuntimeError(f"no plan for the step height(s) {', '.join(missing)}")
    return reports


def _height_key(report: ClimbReport) -> str:
    return report.step_height.removesuffix(" cm")


def _job(context: dict[str, Any], key: tuple[str, str, int]) -> Run:
    """One learner run (a `cpqplan.jobs` job; the context holds the planned reports and the config)."""
    height, arm, seed = key
    report: ClimbReport = context["reports"][height]
    config: Config = context["config"]
    perturbation = sample_perturbation(seed)
    robot = perturbation.apply(RobotParams.from_model(report.problem.model))
    result = learn(report.plan, report.problem, refinement=report.refinement, values=report.refined_values,
                   robot=robot, budget=config.budget, chains=config.chains, seed=seed, with_plan=arm == "plan",
                   max_time=config.max_time)
    curve, best = [], -math.inf
    for r in result.history:
        best = max(best, r)
        curve.append(round(best, 3))
    reasons = Counter(t.reason.split(" (")[0] for t in result.records)
    return Run(height, report.approach, arm, seed, perturbation.as_dict(), result.success, result.trials,
               result.count, round(result.best_reward, 3), curve, dict(reasons), round(result.wall_time, 3),
               result.evaluations, settings(config, report))


def jobs(config: Config, heights: Iterable[str]) -> list[tuple[str, str, int]]:
    """(height, arm, seed) for every cell, in a fixed order."""
    return [(h, arm, s) for h in heights for arm in ARMS for s in range(config.seeds)]


def load_runs(path: Path) -> list[Run]:
    """The runs ``runs.jsonl`` holds (a resumed experiment skips those made with its settings). A last line
    cut short (an interrupted append) is dropped, so that run is made again; any other line that is not a
    run is a DataFileError naming the file and line."""
    if not path.exists():
        return []
    lines = read_text(path, MAX_JSON_BYTES, DataFileError, what="the runs log").splitlines()
    runs = []
    numbered = [(n, line) for n, line in enumerate(lines, 1) if line.strip()]
    for k, (n, line) in enumerate(numbered):
        try:
            runs.append(Run(**json.loads(line)))
        except json.JSONDecodeError as exc:
            if k == len(numbered) - 1:
                break
            raise DataFileError(f"not valid JSON: {exc.msg}", source=str(path), field=f"line {n}") from exc
        except TypeError as exc:  # not an object, or missing or unknown fields
            raise DataFileError(f"not a learner run ({exc})", source=str(path), field=f"line {n}") from exc
    return runs


def run(config: Config, reports: dict[str, ClimbReport], *, executor: str = "serial", workers: int = 1,
        scheduler: str | None = None, log: Path | None = None,
        on_run: Callable[[Run], None] | None = None) -> list[Run]:
    """Every (height, arm, seed) job not already in ``log`` (appended to as jobs finish); all runs, sorted."""
    if log is not None and log.exists():
        _drop_fragment(log)
    done = finished(config, reports, log)
    todo = [k for k in jobs(config, reports) if k not in done]
    context = {"reports": reports, "config": config}
    with make_executor(executor, workers=workers, scheduler=scheduler, context=context) as ex:
        for _, result in ex.as_completed(_job, todo):
            done[result.key] = result
            if log is not None:
                with log.open("a") as f:
                    f.write(json.dumps(asdict(result)) + "\n")
            if on_run is not None:
                on_run(result)
    order = {k: i for i, k in enumerate(jobs(config, reports))}
    return sorted((r for r in done.values() if r.key in order), key=lambda r: order[r.key])


def _drop_fragment(log: Path) -> None:
    """Rewrite ``log`` without a last line an interruption cut short (and with a final newline), so the
    runs appended next start on a line of their own."""
    text = read_text(log, MAX_JSON_BYTES, DataFileError, what="the runs log")
    runs = load_runs(log)
    if text and (not text.endswith("\n") or len(runs) < sum(1 for line in text.splitlines() if line.strip())):
        write_text(log, "".join(json.dumps(asdict(r)) + "\n" for r in runs))


def finished(config: Config, reports: dict[str, ClimbReport], log: Path | None) -> dict[tuple[str, str, int], Run]:
    """The runs in ``log`` this experiment can keep: made with its settings, on its plans."""
    if log is None:
        return {}
    made = {h: settings(config, r) for h, r in reports.items()}
    return {r.key: r for r in load_runs(log) if r.settings == made.get(r.height)}


def median_trials(trials: Sequence[int | None]) -> float | None:
    """The median with a failure counted as more than any budget; None if a failure is the median."""
    ranked = sorted(trials, key=lambda t: math.inf if t is None else t)
    n = len(ranked)
    if n == 0:
        return None
    mid = ranked[(n - 1) // 2], ranked[n // 2]
    if None in mid:
        return None
    return statistics.mean(mid)


def summarise(runs: Sequence[Run]) -> list[Summary]:
    cells: dict[tuple[str, str], list[Run]] = {}
    for r in runs:
        cells.setdefault((r.height, r.arm), []).append(r)
    out = []
    for (height, arm), rs in cells.items():
        wall = sum(r.wall_time for r in rs)
        reasons: Counter[str] = Counter()
        for r in rs:
            reasons.update(r.reasons)
        out.append(Summary(height, rs[0].approach, arm, len(rs), sum(r.success for r in rs),
                           median_trials([r.trials for r in rs]), [r.trials for r in rs],
                           sum(r.evaluations for r in rs) / wall if wall > 0 else 0.0, wall, dict(reasons)))
    return out


def verdicts(summaries: Sequence[Summary], budget: int) -> dict[str, dict[str, Any]]:
    """Per height: the plan arm's median against ``TARGET_PLAN_MEDIAN`` (Approach 1 heights), and the
    baseline's against ``TARGET_RATIO`` times it (or failure within the budget)."""
    by = {(s.height, s.arm): s for s in summaries}
    out = {}
    for height in dict.fromkeys(s.height for s in summaries):
        plan, none = by.get((height, "plan")), by.get((height, "none"))
        if plan is None or none is None:
            continue
        approach1 = plan.approach.startswith("Approach 1")
        plan_ok = plan.median_trials is not None and plan.median_trials <= TARGET_PLAN_MEDIAN
        ratio = None
        if plan.median_trials is not None and none.median_trials is not None:
            ratio = none.median_trials / plan.median_trials
        none_ok = plan.median_trials is not None and (none.median_trials is None or
                                                      none.median_trials >= TARGET_RATIO * plan.median_trials)
        out[height] = {"approach": plan.approach, "approach1": approach1, "plan_median_ok": plan_ok,
                       "baseline_ratio": ratio, "baseline_ok": none_ok,
                       "met": (plan_ok and none_ok) if approach1 else None, "budget": budget}
    return out


def commit() -> str:
    """The source commit the experiment ran on (recorded in its output), or "unknown" outside a checkout."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, timeout=5,
                             cwd=Path(__file__).parent)
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 else "unknown"


def runs_csv(runs: Sequence[Run]) -> str:
    """One row per run (the csv module quotes approach labels with commas)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["height", "approach", "arm", "seed", "friction", "com", "torque", "success", "trials", "count",
                     "best_reward", "evaluations", "wall_time"])
    for r in runs:
        p = r.perturbation
        writer.writerow([r.height, r.approach, r.arm, r.seed, round(p["friction"], 4), round(p["com"], 4),
                         round(p["torque"], 4), r.success, "" if r.trials is None else r.trials, r.count,
                         r.best_reward, r.evaluations, r.wall_time])
    return out.getvalue()


def curve_band(runs: Sequence[Run], budget: int) -> tuple[list[float], list[float], list[float]]:
    """Median and 25/75 % of the best-so-far reward per trial over seeds; a run that stopped at its first
    success keeps its best reward for the rest of the budget."""
    import numpy as np

    grid = np.full((len(runs), budget), np.nan)
    for i, r in enumerate(runs):
        c = r.curve[:budget]
        if c:
            grid[i, :len(c)] = c
            grid[i, len(c):] = c[-1]
    q = np.nanpercentile(grid, [25, 50, 75], axis=0)
    return q[1].tolist(), q[0].tolist(), q[2].tolist()


def plot(runs: Sequence[Run], budget: int, path: Path) -> None:
    """Learning curves: best reward against trial, median and a 25-75 % band over seeds, per height."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    heights = list(dict.fromkeys(r.height for r in runs))
    fig, axes = plt.subplots(1, len(heights), figsize=(max(6.0, 3.6 * len(heights)), 3.4), sharey=True,
                             squeeze=False)
    colours = {"plan": "tab:green", "none": "tab:red"}
    labels = {"plan": "with the plan", "none": "no plan (full ranges)"}
    for ax, height in zip(axes[0], heights, strict=True):
        for arm in ARMS:
            rs = [r for r in runs if r.height == height and r.arm == arm]
            if not rs:
                continue
            med, lo, hi = curve_band(rs, budget)
            xs = range(1, len(med) + 1)
            ax.plot(xs, med, color=colours[arm], label=labels[arm])
            ax.fill_between(xs, lo, hi, color=colours[arm], alpha=0.25, linewidth=0)
        ax.axhline(100, color="grey", linestyle=":", linewidth=0.8)
        ax.set_xscale("log")
        ax.set_xlabel("trial")
        ax.set_title(f"{height} cm: {next(r.approach for r in runs if r.height == height)}", fontsize=9)
    axes[0][0].set_ylabel("best reward so far")
    axes[0][0].legend(fontsize=8, loc="lower right")
    fig.suptitle("Learning on perturbed robots: median and 25-75 % over seeds (success: reward > 100)",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)


def write(out: Path, config: Config, runs: Sequence[Run], summaries: Sequence[Summary],
          extra: dict[str, Any], source_commit: str | None = None) -> None:
    """learning.csv (one row per run), learning.json (everything) and learning.png into ``out``;
    ``source_commit``: the commit the runs started on (default: the current one). No runs is an
    ArgumentError, before anything is written."""
    if not runs:
        raise ArgumentError("no runs to write", field="runs")
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "learning.csv", runs_csv(runs))
    write_text(out / "learning.json", json.dumps({
        "format": "cpqplan.learning", "commit": source_commit or commit(), "config": asdict(config), **extra,
        "summary": [{**asdict(s), "success_rate": s.success_rate} for s in summaries],
        "verdicts": verdicts(summaries, config.budget), "runs": [asdict(r) for r in runs]}, indent=1) + "\n")
    plot(runs, config.budget, out / "learning.png")

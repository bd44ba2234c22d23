"""``cpqplan run MODEL``: plan -> refine -> execute -> learn if needed, into a report folder."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from .common import EXECUTION_FAILED, JsonOpt, ModelArg, QuantOpt, ScenarioOpt, SetOpt, _fail, _overrides, invocation
from .output import output_folder

console = Console()


def run_cmd(
    ctx: typer.Context,
    model: ModelArg,
    scenario: ScenarioOpt = None,
    set_: SetOpt = None,
    quantitative: QuantOpt = None,
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_folder, help="The report folder.")] = Path("run"),
    perturb: Annotated[int | None, typer.Option(
        min=0, help="Execute on a robot perturbed by this seed (friction, centre of mass, flipper torque; "
                    "docs/learning.md).")] = None,
    learn_budget: Annotated[int, typer.Option(min=0, help="Learner's trial budget if the refined policy fails "
                                                          "(0: no learning).")] = 200,
    video: Annotated[str | None, typer.Option(help="Also record the final rollout: gif, mp4 (a video) or png (a still "
                                                       "of six frames).")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers (1: the same plan every run).")] = 1,
    max_horizon: Annotated[int, typer.Option(min=1, help="Largest plan length tried.")] = 40,
    max_time: Annotated[float, typer.Option(min=1, help="Simulated seconds per rollout.")] = 120.0,
    as_json: JsonOpt = False,
) -> None:
    """The whole pipeline on one problem; writes plan, policy, rollout, plots, video and a summary."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
    from rich.table import Table

    from cpqplan.pipeline import run
    from cpqplan.report_text import stage_rows

    if video is not None:
        from cpqplan.plant.render import video_problem

        why = video_problem(video)
        if why:
            raise typer.BadParameter(why, param_hint="--video")
    overrides = _overrides(set_)
    try:
        with Progress(TextColumn("{task.description:<8}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=console, transient=True) as progress:
            tasks: dict[str, int] = {}

            def tell(stage: str, done: int, total: int) -> None:
                if stage not in tasks:
                    tasks[stage] = progress.add_task(stage, total=total)
                progress.update(tasks[stage], completed=done, total=total)

            report = run(model, scenario, overrides=overrides, quantitative=quantitative, out=out, workers=workers,
                         max_horizon=max_horizon, perturbation=perturb, learn_budget=learn_budget,
                         max_time=max_time, video=video, progress=tell, invocation=invocation(ctx))
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(report.summary()))
    else:
        title = report.model + (f", scenario {report.problem.scenario}" if report.problem.scenario else "")
        table = Table(title=title, header_style="bold")
        for col, justify in (("stage", "left"), ("result", "left"), ("time (s)", "right")):
            table.add_column(col, justify=justify, overflow="fold")
        for row in stage_rows(report):
            table.add_row(*row)
        console.print(table)
        console.print(f"report folder: {out} (report.html: everything on one page)", highlight=False)
    if report.plan is None:
        raise typer.Exit(report.status.exit_code)
    if report.success is False:
        raise typer.Exit(EXECUTION_FAILED)

"""``cpqplan climb``: plan, refine and execute the Negotiator's step climb, and report."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from cpqplan.writing import write_json, write_text

from .common import EXECUTION_FAILED, invocation
from .output import output_file, output_folder

console = Console()


def climb_cmd(
    ctx: typer.Context,
    step_height: Annotated[str, typer.Option(help="Step height: a number in cm, or with a unit (0.2m).")] = "20",
    start: Annotated[str, typer.Option(help="The model's scenario: forward (facing the step) or reverse.")] = "forward",
    quantitative: Annotated[bool, typer.Option("--quantitative/--qualitative", metavar="",
                                               help="Plan with the numeric layer (or qualitatively only).")] = True,
    refine_plan: Annotated[bool, typer.Option("--refine/--no-refine", metavar="",
                                              help="Refine the plan's numbers (cvxpy) before executing.")] = True,
    video: Annotated[Path | None, typer.Option(
        callback=output_file, help="Write a video of the rollout here: .gif, .mp4 where ffmpeg is installed, "
                                   "or .png for a still of six frames (headless rendering).")] = None,
    plot: Annotated[Path | None, typer.Option(callback=output_file,
                                              help="Write a plot of the rollout here (PNG).")] = None,
    out: Annotated[Path | None, typer.Option("--out", "-o", callback=output_folder,
                                             help="Write plan.json, rollout.csv, rollout.json and summary.json "
                                                  "into this folder.")] = None,
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model.")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers (1: deterministic, the same plan every "
                                                     "run).")] = 1,
    max_horizon: Annotated[int, typer.Option(min=1, help="Largest plan length tried.")] = 40,
    max_time: Annotated[float, typer.Option(min=1, help="Simulated seconds before the rollout times out.")] = 120.0,
    as_json: Annotated[bool, typer.Option("--json", metavar="", help="Print the summary as JSON.")] = False,
) -> None:
    """Plan -> refine -> execute the step climb in MuJoCo -> report (success or why not)."""
    from cpqplan.climb import climb, height_text

    from .common import _fail
    from .render import actions_table

    try:
        height_text(step_height)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--step-height") from exc
    if video is not None:
        from cpqplan.plant.render import video_problem

        why = video_problem(video.suffix or video.name)
        if why:
            raise typer.BadParameter(f"{video.name}: {why}", param_hint="--video")
    if start not in ("forward", "reverse"):
        raise typer.BadParameter(f"{start!r}: use forward or reverse", param_hint="--start")
    try:
        words = {"plan": f"planning and refining the {step_height} climb", "execute": "executing it on the "
                 f"simulated robot (up to {max_time:g} s simulated)" + (", recording" if video else "")}
        with console.status(words["plan"], spinner="dots") as status:
            report = climb(step_height, start=start, quantitative=quantitative, model=model, workers=workers,
                           max_horizon=max_horizon, refine_plan=refine_plan, max_time=max_time, record=video,
                           progress=lambda stage: status.update(words[stage]))
        summary = report.summary()
        if out is not None:
            if report.plan is not None:
                write_json(out / "plan.json", report.plan.to_dict(report.status))
            if report.rollout is not None:
                report.rollout.to_csv(out / "rollout.csv")
                report.rollout.to_json(out / "rollout.json")
            write_json(out / "summary.json", summary)
            _page(report, out, video, invocation(ctx))
        if plot is not None and report.rollout is not None:
            report.rollout.plot(plot)
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(summary))
    else:
        _print(report, actions_table)
    if report.plan is None:
        raise typer.Exit(report.status.exit_code)
    if not report.success:
        raise typer.Exit(EXECUTION_FAILED)


def _page(report, out: Path, video: Path | None, made: dict) -> None:
    """report.html beside the climb's files, with the plan's and the rollout's plots it shows."""
    from cpqplan.pipeline import from_climb
    from cpqplan.plan_plot import plot_plan
    from cpqplan.report_html import page
    if report.plan is not None:
        plot_plan(report.plan, out / "plan.png")
    if report.rollout is not None:
        report.rollout.plot(out / "rollout.png")
    shown = video if video is not None and video.exists() else None
    write_text(out / "report.html", page(from_climb(report, video=shown, invocation=made), out))


def _print(report, actions_table) -> None:
    console.print(f"[bold]{report.status.value}[/bold]  {report.step_height} step, {report.start} start: "
                  f"{report.approach}  (planned in {report.plan_seconds:.1f} s)", highlight=False)
    if report.plan is None:
        console.print("no plan, so nothing to execute")
        return
    table = actions_table(report.plan)
    if table is not None:
        console.print(table)
    if report.refinement_error:
        console.print(f"refinement failed ({report.refinement_error}): executing with the plan's witnesses",
                      highlight=False)
    ref = report.refinement
    if ref is not None and ref.status != "optimal":
        console.print("refinement: numerically infeasible: " + ", ".join(v.group.label for v in ref.infeasible[:4])
                      + " (executing with the plan's witnesses)", highlight=False)
    policy = report.rollout.policy if report.rollout is not None else None
    if policy is not None:
        source = (f"refined, {ref.total_duration:.1f} s planned" if ref is not None and ref.status == "optimal"
                  else "from the plan's witnesses")
        points = Table(title=f"Commanded set-points ({source})", header_style="bold")
        for col in ("Action", "track speed", "heading", "flipper", "expected"):
            points.add_column(col, justify="right")
        for a in policy.actions:
            speed = f"{a.speed:.1f} cm/s" if a.speed or not a.arrive else f"creep {a.arrive_speed:.1f} cm/s"
            points.add_row(str(a.number), speed, f"{a.heading:.0f} deg", f"{a.flipper:.1f} deg",
                           f"{a.expected_duration:.1f} s")
        console.print(points)
    r = report.rollout
    view = Table(title="Execution (MuJoCo, closed loop)", header_style="bold")
    for col in ("result", "time to goal", "actions reached", "peak pitch", "peak landing impact", "real time"):
        view.add_column(col)
    view.add_row("[green]goal[/]" if r.success else f"[red]{r.reason}[/]",
                 "-" if r.time_to_goal is None else f"{r.time_to_goal:.1f} s",
                 f"{r.last_action}/{len(report.plan.actions())}", f"{r.peak_pitch:.1f} deg",
                 f"{r.peak_impact:.2f} m/s", f"{r.realtime_factor:.0f}x")
    console.print(view)
    planned = len({tuple(sorted(s.items())) for s in r.plan_states})
    console.print(f"qualitative states: {planned} planned, {len(r.observed_states)} observed", highlight=False)

"""``cpqplan experiment learning`` and ``envelope``: experiments on the simulated robot."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from cpqplan.shipped import STATICS_MODELS

from .common import ExecutorOpt, SchedulerOpt
from .experiment import experiment_app
from .output import output_folder

console = Console()


@experiment_app.command("learning")
def learning_cmd(
    heights: Annotated[str, typer.Option(help="Approach 1 step heights, cm, comma-separated ('' for none: "
                                              "Approach 2 only).")] = "10,15,20",
    approach2: Annotated[bool, typer.Option("--approach2/--no-approach2",
                                            help="Add the lowest height where the model gives Approach 2.")] = True,
    seeds: Annotated[int, typer.Option(min=1, help="Seeds per height and arm (seed s: perturbation s).")] = 20,
    budget: Annotated[int, typer.Option(min=1, help="Trials per run, both arms.")] = 200,
    chains: Annotated[int, typer.Option(min=1, help="Metropolis-Hastings chains per run.")] = 4,
    max_time: Annotated[float, typer.Option(min=1, help="Simulated seconds per trial.")] = 60.0,
    executor: ExecutorOpt = "processes",
    jobs: Annotated[int, typer.Option(min=1, help="Learner runs at once (local processes).")] = 2,
    scheduler: SchedulerOpt = None,
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_folder,
                                      help="Folder for runs.jsonl (resumed if present), learning.csv, "
                                           "learning.json and learning.png.")] = Path("learning"),
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model.")] = None,
) -> None:
    """With the plan against without: trials to the first success on perturbed robots (docs/learning.md)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from cpqplan.climb import height_text
    from cpqplan.experiments import learning as L

    from .common import _check_scheduler, _fail

    chosen = tuple(h.strip() for h in heights.split(",") if h.strip())
    if not chosen and not approach2:
        # no heights is an Approach 2-only run; with --no-approach2 as well there is nothing to run
        raise typer.BadParameter("no heights given (e.g. 10,15,20) and --no-approach2: nothing to run",
                                 param_hint="--heights")
    for h in chosen:
        try:
            height_text(h)
        except ValueError as exc:
            raise typer.BadParameter(str(exc), param_hint="--heights") from None
    _check_scheduler(executor, scheduler)
    config = L.Config(chosen, approach2, seeds, budget, chains, max_time)
    source = L.commit()  # before anything runs: the code the results come from
    try:
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=console, transient=True) as progress:
            planning = progress.add_task("planning", total=len(chosen) + approach2)
            reports = L.prepare(config, model=model, on_plan=lambda r: progress.update(
                planning, advance=1, description=f"planned {r.step_height}: {r.approach}"))
            out.mkdir(parents=True, exist_ok=True)
            log = out / "runs.jsonl"
            total = len(L.jobs(config, reports))
            task = progress.add_task("learning", total=total, completed=len(L.finished(config, reports, log)))

            def advance(r: L.Run) -> None:
                got = f"success at trial {r.trials}" if r.success else f"no success in {r.count}"
                progress.update(task, advance=1, description=f"{r.height} cm {r.arm} seed {r.seed}: {got}")
            runs = L.run(config, reports, executor=executor, workers=jobs, scheduler=scheduler, log=log,
                         on_run=advance)
        summaries = L.summarise(runs)
        plans = {h: {"approach": r.approach, "transitions": r.plan.length, "actions": len(r.plan.actions()),
                     "plan_seconds": round(r.plan_seconds, 2)} for h, r in reports.items()}
        L.write(out, config, runs, summaries, {"plans": plans, "executor": executor, "jobs": jobs}, source)
    except Exception as exc:
        _fail(exc)
    verdicts = L.verdicts(summaries, budget)
    view = Table(title=f"Learning on perturbed robots: {seeds} seeds, budget {budget} trials, {chains} chains",
                 header_style="bold")
    for col in ("step", "plan", "arm", "success", "median trials", "trials (min-max)", "trials/s", "target"):
        view.add_column(col)
    for s in summaries:
        found = [t for t in s.trials if t is not None]
        spread = f"{min(found)}-{max(found)}" if found else "-"
        median = f"> {budget}" if s.median_trials is None else f"{s.median_trials:g}"
        v = verdicts.get(s.height, {})
        met = v.get("plan_median_ok") if s.arm == "plan" else v.get("baseline_ok")
        target = "-" if v.get("met") is None else ("met" if met else "[red]missed[/]")
        view.add_row(f"{s.height} cm", s.approach, "with the plan" if s.arm == "plan" else "no plan",
                     f"{s.successes}/{s.seeds}", median, spread, f"{s.trials_per_second:.2f}", target)
    console.print(view)
    console.print(f"wrote {out / 'learning.csv'}, {out / 'learning.json'}, {out / 'learning.png'}")
    if any(v["met"] is False for v in verdicts.values()):
        raise typer.Exit(1)


@experiment_app.command("envelope")
def envelope_cmd(
    start: Annotated[float, typer.Option("--from", min=1, help="Lowest step height, cm.")] = 5.0,
    stop: Annotated[float, typer.Option("--to", min=1, help="Highest step height, cm.")] = 100.0,
    step: Annotated[float, typer.Option(min=0.5, help="Coarse grid spacing, cm.")] = 5.0,
    fine: Annotated[float, typer.Option(min=0, help="Spacing between grid heights where the outcome changes "
                                                      "(0 turns the refinement off).")] = 1.0,
    robots: Annotated[str, typer.Option(help="Robots, comma-separated: default, 'flipper 45 cm', 'COM +5 cm', "
                                             "'COM -5 cm'.")] = "default,flipper 45 cm,COM +5 cm,COM -5 cm",
    approaches: Annotated[str, typer.Option(help="Approaches to plan: 1, 2 or 1,2 (both).")] = "1,2",
    budget: Annotated[int, typer.Option(min=1, help="Trials per cell (the refined policy is trial 1; the "
                                                    "learner gets the rest).")] = 30,
    executor: ExecutorOpt = "processes",
    jobs: Annotated[int, typer.Option(min=1, help="Cells at once (local processes).")] = 2,
    scheduler: SchedulerOpt = None,
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_folder,
                                      help="Folder for envelope.csv, envelope.json and envelope.png.")]
    = Path("envelope"),
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model.")] = None,
    probe: Annotated[bool, typer.Option(help="Execute a height the planner has no plan of an approach for with "
                                             "the plan of the highest height below it (--step apart) that has "
                                             "one, so it gets a simulated outcome.")] = False,
) -> None:
    """Where the simulated robot climbs, per approach and robot (docs/experiments/envelope.md)."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from cpqplan.experiments import envelope as E

    from .common import _check_scheduler, _fail

    _check_scheduler(executor, scheduler)
    if stop < start:
        raise typer.BadParameter(f"--to {stop:g} is below --from {start:g}", param_hint="--to")
    known = {r.name: r for r in E.ROBOTS}
    chosen = [name.strip() for name in robots.split(",") if name.strip()]
    unknown = [n for n in chosen if n not in known]
    if unknown or not chosen:
        raise typer.BadParameter(f"unknown robot(s) {', '.join(unknown) or '(none)'}; choose from "
                                 f"{', '.join(known)}", param_hint="--robots")
    picked = sorted({a.strip() for a in approaches.split(",") if a.strip()})
    if not picked or any(a not in ("1", "2") for a in picked):
        raise typer.BadParameter(f"{approaches!r}: use 1, 2 or 1,2", param_hint="--approaches")
    heights = E.coarse_grid(start, stop, step)
    source = E.commit()  # the skills and the budget are frozen here
    try:
        with Progress(TextColumn("{task.description}"), BarColumn(), TimeElapsedColumn(), console=console,
                      transient=True) as progress:
            task = progress.add_task("envelope", total=None)
            cells = E.run(heights, robots=[known[n] for n in chosen], approaches=[int(a) for a in picked],
                          budget=budget, refine_boundaries=fine > 0,
                          fine=fine or 1.0, model=model, probe=probe, probe_step=step, executor=executor,
                          workers=jobs, scheduler=scheduler,
                          on_cell=lambda c: progress.update(task, advance=1, description=(
                              f"{c.robot}, Approach {c.approach}, {c.height:g} cm: "
                              f"{'climbed' if c.climbed else c.reason or c.plan}")))
        E.write(out, cells, {"budget": budget, "grid": heights, "fine": fine, "robots": chosen,
                             "approaches": [int(a) for a in picked], "probe": probe}, source)
    except Exception as exc:
        _fail(exc)
    view = Table(title=f"Simulated envelope (budget {budget} trials per cell)", header_style="bold")
    for col in ("robot", "approach", "climbed (cm)", "probed (cm)", "statics limit (cm)", "kinematic limit (cm)",
                "boundaries"):
        view.add_column(col)
    bounds = E.boundaries(cells)
    for robot in chosen:
        for approach in E.APPROACHES:
            group = [c for c in cells if c.robot == robot and c.approach == approach]
            if not group:
                continue
            climbed = ", ".join(f"{c.height:g}" for c in group if c.climbed) or "-"
            probed = ", ".join(f"{c.height:g}" for c in group if c.plan == "probe") or "-"
            statics, kinematic = E.limits(known[robot], approach, model)
            view.add_row(robot, str(approach), climbed, probed, f"{statics:.1f}", f"{kinematic:g}",
                         "; ".join(f"{a:g}-{b:g}" for a, b in bounds.get((robot, approach), [])) or "-")
    console.print(view)
    console.print(f"wrote {out / 'envelope.csv'}, {out / 'envelope.json'}, {out / 'envelope.png'}")


StaticsModel = StrEnum("StaticsModel", {name: name for name in STATICS_MODELS})


@experiment_app.command("agreement")
def agreement_cmd(
    envelope: Annotated[list[Path] | None, typer.Option(help="An envelope's folder or envelope.json (from "
                                                             "cpqplan experiment envelope; default: envelope); "
                                                             "repeat it to combine envelopes, e.g. one per "
                                                             "approach.")] = None,
    margin: Annotated[float, typer.Option(min=0, help="Cells this close (cm) to a simulated boundary are "
                                                      "'near' it and left out of the target.")] = 2.0,
    statics_model: Annotated[StaticsModel, typer.Option(help="The statics-aware model to compare: "
                                                             "negotiator_statics, or its face-climb sibling "
                                                             "negotiator_face.")] = StaticsModel.negotiator_statics,
    executor: ExecutorOpt = "processes",
    jobs: Annotated[int, typer.Option(min=1, help="Plans at once (local processes).")] = 2,
    scheduler: SchedulerOpt = None,
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_folder,
                                      help="Folder for agreement.csv and agreement.json.")]
    = Path("agreement"),
) -> None:
    """The kinematic and the statics-aware model against the simulated envelope (docs/experiments/agreement.md).

    Exits 1 when the statics-aware model disagrees with the simulation away from a boundary."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from cpqplan.experiments import agreement as A

    from .common import _check_scheduler, _fail

    _check_scheduler(executor, scheduler)
    envelope = envelope or [Path("envelope")]
    try:
        cells = A.load_envelopes(envelope)
        keys = {(c.robot, c.height) for c in cells}
        with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                      console=console, transient=True) as progress:
            task = progress.add_task("agreement", total=len(keys))
            rows = A.run(cells, margin=margin, statics_model=statics_model.value, executor=executor, workers=jobs,
                         scheduler=scheduler,
                         on_row=lambda r: progress.update(task, advance=1, description=(
                             f"{r.robot}, {r.height:g} cm: {r.kinematic.label} / {r.statics.label}")))
        A.write(out, rows, {"envelope": [str(p) for p in envelope], "margin": margin,
                            "statics_model": statics_model.value})
    except Exception as exc:
        _fail(exc)
    view = Table(title="Planner and physics: the models' answers beside the simulated envelope (green agrees, "
                       "red disagrees, yellow untested)", header_style="bold")
    for col in ("robot", "height (cm)", "kinematic model", statics_model.value, "simulated", "near a boundary",
                "why the statics plan failed"):
        view.add_column(col)
    mark = {"agrees": "[green]", "disagrees": "[red]", "untested": "[yellow]"}
    for r in rows:
        view.add_row(r.robot, f"{r.height:g}", f"{mark[r.verdict('kinematic')]}{r.kinematic.label}",
                     f"{mark[r.verdict('statics')]}{r.statics.label}", A.simulated_text(r),
                     "yes" if r.near_boundary else "", r.failure("statics"))
    console.print(view)
    s = A.summary(rows)
    for which, name in (("kinematic", "kinematic model"), ("statics", statics_model.value)):
        v = s[which]
        console.print(f"{name}: agrees {v['agrees']}, disagrees {v['disagrees']}, untested {v['untested']} of "
                      f"{s['rows']}; away from a boundary {v['agrees_away']} / {v['disagrees_away']} / "
                      f"{v['untested_away']} of {s['away_from_boundary']}; median planning time "
                      f"{v['plan_seconds_median']:.1f} s")
    console.print(f"planning time, statics-aware / kinematic (medians): {s['statics_over_kinematic_time']}")
    console.print(f"wrote {out / 'agreement.csv'}, {out / 'agreement.json'}")
    if not s["target_met"]:
        raise typer.Exit(1)

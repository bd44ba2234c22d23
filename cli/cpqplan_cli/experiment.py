"""``cpqplan experiment``: the paper's tables reproduced from the shipped models."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from cpqplan.writing import write_json, write_text

from .common import ExecutorOpt, SchedulerOpt
from .output import output_folder

experiment_app = typer.Typer(no_args_is_help=True, help="Reproduce the seed paper's experiments.")
console = Console()


@experiment_app.command("table2")
def table2_cmd(
    out: Annotated[Path | None, typer.Option("--out", "-o", callback=output_folder,
                                             help="Write table2.md and table2.json into this folder.")] = None,
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model (default: the shipped "
                                                    "negotiator_step).")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers (1: deterministic, ties broken the same way "
                                                     "every run).")] = 1,
    max_horizon: Annotated[int, typer.Option(min=1, help="Largest plan length tried (the 'no plan' bound).")] = 40,
    astar_timeout: Annotated[float, typer.Option(min=0, help="Also try the explicit A* (MaxQMD) with this time "
                                                            "budget per row, seconds (0: do not).")] = 10.0,
    as_json: Annotated[bool, typer.Option("--json", metavar="", help="Print JSON instead of tables.")] = False,
) -> None:
    """Table 2: the plan each configuration gets (approach, fall prevention, initial turn)."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from cpqplan.experiments.table2 import CONFIGURATIONS, explicit_text, markdown, run_table2

    from .common import _fail

    try:
        with Progress(TextColumn("Table 2"), BarColumn(), MofNCompleteColumn(), TextColumn("{task.description}"),
                      TimeElapsedColumn(), console=console, transient=True) as bar:
            task = bar.add_task("", total=len(CONFIGURATIONS))

            def progress(row) -> None:
                bar.update(task, advance=1, description=f"{row.config.name}: {row.seconds:.1f} s")
            rows = run_table2(model=model, workers=workers, max_horizon=max_horizon, astar_timeout=astar_timeout,
                              on_row=progress)
        data = {"format": "cpqplan.table2", "rows": [r.as_dict() for r in rows]}
        if out is not None:
            write_text(out / "table2.md", markdown(rows))
            write_json(out / "table2.json", data)
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(data))
        return
    table = Table(title="Table 2: the plan each configuration gets", header_style="bold")
    for col in ("quant.", "step", "start", "paper", "cpqplan", "transitions", "time (s)", "valid", "agrees",
                "explicit A*"):
        table.add_column(col, overflow="fold")
    for r in rows:
        c = r.config
        table.add_row("yes" if c.quantitative else "no", c.step_height or "-", c.start, c.paper,
                      r.classification.label, "-" if r.length is None else str(r.length), f"{r.seconds:.2f}",
                      "-" if r.valid is None else "yes" if r.valid else "[red]NO[/]",
                      "yes" if r.agrees else "[red]NO[/]", explicit_text(r))
    console.print(table)
    for r in rows:
        if not r.actions:
            continue
        seq = Table(title=f"{r.config.name}: {r.classification.label}", header_style="bold")
        for col in ("action", "states", "v", "hd", "theta_f"):
            seq.add_column(col)
        for a in r.actions:
            seq.add_row(str(a["number"]), f"{a['states'][0]}..{a['states'][1]}", a["v"], a["hd"], a["theta_f"])
        console.print(seq)
    if len(rows) != len(CONFIGURATIONS) or not all(r.agrees for r in rows):
        raise typer.Exit(1)


@experiment_app.command("table5")
def table5_cmd(
    out: Annotated[Path | None, typer.Option("--out", "-o", callback=output_folder,
                                             help="Write table5.md and table5.json into this folder.")] = None,
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model (default: the shipped "
                                                    "negotiator_step).")] = None,
    engines: Annotated[str, typer.Option(help="Comma-separated engines: cpsat, astar.")] = "cpsat,astar",
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers.")] = 2,
    max_horizon: Annotated[int, typer.Option(min=1, help="CP-SAT's largest plan length.")] = 40,
    astar_timeout: Annotated[float, typer.Option(min=0.1, help="The explicit A*'s time budget per cell, "
                                                               "seconds.")] = 20.0,
    astar_memory: Annotated[float, typer.Option(min=64, help="The explicit A*'s peak memory budget, MiB.")] = 2048.0,
    as_json: Annotated[bool, typer.Option("--json", metavar="", help="Print JSON instead of the table.")] = False,
) -> None:
    """Table 5: planning effort by goal variables, heuristic (MaxQMD/TotalQMD) and mode."""
    from rich.progress import Progress

    from cpqplan.experiments.table5 import cell_text, markdown, paper_text, run_table5, table_rows

    from .common import _fail

    chosen = [e.strip() for e in engines.split(",") if e.strip()]
    unknown = [e for e in chosen if e not in ("cpsat", "astar")]
    if unknown or not chosen:
        raise typer.BadParameter(f"{engines!r}: use cpsat, astar or both, comma-separated", param_hint="--engines")
    try:
        rows = table_rows(model)
        with Progress(console=console, transient=True) as progress:
            task = progress.add_task("Table 5", total=len(rows) * 4 * len(chosen))

            def advance(cell) -> None:
                progress.update(task, advance=1, description=f"{cell.row.name} {cell.key} {cell.engine}")
            table = run_table5(model=model, engines=chosen, rows=rows, workers=workers, max_horizon=max_horizon,
                               astar_timeout=astar_timeout, astar_memory_mb=astar_memory, on_cell=advance)
        if out is not None:
            write_text(out / "table5.md", markdown(table))
            write_json(out / "table5.json", table.as_dict())
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(table.as_dict()))
        return
    view = Table(title="Table 5: planning effort (CP-SAT: seconds to the proven optimum; A*: states expanded)",
                 header_style="bold")
    for col in ("goal variables", "step", "mode", "heuristic", "paper (inferences)", *chosen, "plan"):
        view.add_column(col)
    for row in table.rows:
        for quantitative in (False, True):
            for heuristic in ("max", "total"):
                cells = [table.cell(row, quantitative, heuristic, e) for e in chosen]
                found = next((c.approach for c in cells if c is not None and c.length is not None), "-")
                view.add_row(", ".join(row.goal), row.step_height, "quant." if quantitative else "qual.",
                             "MaxQMD" if heuristic == "max" else "TotalQMD", paper_text(row, quantitative, heuristic),
                             *(cell_text(c) for c in cells), found)
    console.print(view)


@experiment_app.command("heights")
def heights_cmd(
    start: Annotated[float, typer.Option("--from", min=0.1, help="Lowest step height, cm.")] = 5.0,
    stop: Annotated[float, typer.Option("--to", min=0.1, help="Highest step height, cm.")] = 120.0,
    step: Annotated[float, typer.Option(min=0.1, help="Grid spacing, cm (each derived threshold is also "
                                                      "planned 1 cm either side).")] = 5.0,
    f_length: Annotated[float, typer.Option(min=1, help="Flipper length, cm.")] = 30.0,
    b_length: Annotated[float, typer.Option(min=1, help="Base length, cm.")] = 60.0,
    out: Annotated[Path | None, typer.Option("--out", "-o", callback=output_folder, help="Write heights.csv, "
                                             "heights.json and heights.png into this folder.")] = None,
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model.")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers (1: deterministic).")] = 1,
    max_horizon: Annotated[int, typer.Option(min=1, help="Largest plan length tried (the 'no plan' bound).")] = 40,
    jobs: Annotated[int, typer.Option(min=1, help="Heights planned at once (local processes).")] = 1,
    executor: ExecutorOpt = "processes",
    scheduler: SchedulerOpt = None,
) -> None:
    """The answer against the step height: it must change only at the derived thresholds."""
    from rich.progress import Progress

    from cpqplan.experiments.heights import Geometry, changes, csv_text, grid, plot, sweep

    from .common import _check_scheduler, _fail

    _check_scheduler(executor, scheduler)

    if stop < start:
        raise typer.BadParameter(f"--to {stop:g} is below --from {start:g}", param_hint="--to")
    geometry = Geometry(f_length, b_length)
    heights = grid(start, stop, step, geometry)
    try:
        with Progress(console=console, transient=True) as progress:
            task = progress.add_task("heights", total=len(heights))
            rows = sweep(heights, geometry, model=model, workers=workers, max_horizon=max_horizon,
                         on_row=lambda r: progress.update(task, advance=1, description=f"{r.height:g} cm"),
                         executor=executor, jobs=jobs, scheduler=scheduler)
        if out is not None:
            write_text(out / "heights.csv", csv_text(rows))
            write_json(out / "heights.json", {"format": "cpqplan.heights", "geometry": geometry.__dict__,
                                              "rows": [r.as_dict() for r in rows]})
            plot(rows, geometry, out / "heights.png")
    except Exception as exc:
        _fail(exc)
    t = geometry.thresholds
    view = Table(title=f"Step heights (F = {f_length:g} cm, L = {b_length:g} cm; thresholds "
                       f"{t.fall_prevention_above:g}, {t.approach1_up_to:g}, {t.approach2_up_to:g} cm)",
                 header_style="bold")
    for col in ("cm", "status", "transitions", "approach", "fall prevention", "expected", "s", "agrees"):
        view.add_column(col)
    for r in rows:
        view.add_row(f"{r.height:g}", r.status, "-" if r.length is None else str(r.length), str(r.approach or "-"),
                     "yes" if r.fall_prevention else "no",
                     f"{r.expected_approach or '-'}{' + FP' if r.expected_fall_prevention else ''}",
                     f"{r.seconds:.1f}", "yes" if r.agrees else "[red]NO[/]")
    console.print(view)
    console.print("outcome changes between: " + ", ".join(f"{a:g}-{b:g} cm" for a, b in changes(rows)))
    if not all(r.agrees for r in rows):
        raise typer.Exit(1)

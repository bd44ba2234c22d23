"""``cpqplan experiment``: the paper's tables reproduced from the shipped models."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

experiment_app = typer.Typer(no_args_is_help=True, help="Reproduce the seed paper's experiments.")
console = Console()


@experiment_app.command("table2")
def table2_cmd(
    out: Annotated[Path | None, typer.Option("--out", "-o", help="Write table2.md and table2.json into this "
                                              "folder.")] = None,
    model: Annotated[Path | None, typer.Option(help="A variant of the Negotiator model (default: the shipped "
                                                    "negotiator_step).")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers.")] = 2,
    max_horizon: Annotated[int, typer.Option(min=1, help="Largest plan length tried (the 'no plan' bound).")] = 40,
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of tables.")] = False,
) -> None:
    """Table 2: the plan each configuration gets (approach, fall prevention, initial turn)."""
    from cpqplan.experiments.table2 import CONFIGURATIONS, markdown, run_table2

    from .app import _fail

    try:
        with console.status("planning...", spinner="dots") as status:
            def progress(row) -> None:
                status.update(f"planned {row.config.name} ({row.seconds:.1f} s)")
            rows = run_table2(model=model, workers=workers, max_horizon=max_horizon, on_row=progress)
    except Exception as exc:
        _fail(exc)
    data = {"format": "cpqplan.table2", "rows": [r.as_dict() for r in rows]}
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        (out / "table2.md").write_text(markdown(rows))
        (out / "table2.json").write_text(json.dumps(data, indent=2) + "\n")
    if as_json:
        console.print_json(json.dumps(data))
        return
    table = Table(title="Table 2: the plan each configuration gets", header_style="bold")
    for col in ("quant.", "step", "start", "paper", "cpqplan", "transitions", "s", "valid", "agrees"):
        table.add_column(col)
    for r in rows:
        c = r.config
        table.add_row("yes" if c.quantitative else "no", c.step_height or "-", c.start, c.paper,
                      r.classification.label, "-" if r.length is None else str(r.length), f"{r.seconds:.2f}",
                      "-" if r.valid is None else "yes" if r.valid else "[red]NO[/]",
                      "yes" if r.agrees else "[red]NO[/]")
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

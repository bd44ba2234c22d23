"""``cpqplan explain MODEL``: why there is no plan (an irreducible core), or where a parameter's answer changes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.table import Table

from .common import JsonOpt, ModelArg, ProblemOpt, QuantOpt, ScenarioOpt, SemOpt, SetOpt, _fail, _load, _overrides

console = Console()
errors = Console(stderr=True)


def explain_cmd(
    model: ModelArg,
    scenario: ScenarioOpt = None,
    problem: ProblemOpt = None,
    set_: SetOpt = None,
    semantics: SemOpt = None,
    quantitative: QuantOpt = None,
    horizon: Annotated[int | None, typer.Option(min=0, metavar="N", help="Explain why no plan of at most N "
                                                "transitions exists (default: the scenario's, else 32).")] = None,
    parameter: Annotated[str | None, typer.Option(metavar="NAME", rich_help_panel="Boundary", help=(
        "Instead: find where this parameter's answer changes between --from and --to."))] = None,
    low: Annotated[str | None, typer.Option("--from", metavar="VALUE", rich_help_panel="Boundary",
                                            help="The interval's lower end, with its unit.")] = None,
    high: Annotated[str | None, typer.Option("--to", metavar="VALUE", rich_help_panel="Boundary",
                                             help="The interval's upper end, with its unit.")] = None,
    resolution: Annotated[str | None, typer.Option(metavar="VALUE", rich_help_panel="Boundary", help=(
        "How close to find the change (default: a thousandth of the interval)."))] = None,
    max_horizon: Annotated[int, typer.Option(min=0, metavar="N", rich_help_panel="Boundary", help=(
        "The longest plan each probe looks for."))] = 40,
    timeout: Annotated[float, typer.Option(min=0.001, metavar="SECONDS", help=(
        "Time for the whole explanation (the core stays sound when it runs out, but may not be irreducible)."
    ))] = 60.0,
    as_json: JsonOpt = False,
) -> None:
    """Why there is no plan: an irreducible set of the model's rules, forbidden regions, path conditions and
    initial and goal terms that rule every plan out, each with its file and line (docs/explain.md)."""
    from cpqplan.explain import boundary, explain
    from cpqplan.solve import solve

    overrides = _overrides(set_)
    if parameter is not None and (low is None or high is None):
        raise typer.BadParameter("--parameter needs --from and --to", param_hint="--parameter")
    try:
        if parameter is not None:
            def load(value: str):
                return _load(model, scenario, problem, {**overrides, parameter: value}, semantics, quantitative)

            found = boundary(load, lambda p: solve(p, max_horizon=max_horizon), parameter, low, high, resolution,
                             on_probe=lambda probe: errors.print(f"{parameter} = {probe.value}: {probe.status}",
                                                                 highlight=False))
        else:
            from cpqplan.shipped import resolve_model

            path = resolve_model(model)[0].resolve()
            shown = path.relative_to(Path.cwd()) if path.is_relative_to(Path.cwd()) else path
            why = explain(_load(model, scenario, problem, overrides, semantics, quantitative), horizon=horizon,
                          timeout=timeout, model_file=shown)
    except typer.BadParameter:
        raise
    except Exception as exc:
        _fail(exc)
    if parameter is not None:
        if as_json:
            console.print_json(json.dumps(found.to_dict()))
        else:
            console.print(found.sentence() + f" ({len(found.probes)} planner runs, {found.seconds:.1f} s)",
                          highlight=False)
        return
    if as_json:
        console.print_json(json.dumps(why.to_dict()))
        return
    if why.feasible:
        console.print(f"a plan of at most {why.horizon} transitions exists: nothing to explain", highlight=False)
        return
    proven = "irreducible" if why.irreducible else "not proven irreducible (the time ran out)"
    table = Table(title=f"No plan of at most {why.horizon} transitions because of these together ({proven})",
                  header_style="bold")
    for col in ("element", "what it says", "where", "without it alone"):
        table.add_column(col, overflow="fold")
    for r in why.reasons:
        fix = "still no plan" if r.correction is None else \
            f"a plan of {r.correction} transition{'' if r.correction == 1 else 's'}"
        table.add_row(f"{r.kind} {r.name}", r.text, r.where or "-", fix)
    console.print(table)
    console.print(f"{why.solves} CP-SAT solves, {why.seconds:.1f} s", highlight=False)

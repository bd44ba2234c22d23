"""The ``cpqplan`` command line: models, plan, simulate, validate.

Exit codes (README, "Exit codes"): a plan status maps to its own code (0 for SOLVED_OPTIMALLY);
bad input exits 2 (usage), 3 (model), 4 (problem) or 5 (plan or data file); an INVALID plan exits 6;
a failed write exits 8 and an unreachable Dask scheduler 9.
"""

from __future__ import annotations

import json
import sys
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.markup import escape
from rich.table import Table

from cpqplan.errors import CpqplanError, OutputError
from cpqplan.provenance import provenance, versions
from cpqplan.status import Status
from cpqplan.writing import write_json, write_text

from . import render
from .common import (
    STATE,
    ExecutorOpt,
    JsonOpt,
    ModelArg,
    ProblemOpt,
    QuantOpt,
    ScenarioOpt,
    SchedulerOpt,
    SemOpt,
    SetOpt,
    _check_scheduler,
    _fail,
    _load,
    _overrides,
    console,
    errors,
    invocation,
)
from .output import output_file

INVALID_PLAN_EXIT = 6
app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Qualitative planning with quantitative constraints.")
MAX_BEHAVIOURS = 1000  # simulate's default: a tree a terminal can show


class HeuristicChoice(StrEnum):
    max = "max"
    total = "total"
    zero = "zero"


def _horizon_line(solve: dict[str, Any]) -> None:
    """One line on stderr per solve of the horizon schedule, as it ends."""
    seconds = solve.get("seconds")
    took = "" if seconds is None else f" in {seconds:.2f} s"
    errors.print(f"horizon {solve['horizon']}: {solve['status']}{took}", highlight=False)


def _version(asked: bool) -> None:
    if asked:
        found = versions()
        console.print(f"cpqplan {found.pop('cpqplan')}", highlight=False)
        console.print(", ".join(f"{name} {v}" for name, v in found.items()), highlight=False)
        raise typer.Exit(0)


@app.callback()
def _main(debug: Annotated[bool, typer.Option("--debug", metavar="", help="Show tracebacks for errors.")] = False,
          version: Annotated[bool, typer.Option("--version", metavar="", callback=_version, is_eager=True,
                                                help="Print the versions of cpqplan and its solvers.")] = False,
          ) -> None:
    STATE["debug"] = debug


@app.command("params")
def params_cmd(model: ModelArg, set_: SetOpt = None, as_json: JsonOpt = False) -> None:
    """List a model's parameters (values with units, after --set; defaults as written) and its quantities
    (unit, resolution, landmarks with values). A parameter may take any value with its unit that keeps
    every quantity's landmarks in order (a value that does not is a model error, exit 3)."""
    from cpqplan.model.loader import load_model
    from cpqplan.shipped import resolve_model
    from cpqplan.units import shown

    try:
        path, label = resolve_model(model)
        compiled = load_model(path, overrides=_overrides(set_))
    except typer.BadParameter:
        raise
    except Exception as exc:
        _fail(exc)
    params = [{"name": name, "value": shown(compiled.parameters[name]), "default": str(p.default),
               "set": name in compiled.overrides, "doc": " ".join(p.doc.split())}
              for name, p in compiled.spec.parameters.items()]
    quantities = [{"name": q.name, "unit": q.unit, "resolution": q.resolution, "control": q.control,
                   "landmarks": {lm: v for lm, v in zip(q.landmarks, q.values, strict=True)}}
                  for q in compiled.quantities]
    if as_json:
        console.print_json(json.dumps({"format": "cpqplan.params", "model": compiled.name, "parameters": params,
                                       "quantities": quantities}))
        return
    table = Table(title=f"{label}: parameters", header_style="bold")
    for col in ("parameter", "value", "default", "description"):
        table.add_column(col, overflow="fold")
    for p in params:
        table.add_row(p["name"], p["value"] + (" (set)" if p["set"] else ""), p["default"], p["doc"])
    console.print(table)
    table = Table(title=f"{label}: quantities", header_style="bold")
    for col in ("quantity", "unit", "landmarks (values)"):
        table.add_column(col, overflow="fold")
    for q in quantities:
        marks = ", ".join(lm if v is None or abs(v) == float("inf") else f"{lm} {v:.4g}"
                          for lm, v in q["landmarks"].items())
        table.add_row(q["name"] + (" (control)" if q["control"] else ""), q["unit"], marks)
    console.print(table)


@app.command("models")
def models_cmd(as_json: JsonOpt = False) -> None:
    """List the shipped models and their scenarios."""
    from cpqplan.model.loader import load_spec
    from cpqplan.shipped import shipped_models

    try:
        rows = []
        for name, path in shipped_models().items():
            spec = load_spec(path)
            rows.append({"name": name, "doc": " ".join(spec.doc.split()),
                         "scenarios": list(spec.scenarios), "default": spec.default_scenario})
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(rows))
        return
    table = Table(title="Shipped models", header_style="bold")
    for col in ("model", "scenarios (default first)", "description"):
        table.add_column(col, overflow="fold")
    for row in rows:
        scen = sorted(row["scenarios"], key=lambda s: s != row["default"])
        table.add_row(row["name"], ", ".join(scen), render.first_sentence(row["doc"]))
    console.print(table)


class EngineChoice(StrEnum):
    cpsat = "cpsat"
    astar = "astar"
    bfs = "bfs"


class QmdChoice(StrEnum):
    none = "none"
    max = "max"
    total = "total"


def _horizon(text: str | None) -> int | str | None:
    if text is None or text == "auto":
        return text
    if not text.isdigit():
        raise typer.BadParameter(f"{text!r} is not a number of transitions or 'auto'", param_hint="--horizon")
    return int(text)


@app.command("plan")
def plan_cmd(
    ctx: typer.Context,
    model: ModelArg,
    scenario: ScenarioOpt = None,
    problem: ProblemOpt = None,
    set_: SetOpt = None,
    semantics: SemOpt = None,
    quantitative: QuantOpt = None,
    engine: Annotated[EngineChoice, typer.Option(rich_help_panel="Engine",
        help="cpsat (bounded-horizon CP-SAT model), astar (explicit A*) or bfs (explicit breadth-first).")
    ] = EngineChoice.cpsat,
    horizon: Annotated[str | None, typer.Option(rich_help_panel="Engine", metavar="N|auto",
        help="Plan length bound in transitions, or 'auto' (cpsat: grow the horizon; default: the scenario's, "
             "else auto).")] = None,
    max_horizon: Annotated[int, typer.Option(rich_help_panel="Engine", metavar="N", min=0,
                                             help="Largest horizon 'auto' tries.")] = 256,
    growth: Annotated[str, typer.Option(rich_help_panel="Engine", metavar="geometric|linear",
                                        help="How 'auto' grows the horizon: geometric (doubling) or linear.")
                      ] = "geometric",
    heuristic: Annotated[HeuristicChoice | None, typer.Option(rich_help_panel="Engine",
        help="astar: max (MaxQMD, admissible; the default), total (TotalQMD, not admissible), zero (uniform cost)."
    )] = None,
    qmd: Annotated[QmdChoice, typer.Option(rich_help_panel="Objective",
        help="cpsat: QMD to the goal as a secondary objective (summed over the steps before the goal).")
    ] = QmdChoice.none,
    min_actions: Annotated[bool, typer.Option("--min-actions", metavar="", rich_help_panel="Objective",
                                              help="cpsat: prefer fewer control changes.")] = False,
    gentle: Annotated[bool, typer.Option(
        "--gentle", metavar="", rich_help_panel="Objective",
        help="cpsat, last tie-break: controls as close to their initial values as possible.")] = False,
    closest: Annotated[bool, typer.Option(
        "--closest", metavar="", rich_help_panel="Objective",
        help="cpsat, fixed horizon: if the goal is out of reach, return the trajectory that ends closest to it "
             "(least TotalQMD at the horizon; --qmd max for MaxQMD).")] = False,
    enumerate_all: Annotated[bool, typer.Option(
        "--all", metavar="", rich_help_panel="Objective",
        help="cpsat: list every plan of the minimal length.")] = False,
    count: Annotated[bool, typer.Option("--count", metavar="", rich_help_panel="Objective",
                                        help="cpsat: count the plans of the minimal length.")] = False,
    workers: Annotated[int, typer.Option(rich_help_panel="Engine", metavar="N", min=1,
                                         help="cpsat worker threads (1: the same plan on any machine).")] = 1,
    seed: Annotated[int, typer.Option(rich_help_panel="Engine", metavar="S",
                                      help="cpsat random seed (reproducible with --workers 1).")] = 0,
    transitions: Annotated[str | None, typer.Option(rich_help_panel="Engine", metavar="clauses|table",
        help="cpsat transition encoding: clauses (default) or table.")] = None,
    timeout: Annotated[float | None, typer.Option(rich_help_panel="Limits", metavar="SECONDS", min=0,
                                                  help="Seconds before giving up (status TIMEOUT).")] = None,
    max_expansions: Annotated[int | None, typer.Option(rich_help_panel="Limits", metavar="N", min=1,
                                                       help="astar/bfs expansion budget.")] = None,
    max_memory: Annotated[float | None, typer.Option(rich_help_panel="Limits", metavar="MIB",
        min=1, help="astar/bfs: peak memory budget in MiB (status MEMOUT).")] = None,
    verbose: Annotated[bool, typer.Option("--verbose", metavar="", rich_help_panel="Output",
                                          help="cpsat: print the solver's search log.")] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", metavar="", rich_help_panel="Output",
                                        help="No progress lines (on stderr).")] = False,
    out: Annotated[Path | None, typer.Option("--out", "-o", rich_help_panel="Output", metavar="FILE",
                                             callback=output_file, help="Write the plan JSON here.")] = None,
    validate: Annotated[bool, typer.Option(
        "--validate", metavar="", rich_help_panel="Output",
        help="Check the plan with the independent validator.")] = False,
    as_json: JsonOpt = False,
) -> None:
    """Find a shortest plan from the initial state to the goal."""
    from cpqplan.engines import cpsat
    from cpqplan.solve import solve
    from cpqplan.validate import validate_plan

    if growth not in ("geometric", "linear"):
        raise typer.BadParameter(f"{growth!r}: use geometric or linear", param_hint="--growth")
    if transitions not in (None, "table", "clauses"):
        raise typer.BadParameter(f"{transitions!r}: use clauses or table", param_hint="--transitions")
    encoding = {"transitions": transitions} if transitions else {}  # else the engine's default
    bound = _horizon(horizon)
    if (enumerate_all or count or closest or qmd != QmdChoice.none or min_actions or gentle) \
            and engine != EngineChoice.cpsat:
        raise typer.BadParameter("--all, --count, --closest, --qmd, --min-actions and --gentle need --engine cpsat")
    if closest and bound in (None, "auto"):
        raise typer.BadParameter("--closest needs a fixed --horizon N", param_hint="--closest")
    if closest and (enumerate_all or count):
        raise typer.BadParameter("--all and --count count plans that reach the goal, so not with --closest",
                                 param_hint="--closest")
    if engine == EngineChoice.cpsat and (max_expansions is not None or max_memory is not None):
        raise typer.BadParameter("--max-expansions and --max-memory bound the explicit engines: use "
                                 "--engine astar or bfs", param_hint="--engine")
    if engine != EngineChoice.astar and heuristic is not None:
        raise typer.BadParameter("--heuristic is the astar engine's", param_hint="--heuristic")
    started = time.monotonic()  # --timeout covers the whole command: loading the model too
    try:
        prob = _load(model, scenario, problem, _overrides(set_), semantics, quantitative)
        left = None if timeout is None else max(timeout - (time.monotonic() - started), 0.0)
        result = solve(prob, engine=engine.value, horizon=bound, max_horizon=max_horizon, growth=growth,
                       heuristic=(heuristic or HeuristicChoice.max).value, qmd=qmd.value, min_actions=min_actions,
                       gentle=gentle, closest=closest, workers=workers, seed=seed, timeout=left,
                       max_expansions=max_expansions, max_memory_mb=max_memory, verbose=verbose,
                       progress=None if quiet else _horizon_line, **encoding)
        verdict = None
        if validate and result.plan is not None:  # a closest approach is checked as a trajectory
            verdict = validate_plan(prob, result.plan, reach_goal=not result.stats.get("closest_approach", False))
        plans = []
        if (enumerate_all or count) and result.plan is not None:
            left = None if timeout is None else max(timeout - (time.monotonic() - started), 0.001)
            number, plans, complete = cpsat.count_plans(prob, result.plan.length, collect=enumerate_all,
                                                        options=cpsat.SolverOptions(timeout=left, **encoding))
            result.stats["plans_of_minimal_length"] = number
            result.stats["plans_counted_in_full"] = complete
    except typer.BadParameter:
        raise
    except Exception as exc:
        _fail(exc)
    data = result.plan.to_dict(result.status, result.stats) if result.plan else {
        "format": "cpqplan.result", "status": result.status.value, "reason": result.reason, "stats": result.stats}
    data["provenance"] = {**invocation(ctx), **data.get("provenance", provenance())}
    if verdict is not None:
        data["validation"] = verdict.to_dict()
    if enumerate_all:
        data["all_plans"] = [p.to_dict()["states"] for p in plans]
    if as_json:
        console.print_json(json.dumps(data))
    else:
        render.print_result(console, result)
        for i, p in enumerate(plans, 1):
            console.print(render.plan_table(p, f"Plan {i} of {len(plans)}"))
        if "plans_of_minimal_length" in result.stats:
            stopped = "" if result.stats["plans_counted_in_full"] else "at least "
            console.print(f"plans of length {result.plan.length}: {stopped}{result.stats['plans_of_minimal_length']}"
                          + ("" if not stopped else " (the count stopped at the time-out)"))
        if verdict is not None:
            console.print(f"validator: {verdict}")
    if verdict is not None and not verdict.valid:
        errors.print("[bold red]internal error:[/bold red] the engine returned a plan the validator rejects: "
                     + escape(str(verdict)))
        raise typer.Exit(Status.INTERNAL_ERROR.exit_code)
    if out is not None and result.plan is not None:
        try:
            write_json(out, data)
        except OutputError as exc:
            _fail(exc)
    missed = result.stats.get("closest_approach", False)  # a trajectory, not a plan: no plan within the horizon
    raise typer.Exit(Status.UNSOLVABLE_INCOMPLETELY.exit_code if missed else result.status.exit_code)


@app.command("simulate")
def simulate_cmd(
    model: ModelArg,
    depth: Annotated[int, typer.Option("--depth", "-d", min=0, help="Longest behaviour, in transitions.")] = 20,
    scenario: ScenarioOpt = None,
    problem: ProblemOpt = None,
    set_: SetOpt = None,
    semantics: SemOpt = None,
    quantitative: QuantOpt = None,
    hold_controls: Annotated[bool, typer.Option("--hold-controls/--free-controls", metavar="",
                                                help="Keep every control "
                                                "quantity at its initial value (QSIM under one action), or let "
                                                "the controls move too.")] = True,
    max_behaviours: Annotated[int, typer.Option(min=1, help="Stop after this many behaviours (and say so).")
                              ] = MAX_BEHAVIOURS,
    as_json: JsonOpt = False,
) -> None:
    """List every behaviour from the initial state up to a depth (as a tree)."""
    from cpqplan.engines.explicit import simulate

    try:
        prob = _load(model, scenario, problem, _overrides(set_), semantics, quantitative)
        sim = simulate(prob, depth, hold_controls=hold_controls, max_behaviours=max_behaviours)
    except typer.BadParameter:
        raise
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps({
            "format": "cpqplan.simulation", "count": len(sim.behaviours), "ends": sim.counts(),
            "states_generated": sim.states_generated, "truncated": sim.truncated,
            "behaviours": [{"end": b.end, "length": b.plan.length, "states": b.plan.to_dict()["states"]}
                           for b in sim.behaviours]}))
    else:
        render.print_simulation(console, sim)
    if sim.truncated:
        errors.print(f"stopped at {max_behaviours} behaviours (--max-behaviours): there may be more")


@app.command("validate")
def validate_cmd(
    model: ModelArg,
    plan_file: Annotated[Path, typer.Argument(help="A plan JSON file (from `cpqplan plan --out`).")],
    scenario: ScenarioOpt = None,
    problem: ProblemOpt = None,
    set_: SetOpt = None,
    semantics: SemOpt = None,
    quantitative: QuantOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Check a plan file against a problem (the model, its scenario and the options given here, never the
    plan's own claims): VALID, or INVALID with the first broken rule (exit 6)."""
    from cpqplan.plan import read_plan_file
    from cpqplan.validate import validate_plan

    try:
        data = read_plan_file(plan_file)
        prob = _load(model, scenario, problem, _overrides(set_), semantics, quantitative)
        verdict = validate_plan(prob, data)
    except typer.BadParameter:
        raise
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps(verdict.to_dict()))
    else:
        console.print(str(verdict), highlight=False)
    raise typer.Exit(0 if verdict.valid else INVALID_PLAN_EXIT)


def _cell(value: object) -> str:
    return "-" if value is None else str(value)


@app.command("sweep")
def sweep_cmd(
    model: ModelArg,
    horizons: Annotated[str, typer.Option(help="Horizons: START:STOP[:STEP] (inclusive) or a list 4,8,16.")],
    scenario: ScenarioOpt = None,
    set_: Annotated[list[str] | None, typer.Option("--set", help="NAME=V1,V2,... : one configuration per "
                                                   "combination of values. Repeatable.")] = None,
    engine: Annotated[EngineChoice, typer.Option(help="cpsat, astar or bfs.")] = EngineChoice.cpsat,
    semantics: SemOpt = None,
    quantitative: QuantOpt = None,
    jobs: Annotated[int | None, typer.Option(min=1, help="Parallel processes (default: all cores).")] = None,
    workers: Annotated[int, typer.Option(min=1, help="CP-SAT workers per job.")] = 1,
    timeout: Annotated[float | None, typer.Option(min=0, help="Seconds per solve.")] = None,
    csv_out: Annotated[Path | None, typer.Option("--csv", callback=output_file, help="Write the rows as CSV.")] = None,
    plot_out: Annotated[Path | None, typer.Option("--plot", callback=output_file,
                                                  help="Plot solve time and status against horizon.")] = None,
    executor: ExecutorOpt = "processes",
    scheduler: SchedulerOpt = None,
    as_json: JsonOpt = False,
) -> None:
    """Solve at every horizon (and parameter combination), in parallel processes (or on Dask)."""
    from cpqplan.experiments.sweep import parse_horizons, plot, sweep, write_csv
    from cpqplan.shipped import resolve_model

    _check_scheduler(executor, scheduler)

    try:
        values = parse_horizons(horizons)
    except ValueError as exc:
        raise typer.BadParameter(str(exc), param_hint="--horizons") from exc
    sets = {}
    for item in set_ or []:
        name, sep, rest = item.partition("=")
        if not sep or not rest.strip():
            raise typer.BadParameter(f"{item!r} is not NAME=V1,V2,...", param_hint="--set")
        sets[name.strip()] = [v.strip() for v in rest.split(",") if v.strip()]
    try:
        path, label = resolve_model(model)
        first = {k: v[0] for k, v in sets.items()}
        for name, choices in sets.items():  # fail early: every value, each beside the others' first
            for value in choices:
                _load(model, scenario, None, {**first, name: value}, semantics, quantitative)
        rows = sweep(path, values, sets=sets, scenario=scenario, engine=engine.value, jobs=jobs, workers=workers,
                     timeout=timeout, semantics=semantics.value if semantics else None, quantitative=quantitative,
                     progress=not as_json, executor=executor, scheduler=scheduler)
        if csv_out is not None:
            write_csv(rows, csv_out)
        if plot_out is not None:
            plot(rows, plot_out, title=f"{label}: {engine.value}")
    except Exception as exc:
        _fail(exc)
    if as_json:
        console.print_json(json.dumps([r.flat() for r in rows]))
        return
    table = Table(title=f"sweep of {label} ({engine.value})", header_style="bold")
    cells = []
    for r in rows:
        objective = ", ".join(f"{k} {v}" for k, v in r.objective.items() if k != "length") or "-"
        cells.append([*r.config.values(), str(r.horizon),
                      render.short_status(r.status) + (f" ({r.error})" if r.error else ""), _cell(r.length),
                      objective, f"{r.seconds:.3f}", _cell(r.branches), _cell(r.conflicts), _cell(r.expanded)])
    heads = (*sets, "horizon", "status", "length", "objective", "time (s)", "branches", "conflicts", "expanded")
    keep = [k for k, head in enumerate(heads) if k < len(sets) + 3 or any(c[k] != "-" for c in cells)]
    for k in keep:
        table.add_column(heads[k], overflow="fold")
    for c in cells:
        table.add_row(*(c[k] for k in keep))
    console.print(table)


@app.command("import-aspqsim")
def import_aspqsim_cmd(
    db: Annotated[Path, typer.Argument(help="ASPQSIM database facts (db_NAME.lp).")],
    goals: Annotated[Path, typer.Argument(help="ASPQSIM initial state and goal facts (goals_NAME.lp).")],
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_file, help="The cpqplan model file to write.")],
) -> None:
    """Convert an ASPQSIM model into a cpqplan model (kuipers semantics)."""
    from cpqplan.importers.aspqsim import import_aspqsim
    from cpqplan.model.compiled import compile_model
    from cpqplan.model.loader import dump_yaml

    try:
        spec = import_aspqsim(db, goals)
        compile_model(spec, source=str(db))  # the result must load
        text = dump_yaml(spec)
        write_text(out, text)
    except Exception as exc:
        _fail(exc)
    console.print(f"wrote {out}: {len(spec.quantities)} quantities, {len(spec.rules)} rules", highlight=False)


@app.command("generate")
def generate_cmd(
    family: Annotated[str, typer.Argument(help="Model family: tanks (the N-tank cascade).")],
    size: Annotated[int, typer.Argument(min=1, help="Its size (number of tanks).")],
    out: Annotated[Path, typer.Option("--out", "-o", callback=output_file, help="The model file to write.")],
    quantitative: Annotated[bool, typer.Option("--quantitative/--qualitative", metavar="",
                                               help="The scenario's numeric layer.")] = False,
) -> None:
    """Write a generated model of any size (for scaling measurements)."""
    from cpqplan.generators import tanks
    from cpqplan.model.loader import dump_yaml

    if family != "tanks":
        raise typer.BadParameter(f"unknown family {family!r} (known: tanks)", param_hint="FAMILY")
    try:
        write_text(out, dump_yaml(tanks(size, quantitative=quantitative)))
    except CpqplanError as exc:
        _fail(exc)
    console.print(f"wrote {out}", highlight=False)


def _register_subcommands() -> None:
    from . import robot_experiments  # noqa: F401  (registers `experiment learning` and `envelope`)
    from .climb import climb_cmd
    from .experiment import experiment_app
    from .explain import explain_cmd
    from .run import run_cmd

    app.add_typer(experiment_app, name="experiment")
    app.command("climb")(climb_cmd)
    app.command("run")(run_cmd)
    app.command("explain")(explain_cmd)


_register_subcommands()


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()

"""What every command shares: the consoles, the common options, the error path (exit codes: README, "Exit
codes"), loading a problem, and the record of the command line that ran."""

from __future__ import annotations

import re
import shlex
import traceback
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape

from cpqplan.errors import CpqplanError, OutputError
from cpqplan.status import Status

EXECUTION_FAILED = 7  # the plan was executed and the plant did not reach the goal (README, exit codes)

console = Console()
errors = Console(stderr=True)
STATE = {"debug": False}
class SemanticsChoice(StrEnum):
    bratko = "bratko"
    kuipers = "kuipers"


ModelArg = Annotated[str, typer.Argument(metavar="MODEL",
                                         help="A model file, or the name of a shipped model (see `cpqplan models`).")]
ScenarioOpt = Annotated[str | None, typer.Option("--scenario", "-s", metavar="NAME", rich_help_panel="Problem",
                                                 help="Scenario of the model to use (default: "
                                                 "the model's default scenario).")]
ProblemOpt = Annotated[Path | None, typer.Option("--problem", metavar="FILE", rich_help_panel="Problem",
                                                 help="A problem file (initial, goal, path, options) "
                                                 "instead of a scenario.")]
SetOpt = Annotated[list[str] | None, typer.Option("--set", metavar="NAME=VALUE", rich_help_panel="Problem",
                                                  help="Override a parameter: NAME=VALUE with a unit, "
                                                  "e.g. --set h=20cm or --set h=0.2m. Repeatable.")]
SemOpt = Annotated[SemanticsChoice | None, typer.Option("--semantics", rich_help_panel="Problem",
                                                        help="Transition semantics (default: the "
                                                        "scenario's, else bratko).")]
QuantOpt = Annotated[bool | None, typer.Option("--quantitative/--qualitative", metavar="", rich_help_panel="Problem",
                                               help="Switch the numeric layer on "
                                               "or off (default: the scenario's).")]
JsonOpt = Annotated[bool, typer.Option("--json", metavar="", rich_help_panel="Output",
                                       help="Print JSON instead of tables.")]


def _executor_kind(value: str) -> str:
    from cpqplan.jobs import KINDS

    if value not in KINDS:
        raise typer.BadParameter(f"{value!r}: choose one of {', '.join(KINDS)}")
    return value


ExecutorOpt = Annotated[str, typer.Option("--executor", callback=_executor_kind, help="Where the jobs run: serial, "
                                          "processes (local, --jobs of them) or dask (--scheduler).")]
SchedulerOpt = Annotated[str | None, typer.Option("--scheduler", help="Dask scheduler address, tcp://HOST:PORT "
                                                  "(with --executor dask).")]


def _check_scheduler(executor: str, scheduler: str | None) -> None:
    if executor == "dask" and not scheduler:
        raise typer.BadParameter("--executor dask needs --scheduler tcp://HOST:PORT", param_hint="--scheduler")
    if scheduler and not re.fullmatch(r"([a-z]+://)?[^\s:/]+:\d{1,5}", scheduler):
        raise typer.BadParameter(f"{scheduler!r} is not an address like tcp://HOST:PORT", param_hint="--scheduler")


def _plain(value: Any) -> Any:
    if isinstance(value, str | int | float | bool | type(None)):
        return value
    return [str(x) for x in value] if isinstance(value, list | tuple) else str(value)


def invocation(ctx: typer.Context) -> dict[str, Any]:
    """For an output file: the command line as given (an equivalent one: the arguments and the options set on
    it, in the command's order) and every option's value, given or default."""
    words = [f"cpqplan {ctx.info_name}"]
    for param in ctx.command.params:
        source = ctx.get_parameter_source(param.name) if param.name else None
        if source is None or source.name != "COMMANDLINE":  # click's ParameterSource, wherever typer keeps it
            continue
        value = ctx.params[param.name]
        if param.param_type_name == "argument":
            words.append(str(value))
        elif isinstance(value, bool):
            words.append(param.opts[0] if value else (param.secondary_opts or param.opts)[0])
        else:
            for item in value if isinstance(value, list | tuple) else [value]:
                words += [param.opts[0], str(item)]
    return {"command": " ".join(shlex.quote(w) if i else w for i, w in enumerate(words)),
            "arguments": {k: _plain(v) for k, v in ctx.params.items()}}


def _overrides(items: list[str] | None) -> dict[str, str]:
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise typer.BadParameter(f"{item!r} is not NAME=VALUE (e.g. h=20cm)", param_hint="--set")
        out[name.strip()] = value.strip()
    return out


def _fail(exc: BaseException) -> None:
    if isinstance(exc, OSError):  # a file the library writes (rollouts, plots, reports)
        exc = OutputError(exc.strerror or str(exc), source=exc.filename and str(exc.filename))
    if isinstance(exc, CpqplanError):
        errors.print(f"[bold red]{exc.kind}:[/bold red] {escape(exc.message())}", highlight=False, soft_wrap=True)
        code = exc.exit_code
    else:
        errors.print(f"[bold red]internal error:[/bold red] {type(exc).__name__}: {escape(str(exc))}", highlight=False)
        code = Status.INTERNAL_ERROR.exit_code
    if STATE["debug"]:
        errors.print(traceback.format_exc(), highlight=False, markup=False)
    raise typer.Exit(code)


def _load(model: str, scenario: str | None, problem: Path | None, overrides: dict[str, str],
          semantics: SemanticsChoice | None, quantitative: bool | None, horizon: int | None = None):
    from cpqplan.model.problem import load_problem
    from cpqplan.shipped import resolve_model

    path, label = resolve_model(model)
    return load_problem(path, scenario, problem_file=problem, overrides=overrides,
                        semantics=semantics.value if semantics else None, quantitative=quantitative,
                        horizon=horizon, source=label)

"""Planning problems: a compiled model plus initial state, goal, path constraints and options.

Values are written ``MAG/DIR``: ``top/std``, ``zero..top/inc``, ``top`` (direction free),
``[zero, top)/{inc, std}`` (a range of magnitudes, a set of directions), ``*/std`` (any magnitude).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, get_args

from .. import arguments
from ..errors import ArgumentError, ModelError, ProblemError
from . import conditions
from .compiled import CompiledModel, compile_model
from .loader import load_spec
from .quantity import Quantity
from .spec import Model as ModelSpec
from .spec import Scenario, Value

Semantics = Literal["bratko", "kuipers"]
ALL_DIRS = frozenset({-1, 0, 1})
PROBLEM = "a Problem (cpqplan.load_problem)"  # how argument errors say where a problem comes from
_RANGE = re.compile(r"^([\[(])\s*([^,\s]+)\s*,\s*([^,\s\])]+)\s*([\])])$")


@dataclass(frozen=True)
class ValueSet:
    """Allowed magnitudes and directions of one quantity."""

    mags: frozenset[int]
    dirs: frozenset[int] = ALL_DIRS

    def contains(self, q: int, d: int) -> bool:
        return q in self.mags and d in self.dirs


def parse_value(text: str, qty: Quantity) -> ValueSet:
    """Parse ``MAG[/DIR]`` for ``qty``; raises ValueError naming the problem."""
    text = str(text).strip()
    mag_text, _, dir_text = text.partition("/")
    mag_text, dir_text = mag_text.strip(), dir_text.strip()
    mags = _parse_mags(mag_text, qty)
    dirs = ALL_DIRS
    if dir_text:
        names = [n.strip() for n in dir_text.strip("{}").split(",")]
        unknown = [n for n in names if n not in conditions.DIRECTIONS]
        if unknown:
            raise ValueError(f"unknown direction {unknown[0]!r} (use inc, std or dec)")
        dirs = frozenset(conditions.DIRECTIONS[n] for n in names)
    mags = frozenset(q for q in mags if qty.reachable(q))
    if not mags:
        raise ValueError(f"{text!r} names no reachable magnitude of {qty.name!r}")
    if qty.discrete:
        dirs = dirs & {0}
        if not dirs:
            raise ValueError(f"{qty.name!r} is discrete: its direction is always std")
    return ValueSet(mags, dirs)


def _landmark(qty: Quantity, name: str) -> int:
    if not qty.has_landmark(name):
        raise ValueError(f"quantity {qty.name!r} has no landmark {name!r} (landmarks: {', '.join(qty.landmarks)})")
    return qty.landmark_index(name)


def _parse_mags(text: str, qty: Quantity) -> frozenset[int]:
    if text in ("", "*"):
        return frozenset(range(qty.top + 1))
    match = _RANGE.match(text)
    if match:
        lo = 2 * _landmark(qty, match.group(2)) + (match.group(1) == "(")
        hi = 2 * _landmark(qty, match.group(3)) - (match.group(4) == ")")
        if lo > hi:
            raise ValueError(f"the range {text!r} is empty")
        return frozenset(range(lo, hi + 1))
    if ".." in text:
        a, b = (part.strip() for part in text.split("..", 1))
        ka, kb = _landmark(qty, a), _landmark(qty, b)
        if kb != ka + 1:
            raise ValueError(f"{text!r}: {a} and {b} are not adjacent landmarks (write a range like [{a}, {b}])")
        return frozenset({2 * ka + 1})
    return frozenset({2 * _landmark(qty, text)})


@dataclass(frozen=True)
class Problem:
    model: CompiledModel
    initial: dict[int, ValueSet]
    goal: dict[int, ValueSet]
    always: tuple[conditions.Condition, ...] = ()
    never: tuple[conditions.Condition, ...] = ()
    sometime: tuple[conditions.Condition, ...] = ()
    semantics: Semantics = "bratko"
    quantitative: bool = True
    horizon: int | None = None
    scenario: str | None = None
    spec: Scenario = field(default_factory=Scenario)
    origin: str | None = None  # the problem file, when the scenario came from one

    @property
    def overrides(self) -> Mapping[str, Value]:
        """The parameters the model was compiled with (the scenario's ``set`` and the caller's), which
        plan files record."""
        return self.model.overrides

    def initial_error(self, explanation: str | None = None) -> ProblemError:
        """The error for an initial state no state fits: ``explanation`` of the rule it breaks, or (None)
        that its values pass the rules but no numeric witnesses fit them. It names the problem file, or
        the model's scenario."""
        source, field = (self.origin, "initial") if self.origin else (
            self.model.source, f"scenarios.{self.scenario}.initial" if self.scenario else "initial")
        reason = explanation or ("no numeric witness values fit the initial state (its landmark values and "
                                 "the sum/minus/mult constraints conflict)")
        return ProblemError(reason, source=source, field=field)

    def goal_holds(self, state: tuple[tuple[int, int], ...]) -> bool:
        return all(vs.contains(*state[i]) for i, vs in self.goal.items())


def build_problem(model: CompiledModel, scenario: Scenario, *, semantics: Semantics | None = None,
                  quantitative: bool | None = None, horizon: int | None = None,
                  origin: str | None = None) -> Problem:
    """Resolve a scenario against a compiled model; raises ProblemError naming field and reason.
    The model must be compiled with the scenario's ``set`` (``load_problem`` does that); ``origin`` is
    the problem file the scenario came from, which errors then name."""
    if semantics is not None and semantics not in get_args(Semantics):
        raise ArgumentError(f"{semantics!r}: choose one of {', '.join(get_args(Semantics))}", field="semantics")
    if horizon is not None:
        arguments.horizon("horizon", horizon, auto=False)
    arguments.flag("quantitative", quantitative)
    source = origin or model.source
    label = "" if origin else f"scenarios.{scenario.name}" if scenario.name else "problem"

    def at(*parts: str) -> str:
        return ".".join(part for part in (label, *parts) if part)

    def values(mapping: Mapping[str, str], part: str) -> dict[int, ValueSet]:
        out = {}
        for name, text in mapping.items():
            if name not in model.index:
                raise ProblemError(f"unknown quantity {name!r}", source=source, field=at(part, name))
            try:
                out[model.index[name]] = parse_value(text, model.quantity(name))
            except ValueError as exc:
                raise ProblemError(str(exc), source=source, field=at(part, name)) from exc
        return out

    def conds(texts: list[str], part: str) -> tuple[conditions.Condition, ...]:
        out = []
        for i, text in enumerate(texts):
            try:
                out.append(model.condition(text, field_path=at("path", f"{part}[{i}]")))
            except ModelError as exc:
                raise ProblemError(exc.reason, source=source, field=exc.field) from exc
        return tuple(out)

    if not scenario.goal:
        raise ProblemError("the goal is empty", source=source, field=at("goal"))
    unset = sorted(set(scenario.set) - set(model.overrides))
    if unset:
        raise ProblemError(f"the model was compiled without the scenario's parameters ({', '.join(unset)}): "
                           "compile it with them, or use cpqplan.load_problem", source=source, field=at("set"))
    opts = scenario.options
    if opts.horizon is not None and not 0 <= opts.horizon <= arguments.MAX_HORIZON:
        raise ProblemError(f"{opts.horizon}: a number of transitions from 0 to {arguments.MAX_HORIZON}",
                           source=source, field=at("options", "horizon"))
    return Problem(
        model=model,
        initial=values(scenario.initial, "initial"),
        goal=values(scenario.goal, "goal"),
        always=conds(scenario.path.always, "always"),
        never=conds(scenario.path.never, "never"),
        sometime=conds(scenario.path.sometime, "sometime"),
        semantics=semantics or opts.semantics,
        quantitative=opts.quantitative if quantitative is None else quantitative,
        horizon=opts.horizon if horizon is None else horizon,
        scenario=scenario.name or None,
        spec=scenario,
        origin=origin,
    )


def select_scenario(spec: ModelSpec, name: str | None, source: str | None = None) -> Scenario:
    if name is None:
        name = spec.default_scenario or (next(iter(spec.scenarios)) if spec.scenarios else None)
    if name is None:
        raise ProblemError("the model has no scenarios: give a problem file", source=source, field="scenarios")
    if name not in spec.scenarios:
        known = ", ".join(spec.scenarios) or "none"
        raise ProblemError(f"no scenario named {name!r} (scenarios: {known})", source=source, field="scenarios")
    return spec.scenarios[name]


def load_problem(model_path: str | Path, scenario: str | None = None, *, problem_file: str | Path | None = None,
                 overrides: Mapping[str, Value] | None = None, semantics: Semantics | None = None,
                 quantitative: bool | None = None, horizon: int | None = None,
                 source: str | None = None) -> Problem:
    """Load a model file and one of its scenarios (or a separate problem file) as a Problem.

    ``source`` is how messages name the model (default: the path as given).
    """
    source = source or str(model_path)
    spec = load_spec(model_path, source=source)
    if problem_file is not None and scenario is not None:
        raise ProblemError("give a scenario or a problem file, not both", source=str(problem_file),
                           field=f"scenario {scenario!r}")
    try:
        chosen = (_scenario_from_file(Path(problem_file)) if problem_file is not None
                  else select_scenario(spec, scenario, source))
    except ProblemError:
        compile_model(spec, overrides, source=source)  # a broken model is reported first
        raise
    merged = {**chosen.set, **(overrides or {})}
    model = compile_model(spec, merged, source=source)
    return build_problem(model, chosen, semantics=semantics, quantitative=quantitative, horizon=horizon,
                         origin=None if problem_file is None else str(problem_file))


def _scenario_from_file(path: Path) -> Scenario:
    from pydantic import ValidationError

    from .loader import read_yaml, validation_details

    data = read_yaml(path, error=ProblemError, what="a problem file must be a YAML mapping (initial:, goal:, ...)")
    data.setdefault("name", path.stem)
    data.pop("model", None)
    try:
        return Scenario.model_validate(data)
    except ValidationError as exc:
        raise ProblemError("the problem file does not follow the schema", source=str(path),
                           details=validation_details(exc)) from exc


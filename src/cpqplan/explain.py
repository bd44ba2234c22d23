"""Why a problem has no plan, named as the model file names it; and where a parameter's answer changes.

`explain` runs the CP-SAT engine's irreducible core (`cpqplan.engines.cpsat.explain`) at a horizon and names
each element of it: the rule with its precondition and constraints, the forbidden region, the path
condition, the initial or goal term as the scenario writes it, each with the file and line it comes from
(found in the YAML's own node marks; a rule a base model (`extends`) gives is named without a line). Per
element it says whether leaving it out alone gives a plan, and how long.

`boundary` finds where a numeric parameter's answer changes: the planner is run at the two ends of an
interval and then by bisection, to a resolution, and the values that have a plan are reported as an
interval ("a plan up to h_step = 52.3 cm"). It assumes one change in the interval (bisection finds one of
them where there are several) and says which end has the plans.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .arguments import positive
from .engines.cpsat.explain import DEFAULT_TIMEOUT, explain_core
from .errors import ArgumentError
from .model.problem import Problem
from .status import Status
from .units import registry

DEFAULT_HORIZON = 32  # transitions, when neither the caller nor the scenario gives one
MAX_PROBES = 40  # planner runs of one boundary search


@dataclass
class Reason:
    """One element of the core."""

    kind: str  # rule, transition rule, forbidden, always, never, sometime, initial, goal
    name: str
    text: str
    where: str | None  # FILE:LINE, where the file says it
    correction: int | None = None  # the length of the plan leaving this element out alone gives (None: none)


@dataclass
class Explanation:
    """The outcome of `explain`."""

    model: str
    scenario: str | None
    horizon: int
    feasible: bool  # a plan of length <= horizon exists: nothing to explain
    reasons: list[Reason] = field(default_factory=list)
    irreducible: bool = False
    stopped: bool = False  # the time limit ended the search
    solves: int = 0
    seconds: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"format": "cpqplan.explanation", **asdict(self)}


def _lines(path: Path) -> dict[tuple, int]:
    """Line (1-based) of each node of the YAML file by its path of keys and indices."""
    try:
        root = yaml.compose(path.read_text())
    except (OSError, yaml.YAMLError):
        return {}
    out: dict[tuple, int] = {}

    def walk(node: Any, at: tuple) -> None:
        out[at] = node.start_mark.line + 1
        if isinstance(node, yaml.MappingNode):
            for key, value in node.value:
                walk(value, (*at, key.value))
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, (*at, i))

    if root is not None:
        walk(root, ())
    return out


def _constraint_text(con: Any) -> str:
    """A constraint as the model file heads it (``sum(a, b, c)``; correspondences and points left out)."""
    dumped = con.model_dump() if hasattr(con, "model_dump") else con
    if isinstance(dumped, dict) and len(dumped) == 1:
        (head, body), = dumped.items()
        return f"require {body}" if head == "require" else str(head)
    return str(dumped)


def _describe(problem: Problem, key: tuple, lines: dict[tuple, int], where_file: str | None,
              scenario_lines: dict[tuple, int], scenario_file: str | None, scenario_at: tuple) -> Reason:
    spec = problem.model.spec
    kind = key[0]

    def at(table: dict[tuple, int], path: tuple, file: str | None) -> str | None:
        return f"{file}:{table[path]}" if file is not None and path in table else None

    if kind == "rule":
        i, rule = next((i, r) for i, r in enumerate(spec.rules) if r.name == key[1])
        body = "; ".join(_constraint_text(c) for c in rule.constraints)
        label = "transition rule" if rule.transition else "rule"
        return Reason(label, rule.name, f"when {rule.when}: {body}" if rule.when != "true" else body,
                      at(lines, ("rules", i), where_file))
    if kind == "forbidden":
        i, region = next((i, f) for i, f in enumerate(spec.forbidden) if f.name == key[1])
        return Reason("forbidden", region.name, f"never {region.when}", at(lines, ("forbidden", i), where_file))
    if kind in ("always", "never", "sometime"):
        text = getattr(problem.spec.path, kind)[key[1]]
        return Reason(kind, f"{kind}[{key[1]}]", text,
                      at(scenario_lines, (*scenario_at, "path", kind, key[1]), scenario_file))
    name = problem.model.quantities[key[1]].name
    given = getattr(problem.spec, kind).get(name, "")
    return Reason(kind, name, f"{name}: {given}", at(scenario_lines, (*scenario_at, kind, name), scenario_file))


def explain(problem: Problem, *, horizon: int | None = None, timeout: float | None = DEFAULT_TIMEOUT,
            seed: int = 0, model_file: str | Path | None = None) -> Explanation:
    """Why ``problem`` has no plan of length <= ``horizon`` (default: the scenario's, else
    ``DEFAULT_HORIZON``): its irreducible core, named (module docstring), with lines in ``model_file``
    (default: the model's source, where that is a file)."""
    if horizon is None:
        horizon = problem.horizon if isinstance(problem.horizon, int) else DEFAULT_HORIZON
    core = explain_core(problem, horizon, timeout=timeout, seed=seed)
    source = Path(model_file) if model_file is not None else \
        Path(problem.model.source) if problem.model.source and Path(problem.model.source).is_file() else None
    lines = _lines(source) if source is not None else {}
    if problem.origin:
        scenario_file, scenario_lines, scenario_at = problem.origin, _lines(Path(problem.origin)), ()
    else:
        scenario_file, scenario_lines = (str(source) if source else None), lines
        scenario_at = ("scenarios", problem.scenario) if problem.scenario else ()
    reasons = []
    for key in core.elements:
        reason = _describe(problem, key, lines, str(source) if source else None, scenario_lines, scenario_file,
                           scenario_at)
        reason.correction = core.corrections.get(key)
        reasons.append(reason)
    return Explanation(problem.model.name, problem.scenario, horizon, core.feasible, reasons, core.irreducible,
                       core.stopped, core.solves, round(core.seconds, 3))


@dataclass
class Probe:
    value: str
    status: str
    length: int | None


@dataclass
class Boundary:
    """Where a parameter's answer changes (module docstring)."""

    parameter: str
    unit: str
    low: float
    high: float
    resolution: float
    planned: tuple[float, float] | None  # the interval of values with a plan, to the resolution (None: none)
    changes: bool  # the answer differs between the ends
    probes: list[Probe] = field(default_factory=list)
    seconds: float = 0.0

    def sentence(self) -> str:
        u = f" {self.unit}" if self.unit not in ("", "1") else ""
        if self.planned is None:
            return f"no plan for {self.parameter} from {self.low:g} to {self.high:g}{u}"
        lo, hi = self.planned
        if not self.changes:
            return f"a plan for every {self.parameter} from {lo:g} to {hi:g}{u}"
        return f"a plan for {self.parameter} from {lo:g} to {hi:g}{u} (to {self.resolution:g}{u})"

    def to_dict(self) -> dict[str, Any]:
        return {"format": "cpqplan.boundary", **asdict(self), "answer": self.sentence()}


def boundary(load: Callable[[str], Problem], plan: Callable[[Problem], Any], parameter: str, low: str, high: str,
             resolution: str | None = None, *, on_probe: Callable[[Probe], None] | None = None) -> Boundary:
    """The values of ``parameter`` between ``low`` and ``high`` (numbers with units) that have a plan, by
    bisection to ``resolution`` (default: a thousandth of the interval): ``load(value)`` is the problem with
    the parameter set to the text ``value``, ``plan(problem)`` a planner result (module docstring)."""
    reg = registry()
    lo_q, hi_q = (reg.Quantity(v) for v in (low, high))
    unit = lo_q.units
    try:
        lo, hi = float(lo_q.to(unit).magnitude), float(hi_q.to(unit).magnitude)
        step = abs(float(reg.Quantity(resolution).to(unit).magnitude)) if resolution else abs(hi - lo) / 1000
    except Exception as exc:  # pint's DimensionalityError and the rest: the values do not share a unit
        raise ArgumentError(f"{low}, {high} and {resolution} are not quantities of one kind: {exc}",
                            field="parameter") from exc
    if not lo < hi:
        raise ArgumentError(f"the interval {low} .. {high} is empty: give the lower end first", field="from")
    positive("resolution", step)
    began = time.perf_counter()
    probes: list[Probe] = []
    text = lambda v: f"{v:.12g} {unit:~P}".strip()  # noqa: E731

    def solvable(v: float) -> bool:
        if len(probes) >= MAX_PROBES:
            raise ArgumentError(f"more than {MAX_PROBES} planner runs: give a coarser resolution",
                                field="resolution")
        result = plan(load(text(v)))
        probe = Probe(text(v), result.status.value, result.plan.length if result.plan is not None else None)
        probes.append(probe)
        if on_probe is not None:
            on_probe(probe)
        if result.status in (Status.TIMEOUT, Status.MEMOUT, Status.INTERNAL_ERROR):
            raise ArgumentError(f"the planner gave {result.status.value} at {parameter} = {text(v)}: no answer "
                                "to bisect on (give it more time)", field="timeout")
        return result.plan is not None

    at_lo, at_hi = solvable(lo), solvable(hi)
    out = Boundary(parameter, f"{unit:~P}", lo, hi, step, None, at_lo != at_hi, probes)
    if at_lo == at_hi:
        out.planned = (lo, hi) if at_lo else None
    else:
        good, bad = (lo, hi) if at_lo else (hi, lo)
        while abs(bad - good) > step:
            mid = (good + bad) / 2
            good, bad = (mid, bad) if solvable(mid) else (good, mid)
        out.planned = (lo, good) if at_lo else (good, hi)
    out.seconds = round(time.perf_counter() - began, 3)
    return out

"""Compile a model spec against parameter values: evaluate landmarks, resolve names, check everything.

All problems found are reported together, each with its field path, in one ``ModelError``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import pint

from ..errors import ModelError
from ..expressions import FloatFunction, UnitFunction, Unresolved, evaluate
from ..units import magnitude_in, registry, unit
from . import conditions
from . import constraints as C
from .envelope import envelope_forms
from .quantity import MAX_GRID, Quantity
from .spec import Model as ModelSpec
from .spec import Value, name_problem


@dataclass
class CompiledModel:
    """A model ready for the engines: integer indices everywhere, numeric landmark values known."""

    spec: ModelSpec
    source: str | None
    parameters: dict[str, pint.Quantity]
    quantities: tuple[Quantity, ...]
    rules: tuple[C.Rule, ...]
    transition_rules: tuple[C.Rule, ...]
    forbidden: tuple[C.Forbidden, ...]
    costs: tuple[C.StateCost, ...]
    si_factors: tuple[float, ...]
    index: dict[str, int] = field(default_factory=dict)
    overrides: dict[str, Value] = field(default_factory=dict)  # the parameters it was compiled with

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def controls(self) -> tuple[int, ...]:
        return tuple(q.index for q in self.quantities if q.control)

    def state_cost(self, state: tuple[tuple[int, int], ...]) -> int:
        """What ``state`` adds to a plan's cost beyond its transition (docs/semantics.md, "State costs")."""
        return sum(c.cost for c in self.costs if c.when.holds(lambda step, q: state[q]))

    def quantity(self, name: str) -> Quantity:
        return self.quantities[self.index[name]]

    def condition(self, text: str, *, transition: bool = False, field_path: str = "condition") -> conditions.Condition:
        """Compile a condition against this model (ProblemError-free: raises ModelError on bad text)."""
        try:
            return conditions.parse(text, _Resolver(self.quantities, self.index, self.spec.conditions),
                                    transition=transition)
        except ValueError as exc:
            raise ModelError(str(exc), source=self.source, field=field_path) from exc


class _Resolver(conditions.Resolver):
    def __init__(self, quantities: tuple[Quantity, ...], index: Mapping[str, int],
                 definitions: Mapping[str, str]) -> None:
        self.quantities, self.index, self.definitions = quantities, index, definitions

    def definition(self, name: str) -> str | None:
        return self.definitions.get(name)

    def quantity(self, name: str) -> tuple[int, int]:
        if name not in self.index:
            raise ValueError(f"unknown quantity {name!r}")
        return self.index[name], self.quantities[self.index[name]].n_landmarks

    def landmark(self, qty: int, name: str) -> int:
        q = self.quantities[qty]
        if not q.has_landmark(name):
            raise ValueError(f"quantity {q.name!r} has no landmark {name!r} (landmarks: {', '.join(q.landmarks)})")
        return q.landmark_index(name)


class _Problems:
    def __init__(self) -> None:
        self.items: list[str] = []

    def add(self, path: str, reason: str | ValueError) -> None:
        """Record a problem; an ``Unresolved`` one is skipped (the parameter it names has its own)."""
        if not isinstance(reason, Unresolved):
            self.items.append(f"{path}: {reason}")


def evaluate_parameters(spec: ModelSpec, overrides: Mapping[str, Value], problems: _Problems,
                        source: str | None = None) -> dict[str, pint.Quantity | None]:
    """The parameters' values (None where a value fails: its problem is recorded)."""
    values: dict[str, pint.Quantity | None] = {}
    for name in overrides:
        if name not in spec.parameters:
            known = ", ".join(spec.parameters) or "none"
            problems.add(f"set.{name}", f"unknown parameter (parameters: {known})")
    for name, param in spec.parameters.items():
        path = f"parameters.{name}"
        if (bad := name_problem(name, "parameter")) is not None:
            problems.add(path, bad)
        raw = overrides.get(name, param.default)
        try:
            value = evaluate(raw, values)
            target = unit(param.unit) if param.unit is not None else None
            if target is None and name in overrides:  # an override keeps the default's dimension
                default = evaluate(param.default, values)
                target = default.units if isinstance(default, pint.Quantity) else None
                bare = not isinstance(value, pint.Quantity) or value.dimensionless
                if bare and target is not None and not default.dimensionless:
                    raise ValueError(f"{raw!r} has no unit, and {name} is in {target:~P}: give one "
                                     f"(e.g. {name}={raw} {target:~P})")
            if not isinstance(value, pint.Quantity):
                value = registry().Quantity(value, target if target is not None else registry().dimensionless)
            elif target is not None:
                value = registry().Quantity(magnitude_in(value, target), target)
            values[name] = value
        except ValueError as exc:
            problems.add(f"set.{name}" if name in overrides else path, exc)
            values[name] = None
    return values


def compile_model(spec: ModelSpec, overrides: Mapping[str, Value] | None = None,
                  source: str | None = None) -> CompiledModel:
    """Evaluate and check ``spec``; raises ModelError listing every problem found."""
    problems = _Problems()
    params = evaluate_parameters(spec, overrides or {}, problems, source)
    quantities, si = _compile_quantities(spec, params, problems)
    index = {q.name: q.index for q in quantities}
    resolver = _Resolver(quantities, index, spec.conditions)
    for name in spec.conditions:
        if name in index:
            problems.add(f"conditions.{name}", "a named condition may not share a quantity's name")
        else:
            try:
                conditions.parse(name, resolver)
            except ValueError as exc:
                problems.add(f"conditions.{name}", str(exc))
    rules, trules = [], []
    names_seen: set[str] = set()
    for i, rule in enumerate(spec.rules):
        path = f"rules[{i}]({rule.name})"
        if rule.name in names_seen:
            problems.add(path, "duplicate rule name")
        names_seen.add(rule.name)
        try:
            when = conditions.parse(rule.when, resolver, transition=rule.transition)
        except ValueError as exc:
            problems.add(f"{path}.when", str(exc))
            continue
        compiled = []
        for j, con in enumerate(rule.constraints):
            try:
                compiled.append(_compile_constraint(con, quantities, index, resolver, rule.transition, params))
            except ValueError as exc:
                problems.add(f"{path}.constraints[{j}] {con.text()}", exc)
        target = trules if rule.transition else rules
        target.append(C.Rule(rule.name, when, tuple(compiled), rule.transition))
    forbidden = []
    for i, region in enumerate(spec.forbidden):
        try:
            forbidden.append(C.Forbidden(region.name, conditions.parse(region.when, resolver)))
        except ValueError as exc:
            problems.add(f"forbidden[{i}]({region.name}).when", str(exc))
    costs = []
    for i, item in enumerate(spec.costs):
        try:
            costs.append(C.StateCost(item.name, conditions.parse(item.when, resolver), item.cost))
        except ValueError as exc:
            problems.add(f"costs[{i}]({item.name}).when", str(exc))
    if spec.default_scenario and spec.default_scenario not in spec.scenarios:
        problems.add("default_scenario", f"no scenario named {spec.default_scenario!r}")
    if problems.items:
        raise ModelError(f"{len(problems.items)} problem(s) in model {spec.name!r}", source=source,
                         details=problems.items)
    return CompiledModel(spec, source, params, quantities, tuple(rules), tuple(trules), tuple(forbidden),
                         tuple(costs), si, index, dict(overrides or {}))


def _compile_quantities(spec: ModelSpec, params: dict[str, pint.Quantity | None],
                        problems: _Problems) -> tuple[tuple[Quantity, ...], tuple[float, ...]]:
    out: list[Quantity] = []
    si: list[float] = []
    for idx, (name, q) in enumerate(spec.quantities.items()):
        path = f"quantities.{name}"
        if (bad := name_problem(name, "quantity")) is not None:
            problems.add(path, bad)
        try:
            qunit = unit(q.unit)
        except ValueError as exc:
            problems.add(f"{path}.unit", str(exc))
            qunit = registry().dimensionless
        names = [lm.name for lm in q.landmarks]
        for dup in {n for n in names if names.count(n) > 1}:
            problems.add(f"{path}.landmarks", f"landmark {dup!r} appears twice")
        values: list[float | None] = []
        for k, lm in enumerate(q.landmarks):
            if (bad := name_problem(lm.name, "landmark")) is not None:
                problems.add(f"{path}.landmarks[{k}]", bad)
            try:
                values.append(_landmark_value(lm.value, params, qunit))
            except ValueError as exc:
                problems.add(f"{path}.landmarks[{k}]({lm.name})", exc)
                values.append(None)
        try:
            res = magnitude_in(evaluate(q.resolution, params), qunit)
            if not res > 0:
                raise ValueError("the resolution must be positive")
        except ValueError as exc:
            problems.add(f"{path}.resolution", exc)
            res = 1.0
        compiled = Quantity(name, tuple(names), tuple(values), q.unit, res, q.control, q.discrete, idx)
        if _check_grid(compiled, path, problems):
            _check_order(compiled, path, problems)
        out.append(compiled)
        si.append(float(registry().Quantity(1.0, qunit).to_base_units().magnitude))
    return tuple(out), tuple(si)


def _landmark_value(value: Value | None, params: Mapping[str, pint.Quantity | None], qunit: pint.Unit
                    ) -> float | None:
    """A landmark's value in its quantity's unit (None: no value). A literal infinity (YAML ``.inf``) is
    kept, as it marks the landmark infinite; an expression must give a finite number."""
    if value is None or (isinstance(value, float) and math.isinf(value)):
        return value
    return magnitude_in(evaluate(value, params), qunit)


def _check_grid(q: Quantity, path: str, problems: _Problems) -> bool:
    """Every known landmark value lies within MAX_GRID resolution units of zero (so the engines' witness
    domains and their products stay 64-bit integers); False if one does not."""
    fits = True
    for k, value in enumerate(q.values):
        if value is not None and not math.isinf(value) and abs(value / q.resolution) > MAX_GRID:
            problems.add(f"{path}.landmarks[{k}]({q.landmarks[k]})",
                         f"{value:g} {q.unit} is {abs(value / q.resolution):.3g} resolution units from zero, more "
                         f"than the {MAX_GRID:.0e} the witness grid allows (choose a coarser resolution)")
            fits = False
    return fits


def _check_order(q: Quantity, path: str, problems: _Problems) -> None:
    """Known landmark values strictly increase, and every open interval holds an integer witness."""
    known = [(k, v) for k, v in enumerate(q.values) if v is not None and not math.isinf(v)]
    for (ka, va), (kb, vb) in itertools.pairwise(known):
        if not va < vb:
            problems.add(f"{path}.landmarks", f"values are not increasing: {q.landmarks[ka]} = {va:g} "
                                              f"but {q.landmarks[kb]} = {vb:g}")
            continue
        ga, gb = q.grid(ka), q.grid(kb)
        needed = (kb - ka) if q.discrete else 2 * (kb - ka)
        if gb - ga < needed:
            problems.add(f"{path}.resolution", f"too coarse: at resolution {q.resolution:g} {q.unit} there is "
                                               f"no integer witness strictly between {q.landmarks[ka]} and "
                                               f"{q.landmarks[kb]}")
    for k in range(1, q.n_landmarks - 1):
        if q.infinite(k):
            problems.add(f"{path}.landmarks[{k}]", "only the first or last landmark may be infinite")


def _ref(arg: str, index: Mapping[str, int], transition: bool) -> C.Ref:
    step = 0
    if "." in arg:
        prefix, arg = arg.split(".", 1)
        if not transition:
            raise ValueError(f"'{prefix}.{arg}' is only allowed in a transition rule")
        if prefix not in ("prev", "next"):
            raise ValueError(f"unknown state prefix {prefix!r} (use prev or next)")
        step = -1 if prefix == "prev" else 0
    elif transition:
        raise ValueError(f"write prev.{arg} or next.{arg} in a transition rule")
    if arg not in index:
        raise ValueError(f"unknown quantity {arg!r}")
    return (step, index[arg])


def _compile_constraint(con: Any, quantities: tuple[Quantity, ...], index: Mapping[str, int],
                        resolver: _Resolver, transition: bool, params: Mapping[str, pint.Quantity]
                        ) -> C.Constraint:
    text = con.text()
    if con.kind == "require":
        return C.Require(text, conditions.parse(con.condition, resolver, transition=transition))
    arg_names = con.args[:1] if con.kind == "constant" else con.args
    refs = [_ref(a, index, transition) for a in arg_names]
    if transition and len({r[0] for r in refs}) > 1:
        raise ValueError("all arguments of a constraint in a transition rule name the same state")
    qs = [quantities[r[1]] for r in refs]

    def landmark(qty: Quantity, name: str) -> int:
        if not qty.has_landmark(str(name)):
            raise ValueError(f"quantity {qty.name!r} has no landmark {name!r}")
        return qty.landmark_index(str(name))

    corr = tuple(tuple(landmark(q, n) for q, n in zip(qs, tup, strict=True)) for tup in con.corr)
    zeros = tuple(q.zero for q in qs)
    if con.kind in ("M+", "M-"):
        return C.Monotone(text, refs[0], refs[1], 1 if con.kind == "M+" else -1, corr)
    if con.kind in ("sum", "minus", "mult"):
        _check_dimensions(con.kind, [quantities[r[1]] for r in refs])
    if con.kind == "minus":
        auto = ((zeros[0], zeros[1]),) if None not in zeros else ()
        return C.Minus(text, refs[0], refs[1], tuple(dict.fromkeys(auto + corr)))
    if con.kind == "sum":
        auto = ((zeros[0], zeros[1], zeros[2]),) if None not in zeros else ()
        return C.Sum(text, refs[0], refs[1], refs[2], tuple(dict.fromkeys(auto + corr)))
    if con.kind == "mult":
        missing = [q.name for q, z in zip(qs, zeros, strict=True) if z is None]
        if missing:
            raise ValueError(f"mult needs a zero landmark on {', '.join(missing)}")
        return C.Mult(text, refs[0], refs[1], refs[2], (zeros[0], zeros[1], zeros[2]), corr)
    if con.kind == "deriv":
        if zeros[1] is None:
            raise ValueError(f"deriv({con.args[0]}, {con.args[1]}) needs a zero landmark on {qs[1].name!r}")
        return C.Deriv(text, refs[0], refs[1], zeros[1])
    if con.kind == "constant":
        lm = landmark(qs[0], con.args[1]) if len(con.args) > 1 else None
        return C.Constant(text, refs[0], lm)
    if con.kind == "function":
        points = tuple((landmark(qs[0], a), landmark(qs[1], b)) for a, b in con.points)
        xs = [p[0] for p in points]
        if any(b <= a for a, b in itertools.pairwise(xs)):
            raise ValueError("the points' x landmarks must be strictly increasing")
        envelope, fn = (), None
        if con.expr:
            fn = _function_of(con.expr, qs[0], qs[1], params)
            envelope = envelope_forms(fn, qs[0], qs[1], xs[0], xs[-1])
        return C.Function(text, refs[0], refs[1], points, envelope, fn)
    raise ValueError(f"unsupported constraint kind {con.kind!r}")


def _function_of(expr: str, qx: Quantity, qy: Quantity, params: Mapping[str, pint.Quantity]):
    """``expr`` as a float function from x (in x's unit) to y (in y's unit); checked at x's landmarks. The
    float form where it gives the unit-checked values at x's landmarks and between them, else the latter."""
    slow = UnitFunction(expr, params, qx.name, unit(qx.unit), unit(qy.unit))
    finite = [value for value in qx.values if value is not None and not math.isinf(value)]
    for value in finite:
        try:
            slow(value)
        except Unresolved:
            raise
        except ValueError as exc:
            raise ValueError(f"expr {expr!r}: {exc}") from exc
    try:
        fast = FloatFunction(expr, params, qx.name, unit(qx.unit), unit(qy.unit))
        probes = finite + [(a + b) / 2 for a, b in itertools.pairwise(finite)]
        if all(math.isclose(fast(x), slow(x), rel_tol=1e-9, abs_tol=1e-12) for x in probes):
            return fast
    except (ValueError, TypeError, ArithmeticError, AttributeError, pint.PintError):
        pass
    return slow


def _check_dimensions(kind: str, qs: list[Quantity]) -> None:
    dims = [unit(q.unit).dimensionality for q in qs]
    if kind in ("sum", "minus") and any(d != dims[0] for d in dims):
        raise ValueError("the quantities of a " + kind + " must share a dimension: "
                         + ", ".join(f"{q.name} [{q.unit}]" for q in qs))
    if kind == "mult" and dims[0] * dims[1] != dims[2]:
        raise ValueError(f"mult: [{qs[0].unit}] * [{qs[1].unit}] is not [{qs[2].unit}]")

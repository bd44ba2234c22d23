"""The model as written: pydantic records that mirror the YAML file and the Python API.

A spec keeps expressions and conditions as text, so it round-trips to YAML unchanged. ``compile``
(in ``compiled.py``) evaluates it against parameter values and resolves every name.
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, field_validator, model_serializer, model_validator

from .plant_spec import Plant


def _not_bool(value: Any) -> Any:
    """YAML's ``true`` would pass as the number 1."""
    if isinstance(value, bool):
        raise ValueError("a boolean is not a number: write a number, a number with a unit, or an expression")
    return value


Number = float | int
Value = Annotated[Number | str, BeforeValidator(_not_bool)]

# The names the state notation (``zero..top/inc``, ``[a, b)``, ``{inc, std}``) and the condition and expression
# languages can carry: no '..', '/', ',', brackets or spaces. NAME is the condition language's NAME token.
NAME = r"[A-Za-z_][A-Za-z0-9_]*"
NameKind = Literal["quantity", "parameter", "landmark"]
_NAMES: dict[NameKind, tuple[re.Pattern[str], str]] = {
    "quantity": (re.compile(NAME), "letters, digits and _, not starting with a digit"),
    "parameter": (re.compile(NAME), "letters, digits and _, not starting with a digit"),
    "landmark": (re.compile(rf"[+-]?(?:{NAME}|\d+(?:\.\d+)?)"),
                 "letters, digits and _, not starting with a digit, or a number; a sign may lead"),
}


def name_problem(name: str, kind: NameKind) -> str | None:
    """Why ``name`` cannot name a ``kind``, or None if it can."""
    pattern, rule = _NAMES[kind]
    if pattern.fullmatch(name):
        return None
    return (f"{name!r} is not a {kind} name ({rule}; '..', '/', ',', brackets and spaces mean something "
            "in states and conditions)")

CONSTRAINT_KINDS = ("M+", "M-", "sum", "minus", "mult", "deriv", "constant", "function", "require")
ARITY = {"M+": 2, "M-": 2, "sum": 3, "minus": 2, "mult": 3, "deriv": 2, "constant": (1, 2), "function": 2}
_HEAD = re.compile(r"^\s*([A-Za-z][\w+-]*)\s*\((.*)\)\s*$")
_ALIASES = {"mplus": "M+", "m+": "M+", "mminus": "M-", "m-": "M-", "const": "constant", "add": "sum"}


class _Record(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Parameter(_Record):
    """A named model parameter; ``default`` is a number with a unit (``"100 cm"``) or an expression."""

    name: str = ""
    default: Value
    unit: str | None = None
    doc: str = ""

    @model_serializer
    def _dump(self) -> Any:
        if self.unit is None and not self.doc:
            return self.default
        out: dict[str, Any] = {"default": self.default}
        if self.unit is not None:
            out["unit"] = self.unit
        if self.doc:
            out["doc"] = self.doc
        return out


class Landmark(_Record):
    """A landmark: a name and optionally a numeric value (number or expression over parameters)."""

    name: str
    value: Value | None = None

    @model_validator(mode="before")
    @classmethod
    def _from_short(cls, data: Any) -> Any:
        if isinstance(data, str):
            return {"name": data}
        if isinstance(data, dict) and len(data) == 1 and "name" not in data:
            ((name, value),) = data.items()
            return {"name": str(name), "value": value}
        return data

    @model_serializer
    def _dump(self) -> Any:
        return self.name if self.value is None else {self.name: self.value}


class Quantity(_Record):
    """A quantity with an ordered quantity space (landmarks from lowest to highest)."""

    name: str = ""
    landmarks: list[Landmark] = Field(min_length=2)
    unit: str = "1"
    resolution: Value = 1
    control: bool = False
    discrete: bool = False
    doc: str = ""

    @field_validator("landmarks", mode="before")
    @classmethod
    def _landmark_list(cls, value: Any) -> Any:
        if isinstance(value, dict):  # {zero: 0, top: h} keeps YAML order
            return [{k: v} if v is not None else k for k, v in value.items()]
        return value

    @model_serializer
    def _dump(self) -> Any:
        out: dict[str, Any] = {"landmarks": [lm.model_dump() for lm in self.landmarks], "unit": self.unit}
        if self.resolution != 1:
            out["resolution"] = self.resolution
        for flag in ("control", "discrete"):
            if getattr(self, flag):
                out[flag] = True
        if self.doc:
            out["doc"] = self.doc
        return out


class Constraint(_Record):
    """One qualitative constraint, e.g. ``M+(volume, level)`` with corresponding values."""

    kind: Literal["M+", "M-", "sum", "minus", "mult", "deriv", "constant", "function", "require"]
    args: tuple[str, ...] = ()
    corr: tuple[tuple[str, ...], ...] = ()
    points: tuple[tuple[str, str], ...] = ()
    expr: str | None = None  # function only: y as an expression of x (named by its quantity)
    condition: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _from_short(cls, data: Any) -> Any:
        """Accept ``"M+(a, b)"``, ``{"M+(a, b)": [[zero, zero]]}`` and ``{"require": "cond"}``."""
        if isinstance(data, str):
            return _parse_head(data)
        if isinstance(data, dict) and len(data) == 1 and "kind" not in data:
            ((head, body),) = data.items()
            if head == "require":
                return {"kind": "require", "condition": body}
            out = _parse_head(str(head))
            if isinstance(body, dict):
                out.update(body)
            elif body is not None:
                out["corr"] = body
            return out
        return data

    @model_validator(mode="after")
    def _check_shape(self) -> Constraint:
        if self.kind == "require":
            if not self.condition:
                raise ValueError("require needs a condition")
            return self
        arity = ARITY[self.kind]
        allowed = arity if isinstance(arity, tuple) else (arity,)
        if len(self.args) not in allowed:
            raise ValueError(f"{self.kind} takes {' or '.join(map(str, allowed))} arguments, got {len(self.args)}")
        width = 3 if self.kind in ("sum", "mult") else 2
        for tup in self.corr:
            if len(tup) != width:
                raise ValueError(f"a corresponding-value tuple of {self.kind} has {width} landmarks, got {list(tup)}")
        if self.corr and self.kind in ("deriv", "constant", "function"):
            raise ValueError(f"{self.kind} takes no corresponding values")
        if self.kind == "function" and len(self.points) < 2:
            raise ValueError("function needs at least two points [[x_landmark, y_landmark], ...]")
        if (self.points or self.expr) and self.kind != "function":
            raise ValueError("only function takes points and expr")
        return self

    def text(self) -> str:
        if self.kind == "require":
            return f"require({self.condition})"
        return f"{self.kind}({', '.join(self.args)})"

    @model_serializer
    def _dump(self) -> Any:
        if self.kind == "require":
            return {"require": self.condition}
        if self.points:
            body: dict[str, Any] = {"points": [list(p) for p in self.points]}
            if self.expr:
                body["expr"] = self.expr
            return {self.text(): body}
        if self.corr:
            return {self.text(): [list(t) for t in self.corr]}
        return self.text()


def _parse_head(text: str) -> dict[str, Any]:
    match = _HEAD.match(text)
    if not match:
        hint = ""
        if text.count("(") != text.count(")"):
            hint = " (in a YAML flow list [...] commas split items: quote the constraint or use a block list)"
        raise ValueError(f"cannot read constraint {text!r}; write it as KIND(arg, ...), e.g. M+(x, y){hint}")
    kind = _ALIASES.get(match.group(1).lower(), match.group(1))
    if kind not in CONSTRAINT_KINDS:
        raise ValueError(f"unknown constraint kind {match.group(1)!r}; known: {', '.join(CONSTRAINT_KINDS)}")
    args = tuple(a.strip() for a in match.group(2).split(",") if a.strip())
    return {"kind": kind, "args": args}


class Rule(_Record):
    """Constraints enforced wherever the precondition ``when`` holds (over a state, or a transition)."""

    name: str
    when: str = "true"
    transition: bool = False
    constraints: list[Constraint] = Field(default_factory=list)
    doc: str = ""

    @model_serializer
    def _dump(self) -> Any:
        out: dict[str, Any] = {"name": self.name, "when": self.when}
        if self.transition:
            out["transition"] = True
        out["constraints"] = [c.model_dump() for c in self.constraints]
        if self.doc:
            out["doc"] = self.doc
        return out


class Forbidden(_Record):
    """A region of the state space no state may enter."""

    name: str
    when: str
    doc: str = ""


class Cost(_Record):
    """A price paid for every state of a plan in which ``when`` holds (added to its transitions)."""

    name: str
    when: str
    cost: int = Field(default=1, ge=1, strict=True)
    doc: str = ""


class PathConstraints(_Record):
    """PDDL3-style conditions on the states of a plan."""

    always: list[str] = Field(default_factory=list)
    never: list[str] = Field(default_factory=list)
    sometime: list[str] = Field(default_factory=list)


class Options(_Record):
    semantics: Literal["bratko", "kuipers"] = "bratko"
    quantitative: bool = True
    horizon: int | None = Field(default=None, ge=0, strict=True)


class Scenario(_Record):
    """A planning problem stored with the model: overrides, initial state, goal, path constraints."""

    name: str = ""
    doc: str = ""
    set: dict[str, Value] = Field(default_factory=dict)
    initial: dict[str, str] = Field(default_factory=dict)
    goal: dict[str, str] = Field(default_factory=dict)
    path: PathConstraints = Field(default_factory=PathConstraints)
    options: Options = Field(default_factory=Options)

    @model_serializer
    def _dump(self) -> Any:
        out: dict[str, Any] = {}
        if self.doc:
            out["doc"] = self.doc
        if self.set:
            out["set"] = dict(self.set)
        out["initial"] = dict(self.initial)
        out["goal"] = dict(self.goal)
        path = {k: v for k, v in self.path.__dict__.items() if v}
        if path:
            out["path"] = path
        out["options"] = self.options.model_dump(exclude_none=True)
        return out


def _named(items: Any) -> Any:
    """Accept a list of records with names, or a mapping name -> record body."""
    if isinstance(items, dict):
        result = {}
        for key, body in items.items():
            if isinstance(body, _Record):
                body = body.model_copy(update={"name": str(key)})
            elif isinstance(body, dict):
                body = {**body, "name": str(key)}
            elif body is None:
                body = {"name": str(key)}
            result[str(key)] = body
        return result
    if isinstance(items, list):
        out: dict[str, Any] = {}
        for body in items:
            if not isinstance(body, _Record | dict):
                raise ValueError(f"{body!r} is not a record with a name")
            name = str(body.name if isinstance(body, _Record) else body.get("name"))
            if name in out:
                raise ValueError(f"the name {name!r} is given twice")
            out[name] = body
        return out
    return items


class Model(_Record):
    """A qualitative model: parameters, quantities, rules, forbidden regions and scenarios."""

    name: str
    doc: str = ""
    parameters: dict[str, Parameter] = Field(default_factory=dict)
    quantities: dict[str, Quantity] = Field(default_factory=dict)
    conditions: dict[str, str] = Field(default_factory=dict)
    rules: list[Rule] = Field(default_factory=list)
    forbidden: list[Forbidden] = Field(default_factory=list)
    costs: list[Cost] = Field(default_factory=list)
    scenarios: dict[str, Scenario] = Field(default_factory=dict)
    default_scenario: str | None = None
    plant: Plant | None = None  # how the quantities map onto a MuJoCo simulation (plant_spec.py)

    @field_validator("parameters", mode="before")
    @classmethod
    def _params(cls, value: Any) -> Any:
        if isinstance(value, dict):
            value = {k: (v if isinstance(v, dict | Parameter) else {"default": v}) for k, v in value.items()}
        return _named(value)

    @field_validator("quantities", "scenarios", mode="before")
    @classmethod
    def _named_records(cls, value: Any) -> Any:
        return _named(value)

    @model_serializer
    def _dump(self) -> Any:
        out: dict[str, Any] = {"name": self.name}
        if self.doc:
            out["doc"] = self.doc
        out["parameters"] = {k: p.model_dump() for k, p in self.parameters.items()}
        out["quantities"] = {k: q.model_dump() for k, q in self.quantities.items()}
        if self.conditions:
            out["conditions"] = dict(self.conditions)
        out["rules"] = [r.model_dump() for r in self.rules]
        if self.forbidden:
            out["forbidden"] = [f.model_dump(exclude_defaults=True) for f in self.forbidden]
        if self.costs:
            out["costs"] = [c.model_dump(exclude_defaults=True) for c in self.costs]
        if self.scenarios:
            out["scenarios"] = {k: s.model_dump() for k, s in self.scenarios.items()}
        if self.default_scenario:
            out["default_scenario"] = self.default_scenario
        if self.plant is not None:
            out["plant"] = self.plant.model_dump(exclude_defaults=True)
        return out

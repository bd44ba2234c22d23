"""Plans: the state sequence, its actions (maximal runs of constant control values), numeric
ranges, and the versioned JSON form that every engine writes and the validator reads."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import PlanFileError
from .jsonfile import read_json
from .model.compiled import CompiledModel
from .model.conditions import DIR_NAMES, DIRECTIONS
from .provenance import of_result
from .status import Status

FORMAT = "cpqplan.plan"
VERSION = 1
State = tuple[tuple[int, int], ...]
Bounds = tuple[float, float]


@dataclass
class Action:
    """Control values held from state ``start`` to state ``end`` (inclusive)."""

    number: int
    start: int
    end: int
    controls: dict[str, str]
    ranges: dict[str, tuple[float | None, float | None]] = field(default_factory=dict)


@dataclass
class Plan:
    model: CompiledModel
    states: list[State]
    semantics: str = "bratko"
    quantitative: bool = True
    scenario: str | None = None
    overrides: dict[str, Any] = field(default_factory=dict)
    bounds: list[tuple[Bounds, ...]] | None = None
    witnesses: list[tuple[int, ...]] | None = None

    @property
    def length(self) -> int:
        """Number of transitions."""
        return len(self.states) - 1

    @property
    def time_steps(self) -> int | None:
        """Under ``kuipers``: time-point steps (point -> interval -> point), as ASPQSIM's ``t``."""
        return self.length // 2 if self.semantics == "kuipers" else None

    def label(self, i: int, qty: int) -> str:
        q, d = self.states[i][qty]
        return f"{self.model.quantities[qty].label(q)}/{DIR_NAMES[d]}"

    def actions(self) -> list[Action]:
        controls = self.model.controls
        if not controls:
            return []
        runs: list[Action] = []
        for i, state in enumerate(self.states):
            values = tuple(state[c] for c in controls)
            if runs and tuple(self.states[runs[-1].start][c] for c in controls) == values:
                runs[-1].end = i
                continue
            names = {self.model.quantities[c].name: self.label(i, c) for c in controls}
            runs.append(Action(len(runs) + 1, i, i, names))
        for action in runs:
            action.ranges = {self.model.quantities[c].name: self._range(c, action.start, action.end)
                             for c in controls}
        return runs

    def _range(self, qty: int, start: int, end: int) -> tuple[float | None, float | None]:
        """Numeric range of a quantity over states start..end, from witnesses or bounds."""
        q = self.model.quantities[qty]
        if self.witnesses is not None:
            ws = [self.witnesses[i][qty] for i in range(start, end + 1)]
            return (q.to_value(min(ws)), q.to_value(max(ws)))
        if self.bounds is not None:
            lo = min(self.bounds[i][qty][0] for i in range(start, end + 1))
            hi = max(self.bounds[i][qty][1] for i in range(start, end + 1))
            return (None if math.isinf(lo) else q.to_value(lo), None if math.isinf(hi) else q.to_value(hi))
        return (None, None)

    # --- JSON -------------------------------------------------------------------------------
    def changes(self) -> list[str]:
        """Per state ``name=label`` of its values: state 0 all of them, then those that changed (a plan of many
        quantities, compactly)."""
        out = []
        for i in range(len(self.states)):
            shown = [q for q in self.model.quantities
                     if i == 0 or self.states[i][q.index] != self.states[i - 1][q.index]]
            out.append(", ".join(f"{q.name}={self.label(i, q.index)}" for q in shown))
        return out

    def control_heading(self, name: str) -> str:
        """A control quantity's column heading: its name, and its unit where it has one."""
        unit = self.model.quantity(name).unit
        return name if unit in ("1", "") else f"{name} ({unit})"

    def action_rows(self) -> list[tuple[int, str, list[str]]]:
        """Per action: its number, ``start..end`` and per control its label and numeric range (``[lo, hi]`` in
        the control's unit, ``?`` where unknown)."""
        rows = []
        for a in self.actions():
            cells = []
            for name in a.controls:
                lo, hi = a.ranges.get(name, (None, None))
                shown = "" if (lo, hi) == (None, None) else "  [" + ", ".join(
                    "?" if v is None else f"{v:g}" for v in (lo, hi)) + "]"
                cells.append(a.controls[name] + shown)
            rows.append((a.number, f"{a.start}..{a.end}", cells))
        return rows

    def to_dict(self, status: Status | None = None, stats: dict[str, Any] | None = None) -> dict[str, Any]:
        names = [q.name for q in self.model.quantities]
        out: dict[str, Any] = {
            "format": FORMAT,
            "version": VERSION,
            "model": self.model.name,
            "scenario": self.scenario,
            "set": {k: str(v) for k, v in self.overrides.items()},
            "semantics": self.semantics,
            "quantitative": self.quantitative,
            "status": status.value if status else None,
            "length": self.length,
            "time_steps": self.time_steps,
            "quantities": names,
            "states": [{n: self.label(i, k) for k, n in enumerate(names)} for i in range(len(self.states))],
            "actions": [
                {"number": a.number, "start": a.start, "end": a.end, "controls": a.controls,
                 "ranges": {k: list(v) for k, v in a.ranges.items()}}
                for a in self.actions()
            ],
        }
        if self.bounds is not None:
            out["bounds"] = [{n: [_num(lo), _num(hi)] for n, (lo, hi) in zip(names, box, strict=True)}
                             for box in self.bounds]
        if self.witnesses is not None:
            out["witnesses"] = [dict(zip(names, w, strict=True)) for w in self.witnesses]
        if stats:
            out["stats"] = stats
        out["provenance"] = of_result(stats)
        return out


def _num(v: float) -> int | None:
    return None if math.isinf(v) else int(v)


def read_plan_file(path: str | Path) -> dict[str, Any]:
    """The raw JSON of a plan file, with its format and version checked."""
    path = Path(path)
    data = read_json(path, PlanFileError, "the plan file")
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise PlanFileError(f"not a cpqplan plan (expected \"format\": \"{FORMAT}\")", source=str(path),
                            field="format")
    if data.get("version") != VERSION:
        raise PlanFileError(f"unsupported plan version {data.get('version')!r} (this cpqplan reads {VERSION})",
                            source=str(path), field="version")
    if not isinstance(data.get("states"), list) or not data["states"]:
        raise PlanFileError("the plan has no states", source=str(path), field="states")
    overrides = data.get("set", {})
    if not isinstance(overrides, dict) or not all(isinstance(v, str | int | float) for v in overrides.values()):
        raise PlanFileError("must map parameter names to values (e.g. {\"h\": \"20 cm\"})", source=str(path),
                            field="set")
    return data


def parse_label(text: str) -> tuple[str, str]:
    """Split ``mag/dir`` (the direction must be one of inc, std, dec)."""
    mag, sep, direction = str(text).rpartition("/")
    if not sep or direction not in DIRECTIONS:
        raise ValueError(f"{text!r} is not MAG/DIR with DIR one of inc, std, dec")
    return mag, direction

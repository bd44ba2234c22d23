"""Planner and physics, side by side: per robot and step height, the kinematic model's answer, the
statics-aware model's answer, and what the simulated robot achieved (docs/experiments/agreement.md).

The simulation's outcomes are an envelope's cells (``experiments.envelope``: per approach, whether a
climb succeeded). Each model plans the free ``forward`` scenario with the robot's parameters: the flipper
length for both; for the statics-aware model also the COM's lead and height, computed from the robot's
mass layout (``Robot.plan_overrides``), so a robot whose COM is moved gets other landmarks, never another
rule.
A model's answer agrees with the simulation when the approach it plans climbed in simulation, or when it
plans nothing and no approach climbed; it is untested when the envelope did not execute its approach
(``Row.verdict``). A probe (``envelope.probe_job``: a lower step's plan executed on this one) counts as
executed. Cells within ``margin`` cm of a height where the simulated outcome changes are marked as
near a boundary: the target (no disagreement elsewhere) leaves them out.
"""

from __future__ import annotations

import csv
import io
import itertools
import json
import statistics
from collections.abc import Callable, Sequence
from dataclasses import MISSING, asdict, dataclass
from pathlib import Path
from typing import Any

from ..domains.negotiator import classify
from ..errors import ArgumentError, DataFileError
from ..jobs import make_executor
from ..jsonfile import read_json
from ..model.problem import load_problem
from ..shipped import STATICS_MODELS, shipped_model
from ..solve import solve
from ..writing import write_text
from .envelope import ROBOTS, Cell, Robot

MODELS = {"kinematic": "negotiator_step", "statics": "negotiator_statics"}  # the default pair
VERDICTS = ("agrees", "disagrees", "untested")
MARGIN = 2.0  # cm: how close to a simulated boundary a cell counts as "near" it


@dataclass
class Answer:
    """One model's plan for one robot and height."""

    approach: int | None
    label: str
    transitions: int | None
    status: str
    seconds: float


@dataclass
class Row:
    robot: str
    height: float
    kinematic: Answer
    statics: Answer
    simulated: list[int]  # the approaches that climbed in simulation
    tried: list[int]  # the approaches the envelope executed
    reasons: dict[int, str]  # per executed approach that failed, the last failure reason
    near_boundary: bool

    def verdict(self, which: str) -> str:
        """``agrees``: the approach the model plans climbed (or it plans none and every approach was
        executed and none climbed); ``disagrees``: its approach was executed and failed, or it plans none
        and one climbed; ``untested``: the envelope did not execute what would decide it."""
        answer: Answer = getattr(self, which)
        if answer.approach is None:
            if self.simulated:
                return "disagrees"
            return "agrees" if set(self.tried) >= {1, 2} else "untested"
        if answer.approach in self.simulated:
            return "agrees"
        return "disagrees" if answer.approach in self.tried else "untested"

    def failure(self, which: str) -> str:
        """Why the simulation did not climb with the approach the model plans ('' if it did, or none planned)."""
        answer: Answer = getattr(self, which)
        if answer.approach is None or answer.approach in self.simulated:
            return ""
        if answer.approach not in self.tried:
            return "not executed"
        return self.reasons.get(answer.approach, "")

    def as_dict(self) -> dict[str, Any]:
        return {**asdict(self), "kinematic": {**asdict(self.kinematic), "verdict": self.verdict("kinematic")},
                "statics": {**asdict(self.statics), "verdict": self.verdict("statics")},
                "kinematic_failure": self.failure("kinematic"), "statics_failure": self.failure("statics")}


def answer(model: str, robot: Robot, height: float, *, max_horizon: int = 40) -> Answer:
    """What the shipped ``model`` plans for ``robot`` at ``height`` cm (forward start, shortest then fewest
    actions)."""
    path = shipped_model(model)
    overrides = {"h_step": f"{height:g} cm", **robot.plan_overrides(path, height)}
    problem = load_problem(path, "forward", overrides=overrides)
    result = solve(problem, engine="cpsat", workers=1, min_actions=True, max_horizon=max_horizon)
    found = classify(result.plan)
    return Answer(found.approach, found.label, result.plan.length if result.plan else None, result.status.value,
                  round(float(result.stats.get("seconds", 0.0)), 3))


def failure_text(cell: Cell) -> str:
    """A failed cell's reason, saying when it was a probe (the plan of a lower step, executed on this one)."""
    if cell.probe_from is None:
        return cell.reason
    return f"{cell.reason} (probe: the {cell.probe_from:g} cm plan)"


def simulated_boundaries(cells: Sequence[Cell]) -> dict[str, list[float]]:
    """Per robot, the heights midway between neighbouring grid heights whose set of climbing approaches differs."""
    by_robot: dict[str, dict[float, set[int]]] = {}
    for c in cells:
        by_robot.setdefault(c.robot, {}).setdefault(c.height, set())
        if c.climbed:
            by_robot[c.robot][c.height].add(c.approach)
    out = {}
    for robot, outcome in by_robot.items():
        heights = sorted(outcome)
        out[robot] = [(a + b) / 2 for a, b in itertools.pairwise(heights) if outcome[a] != outcome[b]]
    return out


def _job(context: dict[str, Any], key: tuple[str, Robot, float]) -> Answer:
    which, robot, height = key
    return answer(context["models"][which], robot, height, max_horizon=context["max_horizon"])


def run(cells: Sequence[Cell], *, robots: Sequence[Robot] = ROBOTS, margin: float = MARGIN, max_horizon: int = 40,
        statics_model: str = MODELS["statics"], executor: str = "processes", workers: int = 2,
        scheduler: str | None = None, on_row: Callable[[Row], None] | None = None) -> list[Row]:
    """One row per (robot, height) of the envelope's cells, both models planned for each (one CP-SAT worker
    a plan; the plans run in parallel through ``cpqplan.jobs``). ``statics_model`` is the statics-aware
    model compared: the shipped ``negotiator_statics`` or its face-climb sibling ``negotiator_face``."""
    if statics_model not in STATICS_MODELS:
        raise ArgumentError(f"{statics_model!r} is not a statics-aware model (choose from "
                            f"{', '.join(STATICS_MODELS)})", field="statics_model")
    models = {**MODELS, "statics": statics_model}
    known = {r.name: r for r in robots}
    unknown = sorted({c.robot for c in cells} - set(known))
    if unknown:
        raise ValueError(f"the envelope has robots this experiment does not know: {', '.join(unknown)}")
    edges = simulated_boundaries(cells)
    keys = list(dict.fromkeys((c.robot, c.height) for c in cells))
    jobs = [(which, known[name], height) for name, height in keys for which in MODELS]
    answers: dict[tuple[str, str, float], Answer] = {}
    rows = []
    context = {"max_horizon": max_horizon, "models": models}
    with make_executor(executor, workers=workers, scheduler=scheduler, context=context) as ex:
        for i, found in ex.as_completed(_job, jobs):
            which, robot, height = jobs[i]
            answers[(which, robot.name, height)] = found
            if all((w, robot.name, height) in answers for w in MODELS):
                group = [c for c in cells if (c.robot, c.height) == (robot.name, height)]
                row = Row(robot.name, height, answers[("kinematic", robot.name, height)],
                          answers[("statics", robot.name, height)],
                          sorted(c.approach for c in group if c.climbed),
                          sorted(c.approach for c in group if c.executed),
                          {c.approach: failure_text(c) for c in group if c.executed and not c.climbed},
                          any(abs(height - b) <= margin for b in edges.get(robot.name, [])))
                rows.append(row)
                if on_row is not None:
                    on_row(row)
    order = {r.name: i for i, r in enumerate(robots)}
    return sorted(rows, key=lambda r: (order[r.robot], r.height))


def summary(rows: Sequence[Row]) -> dict[str, Any]:
    """Agreement counts per model, over every row and over the rows away from a boundary."""
    away = [r for r in rows if not r.near_boundary]
    out: dict[str, Any] = {"rows": len(rows), "away_from_boundary": len(away)}
    for which in MODELS:
        out[which] = {**{f"{v}_away": sum(r.verdict(which) == v for r in away) for v in VERDICTS},
                      **{v: sum(r.verdict(which) == v for r in rows) for v in VERDICTS},
                      "plan_seconds_median": statistics.median([getattr(r, which).seconds for r in rows] or [0.0])}
    kin, sta = out["kinematic"]["plan_seconds_median"], out["statics"]["plan_seconds_median"]
    out["statics_over_kinematic_time"] = round(sta / kin, 2) if kin else None
    # a target over no rows away from a boundary is not met: there is nothing it was checked on
    out["target_met"] = bool(away) and out["statics"]["disagrees_away"] == 0
    return out


# what each field of an envelope cell holds in its JSON (a bool is not a number here, nor a number a bool)
CELL_TYPES: dict[str, tuple[str, ...]] = {
    "robot": ("text",), "approach": ("a whole number",), "height": ("a number",), "plan": ("text",),
    "transitions": ("a whole number", "null"), "direct": ("true/false", "null"), "learnt": ("true/false", "null"),
    "trials": ("a whole number", "null"), "reason": ("text",), "statics": ("true/false",),
    "kinematic": ("true/false",), "plan_seconds": ("a number",), "wall_seconds": ("a number",),
    "probe_from": ("a number", "null"),
}
# fields an envelope written before they existed may lack (the dataclass default holds)
OPTIONAL = {name for name, f in Cell.__dataclass_fields__.items() if f.default is not MISSING}


def _is(value: Any, kinds: tuple[str, ...]) -> bool:
    checks = {"text": lambda v: isinstance(v, str), "null": lambda v: v is None,
              "true/false": lambda v: isinstance(v, bool),
              "a whole number": lambda v: isinstance(v, int) and not isinstance(v, bool),
              "a number": lambda v: isinstance(v, int | float) and not isinstance(v, bool)}
    return any(checks[k](value) for k in kinds)


def load_cells(path: Path) -> list[Cell]:
    """An envelope's cells from its envelope.json (the file, or the folder holding it); DataFileError names
    the file and what is wrong with it."""
    path = path / "envelope.json" if path.is_dir() else path
    data = read_json(path, DataFileError, "the envelope")
    if not isinstance(data, dict) or data.get("format") != "cpqplan.envelope":
        raise DataFileError("not an envelope's JSON (format cpqplan.envelope)", source=str(path), field="format")
    if not isinstance(data.get("cells"), list) or not all(isinstance(c, dict) for c in data["cells"]):
        raise DataFileError("must be a list of cells", source=str(path), field="cells")
    fields = set(Cell.__dataclass_fields__)
    cells = []
    for i, c in enumerate(data["cells"]):
        missing = sorted(fields - OPTIONAL - set(c))
        if missing:
            raise DataFileError(f"lacks {', '.join(missing)}", source=str(path), field=f"cells[{i}]")
        for name, kinds in CELL_TYPES.items():
            if name in c and not _is(c[name], kinds):
                raise DataFileError(f"{c[name]!r} is not {' or '.join(kinds)}", source=str(path),
                                    field=f"cells[{i}].{name}")
        if c["approach"] not in (1, 2):
            raise DataFileError(f"{c['approach']!r} is not an approach (1 or 2)", source=str(path),
                                field=f"cells[{i}].approach")
        cells.append(Cell(**{k: v for k, v in c.items() if k in fields}))
    unknown = sorted({c.robot for c in cells} - {r.name for r in ROBOTS})
    if unknown:
        raise DataFileError(f"robots this experiment does not know: {', '.join(unknown)}", source=str(path),
                            field="cells")
    return cells


def load_envelopes(paths: Sequence[Path]) -> list[Cell]:
    """The cells of one or more envelopes, e.g. an Approach 1 grid with the learner beside an Approach 2 grid
    without it. A robot, approach and height that two of them both hold is an error: which to believe is the
    user's call, not this function's."""
    cells: list[Cell] = []
    seen: dict[tuple[str, int, float], Path] = {}
    for path in paths:
        for c in load_cells(path):
            key = (c.robot, c.approach, c.height)
            if key in seen:
                raise DataFileError(f"{seen[key]} and {path} both hold {c.robot}, Approach {c.approach}, "
                                    f"{c.height:g} cm", source=str(path), field="cells")
            seen[key] = path
            cells.append(c)
    if not cells:
        raise DataFileError("the envelopes hold no cells", source=", ".join(map(str, paths)), field="cells")
    return cells


def csv_text(rows: Sequence[Row]) -> str:
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["robot", "height", "kinematic", "statics", "simulated", "near_boundary", "kinematic_verdict",
                     "statics_verdict", "kinematic_failure", "statics_failure", "kinematic_s", "statics_s"])
    for r in rows:
        writer.writerow([r.robot, r.height, r.kinematic.label, r.statics.label, simulated_text(r), r.near_boundary,
                         r.verdict("kinematic"), r.verdict("statics"), r.failure("kinematic"), r.failure("statics"),
                         r.kinematic.seconds, r.statics.seconds])
    return out.getvalue()


def simulated_text(row: Row) -> str:
    return " and ".join(f"Approach {a}" for a in row.simulated) or "no climb"


def write(out: Path, rows: Sequence[Row], config: dict[str, Any]) -> None:
    """agreement.csv and agreement.json into ``out``."""
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "agreement.csv", csv_text(rows))
    write_text(out / "agreement.json", json.dumps({"format": "cpqplan.agreement", **config,
                                                    "summary": summary(rows),
                                                    "rows": [r.as_dict() for r in rows]}, indent=1) + "\n")

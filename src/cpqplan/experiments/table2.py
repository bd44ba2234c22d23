"""The seed paper's Table 2 reproduced: which plan each configuration of the Negotiator gets.

One row per configuration (numeric layer on or off, step height, start heading), planned by CP-SAT
with the shortest plan first and the fewest actions as the tie-break, each plan checked by the
independent validator and read back by ``domains.negotiator.classify``.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..domains.negotiator import Classification, classify
from ..model.problem import Problem, load_problem
from ..plan import Plan
from ..shipped import negotiator_model
from ..solve import solve
from ..validate import validate_plan


@dataclass(frozen=True)
class Configuration:
    quantitative: bool
    step_height: str | None  # None: qualitative only, the height has no numeric value
    start: str  # the model's scenario: forward or reverse
    paper: str  # the paper's plan for this row

    @property
    def name(self) -> str:
        height = self.step_height.replace(" ", "") if self.step_height else "any"
        return f"{'quant' if self.quantitative else 'qual'}-{height}-{self.start}"


# The rows of the paper's Table 2 and what it reports for each.
CONFIGURATIONS: tuple[Configuration, ...] = (
    Configuration(False, None, "forward", "Approach 1, no fall prevention"),
    Configuration(False, None, "reverse", "Approach 1, no fall prevention, initial turn"),
    Configuration(True, "20 cm", "forward", "Approach 1 with fall prevention"),
    Configuration(True, "20 cm", "reverse", "Approach 1 with fall prevention, initial turn"),
    Configuration(True, "50 cm", "forward", "Approach 2"),
    Configuration(True, "100 cm", "forward", "no plan"),
)


def expected(config: Configuration) -> Classification:
    """The paper's outcome for a row, as the classification a plan must have."""
    approach = None if config.paper == "no plan" else 2 if "Approach 2" in config.paper else 1
    return Classification(approach, "with fall prevention" in config.paper, "initial turn" in config.paper,
                          approach == 2)


@dataclass
class Row:
    config: Configuration
    status: str
    length: int | None
    seconds: float
    classification: Classification
    valid: bool | None
    actions: list[dict[str, Any]] = field(default_factory=list)
    plan: Plan | None = None
    explicit: dict[str, Any] | None = None  # the explicit A*'s attempt: status, length, expanded, seconds

    @property
    def agrees(self) -> bool:
        want, got = expected(self.config), self.classification
        if want.approach != got.approach:
            return False
        if want.approach == 1:
            return (want.fall_prevention, want.initial_turn) == (got.fall_prevention, got.initial_turn)
        return True

    def as_dict(self) -> dict[str, Any]:
        return {"configuration": self.config.name, "quantitative": self.config.quantitative,
                "step_height": self.config.step_height, "start": self.config.start, "paper": self.config.paper,
                "status": self.status, "length": self.length, "seconds": round(self.seconds, 3),
                "classification": self.classification.as_dict(), "label": self.classification.label,
                "agrees": self.agrees, "valid": self.valid, "actions": self.actions, "explicit": self.explicit}


def problem_of(config: Configuration, model: str | Path | None = None) -> Problem:
    """The planning problem of one configuration, from the Negotiator model (or a variant of it)."""
    overrides = {"h_step": config.step_height} if config.step_height else {}
    return load_problem(negotiator_model(model), config.start, overrides=overrides, quantitative=config.quantitative)


def run_row(config: Configuration, *, model: str | Path | None = None, workers: int = 1,
            max_horizon: int = 40, astar_timeout: float | None = None) -> Row:
    """Plan one configuration with CP-SAT and, given a time budget, with the explicit A* (MaxQMD).

    One worker by default: CP-SAT is then deterministic, so ties between equally cheap plans are broken
    the same way on every run. In the qualitative reverse row some tied plans rest the flipper tip on
    the top under a raised front, a fall-prevention state that qualitatively serves no purpose."""
    problem = problem_of(config, model)
    began = time.perf_counter()
    result = solve(problem, engine="cpsat", workers=workers, min_actions=True, max_horizon=max_horizon)
    seconds = time.perf_counter() - began
    plan = result.plan
    actions = [{"number": a.number, "states": [a.start, a.end], **a.controls} for a in plan.actions()] if plan else []
    explicit = None
    if astar_timeout:
        began = time.perf_counter()
        star = solve(problem, engine="astar", heuristic="max", timeout=astar_timeout)
        explicit = {"status": star.status.value, "length": star.plan.length if star.plan else None,
                    "expanded": star.stats.get("expanded"), "seconds": round(time.perf_counter() - began, 3),
                    "classification": classify(star.plan).label if star.plan else None}
    return Row(config, result.status.value, plan.length if plan else None, seconds, classify(plan),
               validate_plan(problem, plan).valid if plan else None, actions, plan, explicit)


def explicit_text(row: Row) -> str:
    """The explicit A*'s column: its plan, or where its budget ran out."""
    e = row.explicit
    if e is None:
        return "not run"
    if e["length"] is None:
        return f"{e['status']} after {e['expanded']} expansions, {e['seconds']:.0f} s"
    return f"{e['classification']}, {e['length']} transitions, {e['expanded']} expansions, {e['seconds']:.1f} s"


def run_table2(*, model: str | Path | None = None, workers: int = 1, max_horizon: int = 40,
               astar_timeout: float | None = None, configurations: Sequence[Configuration] = CONFIGURATIONS,
               on_row: Callable[[Row], None] | None = None) -> list[Row]:
    rows = []
    for config in configurations:
        rows.append(run_row(config, model=model, workers=workers, max_horizon=max_horizon,
                            astar_timeout=astar_timeout))
        if on_row is not None:
            on_row(rows[-1])
    return rows


def markdown(rows: Sequence[Row]) -> str:
    lines = ["| quantitative | step height | start | paper | cpqplan | transitions | CP-SAT s | valid | agrees | "
             "explicit A* (MaxQMD) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        c = r.config
        lines.append(f"| {'yes' if c.quantitative else 'no'} | {c.step_height or '-'} | {c.start} | {c.paper} | "
                     f"{r.classification.label} | {r.length if r.length is not None else '-'} | {r.seconds:.2f} | "
                     f"{'-' if r.valid is None else 'yes' if r.valid else 'NO'} | {'yes' if r.agrees else 'NO'} | "
                     f"{explicit_text(r)} |")
    for r in rows:
        if not r.actions:
            continue
        lines += ["", f"### {r.config.name}: {r.classification.label}", "",
                  "| action | states | v | hd | theta_f |", "|---|---|---|---|---|"]
        lines += [f"| {a['number']} | {a['states'][0]}..{a['states'][1]} | {a['v']} | {a['hd']} | {a['theta_f']} |"
                  for a in r.actions]
    return "\n".join(lines) + "\n"

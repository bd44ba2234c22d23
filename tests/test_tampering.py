"""The validator judges a plan by the problem it is given, never by the plan's own claims: a corpus of
tampered plan files, each of which must be INVALID (and the untampered files VALID, so that the corpus
tests the validator and not the tampering)."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import cpqplan
from cpqplan_cli.app import app

MODELS = Path(__file__).resolve().parent.parent / "models"

# Two control valves feed a tank: qualitatively the level can reach `full` (the sum's signs allow it), but
# the valves together deliver at most 2 x 10 units where `full` needs 100: only the numbers rule it out.
MIXER = """
name: mixer
doc: two valves whose sum is too small to reach the mark
quantities:
  u: {landmarks: [zero: 0, open: 10], control: true}
  v: {landmarks: [zero: 0, open: 10], control: true}
  y: {landmarks: [zero: 0, full: 100]}
rules:
  - name: mixing
    constraints:
      - sum(u, v, y): [[zero, zero, zero]]
scenarios:
  reach:
    initial: {u: zero/std, v: zero/std, y: zero/std}
    goal: {y: full}
"""


@pytest.fixture(scope="module")
def heater() -> tuple[cpqplan.Problem, dict[str, Any]]:
    problem = cpqplan.load_problem(MODELS / "heater.yaml", "warm_up_numeric")
    result = cpqplan.solve(problem, workers=1)
    assert result.plan is not None and result.plan.witnesses is not None
    return problem, result.plan.to_dict(result.status, result.stats)


@pytest.fixture(scope="module")
def mixer(tmp_path_factory) -> tuple[cpqplan.Problem, dict[str, Any], Path]:
    path = tmp_path_factory.mktemp("mixer") / "mixer.yaml"
    path.write_text(MIXER)
    problem = cpqplan.load_problem(path, "reach")
    assert cpqplan.solve(problem, workers=1, horizon="auto", max_horizon=12).plan is None
    qualitative = cpqplan.load_problem(path, "reach", quantitative=False)
    result = cpqplan.solve(qualitative, workers=1)
    assert result.status is cpqplan.Status.SOLVED_OPTIMALLY
    return problem, result.plan.to_dict(result.status, result.stats), path


def _set(field: str, value: Any) -> Callable[[dict], None]:
    def change(data: dict) -> None:
        data[field] = value
    return change


def _drop(field: str) -> Callable[[dict], None]:
    return lambda data: data.pop(field)


def _action(change: Callable[[list], None]) -> Callable[[dict], None]:
    return lambda data: change(data["actions"])


def _witness(row: int, value: Any, quantity: str = "temp") -> Callable[[dict], None]:
    def change(data: dict) -> None:
        data["witnesses"][row][quantity] = value
    return change


def _add_control(actions: list) -> None:
    actions[0]["controls"]["temp"] = "outside/std"


def _extra_action(actions: list) -> None:
    actions.append({**copy.deepcopy(actions[-1]), "number": len(actions) + 1})


def _widen_range(actions: list) -> None:
    actions[-1]["ranges"]["power"] = [0.0, 1500.0]


TAMPERINGS: dict[str, Callable[[dict], None]] = {
    "quantitative claimed false": _set("quantitative", False),
    "quantitative as a string": _set("quantitative", "yes"),
    "semantics changed": _set("semantics", "kuipers"),
    "semantics invalid": _set("semantics", "magic"),
    "length changed": _set("length", 1),
    "length as a string": _set("length", "2"),
    "time_steps under bratko": _set("time_steps", 1),
    "model renamed": _set("model", "bathtub"),
    "status says unsolvable": _set("status", "UNSOLVABLE_PROVEN"),
    "status unknown": _set("status", "PERFECT"),
    "quantities reordered": lambda d: d["quantities"].reverse(),
    "quantities missing one": lambda d: d["quantities"].pop(),
    "scenario changed": _set("scenario", "warm_up"),
    "parameters changed": _set("set", {"t_comfort": "21 degC"}),
    "parameter unknown": _set("set", {"depth": "40 cm"}),
    "unknown field": _set("valid", True),
    "format changed": _set("format", "cpqplan.result"),
    "version changed": _set("version", 2),
    "action's control changed": _action(_add_control),
    "action added": _action(_extra_action),
    "action deleted": _action(lambda actions: actions.pop()),
    "action renumbered": _action(lambda actions: actions[0].update(number=7)),
    "action's end moved": _action(lambda actions: actions[0].update(end=1)),
    "action's range changed": _action(_widen_range),
    "actions removed": _drop("actions"),
    "witness off its landmark": _witness(-1, 201),
    "witness as a float": _witness(1, 100.5),
    "witness as a string": _witness(1, "100"),
    "witness as a boolean": _witness(0, False),
    "witness row missing": lambda d: d["witnesses"].pop(),
    "witness row names an unknown quantity": lambda d: d["witnesses"][0].update(depth=3),
    "state changed": lambda d: d["states"][1].update(temp="comfort/std"),
    "state dropped": lambda d: (d["states"].pop(1), d["witnesses"].pop(1)),
    "other plans of --all include a bad one": _set("all_plans", [[{"power": "zero/std"}]]),
    "box that misses the witness": _set("bounds", None),  # replaced below with a real box table
}


def _boxes(data: dict) -> None:
    """Boxes that hold every witness but the first one's level."""
    data["bounds"] = [{n: [w, w] for n, w in row.items()} for row in data["witnesses"]]
    data["bounds"][0]["temp"] = [51, 51]


TAMPERINGS["box that misses the witness"] = _boxes


def test_the_untampered_plans_are_valid(heater, mixer):
    problem, data = heater
    assert cpqplan.validate_plan(problem, data).valid
    qualitative = cpqplan.load_problem(mixer[2], "reach", quantitative=False)
    assert cpqplan.validate_plan(qualitative, mixer[1]).valid


@pytest.mark.parametrize("name", TAMPERINGS)
def test_a_tampered_plan_is_invalid(heater, name):
    problem, data = heater
    tampered = copy.deepcopy(data)
    TAMPERINGS[name](tampered)
    verdict = cpqplan.validate_plan(problem, tampered)
    assert not verdict.valid, name


def test_a_qualitative_plan_is_no_plan_of_the_quantitative_problem(mixer):
    problem, data, _ = mixer
    verdict = cpqplan.validate_plan(problem, data)
    assert (verdict.valid, verdict.kind) == (False, "header")
    assert "quantitative" in verdict.message
    claimed = {**copy.deepcopy(data), "quantitative": True}  # and claiming otherwise does not help
    verdict = cpqplan.validate_plan(problem, claimed)
    assert (verdict.valid, verdict.kind) == (False, "witness")
    assert "no witness values fit these states" in verdict.message


def test_the_validator_finds_witnesses_for_an_explicit_engine_plan(heater):
    problem, _ = heater
    result = cpqplan.solve(problem, engine="bfs")
    assert result.plan is not None and result.plan.witnesses is None and result.plan.bounds is not None
    assert cpqplan.validate_plan(problem, result.plan).valid


def test_the_command_line_validator_takes_the_problem_from_its_arguments(heater, mixer, tmp_path):
    runner = CliRunner()
    _, data, path = mixer
    plan_file = tmp_path / "mixer.json"
    plan_file.write_text(json.dumps({**data, "quantitative": True}))
    result = runner.invoke(app, ["validate", str(path), str(plan_file)])
    assert result.exit_code == 6 and "INVALID (witness)" in result.output
    plan_file.write_text(json.dumps(data))
    assert runner.invoke(app, ["validate", str(path), str(plan_file)]).exit_code == 6
    assert runner.invoke(app, ["validate", str(path), str(plan_file), "--qualitative"]).exit_code == 0
    _, good = heater
    tub = tmp_path / "tub.json"
    for name in ("semantics changed", "action deleted", "length changed"):
        tampered = copy.deepcopy(good)
        TAMPERINGS[name](tampered)
        tub.write_text(json.dumps(tampered))
        result = runner.invoke(app, ["validate", "heater", str(tub), "-s", "warm_up_numeric"])
        assert result.exit_code == 6 and result.output.startswith("INVALID"), name

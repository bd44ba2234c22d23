"""`cpqplan explain`: an irreducible core, named as the model file names it, and parameter boundaries."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cpqplan.explain import boundary, explain
from cpqplan.model.problem import load_problem
from cpqplan.solve import solve
from cpqplan_cli.app import app

# two controls add up to c; the goal asks c to be at a target the controls' ranges may not reach, and a
# forbidden region and a rule that never matter are there to be left out of every core
ADDER = """\
name: adder
parameters:
  a_max: {default: 3 m}
  b_max: {default: 4 m}
  target: {default: 8 m}
quantities:
  a: {landmarks: [zero: 0, amax: a_max], unit: m, resolution: 1 cm, control: true}
  b: {landmarks: [zero: 0, bmax: b_max], unit: m, resolution: 1 cm, control: true}
  c: {landmarks: [zero: 0, tgt: target, inf], unit: m, resolution: 1 cm}
  d: {landmarks: [zero: 0, inf], unit: m, resolution: 1 cm}
rules:
  - name: adds
    constraints:
      - sum(a, b, c)
  - name: unrelated
    constraints:
      - constant(d)
forbidden:
  - {name: far, when: d = inf}
scenarios:
  reach:
    initial: {a: zero/std, b: zero/std, d: zero/std}
    goal: {c: tgt/std}
"""


@pytest.fixture
def adder(tmp_path) -> Path:
    path = tmp_path / "adder.yaml"
    path.write_text(ADDER)
    return path


def test_the_core_names_the_rule_and_the_goal_with_their_lines(adder):
    problem = load_problem(adder, "reach")
    assert solve(problem, horizon=6).plan is None  # 3 m + 4 m < 8 m: no plan
    why = explain(problem, horizon=6)
    assert not why.feasible and why.irreducible and not why.stopped
    named = {(r.kind, r.name): r for r in why.reasons}
    assert set(named) == {("rule", "adds"), ("goal", "c")}
    assert named[("rule", "adds")].where == f"{adder}:12" and "sum(a, b, c)" in named[("rule", "adds")].text
    assert named[("goal", "c")].where == f"{adder}:23" and named[("goal", "c")].text == "c: tgt/std"
    # leaving either out alone gives a plan: without the sum c moves freely, without the goal nothing is asked
    assert named[("goal", "c")].correction == 0 and named[("rule", "adds")].correction is not None


def test_a_problem_with_a_plan_has_nothing_to_explain(adder):
    why = explain(load_problem(adder, "reach", overrides={"target": "6 m"}), horizon=6)
    assert why.feasible and why.reasons == []


def test_the_boundary_is_where_the_controls_stop_reaching(adder):
    def load(value: str):
        return load_problem(adder, "reach", overrides={"target": value})

    found = boundary(load, lambda p: solve(p, max_horizon=8), "target", "1 m", "10 m", "1 cm")
    lo, hi = found.planned
    # a_max + b_max = 7 m, and the sum holds to its tolerance of a resolution step per term (docs/semantics.md)
    assert found.changes and lo == 1 and 7 <= hi <= 7.03 and found.resolution == pytest.approx(0.01)
    assert found.probes[0].status == "SOLVED_OPTIMALLY" and found.probes[1].status != "SOLVED_OPTIMALLY"
    assert found.sentence().startswith("a plan for target from 1 to 7.0")


def test_the_command_line_explains_and_bisects(adder):
    runner = CliRunner()
    result = runner.invoke(app, ["explain", str(adder), "-s", "reach", "--horizon", "6", "--json"],
                           catch_exceptions=False)
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    assert data["format"] == "cpqplan.explanation" and {r["name"] for r in data["reasons"]} == {"adds", "c"}
    table = runner.invoke(app, ["explain", str(adder), "-s", "reach", "--horizon", "6"], catch_exceptions=False)
    assert table.exit_code == 0 and "rule adds" in table.stdout and "irreducible" in table.stdout
    bisect = runner.invoke(app, ["explain", str(adder), "-s", "reach", "--parameter", "target", "--from", "1m",
                                 "--to", "10m", "--resolution", "1cm", "--max-horizon", "8", "--json"],
                           catch_exceptions=False)
    assert bisect.exit_code == 0 and 7 <= json.loads(bisect.stdout)["planned"][1] <= 7.03

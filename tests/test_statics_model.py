"""The statics-aware Negotiator model: it keeps Table 2's qualitative and 20 cm rows, its approaches switch
where its own statics thresholds say, and ``experiment agreement`` sets it beside the simulated envelope."""

from __future__ import annotations

import json
import math

import pytest

import cpqplan
from cpqplan.domains.negotiator import classify
from cpqplan.domains.statics import model_limits
from cpqplan.errors import DataFileError, ModelError
from cpqplan.experiments import agreement as A
from cpqplan.experiments import envelope as E
from cpqplan.experiments.table2 import CONFIGURATIONS, expected, run_row

STATICS = cpqplan.shipped_model("negotiator_statics")


def plan(height: str | None, start: str = "forward", **overrides: str):
    values = {"h_step": height, **overrides} if height else dict(overrides)
    problem = cpqplan.load_problem(STATICS, start, overrides=values, quantitative=height is not None)
    result = cpqplan.solve(problem, workers=1, min_actions=True, max_horizon=40)
    if result.plan is not None:
        assert cpqplan.validate_plan(problem, result.plan).valid
    return result


def test_the_com_parameters_come_from_the_mass_layout_and_move_the_limits():
    default = E.ROBOTS[0].plan_overrides(STATICS, 20)
    assert default == {"com_lead": "3.36 cm", "com_height": "2.26 cm"}
    # the kinematic model cannot see the COM: its COM robots share the default geometry's plans
    kinematic = cpqplan.shipped_model("negotiator_step")
    assert E.ROBOTS[3].plan_overrides(kinematic, 20) == {} and E.ROBOTS[3].plan_group(kinematic) == "default"
    assert E.ROBOTS[3].plan_group(STATICS) == "COM -5 cm"
    assert float(E.ROBOTS[3].plan_overrides(STATICS, 20)["com_lead"].split()[0]) < 3.36
    one, two = model_limits(30, 60, 3.36, 2.26)
    assert 25.5 < one < 26.0 and 49.5 < two < 50.0  # below the kinematic 30 / 60
    forward, back = model_limits(30, 60, 8.36, 2.26), model_limits(30, 60, -1.64, 2.26)
    assert forward[0] == 30.0 and back[0] < one  # moving the COM trades Approach 1 height ...
    assert forward[1] < two < back[1]  # ... for Approach 2 height


@pytest.mark.slow
@pytest.mark.parametrize("config", [c for c in CONFIGURATIONS if c.step_height in (None, "20 cm")],
                         ids=lambda c: c.name)
def test_statics_model_keeps_the_qualitative_and_20_cm_rows_of_table2(config):
    row = run_row(config, model=STATICS)
    assert row.valid and row.classification == expected(config), row.classification


@pytest.mark.slow
@pytest.mark.parametrize("height,approach", [("26 cm", 1), ("27 cm", 2), ("51 cm", 2), ("52 cm", None)])
def test_approaches_switch_at_the_models_statics_limits(height, approach):
    """Derived limits 25.8 cm (Approach 1) and 49.8 cm (Approach 2), which the witnesses' tolerances stretch
    by about a centimetre; the kinematic model's are 30 and 60."""
    result = plan(height)
    assert classify(result.plan).approach == approach
    if approach is None:
        assert result.status is cpqplan.Status.UNSOLVABLE_INCOMPLETELY


@pytest.mark.slow
def test_agreement_of_both_models_with_a_simulated_envelope(tmp_path):
    robots = [E.ROBOTS[0], E.ROBOTS[3]]  # default; COM 5 cm back: Approach 1 up to 21.3 cm in the statics model
    cells = E.run([25.0], robots=robots, approaches=[1], budget=2, refine_boundaries=False, executor="serial")
    E.write(tmp_path / "env", cells, {"budget": 2})
    rows = A.run(A.load_cells(tmp_path / "env"), robots=robots, executor="serial")
    by = {r.robot: r for r in rows}
    assert [r.robot for r in rows] == ["default", "COM -5 cm"]
    assert by["default"].kinematic.approach == 1 and by["default"].statics.approach == 1
    assert by["COM -5 cm"].kinematic.approach == 1 and by["COM -5 cm"].statics.approach == 2
    for r in rows:  # the simulation tried Approach 1 only
        assert r.tried == [1] and r.simulated in ([], [1])
        assert r.verdict("kinematic") == ("agrees" if 1 in r.simulated else "disagrees")
    assert by["COM -5 cm"].verdict("statics") == "untested"  # its Approach 2 was not executed
    assert by["COM -5 cm"].failure("statics") == "not executed"
    assert by["default"].verdict("statics") == by["default"].verdict("kinematic")
    A.write(tmp_path / "agree", rows, {"margin": 2.0})
    data = json.loads((tmp_path / "agree" / "agreement.json").read_text())
    assert data["format"] == "cpqplan.agreement" and len(data["rows"]) == 2
    assert data["summary"]["rows"] == 2 and data["summary"]["statics_over_kinematic_time"] > 0
    assert len((tmp_path / "agree" / "agreement.csv").read_text().splitlines()) == 3


def test_agreement_cli_rejects_a_file_that_is_not_an_envelope(tmp_path):
    from typer.testing import CliRunner

    from cpqplan_cli.app import app

    bad = tmp_path / "envelope.json"
    bad.write_text(json.dumps({"format": "something else"}))
    out = tmp_path / "agree"
    runner = CliRunner()
    for source, code in ((bad, 5), (tmp_path / "missing", 5)):
        result = runner.invoke(app, ["experiment", "agreement", "--envelope", str(source), "--out", str(out)])
        assert result.exit_code == code, result.output
        assert "envelope" in result.output
    assert runner.invoke(app, ["experiment", "agreement", "--margin", "-1", "--out", str(out)]).exit_code == 2
    assert not out.exists()


def test_the_executor_derives_the_com_terms_the_robot_does_not_measure():
    """The statics quantities are functions and sums of measured ones; the abstraction fills them in with
    the model's own expressions, the heading-dependent term by the rule whose heading holds."""
    from cpqplan.execute.abstraction import Abstraction

    model = cpqplan.load_problem(STATICS).model
    com = {"ka", "ke", "kk", "comy", "kax", "kex", "kx", "comx"}
    measured = {q.name: 0.0 for q in model.quantities if q.name not in com}
    theta, length, lead, height = 20.0, 60.0, 3.36, 2.26
    s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
    pos = {"theta_b": theta, "sby": -length * s, "sbx": -length * c, "pos_by": 3.0, "pos_bx": 40.0}
    a = length / 2 + lead
    for hd, sign in ((0.0, 1), (180.0, -1)):
        obs = Abstraction(model).complete({**measured, **pos, "hd": hd})
        assert obs["ka"] == pytest.approx(a * s)
        assert obs["ke"] == pytest.approx(-height * s * s / c)
        assert obs["comy"] == pytest.approx(3.0 + a * s - height * s * s / c)
        assert obs["kex"] == pytest.approx(-sign * height * s)
        assert obs["comx"] == pytest.approx(40.0 + a * c - sign * height * s)
    ab = Abstraction(model)
    ab.complete({**measured, **pos, "hd": 0.0})
    turning = ab.complete({**measured, **pos, "hd": 90.0})  # between the headings no rule defines kex
    assert {"kex", "kx", "comx"} <= ab.stale and "ka" not in ab.stale
    assert turning["kex"] == pytest.approx(-height * s)  # it keeps its last value
    from cpqplan.execute.matching import unmet
    from cpqplan.execute.targets import Target

    kx = model.quantity("kx")
    waiting = Target("kx", kx.index, 0, -1, 1, -1, 0.0, 0)  # (zero, kxmax) -> zero
    state = tuple((1, 0) for _ in model.quantities)
    assert unmet([waiting], state) == [waiting] and unmet([waiting], state, stale=ab.stale) == []
    del measured["v"]  # nothing defines the speed from the rest
    with pytest.raises(ModelError, match="does not measure v,"):
        Abstraction(model).complete({**measured, **pos})


def test_derived_terms_keep_the_sign_their_inputs_give_them():
    """ke = -e sin^2/cos is 0.7 mm at a 10 deg pitch, inside a sensor's 3 mm band: read with that band it stays
    "zero" and a plan asking for ke < 0 never sees it. Computed from snapped inputs and read with a hair's band,
    it is negative whenever the pitch reads positive, and exactly zero while the pitch reads zero."""
    from cpqplan.execute.abstraction import Abstraction

    model = cpqplan.load_problem(STATICS).model
    com = {"ka", "ke", "kk", "comy", "kax", "kex", "kx", "comx"}
    for theta, expected_ke in ((10.0, "kemin..zero"), (1.0, "zero"), (-1.2, "zero")):
        s, c = math.sin(math.radians(theta)), math.cos(math.radians(theta))
        obs = {q.name: 0.0 for q in model.quantities if q.name not in com}
        obs.update(theta_b=theta, sby=-60.0 * s, sbx=-60.0 * c, pos_bx=40.0, pos_x=40.0 + 60.0 * c,
                   pos_y=60.0 * s)
        ab = Abstraction(model)
        full = ab.complete(obs)
        assert ab.label(ab(0.0, full))["ke"] == f"{expected_ke}/std", theta
        if expected_ke == "zero":
            assert full["ke"] == 0.0  # the pitch snapped to its landmark: the term is exactly at its own


@pytest.mark.slow
def test_a_statics_model_plan_executes_and_climbs():
    from cpqplan.climb import climb

    report = climb("15", model=STATICS)
    assert report.approach.startswith("Approach 1") and report.success


def test_agreement_combines_envelopes_and_rejects_a_cell_two_of_them_hold(tmp_path):
    from typer.testing import CliRunner

    from cpqplan_cli.app import app

    def cell(approach: int, height: float, climbed: bool) -> E.Cell:
        return E.Cell(robot="default", approach=approach, height=height, plan="plan", transitions=17,
                      direct=climbed, learnt=None, trials=1 if climbed else None,
                      reason="" if climbed else "tip-over", statics=True, kinematic=True, plan_seconds=1.0,
                      wall_seconds=1.0)

    E.write(tmp_path / "a1", [cell(1, 20.0, True), cell(1, 30.0, False)], {"budget": 30})
    E.write(tmp_path / "a2", [cell(2, 30.0, True), cell(2, 40.0, False)], {"budget": 1})
    cells = A.load_envelopes([tmp_path / "a1", tmp_path / "a2"])
    assert [(c.approach, c.height, c.climbed) for c in cells] == [(1, 20.0, True), (1, 30.0, False),
                                                                  (2, 30.0, True), (2, 40.0, False)]
    assert A.simulated_boundaries(cells) == {"default": [25.0, 35.0]}  # climbs by 1, then by 2, then none
    with pytest.raises(DataFileError, match="both hold default, Approach 1, 20 cm"):
        A.load_envelopes([tmp_path / "a1", tmp_path / "a1"])
    out = tmp_path / "agree"
    result = CliRunner().invoke(app, ["experiment", "agreement", "--envelope", str(tmp_path / "a1"),
                                      "--envelope", str(tmp_path / "a1"), "--out", str(out)])
    assert result.exit_code == 5 and "both hold" in result.output, result.output
    assert not out.exists()

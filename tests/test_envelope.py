"""The statics thresholds and `cpqplan experiment envelope` at a small scale."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest

from cpqplan.domains.statics import StaticsThresholds, _best, com_shifted
from cpqplan.experiments import envelope as E
from cpqplan.robot import RobotParams


def test_statics_tighten_the_kinematic_thresholds_and_move_with_the_com():
    base = RobotParams()
    t = StaticsThresholds.of(base)
    assert t.kinematic.approach1_up_to == 30 and t.kinematic.approach2_up_to == 60
    assert 25 < t.approach1_com < 30 and 45 < t.approach2_com < 57
    assert t.approach1_up_to == t.approach1_com and t.approach2_up_to == t.approach2_com
    forward, back = (StaticsThresholds.of(com_shifted(base, s)) for s in (0.05, -0.05))
    # the COM ahead helps the front-first climb and hurts the base-first one, and the other way round
    assert back.approach1_com < t.approach1_com < forward.approach1_com
    assert forward.approach2_com < t.approach2_com < back.approach2_com
    assert forward.approach1_up_to == 30  # then the flipper's reach binds, as in the kinematic model
    longer = StaticsThresholds.of(base.with_(f_length=0.45))
    assert longer.approach2_com - t.approach2_com > 10  # each cm of flipper lifts the axle a cm
    assert t.expected(10) == 1 and t.expected(40) == 2 and t.expected(58) is None


def test_without_an_offset_the_com_passes_a_corner_as_high_as_its_lever():
    """e = 0 and no roller: the bound is a · sin(θ max) (the kinematic L/2 at 90 deg); e > 0 costs height."""
    pitch = np.linspace(0.5, 89.5, 500)
    flat = _best(np.zeros_like(pitch), np.full_like(pitch, 0.3), np.zeros_like(pitch), pitch)
    assert flat.pitch == 89.5 and abs(flat.height - 0.3) < 1e-4
    raised = _best(np.zeros_like(pitch), np.full_like(pitch, 0.3), np.full_like(pitch, 0.03), pitch)
    assert raised.height < flat.height and raised.pitch < 80


def test_boundaries_and_the_heights_between_them():
    def cell(robot, h, climbed):
        return E.Cell(robot, 1, h, "plan", 10, climbed, None, 1 if climbed else None, "", True, True, 1.0, 1.0)

    cells = [cell("default", 10, True), cell("default", 15, True), cell("default", 20, False),
             cell("COM -5 cm", 10, True), cell("COM -5 cm", 15, False), cell("COM -5 cm", 20, False)]
    assert E.boundaries(cells) == {("default", 1): [(15, 20)], ("COM -5 cm", 1): [(10, 15)]}
    assert E.refinement_heights(cells, E.ROBOTS, 1.0) == {("default", 1): [11, 12, 13, 14, 16, 17, 18, 19]}


def _cell(robot: str, h: float, plan: str, climbed: bool = False, approach: int = 1, probe_from=None) -> E.Cell:
    return E.Cell(robot, approach, h, plan, 10 if plan != "no plan" else None, climbed if plan != "no plan" else None,
                  None, None, "" if climbed else "tip-over", True, True, 1.0, 1.0, probe_from)


def test_a_probe_takes_the_highest_plan_below_and_searches_only_where_the_run_has_none():
    cells = [_cell("default", 20, "plan", True), _cell("default", 25, "plan"), _cell("default", 30, "no plan"),
             _cell("default", 35, "other approach"), _cell("COM -5 cm", 35, "no plan"),
             _cell("COM -5 cm", 40, "no plan"), _cell("default", 40, "no plan", approach=2),
             _cell("default", 45, "probe", probe_from=25)]
    robots = [E.ROBOTS[0], E.ROBOTS[3]]  # the kinematic model: one plan group, "default"
    asked = []

    def find(keys):
        asked.extend(keys)
        return [None for _ in keys]

    keys = E.probe_keys(cells, robots, E.negotiator_model(None), 5.0, find)
    # Approach 1: 30, 35 (one group for both robots) and 40 from the 25 cm plan; a probed cell is not probed again
    assert keys == [("default", 1, 30, 25), ("default", 1, 35, 25), ("default", 1, 40, 25)]
    assert asked == [("default", 2, 40, 5.0)]  # Approach 2 has no plan below 40 cm here: search, found none
    assert E.probe_keys(cells, robots, E.negotiator_model(None), 5.0, lambda ks: [15.0 for _ in ks])[-1] == (
        "default", 2, 40, 15.0)


def test_a_probe_counts_as_executed_in_the_agreement():
    from cpqplan.experiments import agreement as A

    none = A.Answer(None, "no climb", None, "UNSOLVABLE_INCOMPLETELY", 1.0)
    a2 = _cell("default", 40, "plan", approach=2)
    probe = _cell("default", 40, "probe", probe_from=25)
    assert probe.executed and not _cell("default", 40, "no plan").executed
    assert A.failure_text(probe) == "tip-over (probe: the 25 cm plan)" and A.failure_text(a2) == "tip-over"
    row = A.Row("default", 40, none, none, [], [1, 2], {1: A.failure_text(probe), 2: a2.reason}, False)
    assert row.verdict("statics") == "agrees"
    row.tried = [2]  # without the probe Approach 1 was never executed: a no-plan answer stays untested
    assert row.verdict("statics") == "untested"


@pytest.mark.slow
def test_a_probe_executes_the_highest_plan_below_on_the_higher_step(tmp_path):
    """35 cm is above Approach 1's kinematic limit (30 cm): the 30 cm plan, read against the 35 cm step,
    tips the robot over (seen in a real run; the learner's second trial too)."""
    from typer.testing import CliRunner

    from cpqplan_cli.app import app

    result = CliRunner().invoke(app, ["experiment", "envelope", "--from", "35", "--to", "35", "--fine", "0",
                                      "--robots", "default", "--approaches", "1", "--budget", "2", "--probe",
                                      "--executor", "serial", "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    data = json.loads((tmp_path / "envelope.json").read_text())
    (cell,) = data["cells"]
    assert data["probe"] is True
    assert cell["plan"] == "probe" and cell["probe_from"] == 30 and cell["transitions"] == 13
    assert cell["climbed"] is False and cell["reason"].startswith("tip-over") and not cell["kinematic"]


@pytest.mark.slow
def test_envelope_cells_at_20_cm(tmp_path):
    robots = [E.ROBOTS[0], E.ROBOTS[3]]  # default and COM -5 cm share the default geometry's plans
    cells = E.run([20.0], robots=robots, budget=2, refine_boundaries=False, executor="serial")
    by = {(c.robot, c.approach): c for c in cells}
    assert len(cells) == 4
    a1 = by["default", 1]
    assert a1.plan == "plan" and a1.direct and a1.climbed and a1.trials == 1 and a1.statics and a1.kinematic
    a2 = by["default", 2]
    assert a2.plan == "plan" and a2.transitions > a1.transitions and a2.statics
    assert by["COM -5 cm", 1].transitions == a1.transitions  # the same plan, another robot
    for c in cells:
        print(c)
    E.write(tmp_path, cells, {"budget": 2})
    data = json.loads((tmp_path / "envelope.json").read_text())
    assert data["format"] == "cpqplan.envelope" and len(data["cells"]) == 4 and data["budget"] == 2
    assert (tmp_path / "envelope.png").stat().st_size > 5_000
    assert len((tmp_path / "envelope.csv").read_text().splitlines()) == 5


def test_envelope_cli_bad_flags_exit_2_and_write_nothing(tmp_path):
    from typer.testing import CliRunner

    from cpqplan_cli.app import app

    out = tmp_path / "env"
    runner = CliRunner()
    for args in (["--robots", "default,tank"], ["--approaches", "3"], ["--from", "40", "--to", "10"], ["--fine", "-1"],
                 ["--executor", "dask"]):
        result = runner.invoke(app, ["experiment", "envelope", "--out", str(out), *args])
        assert result.exit_code == 2, (args, result.output)
    assert "tank" in runner.invoke(app, ["experiment", "envelope", "--robots", "tank"]).output
    assert not out.exists()


def test_experiment_library_calls_refuse_what_they_cannot_take_before_any_work():
    from cpqplan.errors import ArgumentError
    from cpqplan.experiments import table5
    from cpqplan.experiments.grid import even_grid
    from cpqplan.experiments.sweep import parse_horizons, sweep
    from cpqplan.jobs import make_executor

    calls = [
        (lambda: E.run([10.0], budget=0), "budget"),
        (lambda: E.run([10.0], fine=0), "fine"),
        (lambda: E.run([], budget=1), "heights"),
        (lambda: E.run([float("nan")]), "heights"),
        (lambda: even_grid(5, 20, 0), "step"),
        (lambda: even_grid(5, float("inf"), 5), "stop"),
        (lambda: even_grid(20, 5, 5), "stop"),
        (lambda: sweep("bathtub", [2], sets={"tub_height": "30 cm"}), "sets"),
        (lambda: parse_horizons("2:x"), "horizons"),
        (lambda: make_executor("serial", workers=None), "workers"),
        (lambda: make_executor("processes", workers=2, scheduler="tcp://h:1"), "scheduler"),
        (lambda: table5.run_cell(table5.table_rows()[0], False, "max", "bogus", {}), "engine"),
    ]
    for call, field in calls:
        with pytest.raises(ArgumentError) as err:
            call()
        assert err.value.field == field
    assert even_grid(5, 20, 5) == [5, 10, 15, 20]


def test_an_envelope_cell_of_the_wrong_type_is_a_data_file_error(tmp_path):
    from dataclasses import asdict

    from cpqplan.errors import DataFileError
    from cpqplan.experiments import agreement

    good = asdict(E.Cell("default", 1, 10.0, "plan", 13, True, None, 1, "", True, True, 1.0, 9.0))
    for change, field in (({"approach": "1"}, "cells[0].approach"), ({"direct": "no"}, "cells[0].direct"),
                          ({"height": None}, "cells[0].height"), ({"robot": 3}, "cells[0].robot"),
                          ({"approach": 3}, "cells[0].approach"), ({"transitions": True}, "cells[0].transitions"),
                          ({"probe_from": "30"}, "cells[0].probe_from")):
        path = tmp_path / "envelope.json"
        path.write_text(json.dumps({"format": "cpqplan.envelope", "cells": [{**good, **change}]}))
        with pytest.raises(DataFileError, match=rf"envelope\.json: {re.escape(field)}: "):
            agreement.load_cells(path)
    path.write_text(json.dumps({"format": "cpqplan.envelope", "cells": [good]}))
    assert agreement.load_cells(path)[0].climbed
    # an envelope written before probes existed has no probe_from: its cells were no probes
    del good["probe_from"]
    path.write_text(json.dumps({"format": "cpqplan.envelope", "cells": [good]}))
    assert agreement.load_cells(path)[0].probe_from is None


def test_no_rows_meet_no_target_and_no_runs_write_nothing(tmp_path):
    from cpqplan.errors import ArgumentError
    from cpqplan.experiments import agreement
    from cpqplan.experiments import learning as L

    assert agreement.summary([])["target_met"] is False
    with pytest.raises(ArgumentError, match="no runs to write"):
        L.write(tmp_path / "out", L.Config(("10",), False, 1, 1, 1, 10.0), [], [], {})
    assert not (tmp_path / "out").exists()


def test_limits_are_the_thresholds_of_each_robot():
    # what `experiment envelope` prints per robot and approach: the derived limits, not a grid height
    # (docs/models/negotiator-statics.md, "The robots of the envelope")
    robots = {r.name: r for r in E.ROBOTS}
    got = {name: [tuple(round(x, 1) for x in E.limits(robots[name], a)) for a in (1, 2)] for name in robots}
    assert got == {"default": [(29.1, 30.0), (52.3, 60.0)], "flipper 45 cm": [(30.0, 30.0), (68.3, 75.0)],
                   "COM +5 cm": [(30.0, 30.0), (47.9, 60.0)], "COM -5 cm": [(24.5, 30.0), (56.8, 60.0)]}

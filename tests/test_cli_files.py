"""The command line's files and early checks: what plan files record, output paths that cannot be
written, problem and envelope files, and the experiments' arguments.

Every bad path or value is refused before any work (exit 2, or the input file's own code) or, when only
writing shows it, with an output error (exit 8); none leaves a file behind.
"""

from __future__ import annotations

import json
import os

import pytest
from typer.testing import CliRunner

import cpqplan
from cpqplan_cli.app import app

runner = CliRunner()


def run(*args: str):
    result = runner.invoke(app, list(args), catch_exceptions=False)
    assert "Traceback" not in result.output
    return result


def text(result) -> str:
    """The output as one line, without the frame typer draws around usage errors."""
    return " ".join(result.output.translate({ord(c): " " for c in "│╭╮╰╯─"}).split())


def test_a_plan_file_records_the_set_parameters_and_validate_judges_by_the_problem_given(tmp_path):
    out = tmp_path / "plan.json"
    assert run("plan", "bathtub", "-s", "fill_to_top", "--set", "tub_height=40cm", "-o", str(out)).exit_code == 0
    assert json.loads(out.read_text())["set"] == {"tub_height": "40cm"}
    assert run("validate", "bathtub", str(out), "-s", "fill_to_top", "--set", "tub_height=0.4m").exit_code == 0
    other = run("validate", "bathtub", str(out), "-s", "fill_to_top")  # the default tub is 50 cm
    assert other.exit_code == 6
    assert "INVALID (header): set: the plan was made with tub_height = 40.0 centimeter" in text(other)
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask


@pytest.mark.parametrize("args,reason", [
    (["plan", "bathtub", "--out", "{file}/plan.json"], "is a file, not a folder"),
    (["plan", "bathtub", "--out", "{dir}"], "is a folder: give a file name"),
    (["generate", "tanks", "3", "-o", "{file}/x.yaml"], "is a file, not a folder"),
    (["sweep", "bathtub", "--horizons", "1:2", "--csv", "{file}/rows.csv"], "is a file, not a folder"),
    (["run", "bathtub", "--out", "{file}"], "is a file, not a folder"),
    (["climb", "--out", "{file}"], "is a file, not a folder"),
    (["experiment", "table2", "--out", "{file}"], "is a file, not a folder"),
    (["experiment", "envelope", "--out", "{file}"], "is a file, not a folder"),
])
def test_an_output_path_that_cannot_be_written_is_refused_before_any_work(tmp_path, args, reason):
    blocker = tmp_path / "afile"
    blocker.write_text("")
    before = sorted(p.name for p in tmp_path.iterdir())
    result = run(*[a.format(file=blocker, dir=tmp_path) for a in args])
    assert result.exit_code == 2
    assert reason in text(result)
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_a_failed_write_is_an_output_error_and_leaves_no_file(tmp_path, monkeypatch):
    def full(*_):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("cpqplan_cli.output.os.replace", full)
    result = run("plan", "bathtub", "--out", str(tmp_path / "plan.json"))
    assert result.exit_code == 8
    assert "output error:" in text(result) and "No space left on device" in text(result)
    assert list(tmp_path.iterdir()) == []


def test_sweep_makes_the_csv_folder_and_checks_every_set_value_first(tmp_path):
    csv_path = tmp_path / "new" / "rows.csv"
    assert run("sweep", "bathtub", "--horizons", "1:2", "--executor", "serial", "--csv", str(csv_path)).exit_code == 0
    assert csv_path.read_text().count("\n") == 3
    result = run("sweep", "bathtub", "--horizons", "1:2", "--executor", "serial", "-s", "fill_to_top",
                 "--set", "tub_height=40cm,abc")
    assert result.exit_code == 3 and "set.tub_height: unknown name 'abc'" in text(result)
    assert "SOLVED" not in result.output  # refused before the sweep ran


def test_an_unknown_model_name_is_a_problem_error_for_every_command():
    for command in (["plan", "nomodel"], ["run", "nomodel"], ["sweep", "nomodel", "--horizons", "1"]):
        result = run(*command)
        assert result.exit_code == 4, command
        assert "no shipped model 'nomodel'" in text(result)


def test_problem_file_errors_name_the_problem_file(tmp_path, stuck_tank):
    unknown = tmp_path / "p_unk.yaml"
    unknown.write_text("initial: {level: zero/inc}\ngoal: {levl: top/std}\n")
    result = run("plan", "bathtub", "--problem", str(unknown))
    assert result.exit_code == 4 and f"{unknown}: goal.levl: unknown quantity 'levl'" in text(result)
    stuck = tmp_path / "stuck.yaml"
    stuck.write_text("initial: {level: zero/inc, inflow: zero/std}\ngoal: {level: top}\n")
    result = run("plan", str(stuck_tank), "--problem", str(stuck))
    assert result.exit_code == 4 and f"{stuck}: initial:" in text(result)
    for content in ("", "- a\n- b\n"):
        unknown.write_text(content)
        result = run("plan", "bathtub", "--problem", str(unknown))
        assert result.exit_code == 4 and "a problem file must be a YAML mapping" in text(result)
    result = run("plan", "bathtub", "--problem", str(stuck), "-s", "fill_to_top")
    assert result.exit_code == 4 and "give a scenario or a problem file, not both" in text(result)


def test_a_plan_files_own_parameters_are_checked(tmp_path):
    data = json.loads(run("plan", "bathtub", "--json").stdout)
    path = tmp_path / "plan.json"
    for bad, code, reason in (("x", 5, "set: must map parameter names to values"),
                              ({"tub_height": "abc"}, 6, "set: the plan's parameters do not fit the model")):
        path.write_text(json.dumps({**data, "set": bad}))
        result = run("validate", "bathtub", str(path))
        assert result.exit_code == code and reason in text(result)


def test_a_closest_approach_is_validated_as_a_trajectory():
    result = run("plan", "bathtub", "--closest", "--horizon", "1", "--validate")
    assert result.exit_code == 12  # no plan within the horizon: the trajectory is not a plan
    assert "goal not reached: closest approach" in text(result) and "validator: VALID" in text(result)


def test_an_unsolved_result_prints_no_missing_counts():
    result = run("plan", "bathtub", "--horizon", "0")
    assert result.exit_code == 12 and "None" not in result.output


def test_import_refuses_a_goal_on_an_unknown_quantity_and_writes_nothing(tmp_path):
    db = tmp_path / "db_x.lp"
    db.write_text("qvar(x).\nlandmark(x,zero).\nlandmark(x,top).\nadjacent_landmark(x,zero,top).\n")
    goals = tmp_path / "goals_x.lp"
    goals.write_text("init(x,land(zero),inc).\ninit(zz,land(zero),inc).\ngoal(x,land(top),std).\n")
    out = tmp_path / "x.yaml"
    result = run("import-aspqsim", str(db), str(goals), "-o", str(out))
    assert result.exit_code == 3 and "goals_x.lp line 2: init names an unknown quantity 'zz'" in text(result)
    assert not out.exists()
    goals.write_text("init(x,land(zero),inc).\ngoal(x,land(top),std).\n")
    assert run("import-aspqsim", str(db), str(goals), "-o", str(out)).exit_code == 0 and out.exists()


def test_experiment_inputs_are_checked_before_any_work(tmp_path):
    fake = tmp_path / "fake.yaml"
    fake.write_text("extends: " + str(cpqplan.shipped_model("bathtub")) + "\nname: fake\n"
                    "scenarios:\n  forward: {initial: {amount: zero, inflow: if/std}, goal: {level: top/std}}\n")
    out = tmp_path / "out"
    cases = [
        (["climb", "--step-height", "0"], 2, "a step height must be a positive, finite length"),
        (["climb", "--step-height", "1e400"], 2, "a step height must be a positive, finite length"),
        (["experiment", "learning", "--heights", ",", "--no-approach2", "-o", str(out)], 2, "nothing to run"),
        (["experiment", "learning", "--heights", "10,-5", "-o", str(out)], 2, "positive, finite length"),
        (["experiment", "heights", "--executor", "dask", "--scheduler", "junk"], 2, "is not an address like"),
        (["experiment", "table5", "--model", str(fake)], 3, "not a Negotiator model: it has no parameter f_length"),
        (["run", "bathtub", "--perturb", "3", "-o", str(out)], 2, "has no simulator, so a perturbation"),
        (["run", "negotiator_step", "--perturb", "-1", "-o", str(out)], 2, "greater than or equal to 0"),
        (["run", "negotiator_step", "--video", "avi", "-o", str(out)], 2, "'avi' is not a recording kind"),
        (["climb", "--step-height", "10 deg"], 2, "'10 deg' is not a length"),
        (["climb", "--step-height", "20 percent"], 2, "'20 percent' is not a length"),
        (["climb", "--video", str(out / "climb.avi")], 2, "'avi' is not a recording kind"),
    ]
    for args, code, reason in cases:
        result = run(*args)
        assert result.exit_code == code, (args, result.output)
        assert reason in text(result), args
    assert not out.exists()


def test_a_video_without_a_gl_backend_is_refused_before_planning(tmp_path, monkeypatch):
    # with no headless GL library, recording would fail only after planning and executing (exit 16)
    import ctypes.util

    import cpqplan.pipeline as pipeline

    monkeypatch.setattr(ctypes.util, "find_library", lambda name: None)
    out = tmp_path / "out"
    for args in (["run", "negotiator_step", "--video", "gif", "-o", str(out)],
                 ["climb", "--step-height", "10", "--video", str(out / "climb.gif")]):
        result = run(*args)
        assert result.exit_code == 2 and "no headless GL backend to render with" in text(result), args
    with pytest.raises(cpqplan.errors.ArgumentError, match="no headless GL backend"):
        pipeline.run("negotiator_step", video="gif", out=out)
    assert not out.exists()


def test_run_checks_its_library_arguments_before_planning(tmp_path):
    import cpqplan.pipeline as pipeline

    for kwargs, field in (({"video": "gif"}, "video"), ({"max_time": -1}, "max_time"),
                          ({"learn_budget": -5}, "learn_budget"), ({"workers": 0}, "workers"),
                          ({"max_horizon": -1}, "max_horizon")):
        with pytest.raises(cpqplan.errors.ArgumentError) as err:
            pipeline.run("bathtub", **kwargs)
        assert err.value.field == field, kwargs


def test_a_report_folder_holds_only_this_runs_files(tmp_path):
    out = tmp_path / "report"
    assert run("run", "bathtub", "-o", str(out)).exit_code == 0
    earlier = json.loads((out / "summary.json").read_text())
    assert earlier["format"] == "cpqplan.run" and "plan.json" in earlier["files"]
    # the user's own files, even under a report file's name, are not the earlier run's: they stay
    (out / "rollout.csv").write_text("mine\n")
    (out / "notes.txt").write_text("mine\n")
    result = run("run", "bathtub", "--max-horizon", "1", "-o", str(out))
    assert result.exit_code == 12  # no plan of length <= 1
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report.html", "rollout.csv", "summary.json",
                                                     "summary.md"]
    assert "Files: `summary.md`, `summary.json`, `report.html`" in (out / "summary.md").read_text()


def test_files_are_written_whole_or_not_at_all(tmp_path):
    from cpqplan.writing import atomic, write_json

    target = tmp_path / "new" / "deeper" / "data.json"
    write_json(target, {"a": 1})  # the missing folders are made
    assert json.loads(target.read_text()) == {"a": 1}
    with pytest.raises(RuntimeError), atomic(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("the writer failed")
    assert json.loads(target.read_text()) == {"a": 1}  # the old file stands, no temporary is left
    assert [p.name for p in target.parent.iterdir()] == ["data.json"]
    oct_mode = oct(target.stat().st_mode & 0o777)
    assert oct_mode == oct(0o666 & ~_umask())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_an_envelope_that_cannot_be_read_back_is_a_data_file_error(tmp_path):
    out = tmp_path / "agree"
    good = {"format": "cpqplan.envelope", "cells": []}
    for content, reason in (([], "format: not an envelope's JSON"),
                            ({**good, "cells": {"a": 1}}, "cells: must be a list of cells"),
                            ({**good, "cells": [{"robot": "default"}]}, "cells[0]: lacks approach"),
                            (good, "cells: the envelopes hold no cells")):
        path = tmp_path / "envelope.json"
        path.write_text(json.dumps(content))
        result = run("experiment", "agreement", "--envelope", str(path), "--out", str(out))
        assert result.exit_code == 5 and "data file error:" in text(result) and reason in text(result), content
    assert not out.exists()


def test_a_figure_without_a_suffix_is_a_png(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cpqplan.writing import save_figure

    fig, _ = plt.subplots()
    save_figure(fig, tmp_path / "plot", dpi=50)
    assert (tmp_path / "plot").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

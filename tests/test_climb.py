"""`cpqplan climb` and `cpqplan.climb`: plan -> refine -> execute -> report, end to end."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from cpqplan.climb import climb, height_text
from cpqplan.shipped import shipped_model
from cpqplan_cli.app import app

runner = CliRunner()


@pytest.mark.parametrize(("text", "want"), [("20", "20 cm"), ("12.5", "12.5 cm"), ("0.2m", "0.2m"),
                                            ("200 mm", "200 mm")])
def test_heights_default_to_the_models_length_unit(text, want):
    assert height_text(text) == want


@pytest.mark.parametrize("text", ["high", "20 s", ""])
def test_a_height_that_is_not_a_length_is_refused(text):
    with pytest.raises(ValueError):
        height_text(text)


@pytest.mark.parametrize("args", [["--step-height", "high"], ["--step-height", "2 s"], ["--start", "sideways"],
                                  ["--video", "climb.avi"]])
def test_bad_climb_flags_exit_2_and_write_nothing(args, tmp_path):
    result = runner.invoke(app, ["climb", *args, "--out", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    assert not (tmp_path / "out").exists()


def test_a_variant_with_a_quantity_the_robot_cannot_measure_is_a_model_error(tmp_path):
    variant = tmp_path / "variant.yaml"
    variant.write_text(f"extends: {shipped_model('negotiator_step')}\nname: my_negotiator\n"
                       "quantities:\n  payload: {landmarks: [zero: 0, full: 5, inf], unit: kg}\n")
    result = runner.invoke(app, ["climb", "--model", str(variant), "--qualitative", "--out", str(tmp_path / "out")])
    assert result.exit_code == 3, result.output
    assert "variant.yaml" in result.output and "does not measure payload" in result.output
    assert not (tmp_path / "out").exists()


@pytest.mark.slow
def test_climb_10cm_reaches_the_goal_and_writes_its_files(tmp_path):
    out, plot, video = tmp_path / "out", tmp_path / "climb.png", tmp_path / "climb.gif"
    result = runner.invoke(app, ["climb", "--step-height", "0.1m", "--workers", "1", "--out", str(out),
                                 "--plot", str(plot), "--video", str(video)])
    assert result.exit_code == 0, result.output
    assert "Approach 1 (fall prevention)" in result.output and "Commanded set-points (refined" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["rollout"]["reason"] == "goal"
    assert summary["refinement"]["status"] == "optimal"
    assert summary["rollout"]["time_to_goal_s"] < 60
    assert json.loads((out / "plan.json").read_text())["length"] == summary["plan_length"]
    assert (out / "rollout.csv").stat().st_size > 100_000 and plot.stat().st_size > 20_000
    # the report page, as for `run`: the command, the plan's states, its plots and the video inside
    page = (out / "report.html").read_text()
    command = page.split("<p><code>")[1].split("</code>")[0]
    assert command.startswith("cpqplan climb --step-height 0.1m ") and "--workers 1" in command
    assert f"--out {out}" in command and "goal reached" in page
    assert page.count('src="data:image/png;base64,') == 2 and 'id="states"' in page
    assert 'src="http' not in page
    if video.exists():
        assert 'src="data:image/gif;base64,' in page
    if video.exists():  # headless rendering may be unavailable on a machine without EGL/OSMesa
        assert video.stat().st_size > 100_000 and video.read_bytes()[:3] == b"GIF"


@pytest.mark.slow
def test_the_refined_policy_drives_faster_than_the_landmark_one():
    refined = climb("10", workers=1)
    plain = climb("10", workers=1, refine_plan=False)
    assert refined.success and plain.success
    assert refined.rollout.time_to_goal < plain.rollout.time_to_goal
    print("time to goal: refined", refined.rollout.time_to_goal, "landmark set-points", plain.rollout.time_to_goal)


@pytest.mark.slow
def test_no_plan_means_no_execution(tmp_path):
    # a 100 cm step: nothing within 10 transitions (the 40-transition proof is Table 2's row)
    result = runner.invoke(app, ["climb", "--step-height", "100", "--max-horizon", "10", "--out", str(tmp_path)])
    assert result.exit_code == 12, result.output
    assert "no plan, so nothing to execute" in result.output
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["plan_status"] == "UNSOLVABLE_INCOMPLETELY" and "rollout" not in summary
    assert not (tmp_path / "rollout.csv").exists()


@pytest.mark.slow
def test_the_50cm_approach2_plan_is_executed_and_its_failure_measured():
    # docs/models/negotiator-statics.md: with 30 cm flippers the centre of mass rises to tip the base over a
    # 50 cm top with a 2.3 cm margin. The plan is Approach 2 and refines; the simulated robot does not get up
    # (docs/execution.md).
    report = climb("50", workers=1)
    assert report.approach.startswith("Approach 2") and report.refinement.status == "optimal"
    r = report.rollout
    assert not r.success and r.reason.split(" ")[0] in ("tip-over", "action", "stuck", "fell", "fall", "left")
    assert r.last_action >= 8  # it stood on its flippers and reversed onto the step before failing
    print("50 cm:", r.reason, "last action", r.last_action, "of", len(report.plan.actions()),
          "peak COM height", round(float(max(r.series["com_z"])), 3), "m")

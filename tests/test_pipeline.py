"""The whole pipeline (`cpqplan.pipeline.run`, `cpqplan run`) and the plan trajectory plot."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from cpqplan.domains.negotiator import classify
from cpqplan.model.problem import load_problem
from cpqplan.pipeline import run
from cpqplan.plan_plot import plot_plan
from cpqplan.shipped import shipped_model
from cpqplan.solve import solve
from cpqplan.validate import validate_plan
from cpqplan_cli.app import app

runner = CliRunner()


def test_plan_plot_is_written_and_refuses_unknown_quantities(tmp_path):
    problem = load_problem(shipped_model("two_tanks"))
    plan = solve(problem, engine="cpsat", workers=1).plan
    path = plot_plan(plan, tmp_path / "plan.png")
    assert path.stat().st_size > 10_000
    small = plot_plan(plan, tmp_path / "two.png", quantities=[plan.model.quantities[0].name])
    assert 0 < small.stat().st_size < path.stat().st_size
    with pytest.raises(ValueError, match="unknown quantities: nope"):
        plot_plan(plan, tmp_path / "x.png", quantities=["nope"])


def test_run_without_a_simulator_plans_refines_and_reports(tmp_path):
    report = run("bathtub", out=tmp_path / "r")
    assert report.plan is not None and report.plan.length == 2 and not report.simulated
    assert report.refinement.status == "optimal" and report.rollout is None and report.success is None
    names = {p.name for p in (tmp_path / "r").iterdir()}
    assert names == {"plan.json", "plan.png", "refinement.json", "summary.md", "summary.json", "report.html"}
    ref = json.loads((tmp_path / "r" / "refinement.json").read_text())
    assert ref["format"] == "cpqplan.refinement" and ref["status"] == "optimal" and len(ref["values"]) == 3
    assert "not simulated" in (tmp_path / "r" / "summary.md").read_text()
    assert validate_plan(report.problem, report.plan).valid


def test_run_cli_bad_input_exits_with_its_code_and_writes_nothing(tmp_path):
    out = tmp_path / "r"
    bad_video = runner.invoke(app, ["run", "bathtub", "--video", "avi", "--out", str(out)])
    assert bad_video.exit_code == 2 and "gif, mp4 or png" in " ".join(bad_video.output.replace("│", " ").split())
    unknown = runner.invoke(app, ["run", "no_such_model", "--out", str(out)])
    assert unknown.exit_code != 0 and "no_such_model" in unknown.output
    bad_set = runner.invoke(app, ["run", "bathtub", "--set", "nonsense", "--out", str(out)])
    assert bad_set.exit_code == 2
    assert not out.exists()


@pytest.mark.slow
def test_run_learns_when_the_refined_policy_fails(tmp_path):
    """The statics-aware model's 23 cm Approach 1 plan: the refined policy lands too hard after the COM passes
    the edge (1.2 m/s), and the learner finds set-points that climb (trial 16). (The 20 cm
    kinematic plan on a weakened robot used to serve; the executor now climbs it at once, or, at the box's
    corner, neither it nor 30 trials of the learner do.)"""
    report = run("negotiator_statics", "forward_approach1", overrides={"h_step": "23 cm"}, learn_budget=30,
                 max_time=90, out=tmp_path / "r")
    assert report.simulated and classify(report.plan).approach == 1
    assert not report.first_rollout.success and report.first_rollout.reason.split(" ")[0] in ("fall", "action")
    learnt = report.learning
    print("learning:", learnt.summary())
    assert learnt.success and 2 <= learnt.trials <= 30
    assert report.success and report.rollout.reason == "goal"
    files = {p.name for p in (tmp_path / "r").iterdir()}
    assert {"plan.json", "policy.json", "rollout.csv", "rollout.png", "learning.json", "summary.md"} <= files
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["learning"]["success"] and summary["rollout"]["success"]
    assert not summary["refined_policy_rollout"]["success"]
    policy = json.loads((tmp_path / "r" / "policy.json").read_text())
    assert len(policy["actions"]) == len(report.plan.actions())


@pytest.mark.slow
def test_run_cli_no_plan_exits_with_the_status_code(tmp_path):
    result = runner.invoke(app, ["run", "negotiator_step", "--set", "h_step=100cm", "--out", str(tmp_path / "r"),
                                 "--json"])
    assert result.exit_code == 12, result.output
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert summary["plan_length"] is None and summary["success"] is None

"""The command line: outputs, JSON, exit codes for every status and error class, no partial files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cpqplan_cli.app import app

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()


def run(*args: str):
    return runner.invoke(app, list(args), catch_exceptions=False)


def test_plan_prints_a_table_and_exits_0():
    result = run("plan", "bathtub")
    assert result.exit_code == 0
    assert "SOLVED_OPTIMALLY" in result.output and "Plan: 2 transitions" in result.output
    assert "top/std" in result.output


def test_plan_json_and_out_file(tmp_path):
    out = tmp_path / "plan.json"
    result = run("plan", "bathtub", "--json", "--validate", "--out", str(out))
    assert result.exit_code == 0
    data = json.loads(result.output)
    assert data["format"] == "cpqplan.plan" and data["version"] == 1 and data["length"] == 2
    assert data["validation"]["valid"] is True
    assert json.loads(out.read_text())["states"][-1]["level"] == "top/std"
    check = run("validate", "bathtub", str(out))
    assert check.exit_code == 0 and "VALID" in check.output


def test_validate_reports_invalid_plan_with_exit_6(tmp_path):
    data = json.loads(run("plan", "bathtub", "--json").output)
    data["states"][1]["level"] = "zero..top/std"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    result = run("validate", "bathtub", str(path))
    assert result.exit_code == 6
    assert "INVALID (constraint at state 1)" in result.output


def test_models_lists_shipped_models():
    result = run("models", "--json")
    assert result.exit_code == 0
    names = {m["name"] for m in json.loads(result.output)}
    assert "bathtub" in names


def test_simulate_counts_behaviours():
    result = run("simulate", "bathtub", "--depth", "10", "--json")
    data = json.loads(result.output)
    assert data["count"] == 3 and data["ends"] == {"quiescent": 3}
    tree = run("simulate", "bathtub")
    assert "3 behaviour(s)" in tree.output and "behaviour 3: quiescent" in tree.output


def test_status_exit_codes(wall_model):
    blocked = wall_model
    assert run("plan", str(blocked), "--engine", "astar").exit_code == 11  # UNSOLVABLE_PROVEN
    proven = run("plan", str(blocked))
    assert proven.exit_code == 11 and "horizons -" in proven.output and "reachability fixpoint" in proven.output
    assert run("plan", str(blocked), "--engine", "astar", "--horizon", "1").exit_code == 12  # UNSOLVABLE_INCOMPLETELY
    assert run("plan", str(blocked), "--max-horizon", "6").exit_code == 12  # cpsat: no plan within the bound
    assert run("plan", str(blocked), "--engine", "astar", "--timeout", "0").exit_code == 13  # TIMEOUT
    assert run("plan", str(blocked), "--timeout", "0").exit_code == 13
    assert run("plan", "bathtub", "--engine", "astar", "--heuristic", "total").exit_code == 10  # SOLVED_SATISFICING


@pytest.mark.parametrize("args,code,text", [
    (["plan", "bathtub", "--bogus"], 2, "No such option"),
    (["plan", "bathtub", "--set", "tub_height"], 2, "is not NAME=VALUE"),
    (["plan", "bathtub", "--heuristic", "fancy"], 2, "Invalid value"),
    (["plan", "bathtub", "--set", "tub_height=3kg"], 3, "set.tub_height: 3.0 kg cannot be converted to cm"),
    (["plan", "bathtub", "--set", "depth=3cm"], 3, "set.depth: unknown parameter"),
    (["plan", "nosuch"], 4, "no shipped model 'nosuch'"),
    (["plan", "bathtub", "-s", "drain"], 4, "no scenario named 'drain'"),
    (["validate", "bathtub", "missing.json"], 5, "cannot read the plan file"),
    (["plan", "bathtub", "--max-memory", "1"], 2, "use --engine astar or bfs"),
    (["plan", "bathtub", "--engine", "bfs", "--heuristic", "total"], 2, "--heuristic is the astar engine's"),
    (["plan", "bathtub", "--closest", "--horizon", "3", "--count"], 2, "so not with --closest"),
])
def test_bad_input_exit_codes(args, code, text):
    result = run(*args)
    assert result.exit_code == code
    assert text in " ".join(result.output.split())
    assert "Traceback" not in result.output


def test_model_errors_exit_3_and_write_nothing(write_model, tmp_path):
    bad = write_model("""
        name: broken
        quantities:
          x: {landmarks: [lo: 5, hi: 1], unit: m}
        scenarios:
          s: {initial: {x: lo}, goal: {x: hi}}
        """)
    out = tmp_path / "never.json"
    result = run("plan", str(bad), "--out", str(out))
    assert result.exit_code == 3
    assert "quantities.x.landmarks: values are not increasing" in " ".join(result.output.split())
    assert not out.exists()
    yaml_error = write_model("name: [oops\n", "bad_yaml.yaml")
    result = run("plan", str(yaml_error))
    assert result.exit_code == 3 and "malformed YAML" in result.output


def test_inconsistent_initial_state_exits_4(stuck_tank):
    path = stuck_tank
    result = run("plan", str(path))
    assert result.exit_code == 4
    assert "breaks rule 'fill': deriv(level, inflow)" in " ".join(result.output.split())


def test_unreadable_plan_file(tmp_path):
    path = tmp_path / "plan.json"
    path.write_text("{not json")
    assert run("validate", "bathtub", str(path)).exit_code == 5
    path.write_text(json.dumps({"format": "something else"}))
    result = run("validate", "bathtub", str(path))
    assert result.exit_code == 5 and "not a cpqplan plan" in result.output


def test_debug_shows_traceback_for_errors():
    result = run("--debug", "plan", "bathtub", "--set", "tub_height=3kg")
    assert result.exit_code == 3 and "Traceback" in result.output


def test_console_script_runs_in_a_fresh_process():
    exe = Path(sys.executable).parent / "cpqplan"
    proc = subprocess.run([str(exe), "plan", "bathtub", "--json"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0
    assert json.loads(proc.stdout)["status"] == "SOLVED_OPTIMALLY"


def test_generate_import_and_sweep_commands(tmp_path):
    model = tmp_path / "tanks4.yaml"
    assert run("generate", "tanks", "4", "-o", str(model)).exit_code == 0
    result = run("plan", str(model), "--json")
    assert json.loads(result.output)["length"] == 10
    csv_path, png = tmp_path / "sweep.csv", tmp_path / "sweep.png"
    result = run("sweep", str(model), "--horizons", "8:11", "--jobs", "2", "--csv", str(csv_path),
                 "--plot", str(png), "--json")
    assert result.exit_code == 0
    rows = json.loads(result.output)
    assert [(r["horizon"], r["status"], r["length"]) for r in rows] == [
        (8, "UNSOLVABLE_INCOMPLETELY", None), (9, "UNSOLVABLE_INCOMPLETELY", None),
        (10, "SOLVED_OPTIMALLY", 10), (11, "SOLVED_OPTIMALLY", 10)]
    assert csv_path.read_text().count("\n") == 5
    assert png.stat().st_size > 10_000


def test_sweep_over_parameter_values(tmp_path):
    result = run("sweep", "bathtub", "--horizons", "1,2", "--set", "tub_height=40cm,60cm", "--jobs", "1", "--json")
    rows = json.loads(result.output)
    assert [(r["set:tub_height"], r["horizon"], r["length"]) for r in rows] == [
        ("40cm", 1, None), ("40cm", 2, 2), ("60cm", 1, None), ("60cm", 2, 2)]
    assert run("sweep", "bathtub", "--horizons", "5:1").exit_code == 2
    assert run("sweep", "bathtub", "--horizons", "1", "--set", "tub_height").exit_code == 2


def test_plan_count_and_all(tmp_path):
    result = run("plan", "two_tanks", "--all", "--json")
    data = json.loads(result.output)
    assert data["stats"]["plans_of_minimal_length"] == 2 and len(data["all_plans"]) == 2
    assert run("plan", "two_tanks", "--count", "--engine", "astar").exit_code == 2


def test_plan_takes_either_transition_encoding():
    """--transitions table and the default (support clauses) count the same plans; another name is a usage error."""
    counts = {enc: json.loads(run("plan", "two_tanks", "--count", "--json", *flag).output)["stats"]
              for enc, flag in (("clauses", []), ("table", ["--transitions", "table"]))}
    assert {enc: c["plans_of_minimal_length"] for enc, c in counts.items()} == {"clauses": 2, "table": 2}
    assert run("plan", "two_tanks", "--transitions", "tables").exit_code == 2

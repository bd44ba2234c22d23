"""The command line: outputs, JSON, exit codes for every status and error class, no partial files."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import cpqplan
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
    data = json.loads(result.stdout)
    assert data["format"] == "cpqplan.plan" and data["version"] == 1 and data["length"] == 2
    assert data["validation"]["valid"] is True
    assert json.loads(out.read_text())["states"][-1]["level"] == "top/std"
    check = run("validate", "bathtub", str(out))
    assert check.exit_code == 0 and "VALID" in check.output


def test_validate_reports_invalid_plan_with_exit_6(tmp_path):
    data = json.loads(run("plan", "bathtub", "--json").stdout)
    data["states"][1]["level"] = "zero..top/std"
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    result = run("validate", "bathtub", str(path))
    assert result.exit_code == 6
    assert "INVALID (constraint at state 1)" in result.output


def test_models_lists_shipped_models():
    result = run("models", "--json")
    assert result.exit_code == 0
    names = {m["name"] for m in json.loads(result.stdout)}
    assert "bathtub" in names


def test_simulate_counts_behaviours():
    result = run("simulate", "bathtub", "--depth", "10", "--json")
    data = json.loads(result.stdout)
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
    # SOLVED_SATISFICING: a plan, not proven shortest, exits 0 (the status says which)
    satisficing = run("plan", "bathtub", "--engine", "astar", "--heuristic", "total", "--json")
    assert satisficing.exit_code == 0 and json.loads(satisficing.stdout)["status"] == "SOLVED_SATISFICING"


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
    assert json.loads(result.stdout)["length"] == 10
    csv_path, png = tmp_path / "sweep.csv", tmp_path / "sweep.png"
    result = run("sweep", str(model), "--horizons", "8:11", "--jobs", "2", "--csv", str(csv_path),
                 "--plot", str(png), "--json")
    assert result.exit_code == 0
    rows = json.loads(result.stdout)
    assert [(r["horizon"], r["status"], r["length"]) for r in rows] == [
        (8, "UNSOLVABLE_INCOMPLETELY", None), (9, "UNSOLVABLE_INCOMPLETELY", None),
        (10, "SOLVED_OPTIMALLY", 10), (11, "SOLVED_OPTIMALLY", 10)]
    assert csv_path.read_text().count("\n") == 5
    assert png.stat().st_size > 10_000


def test_sweep_over_parameter_values(tmp_path):
    result = run("sweep", "bathtub", "--horizons", "1,2", "--set", "tub_height=40cm,60cm", "--jobs", "1", "--json")
    rows = json.loads(result.stdout)
    assert [(r["set:tub_height"], r["horizon"], r["length"]) for r in rows] == [
        ("40cm", 1, None), ("40cm", 2, 2), ("60cm", 1, None), ("60cm", 2, 2)]
    assert run("sweep", "bathtub", "--horizons", "5:1").exit_code == 2
    assert run("sweep", "bathtub", "--horizons", "1", "--set", "tub_height").exit_code == 2


def test_plan_count_and_all(tmp_path):
    result = run("plan", "two_tanks", "--all", "--json")
    data = json.loads(result.stdout)
    assert data["stats"]["plans_of_minimal_length"] == 2 and len(data["all_plans"]) == 2
    assert run("plan", "two_tanks", "--count", "--engine", "astar").exit_code == 2


def test_plan_takes_either_transition_encoding():
    """--transitions table and the default (support clauses) count the same plans; another name is a usage error."""
    counts = {enc: json.loads(run("plan", "two_tanks", "--count", "--json", *flag).stdout)["stats"]
              for enc, flag in (("clauses", []), ("table", ["--transitions", "table"]))}
    assert {enc: c["plans_of_minimal_length"] for enc, c in counts.items()} == {"clauses": 2, "table": 2}
    assert run("plan", "two_tanks", "--transitions", "tables").exit_code == 2


def test_version_names_cpqplan_and_its_solvers():
    result = run("--version")
    first, second = result.output.splitlines()[:2]
    assert result.exit_code == 0 and first == f"cpqplan {cpqplan.__version__}"
    assert "ortools " in second and "python " in second


def _without_timings(data):
    """A plan file less what a clock decides: seconds, wall times (the rest must be byte-identical)."""
    if isinstance(data, dict):
        return {k: _without_timings(v) for k, v in data.items() if "seconds" not in k and k != "wall_time"}
    if isinstance(data, list):
        return [_without_timings(v) for v in data]
    return data


@pytest.mark.slow
def test_the_same_command_gives_the_same_plan_file(tmp_path):
    """One plan for one command line: the Negotiator's 20 cm step (where several workers gave plans of 13
    and 14 actions) planned twice, by default settings, gives the same file apart from timings, and the
    file records the command, the workers, the seed and the versions."""
    files = []
    out = tmp_path / "plan.json"
    for _ in range(2):
        assert run("plan", "negotiator_step", "--set", "h_step=20cm", "--out", str(out)).exit_code == 0
        files.append(json.loads(out.read_text()))
    assert json.dumps(_without_timings(files[0])) == json.dumps(_without_timings(files[1]))
    made = files[0]["provenance"]
    assert made["command"] == f"cpqplan plan negotiator_step --set h_step=20cm --out {out}"
    assert made["arguments"]["set_"] == ["h_step=20cm"] and made["arguments"]["workers"] == 1
    assert made["workers"] == 1 and made["seed"] == 0
    assert made["versions"]["ortools"] and made["versions"]["cpqplan"] == cpqplan.__version__


def test_a_bare_number_for_a_parameter_with_a_unit_is_refused():
    result = run("plan", "negotiator_step", "--set", "h_step=0.2")
    assert result.exit_code == 3
    said = " ".join(result.output.split())
    assert "set.h_step: '0.2' has no unit, and h_step is in cm: give one (e.g. h_step=0.2 cm)" in said
    assert run("plan", "cartpole", "--set", "ctrl_max=0.5", "--horizon", "1").exit_code == 12  # a pure number


def test_plan_tells_each_horizon_on_stderr_and_keeps_stdout_json():
    told = run("plan", "two_tanks", "--json")
    assert told.exit_code == 0 and json.loads(told.stdout)["status"] == "SOLVED_OPTIMALLY"
    lines = [line for line in told.stderr.splitlines() if line.startswith("horizon ")]
    assert lines and lines[-1].split(":")[1].split()[0] == "SOLVED_OPTIMALLY"
    quiet = run("plan", "two_tanks", "--json", "--quiet")
    assert quiet.exit_code == 0 and "horizon " not in quiet.stderr


def test_simulate_stops_at_its_behaviour_limit_and_says_so():
    result = run("simulate", "negotiator_step", "--free-controls", "--depth", "4", "--max-behaviours", "30",
                 "--json")
    assert result.exit_code == 0 and json.loads(result.stdout)["count"] == 30
    assert "stopped at 30 behaviours (--max-behaviours)" in result.stderr


def test_params_lists_values_with_units_and_landmarks():
    result = run("params", "cartpole", "--set", "gear=12N", "--json")
    assert result.exit_code == 0
    data = json.loads(result.stdout)
    params = {p["name"]: p for p in data["parameters"]}
    assert params["gear"]["value"] == "12 N" and params["gear"]["set"] and params["gear"]["default"] == "10 N"
    assert params["f_max"]["value"] == "12 N" and not params["f_max"]["set"]  # derived from the gear
    force = next(q for q in data["quantities"] if q["name"] == "F")
    assert force["control"] and force["unit"] == "N" and force["landmarks"] == {"f_min": -12, "zero": 0, "f_max": 12}
    table = run("params", "bathtub")
    assert table.exit_code == 0 and all(len(line) <= 80 for line in table.stdout.splitlines())

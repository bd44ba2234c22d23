"""The library checks its arguments as the command line does: typed errors from cpqplan.errors, never a
bare KeyError, a silent fallback, a string stored as a flag, or an INTERNAL_ERROR for a bad number."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

import cpqplan
from cpqplan.arguments import MAX_HORIZON, MAX_SEED
from cpqplan.errors import ArgumentError, ProblemError
from cpqplan_cli.app import app

NAN, INF = float("nan"), float("inf")


@pytest.fixture(scope="module")
def tub() -> cpqplan.Problem:
    return cpqplan.load_problem(cpqplan.shipped_model("bathtub"))


@pytest.mark.parametrize("call,field", [
    (lambda p: cpqplan.plan(p, search="magic"), "search"),
    (lambda p: cpqplan.plan(p, heuristic="best"), "heuristic"),
    (lambda p: cpqplan.plan(p, timeout=NAN), "timeout"),
    (lambda p: cpqplan.plan(p, timeout=-1), "timeout"),
    (lambda p: cpqplan.plan(p, max_expansions=-3), "max_expansions"),
    (lambda p: cpqplan.plan(p, max_expansions=2.5), "max_expansions"),
    (lambda p: cpqplan.plan(p, max_depth=-1), "max_depth"),
    (lambda p: cpqplan.plan(p, max_depth=MAX_HORIZON + 1), "max_depth"),
    (lambda p: cpqplan.plan(p, max_memory_mb=-5), "max_memory_mb"),
    (lambda p: cpqplan.plan(p, max_memory_mb=INF), "max_memory_mb"),
    (lambda p: cpqplan.plan(p, max_nodes=-1), "max_nodes"),
    (lambda p: cpqplan.plan("bathtub"), "problem"),
    (lambda p: cpqplan.solve(p, timeout=NAN), "timeout"),
    (lambda p: cpqplan.solve(p, timeout=-0.5), "timeout"),
    (lambda p: cpqplan.solve(p, engine="astar", max_expansions=-1), "max_expansions"),
    (lambda p: cpqplan.solve(p, engine="bfs", max_memory_mb=0), "max_memory_mb"),
    (lambda p: cpqplan.solve(p, seed=MAX_SEED + 1), "seed"),
    (lambda p: cpqplan.solve(p, seed=-1), "seed"),
    (lambda p: cpqplan.solve(p, horizon=10**23), "horizon"),
    (lambda p: cpqplan.solve(p, horizon=MAX_HORIZON + 1), "horizon"),
    (lambda p: cpqplan.solve(p, max_horizon=10**9), "max_horizon"),
    (lambda p: cpqplan.solve(p, engine="magic"), "engine"),
    (lambda p: cpqplan.solve(p, qmd=None), "qmd"),
    (lambda p: cpqplan.simulate(p, -1), "depth"),
    (lambda p: cpqplan.simulate(p, MAX_HORIZON + 1), "depth"),
    (lambda p: cpqplan.simulate(p, 4, max_behaviours=0), "max_behaviours"),
    (lambda p: cpqplan.simulate(p, 4, hold_controls="no"), "hold_controls"),
    (lambda p: cpqplan.load_problem(cpqplan.shipped_model("bathtub"), quantitative="yes"), "quantitative"),
    (lambda p: cpqplan.load_problem(cpqplan.shipped_model("bathtub"), semantics="qsim"), "semantics"),
    (lambda p: cpqplan.load_problem(cpqplan.shipped_model("bathtub"), horizon=-2), "horizon"),
])
def test_a_bad_library_argument_is_an_argument_error_naming_it(tub, call, field):
    with pytest.raises(ArgumentError) as caught:
        call(tub)
    assert caught.value.field == field and caught.value.exit_code == 2


def test_an_unknown_shipped_model_is_a_problem_error_listing_the_models():
    with pytest.raises(ProblemError) as caught:
        cpqplan.shipped_model("nosuch")
    assert "no shipped model 'nosuch'" in str(caught.value) and "bathtub" in str(caught.value)
    assert caught.value.exit_code == 4


def test_the_limits_themselves_are_accepted(tub):
    assert cpqplan.solve(tub, seed=MAX_SEED, workers=1, max_horizon=MAX_HORIZON).plan.length == 2
    assert cpqplan.solve(tub, timeout=0, workers=1).status is cpqplan.Status.TIMEOUT


@pytest.mark.parametrize("args,reason", [
    (["--horizon", "99999999999999999999999"], f"a number of transitions from 0 to {MAX_HORIZON}"),
    (["--max-horizon", "100000"], f"a number of transitions from 0 to {MAX_HORIZON}"),
    (["--seed", "99999999999999999999"], f"the seed must be a whole number from 0 to {MAX_SEED}"),
])
def test_the_command_line_refuses_what_the_library_refuses(args, reason):
    result = CliRunner().invoke(app, ["plan", "bathtub", *args])
    assert result.exit_code == 2 and reason in " ".join(result.output.split())


def test_verbose_json_keeps_stdout_json():
    result = CliRunner().invoke(app, ["plan", "bathtub", "--verbose", "--json", "--workers", "1"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)["status"] == "SOLVED_OPTIMALLY"
    assert "Starting CP-SAT solver" in result.stderr

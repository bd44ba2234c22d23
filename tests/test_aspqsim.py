"""The ASPQSIM importer on ASPQSIM's own example models (read from ../shared at test time).

ASPQSIM's fixed-step mode finds its first solution at t = 2 (ball), 2 (bathtub), 4 (tanks_3) and
4 (pole_cart) time-point steps, with 3 (bathtub), 64 (tanks_3) and 1024 (pole_cart) solutions at
that length; docs/aspqsim.md compares the counts.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.errors import ModelError
from cpqplan.importers.aspqsim import import_aspqsim

REFERENCE = Path(__file__).resolve().parents[2] / "shared" / "reference" / "aspqsim"
needs_reference = pytest.mark.skipif(not REFERENCE.is_dir(), reason="ASPQSIM examples not available")
EXPECTED = {"ball": (2, None), "bathtub": (2, 3), "tanks_3": (4, 64), "pole_cart": (4, 1024)}


def _load(name: str, tmp_path: Path, **kw):
    spec = import_aspqsim(REFERENCE / f"db_{name}.lp", REFERENCE / f"goals_{name}.lp")
    path = tmp_path / f"{name}.yaml"
    path.write_text(cpqplan.dump_yaml(spec))
    return cpqplan.load_problem(path, **kw)


@needs_reference
@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_minimal_steps_and_solution_counts_match_aspqsim(name, tmp_path):
    steps, solutions = EXPECTED[name]
    problem = _load(name, tmp_path)
    assert problem.semantics == "kuipers"
    result = cpsat.plan_auto(problem, options=cpsat.SolverOptions(workers=2))
    assert result.status is cpqplan.Status.SOLVED_OPTIMALLY
    assert result.plan.time_steps == steps and result.plan.length == 2 * steps
    assert cpqplan.plan(problem, search="bfs").plan.length == result.plan.length
    assert cpqplan.validate_plan(problem, result.plan).valid
    data = result.plan.to_dict(result.status)
    assert data["time_steps"] == steps and data["length"] == 2 * steps
    if solutions is not None:
        assert cpsat.count_plans(problem, result.plan.length)[0] == solutions


@needs_reference
def test_ball_solution_count(tmp_path):
    # ASPQSIM reports no count for the ball; ours, with the documented semantics, is 33
    problem = _load("ball", tmp_path)
    assert cpsat.count_plans(problem, 4)[0] == 33


@needs_reference
def test_numeric_layer_prunes_pole_cart(tmp_path):
    problem = _load("pole_cart", tmp_path, quantitative=True)
    result = cpsat.plan_auto(problem, options=cpsat.SolverOptions(workers=2))
    assert result.plan.time_steps == 4 and cpqplan.validate_plan(problem, result.plan).valid
    assert cpsat.count_plans(problem, 8)[0] == 192


@needs_reference
def test_import_structure(tmp_path):
    spec = import_aspqsim(REFERENCE / "db_pole_cart.lp", REFERENCE / "goals_pole_cart.lp")
    assert spec.quantities["a"].control
    assert [lm.name for lm in spec.quantities["angle_pole"].landmarks] == ["npi2", "nlimit", "zero", "limit", "pi2"]
    assert {f.name for f in spec.forbidden} == {"fall_1", "fall_2"}  # qnull: a constraint that never holds
    left = next(r for r in spec.rules if r.name == "left")
    assert left.when == "angle_pole in (zero, pi2]"


def test_unknown_fact_names_the_line(tmp_path):
    db = tmp_path / "db_x.lp"
    db.write_text("qvar(x).\nlandmark(x,zero).\nlandmark(x,top).\nadjacent_landmark(x,zero,top).\nwobble(x).\n")
    goals = tmp_path / "goals_x.lp"
    goals.write_text("goal(x,land(top),std).\n")
    with pytest.raises(ModelError, match=r"db_x.lp: line 5: unknown fact wobble\(x\)"):
        import_aspqsim(db, goals)


def test_syntax_error_names_the_line(tmp_path):
    db = tmp_path / "db_x.lp"
    db.write_text("qvar(x).\nlandmark(x,zero\n")
    goals = tmp_path / "goals_x.lp"
    goals.write_text("")
    with pytest.raises(ModelError, match=r"db_x.lp: line 2, column 12: cannot parse"):
        import_aspqsim(db, goals)


def test_small_hand_written_model_imports_and_plans(tmp_path):
    db = tmp_path / "db_fall.lp"
    db.write_text("""% a falling object
qvar(h). qvar(v).
landmark(h,zero). landmark(h,top). adjacent_landmark(h,zero,top).
landmark(v,minf). landmark(v,zero). adjacent_landmark(v,minf,zero).
rule(fall, fall, deriv(h,v)).
precond(fall, true).
""")
    goals = tmp_path / "goals_fall.lp"
    goals.write_text("init(h,land(top),std). init(v,land(zero),std). goal(h,land(zero),dec).\n")
    path = tmp_path / "fall.yaml"
    path.write_text(cpqplan.dump_yaml(import_aspqsim(db, goals)))
    result = cpsat.plan_auto(cpqplan.load_problem(path), options=cpsat.SolverOptions(workers=1))
    assert result.plan.time_steps == 1

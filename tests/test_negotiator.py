"""The Negotiator step model: its geometry, the approach classification and the paper's Table 2 rows.

The planning tests are end-to-end (CP-SAT at the model's real horizons) and marked slow; they still
run in CI.
"""

from __future__ import annotations

import pytest

import cpqplan
from cpqplan.domains.negotiator import Thresholds, classify
from cpqplan.engines.cpsat.solve import check_initial
from cpqplan.engines.explicit.states import StateSpace
from cpqplan.errors import ModelError
from cpqplan.experiments.table2 import CONFIGURATIONS, Configuration, expected, markdown, run_row

MODEL = cpqplan.shipped_model("negotiator_step")


def landmark_values(problem: cpqplan.Problem, quantity: str) -> dict[str, float | None]:
    q = problem.model.quantity(quantity)
    return dict(zip(q.landmarks, q.values, strict=True))


def test_landmarks_are_expressions_of_the_parameters():
    default = cpqplan.load_problem(MODEL)
    assert landmark_values(default, "pos_y") == {"y0": 0, "h": 20, "hdrop": 25, "ymax": 110}
    assert landmark_values(default, "c2y")["cyh"] == 40
    varied = cpqplan.load_problem(MODEL, overrides={"h_step": "0.5 m", "f_length": "45 cm"})
    assert landmark_values(varied, "pos_y") == {"y0": 0, "h": 50, "hdrop": 55, "ymax": 155}
    assert landmark_values(varied, "sfy") == {"mF": -45, "zero": 0, "pF": 45}


def test_the_initial_state_is_consistent_and_its_geometry_follows():
    problem = cpqplan.load_problem(MODEL)
    states = StateSpace(problem).initial_states()
    assert states  # the qualitative sums leave a few completions (e.g. where the tip is relative to xs)
    m = problem.model
    for state in states:
        value = {q.name: f"{q.label(state[q.index][0])}" for q in m.quantities}
        assert (value["sfx"], value["sbx"], value["pos_fy"], value["pos_by"]) == ("pF", "mL", "fy0", "by0")
    check_initial(problem)  # numeric witnesses exist


def test_classify_reads_variants_and_refuses_other_models(tmp_path):
    plan = cpqplan.plan(cpqplan.load_problem(cpqplan.shipped_model("bathtub"))).plan
    with pytest.raises(ModelError, match=r"not a Negotiator model.*pos_x"):
        classify(plan)
    assert classify(None).approach is None
    variant = tmp_path / "variant.yaml"  # renamed, with a quantity of its own: still the Negotiator
    variant.write_text(f"extends: {cpqplan.shipped_model('negotiator_step')}\nname: my_negotiator\n"
                       "quantities:\n  payload: {landmarks: [zero: 0, full: 5, inf], unit: kg}\n")
    problem = cpqplan.load_problem(variant, "forward", quantitative=False)
    # one worker and fewest actions, as Table 2's qualitative row: two workers' portfolio may return either of
    # the equally short plans, with or without fall prevention
    plan = cpqplan.solve(problem, workers=1, min_actions=True, max_horizon=20).plan
    assert classify(plan).label == "Approach 1"


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIGURATIONS, ids=lambda c: c.name)
def test_table2_rows(config: Configuration):
    row = run_row(config, astar_timeout=1.0)
    assert row.explicit["status"] == "TIMEOUT" and row.explicit["expanded"] > 0  # far out of A*'s reach
    want = expected(config)
    assert row.classification.approach == want.approach, row.classification
    if want.approach is None:
        assert row.status == "UNSOLVABLE_INCOMPLETELY" and row.length is None
        return
    assert row.status == "SOLVED_OPTIMALLY" and row.valid
    assert row.classification.fall_prevention == want.fall_prevention
    assert row.classification.initial_turn == (config.start == "reverse" or want.approach == 2)
    assert row.classification.stands_on_flippers == (want.approach == 2)
    assert row.agrees
    assert {"v", "hd", "theta_f"} <= set(row.actions[0]) and f"| {row.actions[-1]['number']} |" in markdown([row])


# Just either side of each threshold, for the default robot and two others (same model file).
GEOMETRIES = {"default": {}, "short flippers": {"f_length": 20}, "long base, long flippers": {"f_length": 45,
                                                                                           "b_length": 80}}


def _threshold_cases():
    for name, dims in GEOMETRIES.items():
        f, b = dims.get("f_length", 30), dims.get("b_length", 60)
        limits = Thresholds.of(f, b, 5)
        points = (limits.fall_prevention_above, limits.approach1_up_to, limits.approach2_up_to)
        if name != "default":
            points = points[1:2]  # the thresholds that move with the flipper and base lengths
        for at in points:
            for height in (at - 1, at + 1):  # the equality itself is a degenerate pose
                yield pytest.param(dims, height, limits.expected(height), id=f"{name}-{height:g}cm")


@pytest.mark.slow
@pytest.mark.parametrize("dims,height,want", list(_threshold_cases()))
def test_outcome_changes_only_at_the_derived_thresholds(dims, height, want):
    overrides = {"h_step": f"{height} cm", **{k: f"{v} cm" for k, v in dims.items()}}
    problem = cpqplan.load_problem(MODEL, "forward", overrides=overrides)
    result = cpqplan.solve(problem, workers=1, max_horizon=40)  # deterministic: ties broken one way
    got = classify(result.plan)
    assert (got.approach, got.fall_prevention) == want, (result.status, got)


# --- the step-height sweep (experiments.heights) ------------------------------------------------

def test_the_sweep_grid_brackets_every_threshold():
    from cpqplan.experiments.heights import Geometry, grid

    heights = grid(5, 120, 5, Geometry())
    assert set(range(5, 121, 5)) <= set(heights) and len(heights) == 24 + 6 and heights == sorted(heights)
    assert {4, 6, 29, 31, 59, 61} <= set(heights)
    assert {19, 21} <= set(grid(5, 120, 5, Geometry(f_length=20)))


# Six heights of the 5 cm grid, each region twice. The full grid (30 heights, about 30 minutes)
# runs as `cpqplan experiment heights`, and docs/models/negotiator.md records its last run. The
# no-plan proofs at 65-90 cm take minutes each, so CI skips them here; the thresholds themselves are
# bracketed by test_outcome_changes_only_at_the_derived_thresholds.
@pytest.mark.slow
def test_a_height_sweep_changes_outcome_only_at_the_thresholds(tmp_path):
    from cpqplan.experiments.heights import Geometry, changes, csv_text, plot, sweep

    geometry = Geometry()
    rows = sweep([5, 20, 35, 50, 95, 110], geometry)
    assert all(r.agrees for r in rows), [(r.height, r.approach, r.fall_prevention) for r in rows]
    assert changes(rows) == [(5, 20), (20, 35), (50, 95)]  # fall prevention, A1 -> A2, A2 -> none
    assert all(r.valid for r in rows if r.length is not None)
    assert csv_text(rows).count("\n") == len(rows) + 1
    plot(rows, geometry, tmp_path / "heights.png")
    assert (tmp_path / "heights.png").stat().st_size > 10_000


# --- Table 5 (experiments.table5) -------------------------------------------------------------

def test_table5_rows_follow_the_paper_and_the_thresholds():
    from cpqplan.experiments.table5 import GOAL_SETS, PAPER, table_rows

    rows = table_rows()
    assert [r.goal for r in rows[:5]] == list(GOAL_SETS) and rows[5].goal == ("v", "pos_x")
    assert [r.approach for r in rows] == [1] * 5 + [2]
    assert rows[5].step_height == "45 cm"  # halfway between min(F, L/2) = 30 and F + L/2 = 60
    assert all((r.goal, r.approach) in PAPER for r in rows)


@pytest.mark.slow
def test_table5_goal_values_come_from_the_reference_plan_and_hold_at_the_end():
    from cpqplan.experiments.table5 import GOAL_SETS, Row, cell_text, problem_for, reference_goal, run_cell

    goal = reference_goal()
    assert goal["v"] == "zero/std" and goal["pos_x"] == "xg"
    assert set(goal) == {"v", "pos_x", "pos_fx", "pos_bx", "theta_f"}
    row = Row(GOAL_SETS[4], 1, "10 cm")
    problem = problem_for(row, True, goal)
    assert sorted(problem.model.quantities[x].name for x in problem.goal) == sorted(GOAL_SETS[4])
    cell = run_cell(row, True, "total", "cpsat", goal)
    assert cell.status == "SOLVED_OPTIMALLY" and cell.valid and cell.approach.startswith("Approach 1")
    star = run_cell(row, True, "max", "astar", goal, astar_timeout=2.0)
    assert star.status in ("TIMEOUT", "SOLVED_OPTIMALLY") and star.expanded > 0
    assert "exp." in cell_text(star) and cell_text(cell).endswith(f"({cell.length})")

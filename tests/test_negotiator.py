"""The Negotiator step model: its geometry, the approach classification and the paper's Table 2 rows.

The planning tests are end-to-end (CP-SAT at the model's real horizons) and marked slow; they still
run in CI.
"""

from __future__ import annotations

import pytest

import cpqplan
from cpqplan.domains.negotiator import classify
from cpqplan.engines.cpsat.solve import check_initial
from cpqplan.engines.explicit.states import StateSpace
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


def test_classify_refuses_other_models():
    plan = cpqplan.plan(cpqplan.load_problem(cpqplan.shipped_model("bathtub"))).plan
    with pytest.raises(ValueError, match="negotiator_step"):
        classify(plan)
    assert classify(None).approach is None


@pytest.mark.slow
@pytest.mark.parametrize("config", CONFIGURATIONS, ids=lambda c: c.name)
def test_table2_rows(config: Configuration):
    row = run_row(config)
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

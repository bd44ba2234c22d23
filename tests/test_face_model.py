"""The face-climb model (models/negotiator_face.yaml): the face climb's window of flipper angles comes from
the robot and the step, and the model finds no Approach 2 plan where the folded flippers cannot lift the front
(docs/models/negotiator-statics.md, "The face-climb model")."""

from __future__ import annotations

import pytest

import cpqplan
from cpqplan.climb import plan_climb
from cpqplan.domains.face_climb import face_climb, first_block, fold_window, reach
from cpqplan.domains.statics import com_shifted
from cpqplan.experiments import envelope as E
from cpqplan.model.loader import load_model
from cpqplan.robot import RobotParams

FACE = cpqplan.shipped_model("negotiator_face")


@pytest.mark.parametrize(("robot", "height", "window"), [
    (0, 35, (-179.0, -160.0)),  # the default robot: at -155 deg it stands up off the face (a wheelie)
    (1, 35, (-179.0, -170.0)),  # 45 cm flippers: wheelies from -165 deg
    (3, 35, (-175.0, -165.0)),  # COM 5 cm back: at -179 deg the end stalls, from -160 deg the servo yields
])
def test_the_window_comes_from_the_robot_and_the_step(robot: int, height: float, window: tuple[float, float]) -> None:
    variant = E.ROBOTS[robot]
    params = variant.params(load_model(FACE, {**variant.overrides(), "h_step": f"{height} cm"}))
    found = fold_window(params)
    assert (found.first, found.last) == window and found.reach == pytest.approx(height / 100)
    overrides = variant.plan_overrides(FACE, height)
    assert overrides["fold_from"] == f"{-window[0]:g} deg" and overrides["fold_to"] == f"{-window[1]:g} deg"


def test_the_end_reaches_the_top_where_the_contacts_slide_and_stops_where_they_jam() -> None:
    robot = RobotParams(h_step=0.35)
    assert reach(robot, -105.0) < 0.06  # the end's roller jams as soon as it leaves the ground
    assert reach(robot, -155.0) < robot.h_step  # a wheelie: the end rises away from the face
    assert reach(robot, -170.0) == robot.h_step
    assert fold_window(robot).overrides() == {"fold_from": "179 deg", "fold_to": "160 deg"}  # the model's defaults
    back = com_shifted(robot, -0.05)  # the COM 5 cm back: from -160 deg the tips need more than the servo's torque
    assert first_block(face_climb(back, -140.0, back.h_step), back.flipper_torque).blocked_by(80.0) == "torque"
    assert reach(back, -165.0) == back.h_step
    assert reach(back, -160.0) < 0.15 and reach(back, -140.0) < 0.06  # the servo yields there, and the front sinks


def test_agreement_compares_either_statics_aware_model_and_refuses_another() -> None:
    from typer.testing import CliRunner

    from cpqplan.errors import ArgumentError
    from cpqplan.experiments import agreement as A
    from cpqplan_cli.app import app
    from cpqplan_cli.robot_experiments import StaticsModel

    assert [m.value for m in StaticsModel] == list(A.STATICS_MODELS)
    with pytest.raises(ArgumentError, match="'negotiator_step' is not a statics-aware model"):
        A.run([], statics_model="negotiator_step")
    result = CliRunner().invoke(app, ["experiment", "agreement", "--statics-model", "negotiator_step"])
    assert result.exit_code == 2 and "negotiator_face" in result.output


@pytest.mark.slow
def test_the_face_climb_rules_out_approach_2_at_35_cm_where_the_statics_aware_model_plans_it() -> None:
    """Folded into the window, the flippers reach beyond the COM when the end gets to the top and cannot lift
    the front; less folded, the end jams at the face (both seen in simulation). With the window widened to
    -100 deg, into the jam band, the same model plans Approach 2 (26 transitions)."""
    face = plan_climb("35 cm", start="forward_approach2", model=FACE, refine_plan=False)
    assert face.plan is None and face.status is cpqplan.Status.UNSOLVABLE_INCOMPLETELY
    statics = plan_climb("35 cm", start="forward_approach2", model=cpqplan.shipped_model("negotiator_statics"),
                         refine_plan=False)
    assert statics.approach.startswith("Approach 2") and cpqplan.validate_plan(statics.problem, statics.plan).valid


@pytest.mark.slow
def test_the_servo_torque_narrows_the_window_and_rules_out_approach_2_with_the_com_back() -> None:
    """With the COM 5 cm back the tips need more than the servo's torque from -160 deg on. Counting the
    window up to -115 deg, as if the servo held there, the model plans Approach 2 at 25 cm; in simulation the
    servo yields and the front sinks to the ground. Within the torque (-175 to -165 deg) it plans nothing, as
    the envelope finds."""
    robot = E.ROBOTS[3]
    overrides = robot.plan_overrides(FACE, 25)
    assert (overrides["fold_from"], overrides["fold_to"]) == ("175 deg", "165 deg")
    within = plan_climb("25 cm", model=FACE, overrides=overrides, refine_plan=False)
    assert within.plan is None and within.status is cpqplan.Status.UNSOLVABLE_INCOMPLETELY
    held = plan_climb("25 cm", model=FACE, overrides={**overrides, "fold_to": "115 deg"}, refine_plan=False)
    assert held.approach.startswith("Approach 2") and cpqplan.validate_plan(held.problem, held.plan).valid

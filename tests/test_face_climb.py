"""The face climb of Approach 2 (cpqplan.domains.face_climb): where the rigid robot's contacts jam, and the
simulated robot against it (docs/models/negotiator-statics.md, "The face climb")."""

from __future__ import annotations

from collections import Counter

import pytest

from cpqplan.domains.face_climb import Verdict, face_climb, face_stance, first_block
from cpqplan.robot import RobotParams
from cpqplan.robot.scripted import face_climb_run

ROBOT = RobotParams(h_step=0.35)


def _verdicts(theta_f: float) -> Counter:
    return Counter(s.verdict for s in face_climb(ROBOT, theta_f, ROBOT.h_step))


def test_near_vertical_flippers_jam_against_the_face() -> None:
    jams = _verdicts(-105.0)
    assert set(jams) == {Verdict.JAMS} and jams[Verdict.JAMS] > 100  # no stance from the ground to the top
    vertical = face_climb(ROBOT, -90.0, ROBOT.h_step)
    assert first_block(vertical, ROBOT.flipper_torque).end_height < 0.06  # the end does not leave the ground
    higher = [s for s in vertical if s.end_height > 0.15]
    assert len(higher) > 50 and all(s.verdict is Verdict.JAMS for s in higher)


def test_flippers_tucked_back_let_the_end_slide_up_within_the_servos_torque() -> None:
    stances = face_climb(ROBOT, -160.0, ROBOT.h_step)
    assert stances[0].end_height < 0.06 and stances[-1].end_height > 0.34  # from the ground to the top
    assert first_block(stances, ROBOT.flipper_torque) is None
    assert max(s.torque for s in stances) < 0.9 * ROBOT.flipper_torque  # computed 70 N m
    assert all(s.tip_force > 0 and s.face_force > 0 for s in stances)
    # a stance the geometry rules out: the end cannot be below the ground
    assert face_stance(ROBOT, -160.0, 60.0) is None


@pytest.mark.slow
@pytest.mark.parametrize(("theta_f", "climbs"), [(-105.0, False), (-160.0, True)])
def test_the_simulated_end_climbs_the_face_only_where_the_contacts_slide(theta_f: float, climbs: bool) -> None:
    highest, on_top = face_climb_run(ROBOT, theta_f)
    assert on_top is climbs  # measured: onto the top after 21 s at -160 deg
    if not climbs:
        assert highest < 3.0  # measured 1.0 cm: the end stays on the ground, jammed against the face

"""Approach 1's drive up the corner (cpqplan.domains.corner_drive): the band of steps where the tracks stall a
degree before the COM gets over the corner, and the simulated robot against it (docs/models/negotiator-statics.md,
"The drive up the corner")."""

from __future__ import annotations

import pytest

from cpqplan.domains.corner_drive import corner_drive, stall_band
from cpqplan.domains.statics import com_shifted
from cpqplan.robot import RobotParams
from cpqplan.robot.scripted import corner_drive_run

DEFAULT = RobotParams()


@pytest.mark.parametrize(("height", "stalls"), [(0.20, False), (0.22, False), (0.24, True), (0.25, True),
                                                (0.27, False), (0.29, False)])
def test_the_default_robot_stalls_only_in_a_band_of_heights(height: float, stalls: bool) -> None:
    drive = corner_drive(DEFAULT, height)
    assert (drive.tip_pitch is not None and drive.stall_pitch is not None) or not stalls
    assert drive.stalls is stalls
    if stalls:  # the push runs out within a degree of the tip: the margin the simulated robot misses by
        assert 0 < drive.tip_pitch - drive.stall_pitch < 1.0


def test_above_the_coms_bound_it_never_tips() -> None:
    drive = corner_drive(DEFAULT, 0.30)  # the statics bound for Approach 1 is 29.1 cm
    assert drive.tip_pitch is None and not drive.stalls


def test_the_band_moves_with_the_centre_of_mass() -> None:
    default = stall_band(DEFAULT)
    forward, back = stall_band(com_shifted(DEFAULT, 0.05)), stall_band(com_shifted(DEFAULT, -0.05))
    assert default == (0.23, 0.255)
    assert forward[0] > default[0] + 0.02 and back[1] < default[0]  # 5 cm of COM moves it about 3 cm
    grippier = stall_band(DEFAULT, friction=1.0)  # more grip, a narrower band (the model assumes both belts slip)
    assert default[0] < grippier[0] <= grippier[1] < default[1]


@pytest.mark.slow
@pytest.mark.parametrize(("height", "outcome"), [(0.22, "tipped"), (0.25, "stalled"), (0.28, "stood up")])
def test_the_simulated_robot_tips_only_below_the_band(height: float, outcome: str) -> None:
    run = corner_drive_run(DEFAULT.with_(h_step=height))
    assert run.outcome == outcome
    if outcome == "tipped":
        assert run.lead > 1.0  # measured 1.45 cm
    else:  # measured -0.18 and 0.52 cm: short of the corner, or too little beyond it to tip the robot
        assert abs(run.lead) < 1.0


def test_above_the_band_the_com_gets_less_than_a_centimetre_beyond_the_corner() -> None:
    leads = [corner_drive(DEFAULT, h).lead for h in (0.27, 0.28, 0.29)]
    assert all(0 < lead < 0.01 for lead in leads)  # 0.92, 0.46 and 0.04 cm: the simulated robot does not tip

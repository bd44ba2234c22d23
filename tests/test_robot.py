"""The simulated Negotiator (cpqplan.robot): world geometry, rest, driving, turning, flippers, a climb, rendering.

Every test runs MuJoCo and checks a measured outcome; the tolerances are a few times what was measured
(docs/robot.md lists the measured figures).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from cpqplan.model.problem import load_problem
from cpqplan.robot import Command, Drive, Pose, RobotParams, build, build_world, initial_pose, observe
from cpqplan.robot.world import CAMERA
from cpqplan.shipped import shipped_model


def _params(scenario: str = "forward", h_step: str = "20 cm", **physical) -> tuple[RobotParams, Pose]:
    problem = load_problem(shipped_model("negotiator_step"), scenario, overrides={"h_step": h_step})
    params = RobotParams.from_model(problem.model, **physical)
    return params, initial_pose(problem, params)


def _run(world, data, seconds: float, drive: Drive | None = None, command: Command | None = None):
    if drive is not None and command is not None:
        drive.apply(data, command)
    for _ in range(round(seconds / world.model.opt.timestep)):
        mujoco.mj_step(world.model, data)
    return observe(world.model, data, world.params)


@pytest.mark.parametrize("h_cm", [10, 20, 50])
def test_world_step_matches_the_model_parameters(h_cm: int) -> None:
    params, pose = _params(h_step=f"{h_cm} cm")
    assert params.h_step == pytest.approx(h_cm / 100)
    model = build(params, pose)
    step = model.geom("step")
    top = step.pos[2] + step.size[2]
    face = step.pos[0] - step.size[0]
    end = step.pos[0] + step.size[0]
    assert top == pytest.approx(h_cm / 100, abs=1e-9)
    assert face == pytest.approx(params.x_step, abs=1e-9)
    assert end > params.x_goal + params.b_length + params.f_length
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.body("base").subtreemass[0] == pytest.approx(25.0)


def test_from_model_reads_the_dimensions_and_rejects_unknown_overrides() -> None:
    problem = load_problem(shipped_model("negotiator_step"), "forward", overrides={"f_length": "40 cm"})
    params = RobotParams.from_model(problem.model, friction=0.8)
    assert (params.f_length, params.b_length, params.x_step, params.v_max) == pytest.approx((0.4, 0.6, 1.0, 0.1))
    assert params.friction == 0.8
    with pytest.raises(TypeError, match="no_such_field"):
        RobotParams.from_model(problem.model, no_such_field=1)


@pytest.mark.parametrize("theta_f", [0.0, 90.0, -60.0])
def test_com_offset_matches_mujoco_and_sits_ahead_and_low(theta_f: float) -> None:
    params, _ = _params()
    world = build_world(params, Pose(x=0.0, theta_f=theta_f))
    data = world.data()
    centre = data.site("axle").xpos - np.array([params.b_length / 2, 0, 0])
    com = data.subtree_com[world.model.body("base").id] - centre
    ahead, up = params.com_offset(theta_f)
    assert (com[0], com[2]) == pytest.approx((ahead, up), abs=1e-6)
    assert ahead >= 0.03  # the climb needs the COM >= 3 cm ahead of the base centre (docs/robot.md)
    assert -0.025 < up < -0.01 or theta_f != 0.0


@pytest.mark.parametrize(("scenario", "hd"), [("forward", 0.0), ("reverse", 180.0)])
def test_at_rest_the_robot_stays_level_where_the_model_starts(scenario: str, hd: float) -> None:
    params, pose = _params(scenario)
    assert pose.hd == hd
    world = build_world(params, pose)
    data = world.data()
    o = _run(world, data, 2.0)
    assert abs(o["theta_b"]) < 2 and abs(o["roll"]) < 1
    assert o["pos_x"] == pytest.approx(params.x0 * 100, abs=0.5)
    assert o["pos_y"] == pytest.approx(0.0, abs=0.5)
    assert o["theta_b"] == pytest.approx(0.0, abs=0.5)
    assert o["hd"] == pytest.approx(hd, abs=0.5)
    sign = 1 if hd == 0 else -1
    assert o["pos_bx"] == pytest.approx(params.x0 * 100 - sign * params.b_length * 100, abs=0.5)
    assert o["pos_by"] == pytest.approx(0.0, abs=0.5)
    assert o["v"] == pytest.approx(0.0, abs=0.2)
    assert o["touch_base_ground"] == 1.0 and o["touch_base_step"] == 0.0


@pytest.mark.parametrize(("scenario", "v_sign"), [("forward", 1), ("reverse", -1)])
def test_both_tracks_forward_move_the_axle_at_track_speed(scenario: str, v_sign: int) -> None:
    params, pose = _params(scenario)
    world = build_world(params, pose)
    data, drive = world.data(), Drive(world)
    start = _run(world, data, 0.2)
    o = _run(world, data, 3.0, drive, Command.drive(10.0))
    moved = o["pos_x"] - start["pos_x"]
    assert moved == pytest.approx(v_sign * 30.0, abs=1.0)  # measured 29.9 cm (the first few ms accelerate)
    assert o["v"] == pytest.approx(v_sign * 10.0, abs=0.3)
    assert abs(o["theta_b"]) < 1 and abs(o["pos_lateral"]) < 0.5 and o["hd"] == pytest.approx(pose.hd, abs=0.5)


def test_track_commands_are_clipped_to_the_motor_limit() -> None:
    params, pose = _params()
    world = build_world(params, pose)
    drive = Drive(world)
    drive.set_tracks(1000.0, -1000.0)
    assert (drive.left, drive.right) == (params.max_track_speed * 100, -params.max_track_speed * 100)
    assert Command.drive(5.0, turn=2.0) == Command(left=3.0, right=7.0)


def test_opposite_track_speeds_turn_the_robot_in_place() -> None:
    params, pose = _params()
    world = build_world(params, Pose(x=pose.x, hd=0.0, theta_f=40.0))
    data, drive = world.data(), Drive(world)
    start = _run(world, data, 0.5)
    centre0 = np.array([start["c2x"] / 2, start["pos_lateral"]])
    drive.apply(data, Command.drive(0.0, turn=25.0))
    t0, p_drift, c_drift, o = data.time, 0.0, 0.0, start
    while o["hd"] < 179.0 and data.time - t0 < 10.0:
        o = _run(world, data, 0.05)
        p_drift = max(p_drift, math.hypot(o["pos_x"] - start["pos_x"], o["pos_lateral"] - start["pos_lateral"]))
        c_drift = max(c_drift, float(np.hypot(*(np.array([o["c2x"] / 2, o["pos_lateral"]]) - centre0))))
    turn_time = data.time - t0
    assert o["hd"] >= 179.0
    assert turn_time < 8.0  # measured 6.4 s at 0.25 m/s (the no-slip rate would take 1.9 s)
    assert o["yaw"] > 0  # the right track forward turns the robot to the left
    assert p_drift < 60.0  # P swings round the turning centre (measured 49 cm, < 2 * 30 cm)
    assert abs(o["pos_y"]) < 0.5 and abs(o["theta_b"]) < 1 and abs(o["roll"]) < 1


@pytest.mark.parametrize("scenario", ["forward", "reverse"])
def test_flipper_servo_reaches_its_target_and_the_tip_follows_the_geometry(scenario: str) -> None:
    params, pose = _params(scenario)
    world = build_world(params, pose)
    data, drive = world.data(), Drive(world)
    o = _run(world, data, 1.0, drive, Command(flipper=45.0))
    assert o["theta_f"] == pytest.approx(45.0, abs=1.5)
    f = params.f_length * 100
    phi = math.radians(o["phi"])
    assert o["pos_fy"] - o["pos_y"] == pytest.approx(f * math.sin(phi), abs=0.3)
    sign = 1 if pose.hd == 0 else -1
    assert o["pos_fx"] - o["pos_x"] == pytest.approx(sign * f * math.cos(phi), abs=0.3)
    assert o["pos_fy"] > 0.6 * f  # raised: the tip is well off the ground
    assert o["touch_flipper_ground"] == 1.0  # the flipper's axle pulley still rests on the ground
    o = _run(world, data, 1.0, drive, Command(flipper=-20.0))
    assert o["theta_f"] == pytest.approx(-20.0, abs=2.0)
    assert o["theta_b"] > 3.0  # pressing the flippers down lifts the front


def test_open_loop_climb_onto_a_10_cm_step_with_raised_flippers() -> None:
    params, pose = _params(h_step="10 cm")
    world = build_world(params, Pose(x=pose.x, hd=0.0, theta_f=35.0))
    data, drive = world.data(), Drive(world)
    drive.apply(data, Command.drive(10.0))
    peak, seen = 0.0, {"touch_flipper_step": 0.0, "touch_base_edge": 0.0, "touch_base_top": 0.0}
    o = observe(world.model, data, params)
    while o["pos_x"] < params.x_goal * 100 and data.time < 25.0:
        o = _run(world, data, 0.1)
        peak = max(peak, o["theta_b"])
        for key in seen:
            seen[key] = max(seen[key], o[key])
    assert o["pos_x"] >= params.x_goal * 100  # reached the goal (measured at t = 20.3 s)
    assert o["pos_y"] >= 0.9 * params.h_step * 100 and o["pos_by"] >= 0.9 * params.h_step * 100
    assert abs(o["theta_b"]) < 2 and abs(o["roll"]) < 2
    assert 8.0 < peak < 30.0  # it did pitch up over the edge (measured 17 deg)
    assert all(seen.values()), seen


def test_render_writes_a_gif_and_an_mp4(tmp_path) -> None:
    from cpqplan.plant.render import RenderUnavailable, mp4_available, record, write_gif, write_mp4

    params, _ = _params(h_step="10 cm")
    world = build_world(params, Pose(x=0.7, theta_f=35.0))
    data, drive = world.data(), Drive(world)
    drive.set_tracks(10.0, 10.0)
    try:
        frames = record(world.model, data, 1.5, CAMERA, fps=8, width=320, height=240)
    except RenderUnavailable as err:
        pytest.skip(str(err))
    assert len(frames) >= 10 and frames[0].shape == (240, 320, 3)
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved in view
    path = write_gif(tmp_path / "robot.gif", frames, fps=8)
    assert path.stat().st_size > 10_000
    from PIL import Image

    with Image.open(path) as gif:
        assert gif.n_frames == len(frames)
    assert mp4_available()  # the imageio-ffmpeg dependency ships an ffmpeg binary
    video = write_mp4(tmp_path / "robot.mp4", frames, fps=8)
    assert video.stat().st_size > 5_000 and video.read_bytes()[4:8] == b"ftyp"


@pytest.mark.parametrize("theta_f", [0.0, -90.0, -150.0])
def test_pitch_inertia_matches_mujoco(theta_f: float) -> None:
    params, _ = _params()
    world = build_world(params, Pose(x=0.0, theta_f=theta_f))
    model, data = world.model, world.data()
    root = model.body("base").id
    inertia = 0.0
    for b in (b for b in range(model.nbody) if model.body_rootid[b] == root):
        rot = data.ximat[b].reshape(3, 3)
        arm = data.xipos[b] - data.subtree_com[root]
        own = (rot @ np.diag(model.body_inertia[b]) @ rot.T)[1, 1]
        inertia += own + model.body_mass[b] * (arm[0] ** 2 + arm[2] ** 2)
    assert params.pitch_inertia(theta_f) == pytest.approx(inertia, rel=0.01)  # measured within 0.2 %

"""Scripted stances on the simulated robot: open-loop checks of the statics analyses, no plan and no executor.

``face_climb_run`` reverses the far end into the face with the flippers folded to a fixed angle
(`domains.face_climb`); ``corner_drive_run`` drives front first up the corner with the flippers held level
(`domains.corner_drive`). Each reports what the analysis predicts: whether the end gets onto the top, whether
the robot tips over the corner or stalls before it.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from .drive import Command, Drive
from .observe import observe
from .params import TIP_PITCH, RobotParams
from .world import Pose, build_world

FLIPPER_RATE = 20.0  # deg/s: slow enough that the servo follows under load
SPEED = 5.0  # cm/s: the plans' track speed
STALL_TIME = 10.0  # s without 0.5 cm of progress: stalled
LEVELLING_RATE = 90.0  # deg/s: how fast the corner drive's flipper set-point follows the pitch to stay level


def face_climb_run(robot: RobotParams, theta_f: float, seconds: float = 30.0) -> tuple[float, bool]:
    """Facing away with the end 3 cm from the face: fold the flippers to theta_f at a standstill, then reverse
    at 5 cm/s holding them. Returns the end's highest point (cm) and whether it got onto the top."""
    world = build_world(robot, Pose(x=robot.x_step - robot.b_length - 0.03, hd=180.0, theta_f=0.0))
    model, data, drive = world.model, world.data(), Drive(world)
    angle, highest = 0.0, 0.0
    while data.time < seconds:
        angle = max(theta_f, angle - FLIPPER_RATE * model.opt.timestep)
        folding = angle > theta_f or data.time < abs(theta_f) / FLIPPER_RATE + 1.0
        drive.apply(data, Command.drive(0.0 if folding else -SPEED, flipper=angle))
        mujoco.mj_step(model, data)
        o = observe(model, data, robot)
        highest = max(highest, o["pos_by"])
        if o["pos_by"] > 100 * robot.h_step - 1.0 and o["pos_bx"] > 100 * robot.x_step + 2.0:
            return highest, True
    return highest, False


@dataclass(frozen=True)
class CornerRun:
    """How a scripted drive up the corner ended: ``tipped`` (the robot tipped forward over the corner, onto the
    top), ``stalled`` (the tracks ran, the robot did not move on) or ``stood up`` (the pitch reached 75 deg)."""

    outcome: str
    pitch: float  # deg, the steepest pitch of the climb
    lead: float  # cm, the COM's largest lead beyond the corner (negative: it stayed short by that much)


TIPPED_BACK = 5.0  # deg below the steepest pitch, the COM beyond the corner: the robot is tipping forward


def corner_drive_run(robot: RobotParams, seconds: float = 60.0, raised: float = 53.0) -> CornerRun:
    """Front first, from 60 cm before the face: drive at 5 cm/s with the flippers raised to ``raised`` deg, so
    that they get the front onto the edge; once the axle is over the edge, hold them level (φ = 0, clear of the
    top) and drive on until the robot tips forward over the corner, stands up to 75 deg, or has not moved on
    for 10 s."""
    world = build_world(robot, Pose(x=robot.x_step - 0.6))
    model, data, drive = world.model, world.data(), Drive(world)
    edge = 100 * robot.x_step
    angle, over, best, since, peak, lead = 0.0, False, -1e9, 0.0, 0.0, -1e9
    o = observe(model, data, robot)
    outcome = "stalled"
    step = LEVELLING_RATE * model.opt.timestep
    while data.time < seconds and data.time - since < STALL_TIME:
        over = over or o["pos_x"] > edge + 0.5
        target = -o["theta_b"] if over else raised
        angle += max(-step, min(step, target - angle))
        drive.apply(data, Command.drive(SPEED, flipper=angle))
        mujoco.mj_step(model, data)
        o = observe(model, data, robot)
        peak, lead = max(peak, o["theta_b"]), max(lead, o["com_x"] - edge)
        if o["com_x"] > edge and o["theta_b"] < peak - TIPPED_BACK:
            outcome = "tipped"
            break
        if o["theta_b"] >= TIP_PITCH:
            outcome = "stood up"
            break
        if o["pos_x"] > best + 0.5:
            best, since = o["pos_x"], data.time
    return CornerRun(outcome, peak, lead)

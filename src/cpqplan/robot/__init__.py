"""The simulated Negotiator in MuJoCo, built from the qualitative model's parameters (docs/robot.md).

``params`` (dimensions and physical constants), ``world`` (the MjSpec / MjModel), ``drive`` (track and flipper
commands), ``observe`` (the model's quantities from the simulated state), ``scenario`` (a problem's start pose),
``render`` (headless GIF/MP4; imported on demand), ``scripted`` (open-loop stances that check the statics
analyses; imported on demand).
"""

from .drive import Command, Drive, set_tracks
from .observe import Observer, observe
from .params import GRAVITY, RobotParams, simulated
from .scenario import initial_pose
from .world import Pose, World, build, build_world, make_spec, reset

__all__ = [
    "GRAVITY",
    "Command",
    "Drive",
    "Observer",
    "Pose",
    "RobotParams",
    "World",
    "build",
    "build_world",
    "initial_pose",
    "make_spec",
    "observe",
    "reset",
    "set_tracks",
    "simulated",
]

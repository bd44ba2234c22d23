"""Can the tracks drive the base end up the step's face while the front stands on the ground?
(docs/models/negotiator-statics.md, "The face climb: where the rigid robot jams").

Side view, facing away from the step, at the start of Approach 2: the front stands on the flipper tips (or on
its own roller where the tips are higher), the base end's roller presses against the face, and the flipper
servo holds the relative angle theta_f. The belts run faster than the robot moves, so a contact that touches
slides with full traction, mu N, in the drive's direction: on the ground towards the face, at the face
upwards. Each contact either slides (normal force >= 0, no acceleration into the surface) or separates (no
force, accelerating away from it). Newton and Euler for the rigid robot give the accelerations and normal
forces of each combination; a combination is consistent when no normal force pulls and no separating
contact moves into its surface.

With mu = 0.9 a band of flipper angles around vertical has no consistent combination once the end is a
few centimetres up: the rigid-body Coulomb problem has no solution there (Painleve's paradox), and the
simulated robot jams against the face in a train of impacts. Tucked far back under the body, the flippers
let the end slide up the face.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from ..robot import GRAVITY, RobotParams


class Verdict(StrEnum):
    CLIMBS = "climbs"  # both contacts slide and the end rises
    WHEELIE = "wheelie"  # the end rises away from the face: the tips' traction tips the robot up
    STALLS = "stalls"  # no consistent combination raises the end
    JAMS = "jams"  # no combination is consistent (Painleve)


@dataclass(frozen=True)
class Contact:
    point: np.ndarray  # m, world (x towards the face, y up)
    normal: np.ndarray  # unit, onto the robot
    drive: np.ndarray  # unit, the traction's direction on the robot


@dataclass(frozen=True)
class FaceStance:
    """One configuration of the face climb and what the contacts make of it."""

    theta_f: float  # deg, the servo's relative angle
    pitch: float  # deg, the base's pitch (front up positive)
    end_height: float  # m, the base end's axle above the ground
    verdict: Verdict
    on_tips: bool  # the front stands on the flipper tips (else on its own roller)
    tip_force: float  # N, the ground's normal force on the front in the mode taken (0 if it lifts)
    face_force: float  # N, the face's normal force (0 if the end leaves it)
    torque: float  # N m the servo must hold against the tips' force

    def blocked_by(self, torque_limit: float) -> str | None:
        """Why the end cannot slide on up from here (a verdict, or "torque"), or None if it can."""
        if self.verdict is not Verdict.CLIMBS:
            return self.verdict.value
        return "torque" if self.torque > torque_limit else None


def _cross(a: np.ndarray, b: np.ndarray) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _solve(robot: RobotParams, com: np.ndarray, inertia: float, contacts: list[Contact]):
    """Accelerations (a_x, a_y, alpha) and normal forces with every contact in ``contacts`` sliding."""
    m, mu, k = robot.total_mass, robot.friction, len(contacts)
    lhs, rhs = np.zeros((3 + k, 3 + k)), np.zeros(3 + k)
    lhs[0, 0] = lhs[1, 1] = m
    lhs[2, 2] = inertia
    rhs[1] = -m * GRAVITY
    for i, c in enumerate(contacts):
        force, arm = c.normal + mu * c.drive, c.point - com
        lhs[0, 3 + i], lhs[1, 3 + i], lhs[2, 3 + i] = -force[0], -force[1], -_cross(arm, force)
        lhs[3 + i, :3] = [c.normal[0], c.normal[1], -arm[1] * c.normal[0] + arm[0] * c.normal[1]]
    x = np.linalg.solve(lhs, rhs)
    return x[:2], x[2], x[3:]


def _point_acceleration(acc: np.ndarray, alpha: float, arm: np.ndarray) -> np.ndarray:
    return acc + alpha * np.array([-arm[1], arm[0]])


def face_stance(robot: RobotParams, theta_f: float, pitch: float, x_face: float = 1.0) -> FaceStance | None:
    """The stance with the front on the ground (on the flipper tips, or on its own roller where the tips are
    higher) and the end's roller on the face at ``pitch``, or None where the geometry does not allow it
    (the end below the ground, the tips beyond the face)."""
    r, f, length, mu = robot.track_radius, robot.f_length, robot.b_length, robot.friction
    th = math.radians(-pitch)  # rising towards the end
    u, n = np.array([math.cos(th), math.sin(th)]), np.array([-math.sin(th), math.cos(th)])
    a = math.radians(theta_f)
    flipper = f * (math.cos(a) * -u + math.sin(a) * n)
    on_tips = flipper[1] < 0  # the front stands on whichever is lower: the tips or its own roller
    axle_y = r - min(flipper[1], 0.0)
    end = np.array([x_face - r, axle_y + length * u[1]])
    axle = end - length * u
    support = axle + flipper if on_tips else axle.copy()  # the front's contact with the ground
    support[1] -= r
    if end[1] < r or support[0] > x_face - r:
        return None
    ahead, up = robot.com_offset(theta_f)
    com = axle + (length / 2 - ahead) * u + up * n
    contacts = [Contact(support, np.array([0.0, 1.0]), np.array([1.0, 0.0])),
                Contact(np.array([x_face, end[1]]), np.array([-1.0, 0.0]), np.array([0.0, 1.0]))]
    inertia = robot.pitch_inertia(theta_f)
    found: dict[tuple[int, ...], tuple[float, np.ndarray]] = {}
    for mask in itertools.product((1, 0), repeat=2):
        active = [c for c, on in zip(contacts, mask, strict=True) if on]
        acc, alpha, normals = _solve(robot, com, inertia, active)
        moving_away = all(_point_acceleration(acc, alpha, c.point - com) @ c.normal >= -1e-9
                          for c, on in zip(contacts, mask, strict=True) if not on)
        if np.all(normals >= -1e-9) and moving_away:
            full = np.zeros(2)
            full[[i for i, on in enumerate(mask) if on]] = normals
            found[mask] = (float(_point_acceleration(acc, alpha, end - com)[1]), full)
    if not found:
        return FaceStance(theta_f, pitch, float(end[1]), Verdict.JAMS, on_tips, 0.0, 0.0, 0.0)
    rising = {mask: v for mask, v in found.items() if v[0] > 0}
    if (1, 1) in rising:
        mask, verdict = (1, 1), Verdict.CLIMBS
    elif (1, 0) in rising:
        mask, verdict = (1, 0), Verdict.WHEELIE
    else:
        mask, verdict = next(iter(found)), Verdict.STALLS
    normals = found[mask][1]
    torque = abs(_cross(support - axle, normals[0] * np.array([mu, 1.0]))) if on_tips else 0.0
    return FaceStance(theta_f, pitch, float(end[1]), verdict, on_tips, float(normals[0]), float(normals[1]), torque)


def face_climb(robot: RobotParams, theta_f: float, height: float, resolution: float = 0.25) -> list[FaceStance]:
    """The stances the end passes through on its way from the ground to ``height`` (m) with the servo
    holding ``theta_f``, lowest end first."""
    stances = (face_stance(robot, theta_f, p) for p in np.arange(-89.0, 89.0, resolution))
    return sorted((s for s in stances if s is not None and s.end_height <= height), key=lambda s: s.end_height)


def first_block(stances: list[FaceStance], torque_limit: float) -> FaceStance | None:
    """The lowest stance where the end cannot rise by sliding up the face within the servo's torque."""
    return next((s for s in stances if s.blocked_by(torque_limit)), None)


FOLD_ANGLES = (-179.0, *np.arange(-175.0, -90.0, 5.0))  # deg: the angles the window is sought among


@dataclass(frozen=True)
class FoldWindow:
    """The flipper angles (deg) at which the far end slides highest up the face, most folded first."""

    first: float
    last: float
    reach: float  # m: how high the end gets at those angles (the step's height if it gets onto the top)

    def overrides(self) -> dict[str, str]:
        """The face-climb model's parameters for this window (models/negotiator_face.yaml)."""
        return {"fold_from": f"{-self.first:g} deg", "fold_to": f"{-self.last:g} deg"}


def reach(robot: RobotParams, theta_f: float) -> float:
    """How high (m) the far end slides up the face with the flippers at ``theta_f``: the step's height if it
    gets onto the top, else the end's height at the first stance that does not climb (it jams, stalls, or
    tips the robot up off the face), or where the tips need more than the servo's torque. There the servo
    yields, the flippers fold further back and the front sinks, which a plan holding the angle does not
    expect (docs/models/negotiator-statics.md, "The servo's torque in the window")."""
    stop = first_block(face_climb(robot, theta_f, robot.h_step), torque_limit=robot.flipper_torque)
    return robot.h_step if stop is None else stop.end_height


def fold_window(robot: RobotParams) -> FoldWindow:
    """The contiguous run of ``FOLD_ANGLES`` that gets the end highest (onto the top where any does),
    starting from the most folded such angle. A run of one angle is widened by half a step each way, so the
    model's two landmarks stay distinct."""
    reaches = [reach(robot, a) for a in FOLD_ANGLES]
    best = min(robot.h_step, max(reaches)) - 1e-9
    start = next(k for k, r in enumerate(reaches) if r >= best)
    stop = start
    while stop + 1 < len(FOLD_ANGLES) and reaches[stop + 1] >= best:
        stop += 1
    first, last = float(FOLD_ANGLES[start]), float(FOLD_ANGLES[stop])
    if first == last:
        first, last = max(first - 2.5, -179.5), last + 2.5
    return FoldWindow(first, last, float(reaches[start]))

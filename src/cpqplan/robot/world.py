"""Build the simulated world (ground, step, Negotiator) with mujoco.MjSpec from `RobotParams`.

The base body's frame origin is the front axle A, x forward, z up; the model's P (pos_x, pos_y) is the point
track_radius below A, on the tracks' bottom line. Tracks and flipper tracks are moving contact surfaces
(geom ``surfacevel``, see drive.py): no wheel or belt degrees of freedom, so the robot has 7 (free body + flipper
axle) and steps fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np

from .params import RobotParams

BASE = "base"
FLIPPERS = "flippers"
FLIPPER_JOINT = "flipper_axle"
FLIPPER_ACTUATOR = "flipper_servo"
GROUND = "ground"
STEP = "step"
CAMERA = "side"
SIDES = ("left", "right")

# rotation taking a geom's local z axis onto the body's y axis (cylinders whose axis is the axle)
_Z_TO_Y = (math.cos(-math.pi / 4), math.sin(-math.pi / 4), 0.0, 0.0)


@dataclass(frozen=True)
class Pose:
    """An initial pose: P at (x0, 0) on flat ground, heading hd (deg about world z), flippers at theta_f (deg)."""

    x: float = 0.0  # m, P's world x
    hd: float = 0.0  # deg, 0 faces +x (the step)
    theta_f: float = 0.0  # deg


@dataclass
class World:
    """The compiled model together with the spec it came from and the ids the other modules need."""

    spec: mujoco.MjSpec
    model: mujoco.MjModel
    params: RobotParams
    pose: Pose
    track_geoms: dict[str, np.ndarray] = field(default_factory=dict)  # side -> geom ids with surfacevel
    track_geom_radius: dict[str, np.ndarray] = field(default_factory=dict)  # side -> surface radius per geom

    def xml(self) -> str:
        return self.spec.to_xml()

    def data(self) -> mujoco.MjData:
        """A fresh MjData at the initial pose, with the flipper servo holding the initial angle."""
        data = mujoco.MjData(self.model)
        reset(self, data)
        return data


def _add_track(body: mujoco.MjsBody, name: str, x0: float, x1: float, y: float, width: float, radius: float,
               n_rollers: int, recess: float, mass: float, friction: float) -> None:
    """A track from x0 to x1 (end roller centres) at lateral position y: a belt box and rollers, all moving surfaces.

    The rollers (cylinders, ``n_rollers`` evenly spaced including both ends) carry the load on flat ground, spread
    along the track as road wheels do; the belt box, ``recess`` thinner than the rollers, takes a step's edge
    between them. The box's rotational surface field about its centre moves its bottom face backwards and its top
    face forwards (a belt); the rollers, at the same surface speed about their axes, carry the belt round the ends,
    so a step's face meets a surface moving up at track speed, not a box end moving at (L/2) * omega.
    """
    length = x1 - x0
    names = track_piece_names(name, n_rollers)
    body.add_geom(name=names[0], type=mujoco.mjtGeom.mjGEOM_BOX, pos=[(x0 + x1) / 2, y, 0],
                  size=[length / 2, width / 2, radius - recess], mass=mass, friction=[friction, 0.005, 0.0001],
                  rgba=[0.15, 0.15, 0.15, 1])
    for k, geom_name in enumerate(names[1:]):
        x = x0 + length * k / (n_rollers - 1)
        body.add_geom(name=geom_name, type=mujoco.mjtGeom.mjGEOM_CYLINDER, pos=[x, y, 0], quat=list(_Z_TO_Y),
                      size=[radius, width / 2, 0], mass=0.0, density=0.0, friction=[friction, 0.005, 0.0001],
                      rgba=[0.3, 0.3, 0.3, 1])


def track_piece_names(name: str, n_rollers: int) -> list[str]:
    return [f"{name}_belt"] + [f"{name}_roller{k}" for k in range(n_rollers)]


def _add_zone(spec: mujoco.MjSpec, name: str, lo: tuple[float, float, float], hi: tuple[float, float, float]) -> None:
    """A box site in the world whose volume classifies contacts (step top, face, edge) for the contact sensors."""
    lo_a, hi_a = np.asarray(lo), np.asarray(hi)
    spec.worldbody.add_site(name=name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list((lo_a + hi_a) / 2),
                            size=list((hi_a - lo_a) / 2), rgba=[1, 0, 0, 0], group=5)


def _contact_sensor(spec: mujoco.MjSpec, name: str, objtype: mujoco.mjtObj, objname: str,
                    reftype: mujoco.mjtObj = mujoco.mjtObj.mjOBJ_UNKNOWN, refname: str = "") -> None:
    """A `contact` sensor reporting only 'found' (the number of matching contacts): computed in C every step."""
    sensor = spec.add_sensor(name=name, type=mujoco.mjtSensor.mjSENS_CONTACT, objtype=objtype, objname=objname)
    if refname:
        sensor.reftype = reftype
        sensor.refname = refname
    sensor.intprm[0] = 1  # data = found
    sensor.intprm[1] = 0  # reduce = none
    sensor.intprm[2] = 1  # num = 1 slot


def make_spec(params: RobotParams, pose: Pose | None = None) -> mujoco.MjSpec:
    """The world as an MjSpec (edit it before compiling to change anything `build` does not expose)."""
    p = params
    pose = pose or Pose(x=p.x0)
    r = p.track_radius
    spec = mujoco.MjSpec()
    spec.modelname = "negotiator_step"
    spec.option.timestep = p.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    if p.elliptic_cone:
        spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.visual.global_.offwidth = 960
    spec.visual.global_.offheight = 720
    spec.stat.extent = 2.0

    tex = spec.add_texture(name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
                           builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.55, 0.6, 0.65],
                           rgb2=[0.45, 0.5, 0.55], width=256, height=256)
    mat = spec.add_material(name="grid", texrepeat=[10, 10], reflectance=0.0)
    spec.add_texture(name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX, builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
                     rgb1=[0.75, 0.85, 0.95], rgb2=[0.3, 0.4, 0.55], width=256, height=256)
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = tex.name

    world = spec.worldbody
    world.add_light(name="sun", pos=[0, 0, 4], dir=[0.2, 0.3, -1], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
                    diffuse=[0.8, 0.8, 0.8])
    world.add_geom(name=GROUND, type=mujoco.mjtGeom.mjGEOM_PLANE, size=[10, 10, 0.1], material="grid",
                   friction=[p.friction, 0.005, 0.0001])
    reach = p.b_length + p.f_length + 2 * r
    step_end = p.x_goal + reach + 1.0
    step_half = (step_end - p.x_step) / 2
    world.add_geom(name=STEP, type=mujoco.mjtGeom.mjGEOM_BOX, pos=[p.x_step + step_half, 0, p.h_step / 2],
                   size=[step_half, 1.5, p.h_step / 2], rgba=[0.7, 0.55, 0.4, 1], friction=[p.friction, 0.005, 0.0001])
    e = 0.015  # half size of the edge zone; contacts within it of the corner count as "edge"
    _add_zone(spec, "zone_top", (p.x_step + e, -2, p.h_step - 0.01), (step_end, 2, p.h_step + 0.01))
    _add_zone(spec, "zone_face", (p.x_step - 0.01, -2, 0.01), (p.x_step + 0.01, 2, p.h_step - e))
    _add_zone(spec, "zone_edge", (p.x_step - e, -2, p.h_step - e), (p.x_step + e, 2, p.h_step + e))
    # tracks the robot's COM (the world's only mass) from the side, 2.4 m away and looking 15 deg down
    tilt = math.radians(75)
    world.add_camera(name=CAMERA, mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM,
                     pos=[pose.x - math.cos(math.radians(pose.hd)) * p.b_length / 2, -2.4, r + 2.4 * math.tan(
                         math.pi / 2 - tilt)], quat=[math.cos(tilt / 2), math.sin(tilt / 2), 0, 0], fovy=45)

    # --- the robot --------------------------------------------------------------------------------
    yaw = math.radians(pose.hd)
    base = world.add_body(name=BASE, pos=[pose.x, 0, r + 0.0005], quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    base.add_freejoint(name="root")
    for part in p.base_parts:
        if part.name.startswith("track"):
            continue  # the track's mass is its belt geom's
        collide = part.name == "hull"
        base.add_geom(name=part.name, type=mujoco.mjtGeom.mjGEOM_BOX, pos=list(part.pos), size=list(part.half),
                      mass=part.mass, contype=int(collide), conaffinity=int(collide),
                      friction=[p.friction, 0.005, 0.0001],
                      rgba=[0.2, 0.35, 0.6, 1] if collide else [0.9, 0.7, 0.1, 1], group=0 if collide else 3)
    for side, sign in zip(SIDES, (1, -1), strict=True):
        _add_track(base, f"track_{side}", -p.b_length, 0.0, sign * p.track_y, p.track_width, r, p.track_rollers,
                   p.belt_recess, p.track_mass, p.friction)
    base.add_site(name="axle", pos=[0, 0, 0], size=[0.01, 0, 0])
    base.add_site(name="P", pos=[0, 0, -r], size=[0.012, 0, 0], rgba=[1, 0, 0, 1])
    base.add_site(name="B", pos=[-p.b_length, 0, -r], size=[0.012, 0, 0], rgba=[0, 0, 1, 1])

    flippers = base.add_body(name=FLIPPERS, pos=[0, 0, 0])
    flippers.add_joint(name=FLIPPER_JOINT, type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, -1, 0],
                       armature=p.flipper_armature, damping=p.flipper_damping)
    for side, sign in zip(SIDES, (1, -1), strict=True):
        _add_track(flippers, f"flipper_{side}", 0.0, p.f_length, sign * p.flipper_y, p.flipper_width, r,
                   p.flipper_rollers, p.belt_recess, p.flipper_mass, p.friction)
    flippers.add_site(name="tip", pos=[p.f_length, 0, 0], size=[0.01, 0, 0])

    act = spec.add_actuator(name=FLIPPER_ACTUATOR, trntype=mujoco.mjtTrn.mjTRN_JOINT, target=FLIPPER_JOINT)
    act.set_to_position(kp=p.flipper_kp, dampratio=1.0)
    act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.forcerange = [-p.flipper_torque, p.flipper_torque]
    act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
    act.ctrlrange = [-math.pi, math.pi]

    # --- sensors: everything observe() reads, computed in C inside mj_step ------------------------
    site, body, geom = mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_GEOM
    sens = mujoco.mjtSensor
    for name in ("P", "B", "tip"):
        spec.add_sensor(name=f"pos_{name}", type=sens.mjSENS_FRAMEPOS, objtype=site, objname=name)
    spec.add_sensor(name="xaxis", type=sens.mjSENS_FRAMEXAXIS, objtype=site, objname="axle")
    spec.add_sensor(name="yaxis", type=sens.mjSENS_FRAMEYAXIS, objtype=site, objname="axle")
    spec.add_sensor(name="zaxis", type=sens.mjSENS_FRAMEZAXIS, objtype=site, objname="axle")
    spec.add_sensor(name="vel_P", type=sens.mjSENS_FRAMELINVEL, objtype=site, objname="P")
    spec.add_sensor(name="flipper_angle", type=sens.mjSENS_JOINTPOS, objtype=mujoco.mjtObj.mjOBJ_JOINT,
                    objname=FLIPPER_JOINT)
    spec.add_sensor(name="flipper_torque", type=sens.mjSENS_ACTUATORFRC, objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
                    objname=FLIPPER_ACTUATOR)
    spec.add_sensor(name="com", type=sens.mjSENS_SUBTREECOM, objtype=body, objname=BASE)
    _contact_sensor(spec, "c_flipper", body, FLIPPERS)
    _contact_sensor(spec, "c_flipper_ground", body, FLIPPERS, geom, GROUND)
    _contact_sensor(spec, "c_flipper_step", body, FLIPPERS, geom, STEP)
    _contact_sensor(spec, "c_base_ground", body, BASE, geom, GROUND)
    _contact_sensor(spec, "c_base_step", body, BASE, geom, STEP)
    for zone in ("top", "face", "edge"):
        _contact_sensor(spec, f"c_base_{zone}", site, f"zone_{zone}", body, BASE)
    _contact_sensor(spec, "c_flipper_top", site, "zone_top", body, FLIPPERS)
    _contact_sensor(spec, "c_flipper_edge", site, "zone_edge", body, FLIPPERS)

    spec.add_key(name="initial", qpos=_initial_qpos(p, pose), ctrl=[math.radians(pose.theta_f)])
    return spec


def track_geom_names(side: str, params: RobotParams) -> list[str]:
    """The moving-surface geoms of one side: the main track's belt and rollers, then the flipper's."""
    return (track_piece_names(f"track_{side}", params.track_rollers)
            + track_piece_names(f"flipper_{side}", params.flipper_rollers))


def _initial_qpos(p: RobotParams, pose: Pose) -> list[float]:
    yaw = math.radians(pose.hd)
    return [pose.x, 0.0, p.track_radius + 0.0005, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2),
            math.radians(pose.theta_f)]


def build_world(params: RobotParams, pose: Pose | None = None) -> World:
    """Compile the world; the returned `World` keeps the spec (``world.spec``, ``world.xml()``)."""
    pose = pose or Pose(x=params.x0)
    spec = make_spec(params, pose)
    model = spec.compile()
    model.flg_surfacevel = 1  # the speeds are written at run time; the flag must already be on
    w = World(spec=spec, model=model, params=params, pose=pose)
    for side in SIDES:
        names = track_geom_names(side, params)
        w.track_geoms[side] = np.array([model.geom(n).id for n in names], dtype=int)
        w.track_geom_radius[side] = np.array([params.track_radius - params.belt_recess if n.endswith("_belt")
                                              else params.track_radius for n in names])
    return w


def build(params: RobotParams, pose: Pose | None = None) -> mujoco.MjModel:
    """The compiled MjModel only (use `build_world` to keep the spec and the ids)."""
    return build_world(params, pose).model


def reset(world: World, data: mujoco.MjData) -> None:
    """Back to the initial pose (the 'initial' keyframe), tracks stopped."""
    mujoco.mj_resetDataKeyframe(world.model, data, 0)
    world.model.geom_surfacevel[:] = 0.0
    mujoco.mj_forward(world.model, data)

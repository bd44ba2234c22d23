"""A MuJoCo plant built from a model file's ``plant:`` section (`cpqplan.model.plant_spec`).

`build_plant(model)` loads the MJCF — a file, or a DeepMind Control Suite task from the installed
``dm_control`` package (the suite's own physics stepping, initial-state distribution and reward) — and resolves
every reading and actuator against it. Every mismatch is a ModelError naming the field (``plant.quantities.theta
.joint``): a joint, sensor, body or actuator the MJCF does not have, a reading whose unit is not the quantity's
kind, an actuator that is not a fixed-gain motor, a command limit beyond the actuator's range, or a control
quantity's landmark value that the actuator cannot give.

Readings: ``value = convert(sign * raw + offset)`` from the reading's unit into the quantity's, wrapped into
(-period/2, period/2] first where a period is given; expression readings are evaluated after the others,
with them, the control quantities' last commands (in their quantities' units) and the model's parameters as
names. Commands: a control quantity's number (its unit) -> the actuator's output in SI -> the control signal
``output / gain`` (``gear * gainprm[0]``), within the limit and the actuator's control range.
"""

from __future__ import annotations

import ast
import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pint

from ..errors import ModelError
from ..expressions import FloatExpression, evaluate
from ..model.compiled import CompiledModel
from ..model.plant_spec import Plant as PlantSpec
from ..model.plant_spec import Reading
from ..units import magnitude_in, registry, si_factor, unit
from .perturb import PlantPerturbation

DEFAULT_TICK = 0.01  # s, the control period of an MJCF plant that does not set one
FORCE = registry().newton.dimensionality
TORQUE = (registry().newton * registry().meter).dimensionality


@dataclass(frozen=True)
class _Read:
    """A resolved reading: raw source -> the quantity's number."""

    name: str
    kind: str  # qpos | qvel | qacc | sensor | xpos | expression
    address: int  # into qpos / qvel / sensordata, or the body id (xpos: address * 3 + axis)
    factor: float  # reading unit -> quantity unit
    sign: int
    offset: float
    period: float | None
    expression: FloatExpression | None = None  # of earlier readings and the controls' commands
    rate_address: int | None = None  # qvel address of a joint position's rate


@dataclass(frozen=True)
class _Drive:
    """A resolved actuator: a control quantity's number -> the control signal."""

    name: str
    actuator: int
    to_si: float  # control quantity unit -> SI output
    gain: float  # SI output per unit of control signal
    low: float  # command range, in the control quantity's unit
    high: float


def _fail(model: CompiledModel, field_path: str, reason: str) -> ModelError:
    return ModelError(reason, source=model.source, field=f"plant.{field_path}")


def _factor(model: CompiledModel, where: str, source_unit: str, target: str) -> float:
    try:
        return float(registry().Quantity(1.0, unit(source_unit)).to(unit(target)).magnitude)
    except ValueError as exc:
        raise _fail(model, where, str(exc)) from exc
    except pint.DimensionalityError as exc:
        raise _fail(model, where, f"{source_unit!r} is not a unit of the quantity's kind ({target})") from exc


def _lookup(model: CompiledModel, sim: mujoco.MjModel, kind: mujoco.mjtObj, name: str, where: str) -> int:
    ident = mujoco.mj_name2id(sim, kind, name)
    if ident < 0:
        label = mujoco.mjtObj(kind).name.removeprefix("mjOBJ_").lower()
        known = [mujoco.mj_id2name(sim, kind, i) for i in range(_count(sim, kind))]
        raise _fail(model, where, f"the MJCF has no {label} {name!r} (it has: {', '.join(map(str, known)) or 'none'})")
    return ident


def _count(sim: mujoco.MjModel, kind: mujoco.mjtObj) -> int:
    return {mujoco.mjtObj.mjOBJ_JOINT: sim.njnt, mujoco.mjtObj.mjOBJ_SENSOR: sim.nsensor,
            mujoco.mjtObj.mjOBJ_BODY: sim.nbody, mujoco.mjtObj.mjOBJ_ACTUATOR: sim.nu}[kind]


def _resolve_reading(model: CompiledModel, sim: mujoco.MjModel, name: str, spec: Reading, known: set[str]) -> _Read:
    where = f"quantities.{name}"
    if name not in model.index:
        raise _fail(model, where, f"the model has no quantity {name!r}")
    qunit = model.quantity(name).unit
    factor = _factor(model, f"{where}.unit", spec.unit, qunit)
    common = {"name": name, "factor": factor, "sign": spec.sign, "offset": spec.offset, "period": spec.period}
    if spec.joint is not None:
        joint = _lookup(model, sim, mujoco.mjtObj.mjOBJ_JOINT, spec.joint, f"{where}.joint")
        if int(sim.jnt_type[joint]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
            raise _fail(model, f"{where}.joint", f"joint {spec.joint!r} is not a hinge or a slide")
        qvel = int(sim.jnt_dofadr[joint])
        if spec.derivative:
            return _Read(kind=("qvel", "qacc")[spec.derivative - 1], address=qvel, **common)
        return _Read(kind="qpos", address=int(sim.jnt_qposadr[joint]), rate_address=qvel, **common)
    if spec.sensor is not None:
        sensor = _lookup(model, sim, mujoco.mjtObj.mjOBJ_SENSOR, spec.sensor, f"{where}.sensor")
        return _Read(kind="sensor", address=int(sim.sensor_adr[sensor]), **common)
    if spec.body is not None:
        body = _lookup(model, sim, mujoco.mjtObj.mjOBJ_BODY, spec.body, f"{where}.body")
        return _Read(kind="xpos", address=body * 3 + "xyz".index(spec.axis or "x"), **common)
    return _Read(kind="expression", address=-1, expression=_expression(model, name, spec.expression, known), **common)


def _expression(model: CompiledModel, name: str, text: str, known: set[str]) -> FloatExpression:
    """An expression reading compiled to floats; every quantity it names must be read before it (or be a
    control, read as commanded)."""
    where = f"quantities.{name}.expression"
    try:
        used = {node.id for node in ast.walk(ast.parse(text, mode="eval")) if isinstance(node, ast.Name)}
    except SyntaxError as exc:
        raise _fail(model, where, f"cannot parse {text!r}: {exc.msg}") from exc
    quantities = used & set(model.index)
    if early := sorted(quantities - known):
        raise _fail(model, where, f"{', '.join(early)} must be read before {name} (a reading above it, or a control)")
    fn = FloatExpression(text, model.parameters, {q: unit(model.quantity(q).unit) for q in quantities},
                         unit(model.quantity(name).unit))
    try:
        fn({q: 0.5 for q in quantities})  # names, units and functions resolve now, not at the first tick
    except (ValueError, TypeError, ZeroDivisionError, OverflowError, KeyError) as exc:
        raise _fail(model, where, f"cannot evaluate {text!r}: {exc}") from exc
    return fn


def _resolve_drive(model: CompiledModel, sim: mujoco.MjModel, name: str, spec: Any) -> _Drive:
    where = f"controls.{name}"
    if name not in model.index or not model.quantity(name).control:
        raise _fail(model, where, f"{name!r} is not a control quantity of the model")
    act = _lookup(model, sim, mujoco.mjtObj.mjOBJ_ACTUATOR, spec.actuator, f"{where}.actuator")
    fixed = int(sim.actuator_gaintype[act]) == int(mujoco.mjtGain.mjGAIN_FIXED)
    if not fixed or int(sim.actuator_biastype[act]) != int(mujoco.mjtBias.mjBIAS_NONE):
        raise _fail(model, f"{where}.actuator", f"actuator {spec.actuator!r} is not a fixed-gain motor (a servo's "
                                                "set-point is not a force the model can reason about)")
    try:
        output = unit(spec.unit)
    except ValueError as exc:
        raise _fail(model, f"{where}.unit", str(exc)) from exc
    if output.dimensionality not in (FORCE, TORQUE):
        raise _fail(model, f"{where}.unit", f"{spec.unit!r} is neither a force nor a torque")
    qunit = model.quantity(name).unit
    _factor(model, f"{where}.unit", qunit, spec.unit)  # the quantity is a force (torque) as the actuator's output
    to_si = si_factor(unit(qunit))
    gain = float(sim.actuator_gear[act][0] * sim.actuator_gainprm[act][0])
    lo, hi = (sim.actuator_ctrlrange[act] * gain) if sim.actuator_ctrllimited[act] else (-math.inf, math.inf)
    lo, hi = sorted((float(lo), float(hi)))
    if spec.limit is not None:
        try:
            cap = magnitude_in(evaluate(spec.limit, model.parameters), unit(qunit)) * to_si
        except ValueError as exc:
            raise _fail(model, f"{where}.limit", str(exc)) from exc
        if not 0 < cap <= max(-lo, hi) * (1 + 1e-9):
            raise _fail(model, f"{where}.limit", f"{cap:g} (SI) is outside actuator {spec.actuator!r}'s range "
                                                 f"[{lo:g}, {hi:g}]")
        lo, hi = max(lo, -cap), min(hi, cap)
    for lm, value in zip(model.quantity(name).landmarks, model.quantity(name).values, strict=True):
        if value is not None and math.isfinite(value) and not lo - 1e-9 <= value * to_si <= hi + 1e-9:
            raise _fail(model, where, f"landmark {lm} = {value:g} {qunit} of {name} is beyond what actuator "
                                      f"{spec.actuator!r} can give ({lo / to_si:g} to {hi / to_si:g} {qunit})")
    return _Drive(name, act, to_si, gain, lo / to_si, hi / to_si)


def _wrap(value: float, period: float | None) -> float:
    return value if period is None else -math.remainder(-value, period) if value else 0.0


@dataclass
class MujocoPlant:
    """A plant over one MuJoCo model and data (an MJCF file's, or a suite environment's physics)."""

    model: CompiledModel
    spec: PlantSpec
    sim: mujoco.MjModel
    data: mujoco.MjData
    tick: float
    reads: list[_Read]
    drives: dict[str, _Drive]
    env: Any = None  # the dm_control environment of a suite plant
    episode_return: float = 0.0
    _renderer: Any = field(default=None, repr=False)
    _ctrl: np.ndarray | None = field(default=None, repr=False)
    _commanded: dict[str, float] = field(default_factory=dict, repr=False)  # control -> last command (its unit)
    perturbation: PlantPerturbation | None = None
    _nominal: dict[str, np.ndarray] | None = field(default=None, repr=False)  # the unperturbed physics

    @property
    def units(self) -> dict[str, str]:
        return {r.name: self.model.quantity(r.name).unit for r in self.reads}

    @property
    def controls(self) -> tuple[str, ...]:
        return tuple(self.drives)

    frame_period: float = 0.05  # s: 20 frames a second

    @property
    def periods(self) -> dict[str, float]:
        return {r.name: r.period * r.factor for r in self.reads if r.period is not None}

    @property
    def episode(self) -> int | None:
        return self.spec.episode

    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, seed: int | None = None) -> None:
        if self.env is not None:
            self.env = _suite_env(self.spec, seed)
            self.env.reset()
            self.sim, self.data = self.env.physics.model.ptr, self.env.physics.data.ptr
            self._nominal = _physics(self.sim)
        else:
            mujoco.mj_resetData(self.sim, self.data)
            for joint, value in self.spec.initial.items():
                self.data.qpos[self.sim.jnt_qposadr[self.sim.joint(joint).id]] = value
        self._perturb_physics()
        mujoco.mj_forward(self.sim, self.data)
        self.episode_return, self._commanded = 0.0, {}
        self._ctrl = np.zeros(self.sim.nu)

    def perturb(self, perturbation: PlantPerturbation | None) -> None:
        """Run on a perturbed plant (`cpqplan.plant.perturb`) from the next reset on; None: the nominal one."""
        self.perturbation = perturbation

    def _perturb_physics(self) -> None:
        if self._nominal is None:
            self._nominal = _physics(self.sim)
        p = self.perturbation or PlantPerturbation()
        self.sim.body_mass[:] = self._nominal["body_mass"] * (1 + p.mass)
        self.sim.body_inertia[:] = self._nominal["body_inertia"] * (1 + p.mass)
        self.sim.dof_damping[:] = self._nominal["dof_damping"] * (1 + p.damping)

    def _force_scale(self) -> float:
        return 1.0 + (self.perturbation.force if self.perturbation is not None else 0.0)

    def read(self) -> dict[str, float]:
        out: dict[str, float] = {}
        for r in self.reads:
            if r.kind == "expression":
                continue
            source = {"qpos": self.data.qpos, "qvel": self.data.qvel, "qacc": self.data.qacc,
                      "sensor": self.data.sensordata, "xpos": self.data.xpos.reshape(-1)}[r.kind]
            raw = source[r.address]
            out[r.name] = _wrap(r.sign * float(raw) + r.offset, r.period) * r.factor
        known = {c: self._commanded.get(c, 0.0) for c in self.drives}
        for r in self.reads:
            if r.kind == "expression":
                out[r.name] = r.expression({**known, **out})
        return out

    def rates(self) -> dict[str, float]:
        return {r.name: r.sign * float(self.data.qvel[r.rate_address]) * r.factor
                for r in self.reads if r.rate_address is not None}

    def command_range(self, control: str) -> tuple[float, float]:
        drive = self.drives[control]
        return drive.low * self._force_scale(), drive.high * self._force_scale()

    def command(self, commands: Mapping[str, float]) -> None:
        for name, value in commands.items():
            drive = self.drives[name]
            lo, hi = self.command_range(name)
            self._commanded[name] = min(max(value, lo), hi)
            self._ctrl[drive.actuator] = self._commanded[name] * drive.to_si / drive.gain

    def step(self) -> None:
        if self.env is not None:
            timestep = self.env.step(self._ctrl)
            self.episode_return += float(timestep.reward or 0.0)
            return
        self.data.ctrl[:] = self._ctrl
        for _ in range(max(1, round(self.tick / self.sim.opt.timestep))):
            mujoco.mj_step(self.sim, self.data)

    def failure(self) -> str | None:
        if not np.all(np.isfinite(self.data.qpos)) or self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
            return "the simulation diverged (non-finite accelerations)"
        return None

    def metrics(self) -> dict[str, Any]:
        return {"episode_return": round(self.episode_return, 3)} if self.env is not None else {}

    def frame(self, width: int, height: int) -> np.ndarray:
        if self._renderer is None:
            from .render import FrameRenderer

            self._renderer = FrameRenderer(self.sim, mujoco.mj_id2name(self.sim, mujoco.mjtObj.mjOBJ_CAMERA, 0)
                                           if self.sim.ncam else None, width, height)
        return self._renderer.render(self.data)

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


def _physics(sim: mujoco.MjModel) -> dict[str, np.ndarray]:
    """Copies of the arrays a perturbation scales."""
    return {k: getattr(sim, k).copy() for k in ("body_mass", "body_inertia", "dof_damping")}


def _suite_env(spec: PlantSpec, seed: int | None) -> Any:
    from .render import available_backend

    if "MUJOCO_GL" not in os.environ:  # dm_control picks its GL backend when first imported: a headless one
        os.environ["MUJOCO_GL"] = available_backend() or "disable"
    try:
        from dm_control import suite
    except ImportError as exc:
        raise ModelError("the plant is a DeepMind Control Suite task: install dm_control "
                         "(pip install 'cpqplan[dmc]')", field="plant.suite") from exc
    return suite.load(spec.suite.domain, spec.suite.task, task_kwargs={"random": seed})


def build_plant(model: CompiledModel, base: Path | None = None, seed: int | None = None,
                scenario: str | None = None) -> MujocoPlant:
    """The plant of ``model``'s ``plant:`` section, reset (``seed``: a suite task's initial-state draw); an MJCF
    file is relative to ``base`` (the model file's folder); a suite plant runs ``scenario``'s task."""
    spec = model.spec.plant
    if spec is None:
        raise ModelError("the model has no plant: section, so nothing can execute its plans", source=model.source,
                         field="plant")
    env = None
    if spec.suite is not None:
        unknown = sorted(set(spec.suite.scenarios) - set(model.spec.scenarios))
        if unknown:
            raise _fail(model, "suite.scenarios", f"no scenario {unknown[0]!r} in the model")
        if scenario in spec.suite.scenarios:
            task = spec.suite.model_copy(update={"task": spec.suite.scenarios[scenario]})
            spec = spec.model_copy(update={"suite": task})
        try:
            env = _suite_env(spec, seed)
        except (ValueError, KeyError) as exc:
            raise _fail(model, "suite", f"no suite task {spec.suite.domain}/{spec.suite.task}: {exc}") from exc
        env.reset()
        sim, data, tick = env.physics.model.ptr, env.physics.data.ptr, float(env.control_timestep())
    else:
        path = Path(spec.mjcf) if base is None else base / spec.mjcf
        try:
            sim = mujoco.MjModel.from_xml_path(str(path))
        except ValueError as exc:
            raise _fail(model, "mjcf", f"cannot load {spec.mjcf}: {exc}") from exc
        data, tick = mujoco.MjData(sim), spec.tick or DEFAULT_TICK
    known = {name for name in spec.controls} | {n for n, r in spec.quantities.items() if r.expression is None}
    reads = []
    for name, reading in spec.quantities.items():
        reads.append(_resolve_reading(model, sim, name, reading, set(known)))
        known.add(name)
    reads.sort(key=lambda r: r.kind == "expression")  # stable: expressions in their order, after the rest
    drives = {name: _resolve_drive(model, sim, name, act) for name, act in spec.controls.items()}
    missing = [q.name for q in model.quantities if q.control and q.name not in drives]
    if missing:
        raise _fail(model, "controls", f"control quantities without an actuator: {', '.join(missing)}")
    plant = MujocoPlant(model, spec, sim, data, spec.tick or tick, reads, drives, env=env)
    plant.reset(seed)
    return plant

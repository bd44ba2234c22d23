"""The plant interface: a plant of the test's own (a tank), MuJoCo plants declared in a model's ``plant:``
section (a block on a rail; dm_control's cart-pole), their errors, and the model-derived feedback signs."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from cpqplan.errors import ArgumentError, ModelError
from cpqplan.execute.feedback import influence
from cpqplan.execute.loop import run_plan
from cpqplan.model.loader import load_model
from cpqplan.model.problem import load_problem
from cpqplan.plant import Plant, build_plant
from cpqplan.solve import solve

TANK = """
name: tank
quantities:
  level: {landmarks: [zero: 0, full: 40, top: 50], unit: cm}
  inflow: {landmarks: [zero: 0, most: 2], unit: l/s, control: true}
rules:
  - name: filling
    constraints:
      - deriv(level, inflow)
scenarios:
  fill:
    initial: {level: zero, inflow: zero}
    goal: {level: full/std}
    options: {quantitative: false}
"""

BLOCK_XML = """
<mujoco model="block">
  <option timestep="0.002"/>
  <worldbody>
    <camera name="side" pos="0 -2 0.3" xyaxes="1 0 0 0 0 1"/>
    <light pos="0 0 2"/>
    <body name="block">
      <joint name="slide" type="slide" axis="1 0 0" damping="0.5"/>
      <geom type="box" size="0.05 0.05 0.05" mass="1"/>
    </body>
    <body name="spare" pos="0 1 0">
      <joint name="spare" type="slide" axis="1 0 0"/>
      <geom type="box" size="0.05 0.05 0.05" mass="1"/>
    </body>
  </worldbody>
  <actuator>
    <motor name="push" joint="slide" gear="2" ctrlrange="-1 1" ctrllimited="true"/>
    <position name="servo" joint="spare" kp="10"/>
  </actuator>
</mujoco>
"""

BLOCK = """
name: block
quantities:
  x: {landmarks: [left: -100, zero: 0, mark: 50, right: 100], unit: cm}
  v: {landmarks: [minf, zero: 0, inf], unit: cm/s}
  a: {landmarks: [minf, zero: 0, inf], unit: m/s^2}
  force: {landmarks: [fmin: -2, zero: 0, fmax: 2], unit: N, control: true}
rules:
  - name: motion
    constraints:
      - deriv(x, v)
      - deriv(v, a)
      - M+(force, a): [[zero, zero]]
scenarios:
  to_mark:
    initial: {x: zero, v: zero, force: zero}
    goal: {x: mark/std, v: zero/std}
    options: {quantitative: false}
plant:
  mjcf: block.xml
  quantities:
    x: {joint: slide, unit: m}
    v: {joint: slide, derivative: 1, unit: m/s}
    a: {joint: slide, derivative: 2, unit: m/s^2}
  controls:
    force: {actuator: push, unit: N}
"""


class TankPlant:
    """A tank of 1 l per cm of level, filled through a valve: the smallest plant of the test's own."""

    tick = 0.05
    units = {"level": "cm"}  # noqa: RUF012
    controls = ("inflow",)
    episode = None

    def __init__(self) -> None:
        self.periods: dict[str, float] = {}
        self.frame_period = 0.1
        self.reset()

    @property
    def time(self) -> float:
        return self.t

    def reset(self, seed: int | None = None) -> None:
        self.t, self.level, self.inflow = 0.0, 0.0, 0.0

    def read(self) -> dict[str, float]:
        return {"level": self.level}

    def rates(self) -> dict[str, float]:
        return {"level": self.inflow}

    def command_range(self, control: str) -> tuple[float, float]:
        return 0.0, 2.0

    def command(self, commands: dict[str, float]) -> None:
        self.inflow = min(max(commands["inflow"], 0.0), 2.0)

    def step(self) -> None:
        self.level += self.inflow * self.tick
        self.t += self.tick

    def failure(self) -> str | None:
        return "overflow" if self.level > 50 else None

    def metrics(self) -> dict[str, float]:
        return {"final_level_cm": round(self.level, 2)}

    def frame(self, width: int, height: int):
        raise NotImplementedError

    def close(self) -> None:
        pass


def _write(folder: Path, name: str, text: str) -> Path:
    path = folder / name
    path.write_text(text)
    return path


def test_a_plant_of_ones_own_runs_a_plan_to_its_goal(tmp_path) -> None:
    problem = load_problem(_write(tmp_path, "tank.yaml", TANK))
    plan = solve(problem, engine="cpsat", workers=1, min_actions=True).plan
    plant = TankPlant()
    assert isinstance(plant, Plant)
    rollout = run_plan(plan, problem, plant, max_time=120)
    assert rollout.success, rollout.reason
    assert rollout.reason == "goal"
    assert abs(plant.level - 40) <= 0.5  # at full, within the abstraction's band and one tick's inflow
    assert rollout.summary()["final_level_cm"] == round(plant.level, 2)
    assert [n for n, _ in rollout.switches] == list(range(1, len(plan.actions()) + 1))


def test_the_feedback_sign_and_order_come_from_the_model(tmp_path) -> None:
    _write(tmp_path, "block.xml", BLOCK_XML)
    model = load_model(_write(tmp_path, "block.yaml", BLOCK))
    rest = tuple((1 if q.name == "x" else 2, 0) if not q.control else (2, 0) for q in model.quantities)
    assert (influence(model, rest, "force", "x").sign, influence(model, rest, "force", "x").order) == (1, 2)
    assert influence(model, rest, "force", "v").order == 1
    assert influence(model, rest, "force", "a").order == 0


def test_a_mujoco_plant_reads_in_the_models_units_and_commands_through_the_gear(tmp_path) -> None:
    _write(tmp_path, "block.xml", BLOCK_XML)
    model = load_model(_write(tmp_path, "block.yaml", BLOCK))
    plant = build_plant(model, base=tmp_path)
    assert plant.command_range("force") == (-2.0, 2.0)  # gear 2 times the control range
    plant.command({"force": 2.0})
    for _ in range(100):  # 1 s of 2 N on 1 kg against 0.5 N s/m of damping
        plant.step()
    obs = plant.read()
    assert plant.data.ctrl[0] == pytest.approx(1.0)
    expected_v = 4.0 * (1 - math.exp(-0.5))  # m/s: v = F/c (1 - e^(-c t / m))
    assert obs["v"] == pytest.approx(expected_v * 100, rel=0.02)  # cm/s
    assert obs["x"] == pytest.approx(100 * plant.data.qpos[0])
    assert plant.rates()["x"] == pytest.approx(obs["v"])
    plant.command({"force": -50.0})  # clipped to the actuator's range
    plant.step()
    assert plant.data.ctrl[0] == pytest.approx(-1.0)


@pytest.mark.parametrize(("change", "field", "words"), [
    (("joint: slide, unit: m}", "joint: rail, unit: m}"), "plant.quantities.x.joint", "no joint 'rail'"),
    (("x: {joint: slide, unit: m}", "x: {joint: slide, unit: s}"), "plant.quantities.x.unit", "not a unit"),
    (("actuator: push, unit: N}", "actuator: shove, unit: N}"), "plant.controls.force.actuator", "no actuator"),
    (("actuator: push, unit: N}", "actuator: servo, unit: N}"), "plant.controls.force.actuator", "fixed-gain"),
    (("actuator: push, unit: N}", "actuator: push, unit: m}"), "plant.controls.force.unit", "neither a force"),
    (("actuator: push, unit: N}", "actuator: push, unit: N, limit: 5 N}"), "plant.controls.force.limit",
     "outside"),
    (("fmax: 2]", "fmax: 3]"), "plant.controls.force", "beyond what actuator 'push' can give"),
    (("mjcf: block.xml", "mjcf: nosuch.xml"), "plant.mjcf", "cannot load"),
])
def test_a_bad_plant_declaration_names_the_field(tmp_path, change, field, words) -> None:
    _write(tmp_path, "block.xml", BLOCK_XML)
    model = load_model(_write(tmp_path, "block.yaml", BLOCK.replace(*change)))
    with pytest.raises(ModelError) as err:
        build_plant(model, base=tmp_path)
    assert err.value.field == field and words in err.value.reason and err.value.exit_code == 3


def test_a_plant_section_must_name_one_mjcf(tmp_path) -> None:
    with pytest.raises(ModelError, match="exactly one of mjcf"):
        load_model(_write(tmp_path, "block.yaml", BLOCK.replace("  mjcf: block.xml\n", "")))


def test_a_model_without_a_plant_cannot_be_built(tmp_path) -> None:
    with pytest.raises(ModelError, match="no plant"):
        build_plant(load_model(_write(tmp_path, "tank.yaml", TANK)))


def test_a_suite_plant_is_dm_controls_own_task(tmp_path) -> None:
    pytest.importorskip("dm_control")
    text = BLOCK.split("plant:")[0].replace("name: block", "name: pole") + """plant:
  suite: {domain: cartpole, task: swingup}
  episode: 1000
  quantities:
    x: {joint: slider, unit: m}
    v: {joint: slider, derivative: 1, unit: m/s}
  controls:
    force: {actuator: slide, unit: N}
"""
    text = text.replace("fmin: -2", "fmin: -10").replace("fmax: 2", "fmax: 10")
    model = load_model(_write(tmp_path, "pole.yaml", text))
    plant = build_plant(model, seed=3)
    assert plant.tick == pytest.approx(0.01) and plant.command_range("force") == (-10.0, 10.0)
    start = plant.read()["x"]
    again = build_plant(model, seed=3)
    assert again.read()["x"] == start  # the suite's seeded initial state
    for _ in range(50):
        plant.command({"force": 10.0})
        plant.step()
    assert plant.read()["x"] > start + 10  # cm: the cart moved with the force
    assert 0 < plant.metrics()["episode_return"] < 50


def test_a_perturbed_plant_is_heavier_and_weaker_after_every_reset(tmp_path) -> None:
    from cpqplan.plant.perturb import PlantPerturbation

    _write(tmp_path, "block.xml", BLOCK_XML)
    plant = build_plant(load_model(_write(tmp_path, "block.yaml", BLOCK)), base=tmp_path)
    plant.perturb(PlantPerturbation(mass=0.1, damping=0.0, force=-0.2))
    for _ in range(2):  # a second reset does not compound the perturbation
        plant.reset()
        assert plant.sim.body_mass[1] == pytest.approx(1.1)
        assert plant.command_range("force") == pytest.approx((-1.6, 1.6))
    with pytest.raises(ArgumentError):
        PlantPerturbation(force=0.1)  # a stronger motor is not a perturbation the learner must survive


def test_the_pipeline_runs_a_plant_model_and_reports_it(tmp_path) -> None:
    from cpqplan.pipeline import run

    _write(tmp_path, "block.xml", BLOCK_XML)
    model = _write(tmp_path, "block.yaml", BLOCK.replace("    options: {quantitative: false}\n", ""))
    report = run(model, "to_mark", out=tmp_path / "out", learn_budget=3, learn_chains=1, max_time=15,
                 perturbation=1)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["simulated"] is True and summary["success"] is report.rollout.success
    assert summary["episode_return"] is None  # an MJCF plant has no reward
    assert set(summary["perturbation"]) == {"mass", "damping", "force"}
    if report.learning is not None:
        assert summary["learning"]["count"] == 3 and summary["trials"] == report.learning.trials
    assert {"plan.json", "policy.json", "rollout.csv", "rollout.png", "summary.md"} <= set(summary["files"])
    policy = json.loads((tmp_path / "out" / "policy.json").read_text())
    assert [a["number"] for a in policy["actions"]] == list(range(1, summary["actions"] + 1))


def test_a_scenario_runs_its_own_suite_task(tmp_path) -> None:
    """The cart-pole's balance scenario starts where the suite's balance task does (the pole near upright),
    the swing-up where swingup does (hanging); a task named for a scenario the model lacks is refused."""
    pytest.importorskip("dm_control")
    from cpqplan.shipped import shipped_model

    cartpole = load_problem(shipped_model("cartpole"), "balance").model
    up = build_plant(cartpole, seed=1, scenario="balance")
    down = build_plant(cartpole, seed=1, scenario="swingup")
    assert up.spec.suite.task == "balance" and abs(abs(up.read()["phi"]) - math.pi) < 0.1
    assert down.spec.suite.task == "swingup" and abs(down.read()["phi"]) < 0.1
    text = BLOCK.split("plant:")[0] + """plant:
  suite: {domain: cartpole, task: swingup, scenarios: {elsewhere: balance}}
  controls:
    force: {actuator: slide, unit: N}
"""
    with pytest.raises(ModelError) as err:
        build_plant(load_model(_write(tmp_path, "pole.yaml", text.replace("fmax: 2", "fmax: 10"))))
    assert err.value.field == "plant.suite.scenarios" and "no scenario 'elsewhere'" in err.value.reason


def test_a_wrapped_angle_is_read_continuously_within_its_space() -> None:
    from cpqplan.execute.loop import unwrap

    turn, space = 2 * math.pi, (-math.pi - 0.03, math.pi + 0.03)
    assert unwrap(-math.pi + 0.01, math.pi - 0.005, turn, space) == pytest.approx(math.pi + 0.01)
    assert unwrap(-math.pi + 0.2, math.pi + 0.02, turn, space) == pytest.approx(-math.pi + 0.2)  # over the top
    assert unwrap(0.5, None, turn, space) == 0.5

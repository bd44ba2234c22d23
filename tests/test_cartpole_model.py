"""The shipped cart-pole model (models/cartpole.yaml, docs/models/cartpole.md): dm_control's numbers, the
swing-up the planner deduces, and its swing count against the force limit.

A swing is one push: the pole leaves a turning point (outside the upright band) under a held force and
swings to the next one. The model's idealisation (docs/models/cartpole.md) gives each push at most
2 * atan(f_max / ((cart_mass + pole_mass) * g)) of turning angle, so reaching the upright band
(pi - upright_band from hanging) takes ceil((pi - upright_band) / (2 * atan(f_max / weight))) pushes, and
every push costs 8 transitions (4 to switch the force at rest, 4 to swing). `expected_swings` computes the
formula here, independently of the model file.
"""

from __future__ import annotations

import json
import math

import pytest
from typer.testing import CliRunner

import cpqplan
from cpqplan import Status
from cpqplan_cli.app import app

MODEL = cpqplan.shipped_model("cartpole")
UPRIGHT_BAND = 0.1  # rad
G = 9.81
MASSES = 1.0 + 0.1  # cart + pole, kg
TRANSITIONS_PER_SWING = 8
IN_BAND = {"up_l", "up_l..band_l", "band_r..up_r", "up_r"}  # phi strictly inside the upright band


def expected_swings(f_max: float) -> int:
    return math.ceil((math.pi - UPRIGHT_BAND) / (2 * math.atan(f_max / (MASSES * G))))


def solve(scenario: str, **overrides: str) -> tuple[cpqplan.Problem, cpqplan.PlanResult]:
    problem = cpqplan.load_problem(MODEL, scenario, overrides=overrides or None)
    return problem, cpqplan.solve(problem, workers=1)


def labels(plan, name: str) -> list[str]:
    index = plan.model.index[name]
    return [plan.label(i, index) for i in range(len(plan.states))]


def values(plan, name: str) -> list[float]:
    index = plan.model.index[name]
    quantity = plan.model.quantities[index]
    return [quantity.to_value(w[index]) for w in plan.witnesses]


def departures(plan) -> list[int]:
    """States from which the pole leaves a turning point outside the upright band: one per swing."""
    omega, phi = labels(plan, "omega"), labels(plan, "phi")
    return [i for i in range(len(omega) - 1)
            if omega[i].startswith("zero/") and not omega[i + 1].startswith("zero/")
            and phi[i + 1].split("/")[0] not in IN_BAND]


def test_the_model_loads_with_its_quantities_and_scenarios():
    problem = cpqplan.load_problem(MODEL, "swingup")
    model = problem.model
    assert [q.name for q in model.quantities] == [
        "F", "beta", "phi", "omega", "psi", "swing", "amp", "gap", "tilt", "reach", "x", "v"]
    assert [model.quantities[c].name for c in model.controls] == ["F"]
    assert {q.name: q.unit for q in model.quantities if q.name in ("F", "phi", "omega", "x", "v")} == {
        "F": "N", "phi": "rad", "omega": "rad/s", "x": "m", "v": "m/s"}
    f = model.quantities[model.index["F"]]
    assert [f.label(2 * k) for k in range(3)] == ["f_min", "zero", "f_max"]
    assert set(cpqplan.load_problem(MODEL, "balance").model.index) == set(model.index)


def test_parameter_defaults_are_the_mjcf_values():
    pytest.importorskip("dm_control")
    from dm_control import suite
    from dm_control.suite import cartpole

    named = suite.load("cartpole", "swingup").physics.named.model
    params = cpqplan.load_problem(MODEL, "swingup").model.parameters

    def si(name: str) -> float:
        return params[name].to_base_units().magnitude

    assert si("pole_length") == pytest.approx(2 * named.geom_size["pole_1"][1])  # capsule half-length 0.5
    assert si("com") == pytest.approx(named.body_ipos["pole_1"][2])
    assert si("pole_mass") == pytest.approx(named.body_mass["pole_1"])
    assert si("cart_mass") == pytest.approx(named.body_mass["cart"])
    assert si("gear") == pytest.approx(named.actuator_gear["slide"][0])
    lo, hi = named.actuator_ctrlrange["slide"]
    assert (-lo, hi) == (pytest.approx(si("ctrl_max")), pytest.approx(si("ctrl_max")))
    lo, hi = named.jnt_range["slider"]
    assert (-lo, hi) == (pytest.approx(si("rail")), pytest.approx(si("rail")))
    assert si("gravity") == pytest.approx(-suite.load("cartpole", "swingup").physics.model.opt.gravity[2])
    assert si("upright_band") == pytest.approx(math.acos(cartpole.Balance._ANGLE_COSINE_RANGE[0]), abs=1e-3)
    # the derived numbers: the force limit, and atan written as half-angle steps and a series
    assert si("f_max") == pytest.approx(10.0)
    assert si("beta_max") == pytest.approx(math.atan(10.0 / (1.1 * 9.81)), abs=1e-9)


def test_swingup_pumps_three_swings_at_the_mjcf_numbers():
    problem, result = solve("swingup")
    plan = result.plan
    assert result.status == Status.SOLVED_OPTIMALLY
    assert expected_swings(10.0) == 3
    assert plan.length == 3 * TRANSITIONS_PER_SWING == 24
    starts = departures(plan)
    assert len(starts) == 3
    assert cpqplan.validate_plan(problem, plan).valid
    # every swing is one push of the force held from a turning point, alternating in sign after the first
    forces = [values(plan, "F")[i] for i in starts]
    assert all(abs(f) <= 10.0 for f in forces)
    assert [math.copysign(1, f) for f in forces[1:]] == [-math.copysign(1, forces[0]), math.copysign(1, forces[0])]
    # the turning points climb by at most 2 * beta_max a push (within the witness grid), and the last
    # push ends upright: the pole at rest at pi with the force off
    beta_max = math.atan(10.0 / (MASSES * G))
    phi = values(plan, "phi")
    turning = [abs(phi[i]) for i in starts[1:]]
    assert all(t <= 2 * (k + 1) * beta_max + 2e-3 for k, t in enumerate(turning))
    assert turning[-1] > 2 * beta_max  # the second push got past what one push can do
    assert labels(plan, "phi")[-1] == "up_r/std" and labels(plan, "F")[-1] == "zero/std"
    assert labels(plan, "omega")[-1] == "zero/std"


@pytest.mark.parametrize(("gear", "swings"), [
    ("300 N", 1),    # strong enough to lift in one push (above weight * tan(pi/2 - upright_band/2) = 215.6 N)
    ("20 N", 2),
    ("10.35 N", 2),  # just above the two-swing threshold, weight * tan((pi - upright_band) / 4) = 10.265 N
    ("10.18 N", 3),  # just below it
])
def test_the_swing_count_follows_the_force_limit(gear, swings):
    problem, result = solve("swingup", gear=gear)
    assert expected_swings(float(gear.split()[0])) == swings
    assert result.status == Status.SOLVED_OPTIMALLY
    assert len(departures(result.plan)) == swings
    assert result.plan.length == swings * TRANSITIONS_PER_SWING
    assert cpqplan.validate_plan(problem, result.plan).valid


def test_a_weaker_force_has_no_plan_within_three_swings():
    # 5 N needs four pushes (2 * atan(5 / 10.791) = 0.868 rad each, 3.04 rad to go), i.e. 32 transitions
    assert expected_swings(5.0) == 4
    problem = cpqplan.load_problem(MODEL, "swingup", overrides={"gear": "5 N"})
    result = cpqplan.solve(problem, workers=1, max_horizon=3 * TRANSITIONS_PER_SWING)
    assert result.status == Status.UNSOLVABLE_INCOMPLETELY and result.plan is None


def test_balance_is_caught_without_a_swing():
    problem, result = solve("balance")
    plan = result.plan
    assert result.status == Status.SOLVED_OPTIMALLY and plan.length == 8
    assert departures(plan) == []
    assert labels(plan, "phi")[0] == "band_r..up_r/std" and labels(plan, "phi")[-1] == "up_r/std"
    # in the band the pole's rate turns the way the force pushes (rule feedback): a push towards +x starts
    # the leaning pole up, and a push back brakes it, so that it arrives at upright at rest
    assert labels(plan, "F")[1:4] == ["zero..f_max/inc", "zero..f_max/std", "zero..f_max/dec"]
    assert labels(plan, "F")[5:] == ["f_min..zero/dec", "f_min..zero/std", "f_min..zero/inc", "zero/std"]
    assert labels(plan, "omega")[4] == "zero..inf/std" and labels(plan, "omega")[-1] == "zero/std"
    assert cpqplan.validate_plan(problem, plan).valid


def test_the_upright_is_held_by_feedback_derived_from_the_band_rule():
    """The swing-up's last action holds phi at up_r through F: in the band F tilts the effective gravity
    (beta), beta turns the rate (deriv(omega, beta)), the rate turns phi: two integrations, a PD law, on the
    shorter way round the circle. Outside the band F does not reach phi at all (sum(phi, beta, psi) moves
    psi: phi is integrated, so only omega moves it)."""
    from cpqplan.execute.feedback import influence
    from cpqplan.execute.setpoints import derive_plant_policy

    problem, result = solve("swingup")
    plan = result.plan
    last = derive_plant_policy(plan, lambda c: (-10.0, 10.0), periods={"phi": 2 * math.pi}).actions[-1]
    (hold,) = last.holds
    assert (hold.quantity, hold.control, hold.sign, hold.order) == ("phi", "F", 1, 2)
    assert hold.target == pytest.approx(math.pi) and hold.kd > 0
    assert hold.error(-math.pi + 0.01) == pytest.approx(-0.01)  # past the top: 0.01 rad back, not 2 pi - 0.01
    assert hold.engaged(-math.pi + 0.01)
    swinging = plan.states[4]  # half way through the first push, out of the band
    assert influence(problem.model, swinging, "F", "phi") is None
    assert influence(problem.model, swinging, "F", "psi").order == 0
    assert influence(problem.model, swinging, "F", "x").order == 2


def test_the_command_line_plans_with_a_changed_gear_and_validates(tmp_path):
    runner = CliRunner()
    out = tmp_path / "plan.json"
    planned = runner.invoke(app, ["plan", "cartpole", "-s", "swingup", "--set", "gear=12N", "--workers", "1",
                                  "--json", "--out", str(out)], catch_exceptions=False)
    assert planned.exit_code == 0
    data = json.loads(planned.stdout)
    assert data["status"] == "SOLVED_OPTIMALLY" and data["length"] == 2 * TRANSITIONS_PER_SWING
    assert data["set"] == {"gear": "12N"}
    checked = runner.invoke(app, ["validate", "cartpole", str(out), "-s", "swingup", "--set", "gear=12N"],
                            catch_exceptions=False)
    assert checked.exit_code == 0 and "VALID" in checked.output
    mismatch = runner.invoke(app, ["validate", "cartpole", str(out), "-s", "swingup"], catch_exceptions=False)
    assert mismatch.exit_code == 6


def test_the_plan_runs_on_dm_controls_own_physics():
    """One real rollout through the generic executor: the plant reads the suite's state in the model's terms
    (hanging is phi = 0), the first push starts its swing and the suite's reward is summed."""
    pytest.importorskip("dm_control")
    from cpqplan.execute import run_plan
    from cpqplan.plant import build_plant

    problem, result = solve("swingup")
    plant = build_plant(problem.model, seed=0)
    start = plant.read()
    assert abs(start["phi"]) < 0.05 and abs(start["x"]) < 0.05 and start["amp"] < 0.05
    rollout = run_plan(result.plan, problem, plant, max_time=12, success_return=800)
    assert [n for n, _ in rollout.switches][:3] == [1, 2, 3]  # the first push is on
    assert max(abs(p) for p in rollout.series["phi"]) > 0.3  # and the pole swings with it
    assert rollout.metrics["episode_return"] > 0 and rollout.summary()["episode_return"] > 0

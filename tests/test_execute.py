"""Closed-loop execution (cpqplan.execute): abstraction, policy, and real climbs on the simulated robot."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import cpqplan
from cpqplan.domains.negotiator import classify
from cpqplan.engines import cpsat
from cpqplan.execute import Abstraction, magnitude_index
from cpqplan.execute.abstraction import RateEstimator, direction, numeric_landmarks
from cpqplan.execute.matching import target_met, unmet
from cpqplan.execute.targets import Target
from cpqplan.model.problem import load_problem
from cpqplan.robot.executor import _anticipated_flipper, execute
from cpqplan.robot.policy import (
    ActionPolicy,
    Policy,
    _flipper_limits,
    _flipper_sums,
    _position_like,
    derive_policy,
    timed_segments,
)
from cpqplan.robot.skills import FlipperServo, SkillChooser, TipWatch
from cpqplan.shipped import shipped_model


def _problem(h: str, scenario: str = "forward", quantitative: bool = True):
    return load_problem(shipped_model("negotiator_step"), scenario, overrides={"h_step": h},
                        quantitative=quantitative)


def _solve(problem):
    # one worker: CP-SAT is then deterministic, so each test executes the same plan on every run
    return cpqplan.solve(problem, engine="cpsat", workers=1, min_actions=True, gentle=True, max_horizon=40)


# --- abstraction ---------------------------------------------------------------------------------------
LMS = (0.0, 20.0, 25.0, 110.0)  # pos_y at h_step = 20 cm


@pytest.mark.parametrize(("value", "q"), [
    (0.0, 0), (0.2, 0), (-0.2, 0), (0.5, 1), (10.0, 1), (19.6, 1), (19.8, 2), (20.0, 2), (20.29, 2),
    (20.4, 3), (24.9, 4), (30.0, 5), (110.0, 6), (500.0, 6), (-5.0, 0)])
def test_magnitude_at_near_between_landmarks(value, q):
    assert magnitude_index(value, LMS, band=0.3) == q


def test_rounded_end_slack_only_upwards():
    # a tip resting on the top reads r(1 - cos pitch) high: 0.8 cm at 35 deg
    assert magnitude_index(20.8, LMS, 0.3, slack=5 * (1 - math.cos(math.radians(35)))) == 2
    assert magnitude_index(19.1, LMS, 0.3, slack=1.0) == 1


def test_unknown_landmarks_are_skipped():
    assert magnitude_index(50.0, (0.0, math.nan, 100.0), 0.3) == 1
    assert magnitude_index(100.0, (0.0, math.nan, 100.0), 0.3) == 4


def test_direction_from_rising_falling_flat_series():
    for slope, expected in ((5.0, 1), (-5.0, -1), (0.0, 0), (0.5, 0)):
        est = RateEstimator(window=0.1)
        rng = np.random.default_rng(0)
        for k in range(40):
            t = 0.01 * k
            rate = est.update(t, 10 + slope * t + rng.normal(0, 0.005))
        assert direction(rate, 0.9) == expected, slope


def test_abstraction_maps_an_observation():
    problem = _problem("20 cm")
    ab = Abstraction(problem.model)
    obs = {q.name: 0.0 for q in problem.model.quantities}
    obs.update(pos_x=100.1, pos_y=20.1, theta_f=-45.0, hd=0.4, v=0.2, sfx=30.0, sbx=-60.0, pos_bx=40.1,
               c2x=140.2, pos_fx=130.1, pos_fy=20.1)
    labels = ab.label(ab(0.0, obs))
    assert labels["pos_x"] == "xs/std" and labels["pos_y"] == "h/std" and labels["theta_f"] == "m90..zero/std"
    assert labels["hd"] == "fwd/std" and labels["v"] == "zero/std" and labels["pos_bx"] == "bx0..bxs/std"


def test_a_function_of_a_measured_angle_reads_at_its_point_while_the_angle_does():
    ab = Abstraction(_problem("20 cm").model)
    # sby = -60 sin(theta_b): 1.5 deg of pitch, the angle's band, is 1.57 cm of sby at level
    assert ab.widths["sby"] == {1: pytest.approx(60 * math.sin(math.radians(1.5)))}
    assert ab.magnitude("theta_b", 0.8) == 2 and ab.magnitude("sby", -60 * math.sin(math.radians(0.8))) == 2
    assert ab.magnitude("sby", -2.0) == 1  # beyond the band the angle implies
    assert ab.magnitude("sby", -59.8) == 0  # at -L (theta_b at 90 deg) the length's own band


def test_qualitative_model_gets_numbers():
    lms = numeric_landmarks(_problem("20 cm", quantitative=False).model)
    assert lms["pos_y"] == (0.0, 20.0, 25.0, 110.0) and lms["c2x"][1] == 200.0


# --- matching, policy and skills on hand-made records --------------------------------------------------
def _target(before: int, magnitude: int, after: int | None, reach: float | None = None) -> Target:
    return Target("theta_b", 0, magnitude, 1, before, 0, 0.0, after, reach)


def test_a_blip_the_robot_skips_is_met_but_a_step_it_has_not_taken_is_not():
    blip = _target(before=0, magnitude=1, after=0)  # zero -> (zero, p90) -> zero
    assert target_met(blip, 0) and target_met(blip, 1) and target_met(blip, 2)
    step = _target(before=0, magnitude=1, after=2)  # zero -> (zero, p90) -> p90: must get there
    assert not target_met(step, 0) and target_met(step, 1)


def test_a_refined_position_inside_an_interval_must_be_reached_too():
    target = Target("pos_x", 0, 3, 1, 2, 1, 122.8, 3, reach=122.8)  # xs -> (xs, xg), refined 122.8 cm
    state = ((3, 1),)
    assert unmet([target], state, {"pos_x": 101.0}) == [target]
    assert unmet([target], state, {"pos_x": 123.0}) == []
    assert unmet([target], state) == []  # magnitudes only


def test_the_com_moves_with_the_axle_through_chained_sums():
    statics = load_problem(shipped_model("negotiator_statics"), "forward").model
    assert _position_like(statics, "pos_x") == {"pos_x": 1.0, "pos_fx": 1.0, "pos_bx": 1.0, "c2x": 2.0, "comx": 1.0}


def test_the_servo_moves_with_its_share_and_holds_a_reached_set_point_with_all_the_torque():
    servo = FlipperServo(kp=2000.0, torque_cap=50.0, hold_cap=80.0)
    deg = math.degrees
    # moving: the command leads the flipper by at most 50 N m of error
    assert servo.step(-120.0, 0.0, 0.01) == pytest.approx(-0.9)
    servo.command = -110.0
    assert servo.step(-120.0, -100.0, 0.01) == pytest.approx(-100.0 - deg(50.0 / 2000.0))
    # the command reaches the set-point; a load then folds the flipper to -130: the servo pushes back with 80 N m
    servo.command = -119.5
    servo.step(-120.0, -120.0, 0.01)
    assert servo.step(-120.0, -130.0, 0.01) == pytest.approx(-130.0 + deg(80.0 / 2000.0))
    # a new set-point is moved to with the share again
    assert servo.step(-60.0, -130.0, 0.01) == pytest.approx(-130.0 + deg(50.0 / 2000.0))


def test_a_standing_action_holds_the_position_and_a_stalled_flipper_ramps_on():
    chooser = SkillChooser(FlipperServo(kp=100.0))
    act = ActionPolicy(number=6, start=7, end=8, controls={}, speed=0.0, heading=0.0, turn=0, turning=False,
                       flipper=-50.0, flipper_direction=-1, flipper_reach=-87.0)
    obs = {"pos_x": 110.0, "hd": 0.0, "yaw": 0.0, "theta_f": -40.0, "theta_b": 20.0}
    assert chooser(0.0, 0.01, act, obs, {})[1].left == 0.0  # where the action began
    name, command = chooser(0.01, 0.01, act, {**obs, "pos_x": 108.0}, {})  # pivoting back about the rear end
    assert name == "hold" and command.left == command.right > 0
    backwards = {**obs, "pos_x": 108.0, "hd": 180.0, "yaw": 180.0}
    chooser, back = SkillChooser(FlipperServo(kp=100.0)), replace(act, heading=180.0)
    chooser(0.0, 0.01, back, {**backwards, "pos_x": 110.0}, {})
    assert chooser(0.01, 0.01, back, backwards, {})[1].left < 0  # facing back: reverse the tracks to go +x
    nxt = replace(act, number=7, flipper=-45.0)  # the next set-point goes back up: ramp on to this one's reach
    assert _anticipated_flipper(Policy([act, nxt], "pos_x", "v"), 0) == -87.0
    assert _anticipated_flipper(Policy([act, replace(nxt, flipper=-60.0)], "pos_x", "v"), 0) == -60.0


def test_a_flipper_set_point_is_moved_where_the_plan_has_its_sum_with_the_pitch():
    model = load_problem(shipped_model("negotiator_step"), "forward").model
    sums = _flipper_sums(model, "theta_f")
    assert [(addend, total.name) for _, addend, total in sums] == [("theta_b", "phi")]
    lms = numeric_landmarks(model)
    state = [(0, 0)] * len(model.quantities)
    state[model.quantity("phi").index] = (1, 0)  # phi in (m180, m90): the tips under the body
    (limit,) = _flipper_limits(sums, tuple(state), lms, {"phi": 1.5})
    assert (limit.lo, limit.hi) == (-177.0, -93.0)
    act = ActionPolicy(number=10, start=10, end=10, controls={}, speed=-5.0, heading=180.0, turn=0, turning=False,
                       flipper=-93.0, flipper_direction=1, flipper_limits=[limit])
    assert act.flipper_target(-93.0, {"theta_b": 27.0}) == -120.0  # the witness's -93 at a 27 deg pitch: phi -66
    assert act.flipper_target(-130.0, {"theta_b": 27.0}) == -130.0  # already inside: unchanged
    state[model.quantity("phi").index] = (2, 0)  # phi at a landmark: no interval to keep it in
    assert _flipper_limits(sums, tuple(state), lms, {"phi": 1.5}) == []


def test_a_tip_over_an_edge_is_the_leading_end_going_down():
    on_edge = {"touch_base_edge": 1.0, "theta_b": 25.0}
    assert TipWatch().update(0.0, on_edge, -10.0)  # driving forward, the front goes down over the edge
    assert not TipWatch().update(0.0, on_edge, -10.0, lead=-1.0)  # reversing, the base end climbs the face
    assert TipWatch().update(0.0, {**on_edge, "theta_b": -25.0}, 10.0, lead=-1.0)  # reversing, it goes down
    assert not TipWatch().update(0.0, {**on_edge, "touch_base_edge": 0.0}, -10.0)  # no edge, no tip


# --- plans, computed once ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def plans():
    cases = {"f10": ("10 cm", "forward", True), "f20": ("20 cm", "forward", True),
             "q20": ("20 cm", "forward", False)}
    out = {}
    for key, (h, scenario, quant) in cases.items():
        problem = _problem(h, scenario, quant)
        result = _solve(problem)
        assert result.plan is not None, key
        out[key] = (problem, result.plan)
    return out


@pytest.fixture(scope="module")
def rollouts(plans):
    return {key: execute(plan, problem, max_time=90.0) for key, (problem, plan) in plans.items()}


@pytest.mark.slow
def test_policy_has_one_finite_action_policy_per_action(plans):
    problem, plan = plans["f10"]
    policy = derive_policy(plan)
    actions = plan.actions()
    assert len(policy) == len(actions)
    for act, ap in zip(actions, policy.actions, strict=True):
        assert (ap.number, ap.start, ap.end) == (act.number, act.start, act.end)
        assert all(math.isfinite(x) for x in (ap.speed, ap.heading, ap.flipper, ap.expected_duration, ap.timeout))
        assert abs(ap.speed) <= 10.0 and -90 <= ap.flipper <= 90 and ap.timeout > ap.expected_duration
        for t in ap.targets:
            assert plan.states[act.end][t.index] == (t.magnitude, t.direction)
            assert not problem.model.quantities[t.index].control or t.name == "hd"
    assert policy.actions[0].targets == []  # the first action is the start state itself
    assert any(ap.speed > 0 for ap in policy.actions)
    assert policy.actions[-1].arrive and policy.actions[-1].arrive[0].name == "pos_x"


@pytest.mark.slow
@pytest.mark.parametrize("key", ["f10", "f20"])
def test_forward_approach1_climbs_closed_loop(plans, rollouts, key):
    problem, plan = plans[key]
    assert classify(plan).label == "Approach 1 (fall prevention)"
    r = rollouts[key]
    assert r.success, (r.reason, r.last_action)
    assert r.reason == "goal" and r.time_to_goal < 70.0
    assert r.switches[-1][0] == len(plan.actions())  # every action was reached, in order
    assert [a for a, _ in r.switches] == sorted(a for a, _ in r.switches)
    s = r.series
    assert abs(s["pos_x"][-1] - 200.0) < 0.5 and abs(s["theta_b"][-1]) < 1.5
    h = float(problem.model.parameters["h_step"].to("cm").magnitude)
    assert abs(s["pos_y"][-1] - h) < 0.5 and abs(s["pos_by"][-1] - h) < 0.5
    assert r.peak_pitch < 60 and r.peak_roll < 5
    assert len(r.observed_states) > 10
    print(key, r.summary(), [labels["pos_x"] + " " + labels["pos_y"] for _, labels in r.observed_states][:60])


@pytest.mark.slow
def test_timed_segments_switch_on_their_holds_without_the_plan(plans):
    problem, plan = plans["f10"]
    base = timed_segments(plan.model, 2)
    policy = replace(base, actions=[replace(base.actions[0], speed=10.0, hold=3.0),
                                    replace(base.actions[1], flipper=30.0, hold=1.5)])
    r = execute(plan, problem, policy=policy, max_time=20.0)
    assert r.reason == "segments over" and not r.success
    assert [a for a, _ in r.switches] == [1, 2] and abs(r.switches[1][1] - 3.0) < 0.02
    assert abs(r.duration - 4.5) < 0.05
    assert 25.0 < r.series["pos_x"].max() < 35.0  # 3 s at 10 cm/s from x0 = 0
    assert abs(r.series["theta_f"][-1] - 30.0) < 3.0


@pytest.mark.slow
def test_reverse_start_turns_in_place_then_climbs():
    problem = _problem("20 cm", "reverse")
    plan = _solve(problem).plan
    assert plan is not None and classify(plan).initial_turn
    r = execute(plan, problem, max_time=90.0)
    assert r.success, (r.reason, r.last_action)
    s = r.series
    drive = r.skills.index("drive")
    assert r.skills.index("turn") < drive
    first_drive = int(np.argmax(s["skill"] == drive))
    assert s["hd"][0] > 178 and s["hd"][first_drive] < 10  # turned from facing away to facing the step
    assert np.max(np.abs(s["pos_x"][:first_drive])) < 60  # while turning, P stays near its start
    assert r.time_to_goal < 80
    # every action that changes the heading waits for it: a turn's last state may be a blip of the projections it
    # swings (sbx: (0, L) -> L -> (0, L)), which alone would end the turn as soon as the heading passed 90 deg
    hq = problem.model.quantity("hd")
    turns = [ap for ap in derive_policy(plan).actions
             if plan.states[ap.end][hq.index][0] != plan.states[max(ap.start - 1, 0)][hq.index][0]]
    heading = [next(t for t in ap.targets if t.name == "hd") for ap in turns]
    assert len(heading) == len(turns) >= 2 and heading[-1].magnitude == 0  # the last turn ends facing the step
    assert not target_met(heading[-1], 1) and target_met(heading[-1], 0)  # at 10 deg it is not over; at fwd it is


# Measured (docs/execution.md, "Measured"): the fall-prevention plan sets the front down at < 0.35
# m/s. The equally short qualitative-only plans fail: those that drive over the edge with the flippers up drop the
# front onto the top at 0.73-0.76 m/s, the others ask for poses the numbers rule out and time out. Which of them
# CP-SAT returns is its tie-break; with one worker the seed does not change it, the LP relaxation, the gentle term
# and the transition encoding do.
IMPACT_MARGIN = 0.4  # m/s
# (LP level, gentle) of the other three samples; the fourth, LP off and gentle, is the pipelines' pick (``plans``)
RIVALS = [(0, False), (1, False), (1, True)]


@pytest.mark.slow
def test_qualitative_only_plans_land_harder_than_fall_prevention(plans, rollouts):
    quant = rollouts["f20"]
    assert classify(plans["f20"][1]).fall_prevention
    assert quant.success and quant.peak_impact < IMPACT_MARGIN
    problem, pick = plans["q20"]
    samples = [pick] + [cpsat.plan_auto(problem, max_horizon=40, objective=cpsat.Objective(actions=True, gentle=gentle),
                                        options=cpsat.SolverOptions(workers=1, linearization=lp)).plan
                        for lp, gentle in RIVALS]
    assert all(not classify(plan).fall_prevention and plan.length == 10 for plan in samples)
    outcomes = [rollouts["q20"]] + [execute(plan, problem, max_time=90.0) for plan in samples[1:]]
    print([(r.reason, round(r.peak_impact, 2)) for r in outcomes])
    # none climbs as softly, and one that gets over the edge lands at least the margin harder
    assert not any(r.success and r.peak_impact < quant.peak_impact + IMPACT_MARGIN for r in outcomes)
    assert any(r.peak_impact > quant.peak_impact + IMPACT_MARGIN for r in outcomes)
    assert not outcomes[0].success  # the pipelines' own pick


@pytest.mark.slow
def test_rollout_files(rollouts, tmp_path):
    r = rollouts["f10"]
    csv_path, json_path, png = r.to_csv(tmp_path / "r.csv"), r.to_json(tmp_path / "r.json"), r.plot(tmp_path / "r.png")
    lines = csv_path.read_text().splitlines()
    assert len(lines) == len(r.series["t"]) + 1 > 1000 and "pos_x" in lines[0].split(",")
    data = json.loads(json_path.read_text())
    assert data["success"] is True and len(data["switches"]) == len(r.switches)
    assert len(data["plan_states"]) == len(r.plan_states) and data["observed_states"]
    assert png.stat().st_size > 20_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_execute_refuses_what_it_cannot_run_before_building_the_world():
    bath = load_problem(shipped_model("bathtub"), "fill")
    bath_plan = cpqplan.solve(bath).plan
    step = load_problem(shipped_model("negotiator_step"), "forward")
    statics = load_problem(shipped_model("negotiator_statics"), "forward")
    still = cpqplan.Plan(step.model, [tuple((0, 0) for _ in step.model.quantities)])
    cases = [
        ((bath_plan, bath), {}, "problem", "model 'bathtub' has no simulator"),
        ((bath_plan, step), {}, "plan", "the plan is for model 'bathtub'"),
        ((still, statics), {}, "plan", "the plan is for model 'negotiator_step'"),
        ((still, load_problem(shipped_model("negotiator_step"), "forward", overrides={"h_step": "30 cm"})), {},
         "plan", "the plan is for parameters"),
        ((still, step), {"tick": 0}, "tick", "tick must be a finite number > 0"),
        ((still, step), {"max_time": -5}, "max_time", "max_time must be a finite number > 0"),
        ((still, step), {"values": [{}, {}]}, "values", "values has 2 states, the plan 1"),
        ((still, step), {"values": [{"pos_x": 0.0}]}, "values", "values of state 0 lack"),
    ]
    for args, kwargs, field, message in cases:
        with pytest.raises(cpqplan.errors.ArgumentError, match=message) as err:
            execute(*args, **kwargs)
        assert err.value.field == field

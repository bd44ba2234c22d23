"""cpqplan.learn: the policy space, the reward, the Metropolis–Hastings sampler, robot perturbations.

The fast tests run the sampler on a synthetic reward; the slow ones plan the 10 cm climb once (module fixture)
and run real closed-loop rollouts (~0.6 s each).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace

import numpy as np
import pytest

from cpqplan.errors import ArgumentError, DataFileError
from cpqplan.learn import Evaluation, Parameter, PolicySpace, Sampler, state_ranges
from cpqplan.robot import RobotParams
from cpqplan.robot.learning import RolloutEvaluator, learn
from cpqplan.robot.perturb import Perturbation, sample_perturbation
from cpqplan.robot.policy import Policy
from cpqplan.robot.policy_space import SEGMENT_CAP, NegotiatorSpace, policy_space, segment_space
from cpqplan.robot.reward import PITCH, PROGRESS, SUCCESS_BONUS, reward

# --------------------------------------------------------------------------- synthetic space and reward


def toy_space() -> PolicySpace:
    params = (Parameter(0, "speed", 0.0, 10.0, 2.0), Parameter(0, "flipper", -90.0, 90.0, 0.0),
              Parameter(1, "speed", 0.0, 0.0, 0.0), Parameter(1, "flipper", 0.0, 90.0, 45.0))
    return NegotiatorSpace(Policy([], "pos_x", "v"), params, True)


def toy_eval(x) -> Evaluation:
    """A smooth bump at (8, 30, -, 60); 'success' within a small box around it."""
    d = ((x[0] - 8) / 10) ** 2 + ((x[1] - 30) / 180) ** 2 + ((x[3] - 60) / 90) ** 2
    ok = d < 0.004
    r = (SUCCESS_BONUS if ok else 0.0) + 60 * math.exp(-8 * d)
    return Evaluation(r, ok, "goal" if ok else "stuck", 2, 0.0, None, 0.0, 0.0, 0.0, 0.0)


@dataclass
class ToyEvaluator:
    parallel: bool = False
    calls: list[int] = field(default_factory=list)

    def __call__(self, xs):
        self.calls.append(len(xs))
        return [toy_eval(x) for x in xs]


def trace(sampler: Sampler) -> list[tuple[int, int, float, bool]]:
    return [(t.trial, t.chain, round(t.reward, 12), t.accepted) for t in sampler.trials]


def test_reflect_stays_in_the_box_and_fixed_parameters_stay_put():
    space = toy_space()
    y = space.reflect([12.0, -100.0, 5.0, 200.0])
    assert space.contains(y)
    assert y[0] == pytest.approx(8.0) and y[1] == pytest.approx(-80.0) and y[2] == 0.0
    assert y[3] == pytest.approx(20.0)  # 200 folds at 90 to -20, then at 0 to 20
    rng = np.random.default_rng(1)
    for _ in range(200):
        assert space.contains(space.reflect(space.low + rng.normal(0, 3, 4) * (space.width + 1)))


@pytest.mark.parametrize("start", ["policy", "random"])
def test_sampler_is_reproducible_and_serial_equals_batched(start):
    runs = []
    for parallel in (False, True, False):
        s = Sampler(toy_space(), chains=3, seed=7, start=start, step=0.15).run(ToyEvaluator(parallel), 300)
        runs.append(trace(s))
    assert runs[0] == runs[1] == runs[2]
    other = trace(Sampler(toy_space(), chains=3, seed=8, start=start, step=0.15).run(ToyEvaluator(), 300))
    assert other != runs[0]
    # the chains climb the bump and stop at the first success
    s = Sampler(toy_space(), chains=3, seed=7, start=start, step=0.15).run(ToyEvaluator(), 300)
    assert s.success_trial is not None and s.count == s.success_trial
    assert s.trials[-1].success and not any(t.success for t in s.trials[:-1])


def test_trial_order_is_interleaved_and_the_budget_counts_trials():
    s = Sampler(toy_space(), chains=4, seed=0, start="random", stop_at_success=False)
    s.run(ToyEvaluator(parallel=True), 10)
    assert s.count == 10
    assert [t.chain for t in s.trials] == [0, 1, 2, 3, 0, 1, 2, 3, 0, 1]
    assert [t.round for t in s.trials] == [0] * 4 + [1] * 4 + [2] * 2
    shared = Sampler(toy_space(), chains=4, seed=0, start="policy").run(ToyEvaluator(), 1)
    assert shared.trials[0].chain == -1 and shared.points[3] == toy_space().initial().tolist()


@pytest.mark.parametrize("cut", [1, 6, 9, 13])
def test_save_and_resume_gives_the_same_continuation(tmp_path, cut):
    straight = Sampler(toy_space(), chains=4, seed=3, start="random", stop_at_success=False)
    straight.run(ToyEvaluator(parallel=True), 30)
    first = Sampler(toy_space(), chains=4, seed=3, start="random", stop_at_success=False)
    first.run(ToyEvaluator(parallel=True), cut)
    path = first.save(tmp_path / "sampler.json")
    resumed = Sampler.load(toy_space(), path).run(ToyEvaluator(), 30)  # resumed serially
    assert trace(resumed) == trace(straight)
    assert resumed.points == straight.points
    assert resumed.rngs[0].bit_generator.state == straight.rngs[0].bit_generator.state


def test_resume_refuses_another_space_and_damaged_files(tmp_path):
    path = Sampler(toy_space(), seed=0).run(ToyEvaluator(), 2).save(tmp_path / "s.json")
    space = toy_space()
    fewer = NegotiatorSpace(space.base, space.parameters[:3], True)
    # the same names and box, another starting point: another plan's space (a 15 cm plan resuming a 10 cm run)
    moved = NegotiatorSpace(space.base, (replace(space.parameters[0], initial=3.0), *space.parameters[1:]), True)
    for other in (fewer, moved):
        with pytest.raises(DataFileError, match=r"s\.json: space: the saved sampler belongs to another policy"):
            Sampler.load(other, path)
    state = json.loads(path.read_text())
    damaged = {"truncated": path.read_text()[:50], "list": "[1, 2]",
               "old": json.dumps({**state, "version": 1}), "no rng": json.dumps({k: v for k, v in state.items()
                                                                                 if k != "rng_states"})}
    for name, text in damaged.items():
        bad = tmp_path / "bad.json"
        bad.write_text(text)
        with pytest.raises(DataFileError, match=r"bad\.json"):
            Sampler.load(space, bad)
            pytest.fail(f"a {name} file was loaded")
    with pytest.raises(DataFileError, match="cannot read the saved sampler"):
        Sampler.load(space, tmp_path / "missing.json")


@pytest.mark.parametrize("kwargs,field", [
    ({"chains": 0}, "chains"), ({"chains": 2.5}, "chains"), ({"seed": -1}, "seed"), ({"seed": 1.5}, "seed"),
    ({"temperature": 0}, "temperature"), ({"temperature": math.nan}, "temperature"), ({"step": -0.1}, "step"),
    ({"start": "x"}, "start"),
])
def test_sampler_refuses_arguments_it_cannot_take(kwargs, field):
    with pytest.raises(ArgumentError) as err:
        Sampler(toy_space(), **kwargs)
    assert err.value.field == field
    with pytest.raises(ArgumentError, match="friction perturbation nan"):
        Perturbation(friction=math.nan)


# --------------------------------------------------------------------------- reward and perturbations


@dataclass
class FakeRollout:
    success: bool
    reached: float
    last_action: int
    peak_pitch: float = 20.0
    peak_impact: float = 0.0
    time_to_goal: float | None = None
    series: dict = field(default_factory=dict)

    def __post_init__(self):
        self.series = {"pos_x": np.array([0.0, self.reached])}


def test_reward_is_monotone_in_progress_and_a_success_beats_any_failure():
    kw = {"n_actions": 11, "x0": 0.0, "x_goal": 200.0, "max_time": 60.0}
    worst_success = reward(FakeRollout(True, 200, 11, peak_pitch=75, peak_impact=2.0, time_to_goal=60), **kw)
    best_failure = reward(FakeRollout(False, 200, 11, peak_pitch=0), **kw)
    assert worst_success > best_failure
    assert best_failure == pytest.approx(PROGRESS + 30)
    # ending 50 cm beyond the goal: a quarter of the 2 m span off the progress
    assert reward(FakeRollout(False, 250, 11, peak_pitch=0), **kw) == pytest.approx(PROGRESS * 0.75 + 30)
    rs = [reward(FakeRollout(False, x, a), **kw) for x, a in ((10, 1), (50, 2), (100, 4), (150, 8), (199, 10))]
    assert rs == sorted(rs) and len(set(rs)) == len(rs)
    assert reward(FakeRollout(False, 100, 4, peak_pitch=60), **kw) == pytest.approx(rs[2] - PITCH / 2)
    fast, slow = (reward(FakeRollout(True, 200, 11, time_to_goal=t), **kw) for t in (25, 50))
    assert fast > slow


def test_perturbations_stay_within_their_ranges_and_move_the_com():
    base = RobotParams()
    for seed in range(50):
        p = sample_perturbation(seed)
        assert abs(p.friction) <= 0.2 and abs(p.com) <= 0.02 and abs(p.torque) <= 0.2
    assert sample_perturbation(4) == sample_perturbation(4) != sample_perturbation(5)
    moved = Perturbation(friction=-0.2, com=0.02, torque=-0.2).apply(base)
    assert moved.friction == pytest.approx(0.72) and moved.flipper_torque == pytest.approx(64.0)
    assert moved.com_offset(0)[0] - base.com_offset(0)[0] == pytest.approx(0.02)
    assert Perturbation(com=-0.02).apply(base).com_offset(30)[0] == pytest.approx(base.com_offset(30)[0] - 0.02)
    with pytest.raises(ValueError):
        Perturbation(friction=0.3)


# --------------------------------------------------------------------------- with the 10 cm plan (slow)


@pytest.fixture(scope="module")
def climb10():
    from cpqplan.climb import climb

    report = climb("10", workers=1)
    assert report.plan is not None and report.refinement.status == "optimal"
    return report


@pytest.fixture(scope="module")
def perturbed(climb10):
    return Perturbation(friction=-0.2, torque=-0.2).apply(RobotParams.from_model(climb10.problem.model))


@pytest.mark.slow
def test_space_inside_the_landmark_intervals_with_the_plan(climb10):
    plan, ref = climb10.plan, climb10.refinement
    space = policy_space(plan, refinement=ref)
    assert space.with_plan and len(space) >= 2 * len(space.base)
    ranges = state_ranges(plan)
    assert ranges == [{k: tuple(v) for k, v in r.items()} for r in ref.ranges]
    control = {"speed": "v", "arrive_speed": "v", "flipper": "theta_f", "heading": "hd"}
    for p in space.parameters:
        act = space.base.actions[p.index]
        states = range(max(act.start - 1, 0) if p.field == "arrive_speed" else act.start, act.end + 1)
        lo = min(ranges[s][control[p.field]][0] for s in states)
        hi = max(ranges[s][control[p.field]][1] for s in states)
        assert min(lo, p.initial) <= p.low <= p.initial <= p.high <= max(hi, p.initial), p
        if lo < p.initial < hi:  # an open interval holding the set-point: shrunk by the margin, off the landmarks
            assert lo < p.low < p.high < hi, p
    # a vector maps to a policy by replace: the initial point is the refined policy itself
    assert space.policy(space.initial()).actions == space.base.actions
    x = space.high
    changed = space.policy(x)
    assert [a.flipper for a in changed.actions] == [p.high for p in space.parameters if p.field == "flipper"]
    assert space.base.actions[1].flipper != changed.actions[1].flipper  # the base is left alone


@pytest.mark.slow
def test_baseline_space_is_timed_segments_over_the_full_physical_ranges(climb10):
    plan = climb10.plan
    n = len(plan.actions())
    baseline = segment_space(plan.model, n, v_max=40.0)
    assert not baseline.with_plan and len(baseline) == 4 * n and baseline.free.all()
    assert baseline.names[:4] == ["a1.speed", "a1.flipper", "a1.heading", "a1.duration"]
    assert baseline.low.min() == -180 and baseline.high.max() == 180
    assert {(p.low, p.high) for p in baseline.parameters if p.field == "speed"} == {(-40.0, 40.0)}
    assert {(p.low, p.high) for p in baseline.parameters if p.field == "duration"} == {(0.0, SEGMENT_CAP)}
    policy = baseline.policy(baseline.centre())
    assert policy.timed and len(policy) == n
    assert all(a.targets == [] and a.arrive == [] and a.hold == SEGMENT_CAP / 2 for a in policy.actions)


@pytest.mark.slow
def test_real_rollouts_give_the_same_trials_serial_in_processes_and_on_dask(climb10, perturbed):
    distributed = pytest.importorskip("distributed")
    space = policy_space(climb10.plan, refinement=climb10.refinement)
    traces = {}
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        runs = {"serial": {"workers": 1}, "processes": {"workers": 2},
                "dask": {"executor": "dask", "scheduler": cluster.scheduler_address}}
        for name, how in runs.items():
            sampler = Sampler(space, chains=2, seed=11, start="random", stop_at_success=False)
            with RolloutEvaluator(climb10.plan, climb10.problem, space, perturbed, max_time=40, **how) as ev:
                assert ev.parallel == (name != "serial") and ev.jobs.kind == name
                sampler.run(ev, 4)
            traces[name] = [(t.chain, t.reward, t.reason, t.accepted) for t in sampler.trials]
    assert traces["serial"] == traces["processes"] == traces["dask"] and len(traces["serial"]) == 4


@pytest.mark.slow
def test_learner_reaches_the_goal_on_a_perturbed_robot(climb10, perturbed):
    result = learn(climb10.plan, climb10.problem, refinement=climb10.refinement, robot=perturbed, budget=20,
                   chains=2, seed=0)
    print(f"perturbed 10 cm robot, from the refined policy: {result.trials} trial(s), {result.summary()}")
    assert result.success and result.trials is not None and 1 <= result.trials <= 20
    assert result.count == result.trials and result.history[-1] == result.best_reward
    assert result.best_reward > SUCCESS_BONUS


@pytest.mark.slow
def test_success_reward_exceeds_every_failure_in_a_real_run(climb10, perturbed):
    result = learn(climb10.plan, climb10.problem, refinement=climb10.refinement, robot=perturbed, budget=6,
                   chains=3, seed=2, start="random", max_time=40)
    result_ok = learn(climb10.plan, climb10.problem, refinement=climb10.refinement, robot=perturbed, budget=1)
    failures = [t.reward for t in result.records if not t.success]
    successes = [t.reward for t in result.records + result_ok.records if t.success]
    assert failures and successes and min(successes) > max(failures)


"""cpqplan.refine: continuous values, durations and a policy for qualitative plans (docs/refinement.md)."""

from __future__ import annotations

import math

import pytest

import cpqplan
from cpqplan.model import constraints as C
from cpqplan.model.problem import load_problem
from cpqplan.plan import Plan
from cpqplan.refine import Limits, Refiner, refine
from cpqplan.semantics.witness import order
from cpqplan.shipped import shipped_model

TOL = 1e-6


def _plan(name: str, scenario: str | None = None, **overrides) -> tuple[cpqplan.Problem, Plan]:
    problem = load_problem(shipped_model(name), scenario, overrides=overrides or None)
    result = cpqplan.solve(problem)
    assert result.plan is not None
    return problem, result.plan


def _check_values(problem: cpqplan.Problem, plan: Plan, result) -> None:
    """Every value in its planned interval, ordered by the planned directions, every active sum within the
    witness tolerance."""
    model = problem.model
    for t, state in enumerate(plan.states):
        for q in model.quantities:
            lo, hi = result.ranges[t][q.name]
            v = result.value(t, q.name)
            assert lo - TOL <= v <= hi + TOL, (t, q.name, v, lo, hi)
            if lo != hi:  # open interval: strictly inside
                assert (math.isinf(lo) or v > lo) and (math.isinf(hi) or v < hi), (t, q.name)
        for rule in model.rules:
            if rule.when.holds(lambda step, qi, s=state: s[qi]):
                for con in rule.constraints:
                    if isinstance(con, C.Sum):
                        qs = [model.quantities[r[1]] for r in (con.x, con.y, con.z)]
                        si = [model.si_factors[q.index] for q in qs]
                        lhs = si[0] * result.value(t, qs[0].name) + si[1] * result.value(t, qs[1].name)
                        tol = qs[0].resolution * si[0] + qs[1].resolution * si[1]  # one grid unit per operand
                        assert abs(lhs - si[2] * result.value(t, qs[2].name)) <= tol + 1e-6
    for t in range(plan.length):
        for q in model.quantities:
            rel = order(plan.states[t][q.index][1], plan.states[t + 1][q.index][1])
            a, b = result.value(t, q.name), result.value(t + 1, q.name)
            if rel == "=":
                assert a == pytest.approx(b, abs=1e-6)
            elif rel == ">=":
                assert b >= a - TOL
            elif rel == "<=":
                assert b <= a + TOL


@pytest.mark.parametrize(("name", "scenario"), [("bathtub", "fill"), ("bathtub", "fill_to_top"),
                                                ("two_tanks", "fill"), ("heater", None), ("ball", None)])
def test_refinement_is_optimal_and_consistent(name: str, scenario: str | None) -> None:
    problem, plan = _plan(name, scenario)
    for objective in ("margin", "time"):
        result = refine(plan, problem, objective=objective)
        assert result.status == "optimal"
        assert result.margin is not None and result.margin >= 0.01 - TOL
        assert len(result.durations) == plan.length and all(d >= 0.1 - TOL for d in result.durations)
        _check_values(problem, plan, result)


def test_time_objective_is_not_slower_than_margin() -> None:
    for name, scenario in (("ball", None), ("two_tanks", "fill")):
        problem, plan = _plan(name, scenario)
        refiner = Refiner(plan, problem)
        margin, fastest = refiner.solve("margin"), refiner.solve("time")
        assert fastest.total_duration <= margin.total_duration + 1e-6
        assert margin.margin >= fastest.margin - 1e-6


def test_ball_dynamics_follow_the_constant_acceleration() -> None:
    """deriv(v, a) with a at its landmark -9.81: the rise from 10 m/s to rest takes exactly 10 / 9.81 s."""
    problem, plan = _plan("ball")
    result = refine(plan, problem)
    assert result.rates_consistent
    v, zero = problem.model.index["v"], 2 * problem.model.quantity("v").zero
    rest = next(t for t, state in enumerate(plan.states) if state[v][0] == zero)
    assert result.value(rest, "v") == pytest.approx(0.0, abs=1e-6)
    assert sum(result.durations[:rest]) == pytest.approx(10 / 9.81, rel=1e-5)


def test_resolve_with_a_new_parameter_value_reuses_the_dpp_problem() -> None:
    problem, plan = _plan("bathtub", "fill")
    refiner = Refiner(plan, problem)
    assert refiner.problem.is_dpp()
    before = refiner.solve()
    top = plan.length
    assert before.value(top, "level") == pytest.approx(50.0)
    built = refiner.problem
    refiner.update(load_problem(shipped_model("bathtub"), "fill", overrides={"tub_height": "40 cm"}).model)
    after = refiner.solve()
    assert refiner.problem is built
    assert after.status == "optimal"
    assert after.value(top, "level") == pytest.approx(40.0)
    assert after.value(1, "level") == pytest.approx(20.0, abs=1e-3)  # the middle of (0, 40) at full margin


def test_limits_change_without_rebuilding() -> None:
    problem, plan = _plan("ball")
    refiner = Refiner(plan, problem)
    built = refiner.problem
    slow = refiner.solve("time").total_duration
    refiner.update(limits=Limits(t_min=0.4))
    assert refiner.problem is built
    assert refiner.solve("time").total_duration > slow


def test_a_corrupted_state_names_the_broken_sum() -> None:
    problem, plan = _plan("bathtub", "fill")
    model = problem.model
    last = list(plan.states[-1])
    last[model.index["outflow"]] = (0, 0)  # outflow zero/std: netflow + outflow can no longer make the inflow
    corrupt = Plan(model, [*plan.states[:-1], tuple(last)])
    result = refine(corrupt, problem)
    assert result.status == "infeasible" and result.values is None
    labels = [v.group.label for v in result.infeasible]
    assert f"sum inflow = netflow + outflow at state {plan.length}" in labels


def test_impossible_limits_name_the_dynamics() -> None:
    """The ball reaches its top after 10/9.81 s whatever happens; a 1 s minimum per transition cannot fit."""
    problem, plan = _plan("ball")
    result = refine(plan, problem, t_min=1.0)
    assert result.status == "infeasible"
    kinds = {v.group.kind for v in result.infeasible}
    assert kinds & {"speed", "duration"}
    assert all(v.slack > 0 for v in result.infeasible)


def test_an_impossible_margin_floor_is_named_as_the_reason() -> None:
    # no values keep more than half an interval's width from its ends: the floor alone is what fails,
    # not a relation or a landmark bound
    problem, plan = _plan("bathtub", "fill")
    result = refine(plan, problem, margin_floor=0.6)
    assert result.status == "infeasible"
    assert [v.group.kind for v in result.infeasible] == ["margin floor"]
    assert result.infeasible[0].slack == pytest.approx(0.1, abs=1e-4)
    assert refine(plan, problem, margin_floor=0.4).status == "optimal"


@pytest.fixture(scope="module")
def negotiator():
    problem = load_problem(shipped_model("negotiator_step"), "forward", overrides={"h_step": "20 cm"})
    plan = cpqplan.solve(problem, engine="cpsat", workers=2, min_actions=True, max_horizon=40).plan
    return problem, plan


@pytest.mark.slow
def test_negotiator_20cm_refines_to_a_policy(negotiator) -> None:
    problem, plan = negotiator
    result = refine(plan, problem, rates={"theta_f": 45.0})
    assert result.status == "optimal" and result.rates_consistent
    _check_values(problem, plan, result)
    assert result.total_duration >= 200 / 10 - 1e-6  # 2 m at no more than 10 cm/s
    model = problem.model
    for action in result.policy.actions:
        for name, sp in action.setpoints.items():
            q = model.quantity(name)
            known = [v for v in q.values if v is not None and math.isfinite(v)]
            assert math.isfinite(sp.value) and min(known) - TOL <= sp.value <= max(known) + TOL
            lo, hi = result.ranges[action.end][name]
            if name != "v":  # a speed set-point is the action's average, inside the hull of its states' spans
                assert lo - TOL <= sp.value <= hi + TOL
        assert action.duration_range[0] <= action.duration + 1e-6 <= action.duration_range[1] + 2e-6
    # fall prevention: the flipper tip rests on the top while the axle is higher than the front may drop
    q_y, q_fy = model.index["pos_y"], model.index["pos_fy"]
    hdrop, fh = 2 * model.quantity("pos_y").landmark_index("hdrop"), 2 * model.quantity("pos_fy").landmark_index("fh")
    holding = [t for t, s in enumerate(plan.states) if s[q_fy][0] == fh and s[q_y][0] > hdrop]
    assert holding
    action = next(a for a in result.policy.actions if a.start <= holding[0] <= a.end)
    target = action.setpoints["theta_f"].value
    lo, hi = result.ranges[action.end]["theta_f"]  # a landmark (lo == hi) or an open interval
    assert lo - TOL <= target <= hi + TOL and (lo == hi or lo < target < hi)


@pytest.mark.slow
def test_negotiator_qualitative_plan_is_numerically_infeasible() -> None:
    """Without the numeric layer the planner may put the flipper tip at fxmax (320 cm) with the axle at the
    step's face (100 cm): the refinement finds no numbers and names geometry sums."""
    problem = load_problem(shipped_model("negotiator_step"), "forward", quantitative=False)
    plan = cpqplan.solve(problem, engine="cpsat", workers=2, min_actions=True, max_horizon=40).plan
    assert plan.witnesses is None
    result = refine(plan, problem)
    if result.status == "optimal":  # a different (numerically sound) qualitative plan: it must then be consistent
        _check_values(problem, plan, result)
        return
    assert result.infeasible
    assert any(v.group.kind == "sum" for v in result.infeasible)


def test_an_lp_clarabel_gives_no_verdict_on_is_solved_by_the_fallback(monkeypatch):
    import cvxpy as cp

    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    plan = cpqplan.solve(problem).plan
    solve = cp.Problem.solve

    def no_verdict(self, *args, solver=None, **kwargs):
        if solver == cp.CLARABEL:
            raise cp.error.SolverError("no verdict")
        return solve(self, *args, solver=solver, **kwargs)

    monkeypatch.setattr(cp.Problem, "solve", no_verdict)
    result = refine(plan, problem)
    assert result.status == "optimal"
    _check_values(problem, plan, result)


@pytest.mark.parametrize("kwargs,field", [
    ({"objective": "foo"}, "objective"), ({"t_min": -1}, "t_min"), ({"t_min": math.nan}, "t_min"),
    ({"margin_floor": math.nan}, "margin_floor"), ({"margin_floor": -0.1}, "margin_floor"),
    ({"rates": {"nope": 1.0}}, "rates"), ({"rates": {"level": 0}}, "rates"), ({"solver": "NOPE"}, "solver"),
])
def test_refine_refuses_arguments_it_cannot_take(kwargs, field):
    # each an ArgumentError (exit 2) naming the argument, not a cvxpy error, a KeyError or a silent fallback
    problem, plan = _plan("bathtub", "fill")
    with pytest.raises(cpqplan.errors.ArgumentError) as err:
        refine(plan, problem, **kwargs)
    assert err.value.field == field and err.value.exit_code == 2


def test_refine_refuses_a_plan_of_another_model_and_an_empty_plan():
    problem, plan = _plan("bathtub", "fill")
    other, _ = _plan("two_tanks", "fill")
    with pytest.raises(cpqplan.errors.ArgumentError, match="the plan is for model 'bathtub'"):
        refine(plan, other)
    with pytest.raises(cpqplan.errors.ArgumentError, match="the plan has no states"):
        refine(Plan(problem.model, []), problem)
    result = refine(plan, problem)
    assert result.value(0, "level") == result.values[0]["level"]
    with pytest.raises(cpqplan.errors.ArgumentError, match="no value of 'nope' at state 0"):
        result.value(0, "nope")

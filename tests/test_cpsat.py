"""The CP-SAT engine: agreement with the explicit engine on every shipped model, witnesses that the
validator accepts, horizons, objectives, enumeration, reachability, and the regression of enforced
tables on the pinned ortools."""

from __future__ import annotations

import pytest
from ortools.sat.python import cp_model

import cpqplan
from conftest import CLASSIC_MODELS
from cpqplan import Status
from cpqplan.engines import cpsat
from cpqplan.engines.cpsat.reach import Reachability
from cpqplan.generators import tanks
from cpqplan.semantics import transitions

ONE = cpsat.SolverOptions(workers=1)
CASES = [(name, scenario, semantics)
         for name, path in cpqplan.shipped_models().items() if name in CLASSIC_MODELS
         for scenario in cpqplan.load_spec(path).scenarios
         for semantics in ("bratko", "kuipers")]


@pytest.mark.parametrize("name,scenario,semantics", CASES)
def test_shortest_length_matches_the_explicit_engine(name, scenario, semantics):
    problem = cpqplan.load_problem(cpqplan.shipped_model(name), scenario, semantics=semantics)
    explicit = cpqplan.plan(problem, search="bfs")
    result = cpsat.plan_auto(problem, options=ONE)
    assert result.status is Status.SOLVED_OPTIMALLY
    assert result.plan.length == explicit.plan.length
    verdict = cpqplan.validate_plan(problem, result.plan)
    assert verdict.valid, verdict
    if problem.quantitative:
        assert result.plan.witnesses is not None and len(result.plan.witnesses) == len(result.plan.states)


def test_enforced_table_constraints_on_the_pinned_ortools():
    model = cp_model.CpModel()
    x, y = model.new_int_var(0, 3, "x"), model.new_int_var(0, 3, "y")
    on = model.new_bool_var("on")
    model.add_allowed_assignments([x, y], [(0, 1), (1, 2)]).only_enforce_if(on)
    model.add(x == 3)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    assert solver.Solve(model) == cp_model.OPTIMAL and not solver.BooleanValue(on)
    model.add(on == 1)
    assert solver.Solve(model) == cp_model.INFEASIBLE


def test_fixed_horizon_statuses():
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    assert cpsat.plan(problem, 1, options=ONE).status is Status.UNSOLVABLE_INCOMPLETELY
    longer = cpsat.plan(problem, 9, options=ONE)  # the model at H contains every shorter plan
    assert longer.status is Status.SOLVED_OPTIMALLY and longer.plan.length == 2


def test_both_transition_encodings_agree():
    problem = cpqplan.load_problem(cpqplan.shipped_model("two_tanks"), "fill")
    lengths = {enc: cpsat.plan_auto(problem, options=cpsat.SolverOptions(workers=1, transitions=enc)).plan.length
               for enc in ("table", "clauses")}
    assert lengths == {"table": 4, "clauses": 4}


def test_two_workers_run_the_pair_and_find_the_same_optimum():
    """Two workers run two complete searches (SolverOptions.pair), with the same optimum as one worker
    and as CP-SAT's own two-worker portfolio."""
    assert list(cpsat.solve._solver(cpsat.SolverOptions(workers=2), None).parameters.subsolvers) == [
        "objective_lb_search", "no_lp"]
    assert not cpsat.solve._solver(cpsat.SolverOptions(workers=2, pair=None), None).parameters.subsolvers
    assert not cpsat.solve._solver(ONE, None).parameters.subsolvers
    problem = cpqplan.load_problem(cpqplan.shipped_model("two_tanks"), "fill_numeric")
    results = [cpsat.plan_auto(problem, options=opts, objective=cpsat.Objective(actions=True))
               for opts in (ONE, cpsat.SolverOptions(workers=2), cpsat.SolverOptions(workers=2, pair=None))]
    assert {r.status for r in results} == {Status.SOLVED_OPTIMALLY}
    assert len({(r.plan.length, r.stats["objective"].get("control_changes")) for r in results}) == 1
    assert all(cpqplan.validate_plan(problem, r.plan).valid for r in results)


def test_witnesses_respect_landmark_values():
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill_to_top")
    plan = cpsat.plan_auto(problem, options=ONE).plan
    level = problem.model.index["level"]
    assert plan.witnesses[-1][level] == 500  # the top: 50 cm on a 1 mm grid
    assert plan.witnesses[0][level] == 0
    assert 0 < plan.witnesses[1][level] < 500


def test_secondary_objectives_are_reported_separately():
    problem = cpqplan.load_problem(cpqplan.shipped_model("heater"), "warm_up")
    result = cpsat.plan_auto(problem, objective=cpsat.Objective(qmd="total", actions=True), options=ONE)
    parts = result.stats["objective"]
    assert parts["length"] == 4 and "qmd_total" in parts and parts["control_changes"] == 2
    assert len(result.plan.actions()) == parts["control_changes"] + 1


def test_closest_approach_when_the_goal_is_out_of_reach():
    problem = cpqplan.load_problem(cpqplan.shipped_model("two_tanks"), "fill")
    result = cpsat.plan(problem, 2, objective=cpsat.Objective(qmd="max", closest=True), options=ONE)
    assert result.status is Status.SOLVED_SATISFICING
    assert result.stats["closest_approach"] is True and result.plan.length == 2
    assert "closest approach" in result.reason


def test_reachability_bounds_and_proves():
    problem = cpqplan.build_problem(cpqplan.compile_model(tanks(6)), tanks(6).scenarios["fill"])
    reach = Reachability(problem)
    assert reach.first_goal_layer(40) == 14  # the exact minimum: two transitions per tank, plus two
    result = cpsat.plan_auto(problem, max_horizon=40, options=ONE)
    assert result.plan.length == 14 and [h["horizon"] for h in result.stats["horizons"]] == [14]


@pytest.mark.parametrize("name,semantics", [("two_tanks", "bratko"), ("two_tanks", "kuipers"), ("ball", "kuipers")])
def test_backward_windows_shared_between_horizons_match_their_definition(name, semantics):
    """Backward steps are reused across horizons (keyed by the forward layer, the parity and the next
    step's window); each step must still be what the definition gives for its own horizon."""
    path = cpqplan.shipped_models()[name]
    scenario = next(iter(cpqplan.load_spec(path).scenarios))
    problem = cpqplan.load_problem(path, scenario, semantics=semantics)
    reach = Reachability(problem)
    qs, space = problem.model.quantities, reach.space
    for horizon in (3, 4, 8, 16, 9):
        window = reach.window(horizon)
        for t in range(horizon + 1):
            goal = [sorted(v for v in d if x not in problem.goal or problem.goal[x].contains(*v))
                    for x, d in enumerate(reach.layer(t))]
            expected = goal if space.propagate(goal, None, space.state_items) is not None else [[] for _ in qs]
            if t < horizon:
                expected = [sorted(set(g) | {v for v in reach.layer(t)[x] if any(
                    w in window[t + 1][x] for w in transitions.successors(v, q.top, semantics, t, q.discrete))})
                    for x, (q, g) in enumerate(zip(qs, expected, strict=True))]
                if space.propagate(expected, None, space.state_items) is None:
                    expected = [[] for _ in qs]
            assert window[t] == [set(d) for d in expected], (horizon, t)
    assert len(reach.window(16)) == 17 and reach.window_possible(16)


def test_unreachable_goal_is_proven(wall_model):
    path = wall_model
    result = cpsat.plan_auto(cpqplan.load_problem(path), options=ONE)
    assert result.status is Status.UNSOLVABLE_PROVEN
    assert result.stats["horizons"] == []  # the reachability fixpoint proves it: no horizon is solved
    assert cpqplan.plan(cpqplan.load_problem(path)).status is Status.UNSOLVABLE_PROVEN


def test_inconsistent_initial_state_is_a_problem_error(stuck_tank):
    path = stuck_tank
    with pytest.raises(cpqplan.ProblemError, match=r"breaks rule 'fill': deriv\(level, inflow\)"):
        cpsat.plan_auto(cpqplan.load_problem(path), options=ONE)


def test_counting_plans_of_the_minimal_length():
    problem = cpqplan.load_problem(cpqplan.shipped_model("two_tanks"), "fill")
    count, plans, complete = cpsat.count_plans(problem, 4, collect=True, options=ONE)
    assert count == len(plans) == 2 and complete
    assert all(cpqplan.validate_plan(problem, p).valid for p in plans)
    assert len({tuple(p.states) for p in plans}) == 2
    numeric = cpqplan.load_problem(cpqplan.shipped_model("two_tanks"), "fill_numeric")
    assert cpsat.count_plans(numeric, 4, options=ONE)[0] == 2  # witnesses never make a plan count twice


def test_a_count_cut_short_by_the_time_out_says_it_is_a_lower_bound():
    spec = tanks(4)
    problem = cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])
    whole = cpsat.count_plans(problem, 10, options=ONE)
    assert (whole.number, whole.complete) == (256, True)
    cut = cpsat.count_plans(problem, 10, options=cpsat.SolverOptions(workers=1, timeout=0.01))
    assert not cut.complete and cut.number < 256


def test_tanks_family_scales_linearly_in_plan_length():
    for n in (1, 2, 5):
        spec = tanks(n)
        problem = cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])
        result = cpsat.plan_auto(problem, options=ONE)
        assert result.plan.length == 2 * n + 2 and result.plan.time_steps == n + 1
        assert cpqplan.validate_plan(problem, result.plan).valid


def test_solve_entry_point_dispatches_engines():
    problem = cpqplan.load_problem(cpqplan.shipped_model("ball"), "throw")
    lengths = {e: cpqplan.solve(problem, engine=e, workers=1).plan.length for e in ("cpsat", "astar", "bfs")}
    assert lengths == {"cpsat": 4, "astar": 4, "bfs": 4}
    with pytest.raises(ValueError, match="closest approach needs a fixed horizon"):
        cpqplan.solve(problem, closest=True)


@pytest.mark.parametrize("kwargs,field", [
    ({"engine": "ASTAR"}, "engine"), ({"growth": "cubic"}, "growth"), ({"qmd": "sum"}, "qmd"),
    ({"transitions": "bits"}, "transitions"), ({"engine": "astar", "heuristic": "h2"}, "heuristic"),
    ({"horizon": -1}, "horizon"), ({"horizon": 2.7}, "horizon"), ({"horizon": "x"}, "horizon"),
    ({"workers": -2}, "workers"), ({"max_horizon": -1}, "max_horizon"),
])
def test_solve_refuses_arguments_it_cannot_take(kwargs, field):
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    with pytest.raises(cpqplan.errors.ArgumentError) as err:
        cpqplan.solve(problem, **kwargs)
    assert err.value.field == field and err.value.exit_code == 2
    with pytest.raises(cpqplan.errors.ArgumentError, match="problem must be a Problem"):
        cpqplan.solve(cpqplan.shipped_model("bathtub"))
    with pytest.raises(cpqplan.errors.ArgumentError, match="'foo': choose one of bratko, kuipers"):
        cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill", semantics="foo")
    assert cpqplan.solve(problem, workers=0).status is Status.SOLVED_OPTIMALLY  # 0: CP-SAT chooses


ARM = """
name: arm
parameters:
  F: 30 cm
quantities:
  phi:
    landmarks: [m90: -90, zero: 0, p90: 90]
    unit: deg
    resolution: 0.1 deg
  h:
    landmarks: [mF: -F, low: -25 cm, zero: 0, F: F]
    unit: cm
    resolution: 1 mm
  w:
    landmarks: [minf, zero: 0, inf]
    unit: deg/s
    control: true
rules:
  - name: geometry
    constraints:
      - "function(phi, h)": {points: [[m90, mF], [zero, zero], [p90, F]], expr: "F * sin(phi)"}
      - deriv(phi, w)
scenarios:
  lift:
    initial: {phi: m90/std, w: zero/std}
    goal: {h: low}
"""


def test_function_envelopes_bound_the_witnesses(write_model):
    import math

    problem = cpqplan.load_problem(write_model(ARM), "lift")
    env = problem.model.rules[0].constraints[0].envelope
    assert [q for q, _ in env] == [0, 1, 2, 3, 4]
    result = cpsat.plan_auto(problem, options=ONE)
    plan = result.plan
    assert result.status is Status.SOLVED_OPTIMALLY and plan.length == 2
    assert cpqplan.validate_plan(problem, plan).valid
    phi, h = problem.model.index["phi"], problem.model.index["h"]
    for w in plan.witnesses:  # below zero the sine is convex: the tangents keep h from undercutting it
        assert w[h] >= 300 * math.sin(math.radians(w[phi] / 10)) - 12
    # h = -25 cm needs phi below -56 degrees: the envelope makes the witness say so
    assert plan.witnesses[-1][h] == -250 and plan.witnesses[-1][phi] < -540
    broken = [list(w) for w in plan.witnesses]
    broken[-1][phi] = -100  # -10 degrees: far off the sine for h = -25 cm
    verdict = cpqplan.validate_plan(problem, cpqplan.Plan(problem.model, plan.states,
                                                          witnesses=[tuple(w) for w in broken]))
    assert verdict.kind == "witness" and "envelope" in verdict.message


def test_value_linking_survives_the_presolve_bug():
    """ortools 9.15 presolve declares this feasible model infeasible when z is linked to its one-hot
    literals by z == sum(k * b[k]); the engine's link (z == k enforced by b[k]) must stay feasible."""
    table = ([(9, z) for z in (5, 9, 12, 13, 17)] + [(10, z) for z in (4, 9, 12, 13, 16, 17, 18, 19, 20)]
             + [(x, z) for x in (11, 12, 13) for z in range(9, 21)] + [(14, 0)] + [(14, z) for z in range(9, 21)])
    model = cp_model.CpModel()
    x = model.new_int_var(0, 14, "x")
    z = model.new_int_var_from_domain(cp_model.Domain.from_values([4, 5, 8]), "z")
    lits = [model.new_bool_var(f"b{k}") for k in (4, 5, 8)]
    for k, lit in zip((4, 5, 8), lits, strict=True):
        model.add(z == k).only_enforce_if(lit)
    model.add_exactly_one(lits)
    model.add_allowed_assignments([x, z], table)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    assert solver.Solve(model) == cp_model.OPTIMAL and (solver.Value(x), solver.Value(z)) == (9, 5)


COSTLY = """
name: costly
quantities:
  x: {landmarks: [a: 0, b: 10, c: 20], unit: m}
  v: {landmarks: [vmin: -2, zero: 0, vmax: 2], unit: m/s, control: true}
rules:
  - {name: move, constraints: ["deriv(x, v)"]}
costs:
  - {name: rushing, when: "v = vmax", cost: 3}
scenarios:
  go: {initial: {x: a/std, v: zero/std}, goal: {x: c/std}}
"""


def test_state_costs_are_the_primary_objective_of_both_engines(write_model):
    """Holding v at vmax costs 3 a state, so the cheapest plan keeps v inside (zero, vmax)."""
    problem = cpqplan.load_problem(write_model(COSTLY))
    fast = cpqplan.load_problem(write_model(COSTLY.replace("cost: 3", "cost: 1").replace("v = vmax", "false"),
                                            "free.yaml"))
    shortest = cpsat.plan_auto(fast, options=ONE)
    cheapest = cpsat.plan_auto(problem, options=ONE)
    astar = cpqplan.plan(problem)
    assert cheapest.status is Status.SOLVED_OPTIMALLY and astar.status is Status.SOLVED_OPTIMALLY
    costs = [sum(problem.model.state_cost(s) for s in r.plan.states) + r.plan.length for r in (cheapest, astar)]
    assert costs[0] == costs[1] == cheapest.stats["objective"]["cost"] == astar.stats["objective"]["cost"]
    assert not any(problem.model.state_cost(s) for s in cheapest.plan.states)
    assert cheapest.plan.length == shortest.plan.length  # here the cheap route is as short
    assert cpqplan.plan(problem, search="bfs").status is Status.SOLVED_SATISFICING


def test_factored_tables_allow_exactly_the_states_of_the_full_tables(monkeypatch):
    """A sum's table split into magnitude and direction tables: the same plans, counted one by one."""
    spec = tanks(3)
    problem = cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])
    enc = cpsat.encoding.Encoding(problem.model, problem.semantics)
    factored = [con for rule in problem.model.rules for con in rule.constraints
                if not isinstance(con, cpqplan.model.constraints.Require) and enc.factored_tuples(con) is not None]
    assert factored, "tanks_3 has sums whose tables factor"
    length = cpsat.plan_auto(problem, options=ONE).plan.length
    count = cpsat.count_plans(problem, length, options=ONE)[0]
    monkeypatch.setattr(cpsat.encoding.Encoding, "factored_tuples", lambda self, con: None)
    assert cpsat.count_plans(problem, length, options=ONE)[0] == count == 64


def test_gentle_breaks_ties_towards_the_controls_initial_values(write_model):
    """Without costs, reaching c at vmax or inside (zero, vmax) takes as long; --gentle picks the slower."""
    problem = cpqplan.load_problem(write_model(COSTLY.replace("v = vmax", "false"), "free.yaml"))
    plain = cpsat.plan_auto(problem, options=ONE, objective=cpsat.Objective(actions=True))
    gentle = cpsat.plan_auto(problem, options=ONE, objective=cpsat.Objective(actions=True, gentle=True))
    assert gentle.status is Status.SOLVED_OPTIMALLY and gentle.plan.length == plain.plan.length
    assert gentle.stats["objective"]["control_changes"] == plain.stats["objective"]["control_changes"]
    v = next(q.index for q in problem.model.quantities if q.name == "v")
    vmax = problem.model.quantities[v].magnitudes[-1]
    assert all(state[v][0] < vmax for state in gentle.plan.states)  # never at top speed
    zero = next(iter(problem.initial[v].mags))
    assert gentle.stats["objective"]["effort"] == sum(abs(s[v][0] - zero) for s in gentle.plan.states[1:])
    assert cpqplan.validate_plan(problem, gentle.plan).valid


@pytest.mark.parametrize(("model", "scenario", "horizon"), [("bathtub", "fill", 1), ("two_tanks", None, 2)])
def test_a_closest_approach_ends_no_farther_from_the_goal_than_any_reachable_state(model, scenario, horizon):
    """--closest without --qmd minimises TotalQMD at the horizon: against every state the explicit
    simulator reaches in exactly that many transitions (the controls free), none is closer."""
    from cpqplan.engines.explicit import simulate
    from cpqplan.engines.explicit.heuristics import make_heuristic

    problem = cpqplan.load_problem(cpqplan.shipped_model(model), scenario, quantitative=False)
    result = cpqplan.solve(problem, horizon=horizon, closest=True)
    total = make_heuristic("total", problem.goal, problem.model.quantities)
    reached = [b.plan.states[horizon] for b in simulate(problem, horizon, hold_controls=False).behaviours
               if b.plan.length >= horizon]
    assert reached and result.plan is not None and result.plan.length == horizon
    assert total(result.plan.states[-1]) == min(total(s) for s in reached)
    assert result.stats["objective"]["qmd_total"] == total(result.plan.states[-1])

"""The explicit planner's statuses, limits and heuristics on small models with known answers."""

from __future__ import annotations

import itertools

import pytest

import cpqplan
from cpqplan import Status
from cpqplan.engines.explicit.heuristics import qmd
from cpqplan.model.problem import parse_value

LINE = """
name: line
quantities:
  x:
    landmarks: [l0: 0, l1: 10, l2: 20, l3: 30, l4: 40]
    unit: m
  v:
    landmarks: [minf, zero: 0, inf]
    unit: m/s
    control: true
rules:
  - name: motion
    constraints: ["deriv(x, v)"]
forbidden:
  - name: wall
    when: x in (l2, l3)
scenarios:
  near:
    initial: {x: l0/std, v: zero/std}
    goal: {x: l2}
  blocked:
    initial: {x: l0/std, v: zero/std}
    goal: {x: l4}
"""


@pytest.fixture
def line(write_model):
    return write_model(LINE)


def test_shortest_plan_agrees_across_searches(line):
    problem = cpqplan.load_problem(line, "near")
    lengths = {}
    for search, h in [("astar", "max"), ("astar", "zero"), ("bfs", "max")]:
        result = cpqplan.plan(problem, search=search, heuristic=h)
        assert result.status is Status.SOLVED_OPTIMALLY
        assert cpqplan.validate_plan(problem, result.plan).valid
        lengths[(search, h)] = result.plan.length
    # v leaves zero as x leaves l0 (one transition), then x passes l1, l1..l2 and reaches l2
    assert set(lengths.values()) == {4}


def test_total_qmd_is_satisficing(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "near"), heuristic="total")
    assert result.status is Status.SOLVED_SATISFICING
    assert result.plan.length >= 4


def test_maxqmd_expands_fewer_states_than_uniform_cost(line):
    problem = cpqplan.load_problem(line, "near")
    informed = cpqplan.plan(problem, heuristic="max")
    blind = cpqplan.plan(problem, heuristic="zero")
    assert informed.stats["expanded"] < blind.stats["expanded"]


def test_forbidden_region_makes_goal_unreachable_proven(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "blocked"))
    assert result.status is Status.UNSOLVABLE_PROVEN
    assert "exhausted" in result.reason


def test_horizon_gives_unsolvable_incompletely(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "near", horizon=3))
    assert result.status is Status.UNSOLVABLE_INCOMPLETELY
    result = cpqplan.plan(cpqplan.load_problem(line, "near", horizon=4))
    assert result.status is Status.SOLVED_OPTIMALLY and result.plan.length == 4


def test_expansion_limit_and_memout(line):
    problem = cpqplan.load_problem(line, "blocked")
    result = cpqplan.plan(problem, max_expansions=2)
    assert result.status is Status.UNSOLVABLE_INCOMPLETELY and "expansion limit" in result.reason
    result = cpqplan.plan(problem, max_nodes=3)
    assert result.status is Status.MEMOUT
    result = cpqplan.plan(problem, max_memory_mb=1)  # any Python process is larger than 1 MiB
    assert result.status is Status.MEMOUT and "peak memory" in result.reason


def test_timeout(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "blocked"), timeout=0.0)
    assert result.status is Status.TIMEOUT


def test_plan_actions_are_runs_of_control_values(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "near"))
    actions = result.plan.actions()
    assert actions[0].controls == {"v": "zero/std"} and actions[0].start == 0
    assert all(a.end + 1 == b.start for a, b in itertools.pairwise(actions))
    assert actions[-1].end == result.plan.length


def test_path_constraints(line, write_model):
    text = LINE.replace("""  near:
    initial: {x: l0/std, v: zero/std}
    goal: {x: l2}""", """  near:
    initial: {x: l0/std, v: zero/std}
    goal: {x: l1}
    path:
      sometime: [x = l2]
      never: [v > zero and x = l1]""")
    problem = cpqplan.load_problem(write_model(text), "near")
    result = cpqplan.plan(problem)
    assert result.status is Status.SOLVED_OPTIMALLY
    labels = [result.plan.label(i, 0) for i in range(len(result.plan.states))]
    assert "l2/std" in labels or "l2/inc" in labels  # went past l1 first (never moving up through it)
    assert cpqplan.validate_plan(problem, result.plan).valid


def test_qmd_matches_the_papers_cases():
    angle = cpqplan.compile_model(cpqplan.Model(name="a", quantities=[cpqplan.Quantity(
        name="theta", landmarks=["mpi", "mpi2", "zero", "pi2", "pi"], unit="rad")])).quantity("theta")

    def q(label: str) -> int:
        return next(iter(parse_value(label, angle).mags))

    def dist(a: str, b: str) -> int:
        return qmd(q(a), 0, parse_value(b + "/std", angle), angle)

    # lands(Li, Lj): landmarks strictly between; the paper's four cases for a move upwards
    assert dist("zero", "pi") == 2 + 2 * 1 == 4  # the worked example QMD(0/std, pi/std) = 4
    assert dist("zero..pi2", "pi") == 1 + 2 * 1  # (Li..Li+1, Lj): lands(zero, pi) = 1
    assert dist("zero", "pi2..pi") == 1 + 2 * 1  # (Li, Lj..Lj+1): lands(zero, pi) = 1
    assert dist("mpi2..zero", "pi2..pi") == 2 * 2  # (Li..Li+1, Lj..Lj+1): lands(mpi2, pi) = 2
    assert dist("pi", "pi") == 0
    # same magnitude, wrong direction: one more transition is needed
    assert qmd(q("pi"), 1, parse_value("pi/std", angle), angle) == 1


def test_kuipers_alternates_points_and_intervals(line):
    result = cpqplan.plan(cpqplan.load_problem(line, "near", semantics="kuipers"))
    assert result.status is Status.SOLVED_OPTIMALLY
    plan = result.plan
    assert plan.length % 2 == 0 and plan.time_steps == plan.length // 2
    # interval states (odd index) never have a quantity at a landmark while moving
    for i in range(1, len(plan.states), 2):
        assert all(not (q % 2 == 0 and d != 0) for q, d in plan.states[i])
    assert cpqplan.validate_plan(cpqplan.load_problem(line, "near", semantics="kuipers"), plan).valid

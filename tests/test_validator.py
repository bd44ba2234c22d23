"""The validator against the engine: every mutation of a valid plan gets the verdict the semantics gives.

The oracle is the explicit engine's own successor relation (initial completions, successors, goal
latch); the validator is a separate implementation, so agreement on thousands of mutated plans ties
the two together, and any mutation that breaks the semantics must be caught.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import cpqplan
from cpqplan.engines.explicit.states import StateSpace
from cpqplan.model.problem import Problem
from cpqplan.plan import Plan

MODELS = Path(__file__).resolve().parents[1] / "models"
ARM = """
name: arm
quantities:
  angle:
    landmarks: [down: -90, level: 0, up: 90]
    unit: deg
  height:
    landmarks: [low: -30, zero: 0, high: 30]
    unit: cm
  speed:
    landmarks: [minf, zero: 0, inf]
    unit: deg/s
    control: true
rules:
  - name: lift
    constraints:
      - "function(angle, height)": {points: [[down, low], [level, zero], [up, high]]}
      - deriv(angle, speed)
  - name: brake
    transition: true
    when: prev.angle = up
    constraints: [{require: "next.speed <= zero"}]
forbidden:
  - {name: hit, when: "angle = down and dir(angle) = dec"}
scenarios:
  raise:
    initial: {angle: down/std, speed: zero/std}
    goal: {height: high/std}
    options: {quantitative: false}
"""


def oracle(problem: Problem, states: list) -> bool:
    """What the semantics says, computed with the engine's successor relation."""
    space = StateSpace(problem)
    if states[0] not in space.initial_states():
        return False
    for i in range(1, len(states)):
        if states[i] not in space.successors(states[i - 1], i - 1):
            return False
    goal_at = [i for i, s in enumerate(states) if problem.goal_holds(s)
               and (problem.semantics == "bratko" or i % 2 == 0)]
    return bool(goal_at) and goal_at[0] == len(states) - 1


def _corpus() -> list[tuple[Problem, list]]:
    out = []
    for semantics in ("bratko", "kuipers"):
        problems = [cpqplan.load_problem(MODELS / "bathtub.yaml", "fill", semantics=semantics)]
        problems.append(_arm_problem(semantics))
        for problem in problems:
            result = cpqplan.plan(problem)
            assert result.plan is not None
            out.append((problem, list(result.plan.states)))
            for b in cpqplan.simulate(problem, 12).behaviours[:20]:
                out.append((problem, list(b.plan.states)))
    return out


def _arm_problem(semantics: str) -> Problem:
    import tempfile

    path = Path(tempfile.mkdtemp()) / "arm.yaml"
    path.write_text(ARM)
    return cpqplan.load_problem(path, "raise", semantics=semantics)


CORPUS = _corpus()


def test_corpus_plans_are_valid():
    for problem, states in CORPUS:
        plan = Plan(problem.model, states, problem.semantics, False)
        assert cpqplan.validate_plan(problem, plan).valid == oracle(problem, states)
    solved = [s for p, s in CORPUS if oracle(p, s)]
    assert len(solved) >= 4


def mutate(states: list, model, data) -> list:
    states = list(states)
    kind = data.draw(st.sampled_from(["magnitude", "direction", "drop", "repeat", "swap", "truncate"]))
    i = data.draw(st.integers(0, len(states) - 1))
    if kind in ("magnitude", "direction"):
        qty = data.draw(st.integers(0, len(model.quantities) - 1))
        q, d = states[i][qty]
        if kind == "magnitude":
            q = min(max(q + data.draw(st.sampled_from([-1, 1])), 0), model.quantities[qty].top)
        else:
            d = data.draw(st.sampled_from([x for x in (-1, 0, 1) if x != d]))
        state = list(states[i])
        state[qty] = (q, d)
        states[i] = tuple(state)
    elif kind == "drop" and len(states) > 1:
        del states[i]
    elif kind == "repeat":
        states.insert(i, states[i])
    elif kind == "swap" and len(states) > 1:
        j = data.draw(st.integers(0, len(states) - 1))
        states[i], states[j] = states[j], states[i]
    elif kind == "truncate":
        states = states[: i + 1]
    return states


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_validator_agrees_with_the_semantics_on_mutations(data):
    problem, states = data.draw(st.sampled_from(CORPUS))
    mutated = mutate(states, problem.model, data)
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, mutated, problem.semantics, problem.quantitative))
    assert verdict.valid == oracle(problem, mutated), verdict


def test_invalid_verdict_names_the_first_broken_rule():
    problem = cpqplan.load_problem(MODELS / "bathtub.yaml", "fill")
    states = list(cpqplan.plan(problem).plan.states)
    broken = list(states)
    broken[1] = tuple((q, 0) if k == 0 else v for k, (q, d) in enumerate(states[1]) for v in [(q, d)])
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, broken, quantitative=False))
    assert not verdict.valid and verdict.kind == "constraint" and verdict.state == 1
    assert "M+(amount, level)" in verdict.message
    jump = [states[0], states[2]]
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, jump, quantitative=False))
    assert (verdict.kind, verdict.state) == ("transition", 1)


def test_witnesses_are_checked_with_integers():
    problem = cpqplan.load_problem(MODELS / "bathtub.yaml", "fill_to_top")
    plan = cpqplan.plan(problem).plan
    names = [q.name for q in problem.model.quantities]
    assert names == ["amount", "level", "outflow", "inflow", "netflow"]
    # grid units: amount 0.1 l, level 1 mm, flows 0.01 l/s; the tub holds 100 l up to 50 cm
    rows = [(0, 0, 0, 200, 200), (500, 250, 100, 200, 100), (1000, 500, 200, 200, 0)]
    level, netflow = problem.model.index["level"], problem.model.index["netflow"]
    good = Plan(problem.model, plan.states, witnesses=rows)
    verdict = cpqplan.validate_plan(problem, good)
    assert verdict.valid, verdict
    bad = [list(r) for r in rows]
    bad[2][level] += 1  # off the landmark value 'top'
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, plan.states, witnesses=[tuple(r) for r in bad]))
    assert (verdict.kind, verdict.state) == ("witness", 2) and "outside its magnitude" in verdict.message
    bad = [list(r) for r in rows]
    bad[0][netflow] += 3  # sum(netflow, outflow, inflow) now misses by 3 > tolerance 2
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, plan.states, witnesses=[tuple(r) for r in bad]))
    assert verdict.kind == "witness" and "sum(netflow, outflow, inflow)" in verdict.message
    bad = [list(r) for r in rows]
    bad[1][level], bad[2][level] = 499, 500  # still rising, but amount and level now move unevenly: allowed
    assert cpqplan.validate_plan(problem, Plan(problem.model, plan.states, witnesses=[tuple(r) for r in bad])).valid
    bad[1][netflow] = 250  # netflow is decreasing: it may not grow from 200 to 250
    verdict = cpqplan.validate_plan(problem, Plan(problem.model, plan.states, witnesses=[tuple(r) for r in bad]))
    assert verdict.kind == "witness" and verdict.state in (1, 2)


@pytest.mark.parametrize("text,kind", [
    ('{"format": "cpqplan.plan", "version": 1, "model": "bathtub", "states": [{"amount": "zero/up"}]}', "header"),
])
def test_malformed_plan_dicts(text, kind):
    import json

    problem = cpqplan.load_problem(MODELS / "bathtub.yaml", "fill")
    verdict = cpqplan.validate_plan(problem, json.loads(text))
    assert not verdict.valid and verdict.kind == kind


def test_a_verdict_on_something_that_is_not_a_plan_of_this_model_says_so():
    bathtub = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    heater = cpqplan.load_problem(cpqplan.shipped_model("heater"))
    plan = cpqplan.solve(bathtub, workers=1).plan
    assert str(cpqplan.validate_plan(heater, plan)) == "INVALID (format): the plan is for model 'bathtub', not 'heater'"
    for junk in ({}, "plan.json", {"states": "none"}):
        verdict = cpqplan.validate_plan(bathtub, junk)
        assert not verdict.valid and "not a plan" in str(verdict)
    assert cpqplan.validate_plan(bathtub, plan).valid

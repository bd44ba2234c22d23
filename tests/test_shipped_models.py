"""The shipped models' known answers: behaviours, shortest plans, validity, speed.

Every number here was measured on a real run and is explained next to it. The behaviours are pinned as
whole trajectories (a few quantities per state), so a change in the transition tables, the
constraint checks or the cycle detection shows up as a changed trajectory, not just a changed count.

Abbreviations in the reasons: S0, S1, ... are the states of a behaviour; "A"/"B" the two tanks.
"""

from __future__ import annotations

import time
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import pytest

import cpqplan
from conftest import CLASSIC_MODELS
from cpqplan import Status
from cpqplan.model.loader import load_spec

MODELS = Path(__file__).resolve().parents[1] / "models"
SHIPPED = CLASSIC_MODELS
FAST = 0.5  # seconds; every run below measured at 1-25 ms


def load(model: str, scenario: str | None = None, **options) -> cpqplan.Problem:
    return cpqplan.load_problem(MODELS / f"{model}.yaml", scenario, **options)


def timed(fn, *args, **kwargs):
    start = time.perf_counter()
    result = fn(*args, **kwargs)
    elapsed = time.perf_counter() - start
    assert elapsed < FAST, f"{fn.__name__} took {elapsed:.3f} s"
    return result


def trajectories(sim, names: list[str]) -> list[tuple[str, list[str]]]:
    """Each behaviour as (end, [one 'label label ...' string per state]) over the named quantities, sorted."""
    out = []
    for b in sim.behaviours:
        index = b.plan.model.index
        states = [" ".join(b.plan.label(i, index[n]) for n in names) for i in range(len(b.plan.states))]
        out.append((b.end, states))
    return sorted(out)


# --- (a) simulation under the default bratko semantics ------------------------------------------------
@dataclass(frozen=True)
class Sim:
    model: str
    scenario: str
    depth: int
    names: list[str]
    behaviours: list[tuple[str, list[str]]]
    hold_controls: bool = False
    kuipers: dict[tuple[str, int], int] = field(default_factory=dict)  # (end, length) -> count


SIMULATIONS = [
    # Bathtub, filling from empty. The amount only rises (the net flow stays positive until it is zero) and
    # the net flow only falls, so nothing can repeat: three quiescent ends, one per place the amount can
    # stop relative to the landmark `full` (level top): below it, exactly at it, or past it in the
    # overflow region (two more transitions: reach full while still rising, move on into full..inf).
    Sim("bathtub", "fill", 20, ["amount", "netflow"], [
        ("quiescent", ["zero/inc zero..inf/dec", "zero..full/inc zero..inf/dec", "full/inc zero..inf/dec",
                       "full..inf/inc zero..inf/dec", "full..inf/std zero/std"]),
        ("quiescent", ["zero/inc zero..inf/dec", "zero..full/inc zero..inf/dec", "full/std zero/std"]),
        ("quiescent", ["zero/inc zero..inf/dec", "zero..full/inc zero..inf/dec", "zero..full/std zero/std"]),
    ],
        # kuipers: the same three quiescent ends, plus two cycles. Without landmark creation an interval
        # may be followed by a time-point with the same values ("still filling"), and without a stutter
        # rule that point may again be followed by the same interval: the (state, parity) pair repeats and
        # the walk stops as a cycle. That happens while filling below the top (length 3) and while
        # filling the overflow region (length 5). The landmark states cannot repeat: from a point the
        # amount at full/inc must move on.
        kuipers={("quiescent", 2): 2, ("quiescent", 4): 1, ("cycle", 3): 1, ("cycle", 5): 1}),
    # Ball, thrown up from the ground. a = -g is constant, so v falls monotonically (v0 -> (0, v0) -> 0 ->
    # (minf, 0), where it stays) and y follows the sign of v: rising, steady at the top, falling, and
    # back at zero still moving down. Every step is forced, and y has no value below the ground, so the
    # single behaviour ends with no successor (textbook QSIM: one behaviour, rise - top - fall).
    Sim("ball", "throw", 20, ["y", "v"], [
        ("no successor", ["zero/inc v0/dec", "zero..inf/inc zero..v0/dec", "zero..inf/std zero/dec",
                          "zero..inf/dec minf..zero/dec", "zero/dec minf..zero/dec"]),
    ],
        # kuipers: the same behaviour (4 transitions = 2 time steps, up and down) plus two repeat-cycles
        # of the interval states, while rising (length 3) and while falling (length 5). The top is a
        # time-point with v at zero/dec, which must move on, so it cannot repeat.
        kuipers={("no successor", 4): 1, ("cycle", 3): 1, ("cycle", 5): 1}),
    # Two tanks from empty. A rises and can only settle at `eq` (net_a = 0 forces flow_ab = if by the sum's
    # corresponding values, hence amount_a = eq by the M+). B's net flow starts at zero and rising; until A
    # is steady the qualitative model cannot tell whether it grows or shrinks (flow_ab and outflow both
    # rise), so it chatters inc -> std -> dec -> std -> inc. It cannot reach zero while A still fills
    # (a rising flow_ab needs a falling net_b or a rising outflow), and A cannot become steady while net_b
    # is rising (a steady flow_ab and a rising outflow make net_b fall, and bratko does not jump from inc
    # to dec). B cannot settle before A: at its own `eq`, outflow = if > flow_ab would make net_b < 0.
    # Bratko behaviours, all ending with both tanks steady at eq except the two chatter cycles:
    #   1. the peak of net_b (std), then A settles as net_b starts to fall, then B settles;
    #   2. the peak, net_b falling, then A settles, then B settles;
    #   3. the peak, net_b falling, then A and B settle in the same transition;
    #   4. chatter: the peak, then net_b rising again (state 1 repeats: cycle);
    #   5. chatter: the peak, net_b falling, then the peak again (state 2 repeats: cycle).
    Sim("two_tanks", "fill", 20, ["amount_a", "amount_b", "net_b"], [
        ("cycle", ["zero/inc zero/std zero/inc", "zero..eq/inc zero..eq/inc zero..inf/inc",
                   "zero..eq/inc zero..eq/inc zero..inf/std", "zero..eq/inc zero..eq/inc zero..inf/dec",
                   "zero..eq/inc zero..eq/inc zero..inf/std"]),
        ("cycle", ["zero/inc zero/std zero/inc", "zero..eq/inc zero..eq/inc zero..inf/inc",
                   "zero..eq/inc zero..eq/inc zero..inf/std", "zero..eq/inc zero..eq/inc zero..inf/inc"]),
        ("quiescent", ["zero/inc zero/std zero/inc", "zero..eq/inc zero..eq/inc zero..inf/inc",
                       "zero..eq/inc zero..eq/inc zero..inf/std", "eq/std zero..eq/inc zero..inf/dec",
                       "eq/std eq/std zero/std"]),
        ("quiescent", ["zero/inc zero/std zero/inc", "zero..eq/inc zero..eq/inc zero..inf/inc",
                       "zero..eq/inc zero..eq/inc zero..inf/std", "zero..eq/inc zero..eq/inc zero..inf/dec",
                       "eq/std eq/std zero/std"]),
        ("quiescent", ["zero/inc zero/std zero/inc", "zero..eq/inc zero..eq/inc zero..inf/inc",
                       "zero..eq/inc zero..eq/inc zero..inf/std", "zero..eq/inc zero..eq/inc zero..inf/dec",
                       "eq/std zero..eq/inc zero..inf/dec", "eq/std eq/std zero/std"]),
    ],
        # kuipers: A settles only on entering a time-point, so "A settles right after the peak" merges
        # into "net_b falling, then A settles": two quiescent ends, both tanks together (length 4) or A
        # first, then B two transitions later (length 6). Six cycles: two chatter cycles (peak -> rising
        # again, length 3; falling -> peak again, length 4) and four repeats of a state into the next
        # time-point/interval (net_b rising: 3, at its peak: 4, falling: 5, B filling after A settled: 6).
        kuipers={("quiescent", 4): 1, ("quiescent", 6): 1, ("cycle", 3): 2, ("cycle", 4): 2,
                 ("cycle", 5): 1, ("cycle", 6): 1}),
    # Heater, controls free: the planner's view (the control moves by continuity like any quantity). The
    # space grows quickly (more than 100 000 behaviours at depth 20), so two transitions are pinned.
    # From rest the only move is the heater ramping up: power (zero, hold)/inc, the net heat flow leaving
    # zero upwards (inc) and the room warming. Next the net flow is inc or std (it is inside (0, inf), and
    # power - loss cannot jump to dec) and, since the loss rises, the power must keep rising: inside
    # (zero, hold) or reaching hold. Four combinations, minus the one that repeats S1 (no stutter): 3 cuts.
    # The room cannot reach comfort yet: there loss = at_comfort, and net > 0 would need power > hold.
    Sim("heater", "warm_up", 2, ["power", "temp", "net"], [
        ("cut", ["zero/std outside/std zero/std", "zero..hold/inc outside..comfort/inc zero..inf/inc",
                 "hold/inc outside..comfort/inc zero..inf/inc"]),
        ("cut", ["zero/std outside/std zero/std", "zero..hold/inc outside..comfort/inc zero..inf/inc",
                 "hold/inc outside..comfort/inc zero..inf/std"]),
        ("cut", ["zero/std outside/std zero/std", "zero..hold/inc outside..comfort/inc zero..inf/inc",
                 "zero..hold/inc outside..comfort/inc zero..inf/std"]),
    ],
        # kuipers: no stutter rule, so S1 may repeat at the next time-point (4 cuts), and the rest state
        # may repeat into the first interval, which ends the walk as quiescent after one transition.
        kuipers={("cut", 2): 4, ("quiescent", 1): 1}),
    # Heater held off: the rest state has no other consistent successor (with power 0 the net flow is
    # zero, so the room stays at the outside temperature): one behaviour of length 0, "no successor".
    Sim("heater", "warm_up", 20, ["power", "temp", "net"], [
        ("no successor", ["zero/std outside/std zero/std"]),
    ], hold_controls=True,
        # kuipers: the rest state repeats into the first interval (no stutter rule): quiescent after 1.
        kuipers={("quiescent", 1): 1}),
    # Heater held at the holding power in a cold room: net = hold > 0 and falling as the loss rises; the
    # room can only come to rest where net = 0, i.e. loss = at_comfort, i.e. exactly at comfort (below it
    # net > 0, and passing it would need net < 0 with power = hold). The single textbook behaviour.
    Sim("heater", "switched_on", 20, ["power", "temp", "net"], [
        ("quiescent", ["hold/std outside/inc zero..inf/dec", "hold/std outside..comfort/inc zero..inf/dec",
                       "hold/std comfort/std zero/std"]),
    ], hold_controls=True,
        # kuipers: the same behaviour plus the warming interval repeated (cycle, length 3).
        kuipers={("quiescent", 2): 1, ("cycle", 3): 1}),
]


def _sim_id(case: Sim) -> str:
    return f"{case.model}-{case.scenario}-d{case.depth}" + ("-held" if case.hold_controls else "")


@pytest.mark.parametrize("case", SIMULATIONS, ids=_sim_id)
@pytest.mark.parametrize("quantitative", [False, True], ids=["qual", "quant"])
def test_bratko_behaviours(case: Sim, quantitative: bool):
    """The numeric layer prunes nothing in these models (no landmark value contradicts a branch)."""
    problem = load(case.model, case.scenario, quantitative=quantitative)
    assert problem.semantics == "bratko"
    sim = timed(cpqplan.simulate, problem, case.depth, hold_controls=case.hold_controls)
    assert not sim.truncated
    assert trajectories(sim, case.names) == sorted(case.behaviours)
    assert len(sim.behaviours) == len(case.behaviours)


@pytest.mark.parametrize("case", SIMULATIONS, ids=_sim_id)
def test_kuipers_behaviours(case: Sim):
    problem = load(case.model, case.scenario, semantics="kuipers")
    sim = timed(cpqplan.simulate, problem, case.depth, hold_controls=case.hold_controls)
    assert Counter((b.end, b.plan.length) for b in sim.behaviours) == Counter(case.kuipers)


# --- (b), (c) shortest plans ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Shortest:
    model: str
    scenario: str
    bratko: int  # transitions
    kuipers: int  # transitions; time_steps is half of it
    last: dict[str, str]  # labels in the plan's last state (bratko)


PLANS = [
    # empty -> filling -> full/std: the level must pass through the open interval before reaching top.
    Shortest("bathtub", "fill", 2, 2, {"level": "top/std", "netflow": "zero/std"}),
    Shortest("bathtub", "fill_to_top", 2, 2, {"level": "top/std", "netflow": "zero/std"}),
    # rising, top (v = 0), falling, ground: each a forced step; under kuipers up is one time step, down one.
    Shortest("ball", "throw", 4, 4, {"y": "zero/dec", "v": "minf..zero/dec"}),
    Shortest("ball", "throw_numeric", 4, 4, {"y": "zero/dec", "v": "minf..zero/dec"}),
    Shortest("ball", "to_top", 2, 2, {"y": "zero..inf/std", "v": "zero/dec"}),
    # B settles when net_b reaches zero; net_b leaves zero rising and must turn (inc -> std -> dec) first.
    Shortest("two_tanks", "fill", 4, 4, {"amount_a": "eq/std", "amount_b": "eq/std"}),
    Shortest("two_tanks", "fill_numeric", 4, 4, {"amount_a": "eq/std", "amount_b": "eq/std"}),
    # A settles when net_b falls (see above): rising, peak, then A at eq. Under kuipers A can only reach a
    # landmark on entering a time-point and net_b only starts to fall in an interval: two time steps.
    Shortest("two_tanks", "fill_a", 3, 4, {"amount_a": "eq/std", "amount_b": "zero..eq/inc"}),
    # The net heat flow leaves zero rising when the heater ramps up and must turn (inc -> std -> dec)
    # before it is zero again; then the room is at comfort and the power at hold.
    Shortest("heater", "warm_up", 4, 4, {"power": "hold/std", "temp": "comfort/std", "net": "zero/std"}),
    Shortest("heater", "warm_up_numeric", 4, 4, {"power": "hold/std", "temp": "comfort/std", "net": "zero/std"}),
    Shortest("heater", "switched_on", 2, 2, {"power": "hold/std", "temp": "comfort/std", "net": "zero/std"}),
]


def _plan_id(case: Shortest) -> str:
    return f"{case.model}-{case.scenario}"


@pytest.mark.parametrize("case", PLANS, ids=_plan_id)
@pytest.mark.parametrize("quantitative", [False, True], ids=["qual", "quant"])
def test_shortest_plan_bratko(case: Shortest, quantitative: bool):
    problem = load(case.model, case.scenario, quantitative=quantitative)
    lengths = {}
    for search, heuristic in [("astar", "max"), ("bfs", "max"), ("astar", "zero")]:
        result = timed(cpqplan.plan, problem, search=search, heuristic=heuristic)
        assert result.status is Status.SOLVED_OPTIMALLY, result.reason
        verdict = cpqplan.validate_plan(problem, result.plan)
        assert verdict.valid, str(verdict)
        assert result.plan.time_steps is None
        lengths[(search, heuristic)] = result.plan.length
    assert set(lengths.values()) == {case.bratko}, lengths
    best = cpqplan.plan(problem).plan
    index = problem.model.index
    assert {n: best.label(best.length, index[n]) for n in case.last} == case.last


@pytest.mark.parametrize("case", PLANS, ids=_plan_id)
@pytest.mark.parametrize("quantitative", [False, True], ids=["qual", "quant"])
def test_shortest_plan_kuipers(case: Shortest, quantitative: bool):
    problem = load(case.model, case.scenario, semantics="kuipers", quantitative=quantitative)
    for search, heuristic in [("astar", "max"), ("bfs", "max"), ("astar", "zero")]:
        result = timed(cpqplan.plan, problem, search=search, heuristic=heuristic)
        assert result.status is Status.SOLVED_OPTIMALLY, result.reason
        assert cpqplan.validate_plan(problem, result.plan).valid
        assert (result.plan.length, result.plan.time_steps) == (case.kuipers, case.kuipers // 2)


def test_heater_plan_moves_the_control():
    """Heater off to the room held at comfort: ramp the power up, and stop it exactly at hold (3 actions)."""
    problem = load("heater", "warm_up")
    plan = cpqplan.plan(problem).plan
    actions = [(a.start, a.end, a.controls["power"]) for a in plan.actions()]
    assert actions == [(0, 0, "zero/std"), (1, 3, "zero..hold/inc"), (4, 4, "hold/std")]
    held = cpqplan.plan(load("heater", "switched_on")).plan
    assert [a.controls for a in held.actions()] == [{"power": "hold/std"}]


def test_heater_needs_the_control_to_reach_comfort():
    """With the heater held off the goal is unreachable: the room never leaves the outside temperature."""
    problem = load("heater", "warm_up")
    sim = cpqplan.simulate(problem, 20, hold_controls=True)
    assert [len(b.plan.states) for b in sim.behaviours] == [1]
    assert not any(problem.goal_holds(s) for b in sim.behaviours for s in b.plan.states)


# --- the models themselves -------------------------------------------------------------------------------
def test_every_shipped_model_and_scenario_is_pinned():
    # the Negotiator models are pinned in test_negotiator.py, test_statics_model.py and test_face_model.py, the
    # cart-pole in test_cartpole_model.py
    assert set(cpqplan.shipped_models()) == set(SHIPPED) | {"negotiator_step", "negotiator_statics", "negotiator_face",
                                                            "cartpole"}
    for name in SHIPPED:
        spec = load_spec(MODELS / f"{name}.yaml")
        assert spec.doc and spec.default_scenario in spec.scenarios
        assert {c.scenario for c in PLANS if c.model == name} == set(spec.scenarios), name
        assert any(c.model == name and c.scenario == spec.default_scenario for c in SIMULATIONS), name
        model = load(name).model
        assert model.parameters and all(not p.dimensionless for p in model.parameters.values()), name


@pytest.mark.parametrize(("model", "quantity", "values"), [
    ("ball", "a", (None, -9.81, 0.0, None)),  # minf and inf carry no value
    ("ball", "v", (None, 0.0, 10.0, None)),
    ("two_tanks", "amount_a", (0.0, 20.0, None)),  # 0.5 l/s * 40 s
    ("two_tanks", "amount_b", (0.0, 30.0, None)),  # 0.5 l/s * 60 s
    ("heater", "power", (0.0, 1500.0, 2500.0)),  # 100 W/K * (20 degC - 5 degC)
    ("heater", "temp", (5.0, 20.0, None)),
    ("heater", "gap", (0.0, 15.0, None)),
])
def test_landmark_values(model: str, quantity: str, values: tuple):
    got = load(model).model.quantity(quantity).values
    assert len(got) == len(values)
    for g, v in zip(got, values, strict=True):
        assert (g is None and v is None) or (g is not None and v is not None and g == pytest.approx(v)), got

"""Tests for docs/semantics.md, section by section.

Constraint checks are run through both the engine's code (``semantics.qualitative``) and the
independent validator's (``validate._constraint_ok``), which must agree. Known defects of the code
(docs/semantics.md, section 16) are ``xfail(strict=True)``: they assert the documented semantics.
"""

from __future__ import annotations

import itertools
import math
from collections import deque

import pytest

import cpqplan
from cpqplan import rules
from cpqplan import validate as V
from cpqplan.engines.explicit.heuristics import ADMISSIBLE, make_heuristic, qmd
from cpqplan.engines.explicit.planner import Node, PlanningTask
from cpqplan.engines.explicit.states import StateSpace
from cpqplan.errors import ModelError, ProblemError
from cpqplan.model import conditions as K
from cpqplan.model import constraints as C
from cpqplan.model.problem import ValueSet, parse_value
from cpqplan.model.quantity import Quantity as CQuantity
from cpqplan.model.spec import Options, PathConstraints, Scenario
from cpqplan.semantics import transitions as T
from cpqplan.semantics.intervals import Propagator
from cpqplan.semantics.qualitative import holds, rel, sign_add
from cpqplan.semantics.witness import linear_form, order, pair_key, product_form
from cpqplan.status import Status

INC, STD, DEC = 1, 0, -1
ALL = frozenset({DEC, STD, INC})


# --- helpers -----------------------------------------------------------------------------------
def Q(name, landmarks, **kw):
    return cpqplan.Quantity(name=name, landmarks=landmarks, **kw)


def model(*quantities, rules_=(), forbidden=(), parameters=None):
    spec = cpqplan.Model(name="t", parameters=parameters or {}, quantities=list(quantities),
                         rules=list(rules_),
                         forbidden=[cpqplan.Forbidden(name=n, when=w) for n, w in forbidden])
    return cpqplan.compile_model(spec)


def problem(m, initial, goal, *, semantics="bratko", quantitative=False, always=(), never=(), sometime=(),
            horizon=None):
    scenario = Scenario(initial=initial, goal=goal,
                        path=PathConstraints(always=list(always), never=list(never), sometime=list(sometime)),
                        options=Options(semantics=semantics, quantitative=quantitative, horizon=horizon))
    return cpqplan.build_problem(m, scenario)


def only_constraint(con, *quantities):
    return model(*quantities, rules_=[rules.rule("r", con)]).rules[0].constraints[0]


def check(con, *values):
    """The constraint's verdict on one state (engine and validator must agree)."""
    state = tuple(values)
    engine = holds(con, lambda step, q: state[q])
    independent = V._constraint_ok(con, state, None)
    assert engine == independent, f"engine says {engine}, validator says {independent} on {state}"
    return engine


def line(*names):
    """A quantity space of named landmarks without values."""
    return list(names)


# signed quantity space: q=1 negative, q=2 zero, q=3 positive
SIGNED = ["minf", {"zero": 0}, "inf"]
SIGN_Q = {-1: 1, 0: 2, 1: 3}
SIGN_ADD = {(-1, -1): {-1}, (-1, 0): {-1}, (-1, 1): {-1, 0, 1},
            (0, -1): {-1}, (0, 0): {0}, (0, 1): {1},
            (1, -1): {-1, 0, 1}, (1, 0): {1}, (1, 1): {1}}
SIGNS = (-1, 0, 1)


def three_line():
    return model(Q("x", line("l0", "l1", "l2")))


def bathtub(scenario="fill", **kw):
    return cpqplan.load_problem(cpqplan.shipped_model("bathtub"), scenario, **kw)


# === 1. quantity spaces =========================================================================
def test_magnitude_indices_and_labels():
    q = model(Q("theta", ["mpi", "mhalf", "zero", "half", "pi"])).quantity("theta")
    assert q.top == 8
    assert [q.label(i) for i in range(9)] == [
        "mpi", "mpi..mhalf", "mhalf", "mhalf..zero", "zero", "zero..half", "half", "half..pi", "pi"]
    assert [rel(i, 2) for i in range(9)] == [-1, -1, -1, -1, 0, 1, 1, 1, 1]


@pytest.mark.parametrize("landmarks, unreachable", [
    (["minf", {"zero": 0}, "inf"], {0, 4}),
    ([{"lo": -math.inf}, {"zero": 0}, {"hi": math.inf}], {0, 4}),
    ([{"zero": 0}, "+inf"], {2}),
    ([{"zero": 0}, {"top": 5}], set()),
])
def test_infinite_landmarks_are_never_reached(landmarks, unreachable):
    q = model(Q("x", landmarks)).quantity("x")
    assert {m for m in range(q.top + 1) if not q.reachable(m)} == unreachable
    assert set(q.magnitudes) == set(range(q.top + 1)) - unreachable


def test_infinite_magnitudes_excluded_from_states_and_goals():
    m = model(Q("x", [{"zero": 0}, "inf"]))
    p = problem(m, {}, {"x": "zero"})
    assert {s[0][0] for s in StateSpace(p).initial_states()} == {0, 1}
    with pytest.raises(ValueError, match="no reachable magnitude"):
        parse_value("inf", m.quantity("x"))


@pytest.mark.parametrize("landmarks, zero", [
    ([{"a": -2}, {"b": 0}, {"c": 2}], 1),      # valued 0
    (["minf", "zero", "inf"], 1),              # named zero, no value
    (["minf", "0", "inf"], 1),                 # named 0, no value
    ([{"zero": 5}, {"top": 9}], None),         # named zero but valued 5
    (["a", "b"], None),
])
def test_zero_landmark(landmarks, zero):
    assert model(Q("x", landmarks)).quantity("x").zero == zero


def test_discrete_quantities_take_landmarks_only():
    m = model(Q("s", line("a", "b", "c"), discrete=True))
    q = m.quantity("s")
    assert q.magnitudes == (0, 2, 4)
    p = problem(m, {}, {"s": "c"})
    assert sorted(StateSpace(p).initial_states()) == [((0, 0),), ((2, 0),), ((4, 0),)]


# === 3. values ==================================================================================
@pytest.mark.parametrize("text, mags, dirs", [
    ("l1", {2}, ALL),
    ("l1/std", {2}, {STD}),
    ("l0..l1/inc", {1}, {INC}),
    ("[l0, l2)", {0, 1, 2, 3}, ALL),
    ("(l0, l2]", {1, 2, 3, 4}, ALL),
    ("(l0, l1)/dec", {1}, {DEC}),
    ("*/std", {0, 1, 2, 3, 4}, {STD}),
    ("/std", {0, 1, 2, 3, 4}, {STD}),
    ("l2/{inc, std}", {4}, {INC, STD}),
])
def test_value_syntax(text, mags, dirs):
    vs = parse_value(text, three_line().quantity("x"))
    assert vs.mags == frozenset(mags) and vs.dirs == frozenset(dirs)


@pytest.mark.parametrize("text, message", [
    ("l0..l2", "not adjacent"),
    ("(l1, l1)", "empty"),
    ("l9", "no landmark"),
    ("l1/up", "unknown direction"),
])
def test_value_syntax_errors(text, message):
    with pytest.raises(ValueError, match=message):
        parse_value(text, three_line().quantity("x"))


def test_discrete_values_are_std():
    q = model(Q("s", line("a", "b", "c"), discrete=True)).quantity("s")
    assert parse_value("b", q) == ValueSet(frozenset({2}), frozenset({STD}))
    assert parse_value("[a, c]", q).mags == frozenset({0, 2, 4})
    with pytest.raises(ValueError, match="discrete"):
        parse_value("b/inc", q)


def test_partial_initial_state_completions_and_goal():
    m = model(Q("x", line("l0", "l1")), Q("y", line("m0", "m1")), rules_=[rules.rule("r", rules.mplus("x", "y"))])
    p = problem(m, {"x": "l0/inc"}, {"y": "m1/std"})
    starts = StateSpace(p).initial_states()
    assert sorted(starts) == [((0, INC), (q, INC)) for q in (0, 1, 2)]
    assert p.goal_holds(((0, INC), (2, STD))) and not p.goal_holds(((0, INC), (2, INC)))
    with pytest.raises(ProblemError, match="empty"):
        problem(m, {}, {})


def test_inconsistent_initial_state_is_a_problem_error():
    m = model(Q("x", line("l0", "l1")), Q("y", line("m0", "m1")), rules_=[rules.rule("r", rules.mplus("x", "y"))])
    with pytest.raises(ProblemError, match="inconsistent"):
        cpqplan.plan(problem(m, {"x": "l0/inc", "y": "m0/dec"}, {"y": "m1"}))
    numeric = model(Q("x", [{"zero": 0}, {"a": 10}]), Q("y", [{"zero": 0}, {"b": 10}]),
                    Q("z", [{"zero": 0}, {"c": 50}, "inf"]), rules_=[rules.rule("r", rules.add("x", "y", "z"))])
    initial = {"x": "zero..a/std", "y": "zero..b/std", "z": "c..inf/std"}
    assert cpqplan.plan(problem(numeric, initial, {"z": "c"})).status.solved  # qualitatively fine
    with pytest.raises(ProblemError, match="witness"):
        cpqplan.plan(problem(numeric, initial, {"z": "c"}, quantitative=True))


# === 4. transitions =============================================================================
TOP = 4  # three landmarks l0 l1 l2
LM, IV = 2, 1  # a middle landmark and an interval

BRATKO_ROWS = {
    "B1": ((LM, STD), (LM, STD)), "B2": ((LM, STD), (LM + 1, INC)), "B3": ((LM, STD), (LM - 1, DEC)),
    "B4": ((LM, INC), (LM + 1, INC)), "B5": ((LM, DEC), (LM - 1, DEC)),
    "B6": ((IV, INC), (IV, INC)), "B7": ((IV, INC), (IV, STD)), "B8": ((IV, INC), (IV + 1, INC)),
    "B9": ((IV, INC), (IV + 1, STD)),
    "B10": ((IV, DEC), (IV, DEC)), "B11": ((IV, DEC), (IV, STD)), "B12": ((IV, DEC), (IV - 1, DEC)),
    "B13": ((IV, DEC), (IV - 1, STD)),
    "B14": ((IV, STD), (IV, STD)), "B15": ((IV, STD), (IV, INC)), "B16": ((IV, STD), (IV, DEC)),
}
P_ROWS = {
    "P1": ((LM, STD), (LM, STD)), "P2": ((LM, STD), (LM + 1, INC)), "P3": ((LM, STD), (LM - 1, DEC)),
    "P4": ((LM, INC), (LM + 1, INC)), "P5": ((IV, INC), (IV, INC)), "P6": ((LM, DEC), (LM - 1, DEC)),
    "P7": ((IV, DEC), (IV, DEC)),
    "P-std-std": ((IV, STD), (IV, STD)), "P-std-inc": ((IV, STD), (IV, INC)), "P-std-dec": ((IV, STD), (IV, DEC)),
}
I_ROWS = {
    "I1": ((LM, STD), (LM, STD)), "I2": ((IV, INC), (IV + 1, STD)), "I3": ((IV, INC), (IV + 1, INC)),
    "I4": ((IV, INC), (IV, INC)), "I5": ((IV, DEC), (IV - 1, STD)), "I6": ((IV, DEC), (IV - 1, DEC)),
    "I7": ((IV, DEC), (IV, DEC)), "I8": ((IV, INC), (IV, STD)), "I9": ((IV, DEC), (IV, STD)),
    "IV-std": ((IV, STD), (IV, STD)),
}


def _table(rows):
    out = {}
    for frm, to in rows.values():
        out.setdefault(frm, set()).add(to)
    return out


ALL_VALUES = [(q, d) for q in range(TOP + 1) for d in (DEC, STD, INC)]


@pytest.mark.parametrize("row", sorted(BRATKO_ROWS))
def test_bratko_row(row):
    frm, to = BRATKO_ROWS[row]
    assert to in T.bratko(*frm, TOP)


@pytest.mark.parametrize("row", sorted(P_ROWS))
def test_kuipers_p_row(row):
    frm, to = P_ROWS[row]
    assert to in T.kuipers_from_point(*frm, TOP)


@pytest.mark.parametrize("row", sorted(I_ROWS))
def test_kuipers_i_row(row):
    frm, to = I_ROWS[row]
    assert to in T.kuipers_from_interval(*frm, TOP)


@pytest.mark.parametrize("fn, rows", [(T.bratko, BRATKO_ROWS), (T.kuipers_from_point, P_ROWS),
                                      (T.kuipers_from_interval, I_ROWS)])
def test_tables_have_exactly_the_rows(fn, rows):
    """Away from the ends, each table is exactly its rows (nothing more); IV-table: landmark inc/dec die."""
    table = _table(rows)
    for frm in [(LM, STD), (LM, INC), (LM, DEC), (IV, INC), (IV, DEC), (IV, STD)]:
        assert set(fn(*frm, TOP)) == table.get(frm, set()), frm
    if fn is T.kuipers_from_interval:
        assert fn(LM, INC, TOP) == () and fn(LM, DEC, TOP) == ()


@pytest.mark.parametrize("fn", [T.bratko, T.kuipers_from_point])
def test_no_move_beyond_the_first_or_last_landmark(fn):
    assert set(fn(TOP, STD, TOP)) == {(TOP, STD), (TOP - 1, DEC)}
    assert fn(TOP, INC, TOP) == ()
    assert set(fn(0, STD, TOP)) == {(0, STD), (1, INC)}
    assert fn(0, DEC, TOP) == ()


def test_bratko_interval_below_infinite_landmark():
    p = problem(model(Q("x", [{"zero": 0}, "inf"])), {"x": "zero..inf/inc"}, {"x": "zero"})
    # B6 is stutter, B8/B9 land on inf: only B7 is left
    assert StateSpace(p).successors(((1, INC),), 0) == [((1, STD),)]


@pytest.mark.parametrize("semantics", ["bratko", "kuipers"])
@pytest.mark.parametrize("is_discrete", [False, True])
def test_engine_tables_equal_validator_rules(semantics, is_discrete):
    q = CQuantity("x", ("a", "b", "c"), (None, None, None), discrete=is_discrete)
    for depth in (0, 1):
        for a in ALL_VALUES:
            if is_discrete and (a[1] != STD or a[0] % 2):
                continue
            engine = set(T.successors(a, TOP, semantics, depth, is_discrete))
            independent = {b for b in ALL_VALUES if V._step_ok(a, b, q, semantics, depth % 2 == 0)}
            assert engine == independent, (depth, a)


@pytest.mark.parametrize("semantics", ["bratko", "kuipers"])
@pytest.mark.parametrize("depth", [0, 1])
def test_discrete_table(semantics, depth):
    assert set(T.successors((2, STD), TOP, semantics, depth, True)) == {(0, STD), (2, STD), (4, STD)}
    assert set(T.successors((4, STD), TOP, semantics, depth, True)) == {(4, STD), (2, STD)}
    assert set(T.successors((0, STD), TOP, semantics, depth, True)) == {(0, STD), (2, STD)}


@pytest.mark.parametrize("semantics, length", [("bratko", 1), ("kuipers", 2)])
def test_discrete_quantity_steps_on_every_transition(semantics, length):
    m = model(Q("s", line("a", "b", "c"), discrete=True), Q("x", line("l0", "l1")))
    p = problem(m, {"s": "a", "x": "l0/std"}, {"s": "b"}, semantics=semantics)
    space = StateSpace(p)
    start = ((0, STD), (0, STD))
    for depth in (0, 1):  # from a time-point and from an interval alike
        assert {s[0] for s in space.successors(start, depth)} == {(0, STD), (2, STD)}
    result = cpqplan.plan(p)
    assert result.plan.length == length
    assert cpqplan.plan(problem(m, {"s": "a", "x": "l0/std"}, {"s": "c"}, semantics=semantics)).plan.length == 2


def test_no_stutter_under_bratko_only():
    m = three_line()
    start = ((0, STD),)
    bratko = StateSpace(problem(m, {"x": "l0/std"}, {"x": "l2"}))
    kuipers = StateSpace(problem(m, {"x": "l0/std"}, {"x": "l2"}, semantics="kuipers"))
    assert bratko.successors(start, 0) == [((1, INC),)]
    assert set(kuipers.successors(start, 0)) == {((0, STD),), ((1, INC),)}
    verdict = V.validate_states(problem(m, {"x": "l0/std"}, {"x": "l0..l1"}), [start, start, ((1, INC),)])
    assert not verdict.valid and verdict.kind == "transition"


def test_kuipers_alternation_and_lengths():
    m = three_line()
    bratko = cpqplan.plan(problem(m, {"x": "l0/std"}, {"x": "l0..l1/inc"}))
    kuipers = cpqplan.plan(problem(m, {"x": "l0/std"}, {"x": "l0..l1/inc"}, semantics="kuipers"))
    assert bratko.plan.length == 1 and bratko.plan.time_steps is None
    # the goal already holds at state 1, but that is an interval: the plan ends at the time-point 2
    assert kuipers.plan.states == [((0, STD),), ((1, INC),), ((1, INC),)]
    assert kuipers.plan.length == 2 and kuipers.plan.time_steps == 1
    long = cpqplan.plan(problem(m, {"x": "l0/inc"}, {"x": "l2"}, semantics="kuipers"))
    assert long.plan.length == 4 and long.plan.time_steps == 2
    task = PlanningTask(problem(m, {"x": "l0/std"}, {"x": "l2"}, semantics="kuipers"))
    node = task.initial_nodes()[0]
    assert node.parity == 0
    child = task.successors(node)[0]
    assert child.parity == 1 and task.successors(child)[0].parity == 0


def test_horizon_counts_transitions_under_kuipers():
    assert cpqplan.plan(bathtub(semantics="kuipers", horizon=1)).status is Status.UNSOLVABLE_INCOMPLETELY
    result = cpqplan.plan(bathtub(semantics="kuipers", horizon=2))
    assert result.status is Status.SOLVED_OPTIMALLY and result.plan.length == 2 and result.plan.time_steps == 1


# === 5. constraints =============================================================================
def test_sign_addition_table():
    for (a, b), expected in SIGN_ADD.items():
        assert sign_add(a, b) == frozenset(expected), (a, b)


@pytest.mark.parametrize("kind, sign", [("M+", 1), ("M-", -1)])
def test_monotone_directions(kind, sign):
    maker = rules.mplus if kind == "M+" else rules.mminus
    con = only_constraint(maker("x", "y"), Q("x", SIGNED), Q("y", SIGNED))
    for dx, dy in itertools.product(SIGNS, SIGNS):
        assert check(con, (3, dx), (1, dy)) == (dy == sign * dx)


@pytest.mark.parametrize("kind, sign", [("M+", 1), ("M-", -1)])
def test_monotone_correspondences(kind, sign):
    maker = rules.mplus if kind == "M+" else rules.mminus
    with_corr = only_constraint(maker("x", "y", corr=[("zero", "zero")]), Q("x", SIGNED), Q("y", SIGNED))
    without = only_constraint(maker("x", "y"), Q("x", SIGNED), Q("y", SIGNED))
    assert without.corr == ()  # no automatic correspondence for M+/M-
    for sx, sy in itertools.product(SIGNS, SIGNS):
        assert check(with_corr, (SIGN_Q[sx], STD), (SIGN_Q[sy], STD)) == (sy == sign * sx)
        assert check(without, (SIGN_Q[sx], STD), (SIGN_Q[sy], STD))


def test_monotone_non_zero_correspondence():
    con = only_constraint(rules.mplus("x", "y", corr=[("a", "b")]),
                          Q("x", line("lo", "a", "hi")), Q("y", line("lo", "b", "hi")))
    assert check(con, (2, STD), (2, STD))
    assert check(con, (3, INC), (3, INC))
    assert not check(con, (3, STD), (1, STD))
    assert not check(con, (2, STD), (3, STD))


def test_sum_directions():
    con = only_constraint(rules.add("x", "y", "z"), Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED))
    for dx, dy, dz in itertools.product(SIGNS, SIGNS, SIGNS):
        assert check(con, (3, dx), (3, dy), (3, dz)) == (dz in SIGN_ADD[(dx, dy)]), (dx, dy, dz)


def test_sum_automatic_zero_correspondence():
    con = only_constraint(rules.add("x", "y", "z"), Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED))
    assert con.corr == ((1, 1, 1),)
    for sx, sy, sz in itertools.product(SIGNS, SIGNS, SIGNS):
        ok = check(con, (SIGN_Q[sx], STD), (SIGN_Q[sy], STD), (SIGN_Q[sz], STD))
        assert ok == (sz in SIGN_ADD[(sx, sy)]), (sx, sy, sz)


def test_sum_correspondences_added_only_with_three_zeros_and_deduplicated():
    no_zero = only_constraint(rules.add("x", "y", "z"), Q("x", SIGNED), Q("y", SIGNED), Q("z", line("a", "b")))
    assert no_zero.corr == ()
    assert check(no_zero, (3, STD), (3, STD), (0, STD))  # nothing links the magnitudes
    both = only_constraint(rules.add("x", "y", "z", corr=[("zero", "zero", "zero")]),
                           Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED))
    assert both.corr == ((1, 1, 1),)
    extra = only_constraint(rules.add("x", "y", "z", corr=[("inf", "inf", "inf")]),
                            Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED))
    assert extra.corr == ((1, 1, 1), (2, 2, 2))


def test_sum_explicit_correspondence():
    xs = [{"zero": 0}, {"a": 2}, "inf"]
    ys = [{"zero": 0}, {"b": 3}, "inf"]
    zs = [{"zero": 0}, {"c": 5}, "inf"]
    con = only_constraint(rules.add("x", "y", "z", corr=[("a", "b", "c")]), Q("x", xs), Q("y", ys), Q("z", zs))
    assert check(con, (2, STD), (2, STD), (2, STD))          # a + b = c
    assert not check(con, (2, STD), (2, STD), (3, STD))
    assert check(con, (3, STD), (3, STD), (3, STD))          # above both: above c
    assert not check(con, (3, STD), (3, STD), (1, STD))
    assert check(con, (3, STD), (1, STD), (1, STD))          # + and -: anything
    assert check(con, (3, STD), (1, STD), (3, STD))


def test_minus():
    con = only_constraint(rules.minus("x", "y"), Q("x", SIGNED), Q("y", SIGNED))
    assert con.corr == ((1, 1),)  # automatic (zero, zero)
    for dx, dy in itertools.product(SIGNS, SIGNS):
        assert check(con, (3, dx), (1, dy)) == (dy == -dx)
    for sx, sy in itertools.product(SIGNS, SIGNS):
        assert check(con, (SIGN_Q[sx], STD), (SIGN_Q[sy], STD)) == (sy == -sx)
    lone = only_constraint(rules.minus("x", "y"), Q("x", SIGNED), Q("y", line("a", "b")))
    assert lone.corr == ()


def test_mult_signs_and_directions():
    con = only_constraint(rules.mult("x", "y", "z"), Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED))
    assert con.zeros == (1, 1, 1) and con.corr == ()
    for sx, sy, sz in itertools.product(SIGNS, SIGNS, SIGNS):
        for dx, dy, dz in itertools.product(SIGNS, SIGNS, SIGNS):
            expected = sz == sx * sy and dz in SIGN_ADD[(dx * sy, sx * dy)]
            assert check(con, (SIGN_Q[sx], dx), (SIGN_Q[sy], dy), (SIGN_Q[sz], dz)) == expected


def test_mult_correspondence_on_the_non_negative_quadrant():
    pos = [{"zero": 0}, {"one": 1}, "inf"]
    con = only_constraint(rules.mult("x", "y", "z", corr=[("one", "one", "one")]),
                          Q("x", pos, resolution=0.1), Q("y", pos, resolution=0.1), Q("z", pos, resolution=0.1))
    assert check(con, (2, STD), (2, STD), (2, STD))
    assert not check(con, (2, STD), (2, STD), (3, STD))     # 1*1 = 1
    assert check(con, (3, STD), (3, STD), (3, STD))
    assert not check(con, (3, STD), (3, STD), (1, STD))     # both above 1: above 1
    assert check(con, (3, STD), (1, STD), (1, STD))         # one above, one below: anything
    assert check(con, (3, STD), (1, STD), (3, STD))
    assert not check(con, (2, STD), (1, STD), (3, STD))     # 1 * (0,1) < 1


def test_mult_correspondence_rule_skipped_off_the_quadrant():
    neg = ["minf", {"mone": -1}, {"zero": 0}, "inf"]
    zs = ["minf", {"zero": 0}, {"one": 1}, "inf"]
    con = only_constraint(rules.mult("x", "y", "z", corr=[("mone", "mone", "one")]),
                          Q("x", neg, resolution=0.1), Q("y", neg, resolution=0.1), Q("z", zs, resolution=0.1))
    assert check(con, (1, STD), (1, STD), (5, STD))      # (-2)(-2) = 4 > 1, though both are below -1
    assert check(con, (2, STD), (2, STD), (4, STD))      # (-1)(-1) = 1
    assert not check(con, (2, STD), (2, STD), (5, STD))


def test_mult_zero_correspondence_allows_zero_times_positive():
    pos = [{"zero": 0}, "inf"]
    con = only_constraint(rules.mult("x", "y", "z", corr=[("zero", "zero", "zero")]),
                          Q("x", pos), Q("y", pos), Q("z", pos))
    assert check(con, (0, STD), (1, STD), (0, STD))  # 0 * y = 0


def test_deriv():
    con = only_constraint(rules.deriv("x", "v"), Q("x", line("a", "b")), Q("v", SIGNED))
    assert con.zero == 1
    for dx, sv in itertools.product(SIGNS, SIGNS):
        for qx in (0, 1, 2):
            assert check(con, (qx, dx), (SIGN_Q[sv], STD)) == (sv == dx)


def test_constant():
    free = only_constraint(rules.constant("x"), Q("x", line("a", "b", "c")))
    at_b = only_constraint(rules.constant("x", "b"), Q("x", line("a", "b", "c")))
    for q, d in ALL_VALUES:
        assert check(free, (q, d)) == (d == STD)
        assert check(at_b, (q, d)) == (d == STD and q == 2)


def test_require():
    con = only_constraint(rules.require("x in (a, c] and dir(x) != dec"), Q("x", line("a", "b", "c")))
    for q, d in ALL_VALUES:
        assert check(con, (q, d)) == (q >= 1 and d != DEC)


# --- function with turning points ---------------------------------------------------------------
def hump():
    """y = f(a): rises from lo at a0 to hi at a1 (a turning point), falls to lo at a2; a3 beyond."""
    return model(Q("a", line("a0", "a1", "a2", "a3")), Q("y", line("lo", "hi")),
                 rules_=[rules.rule("f", rules.function("a", "y", [("a0", "lo"), ("a1", "hi"), ("a2", "lo")]))])


@pytest.mark.parametrize("a, y, ok", [
    ((2, INC), (2, STD), True),    # turning point: y at its extreme and std while a moves
    ((2, INC), (2, INC), False),
    ((2, DEC), (2, STD), True),
    ((2, INC), (1, STD), False),   # y must be at hi
    ((1, INC), (1, INC), True),    # rising segment
    ((1, INC), (1, DEC), False),
    ((1, DEC), (1, DEC), True),
    ((1, INC), (2, INC), False),   # strictly between lo and hi inside the segment
    ((1, STD), (1, STD), True),
    ((3, INC), (1, DEC), True),    # falling segment
    ((3, INC), (1, INC), False),
    ((0, INC), (0, INC), True),    # at a non-turning point y moves as the segment a enters
    ((0, INC), (0, STD), False),
    ((0, STD), (0, STD), True),    # x steady at a point: y steady
    ((0, STD), (0, INC), False),
    ((0, DEC), (0, DEC), True),    # leaving the span at the left end: first segment's shape
    ((0, DEC), (0, INC), False),
    ((4, INC), (0, DEC), True),    # right end moving on: last segment's shape (clamped)
    ((4, INC), (0, INC), False),
    ((5, INC), (2, INC), True),    # outside the points' span: no condition
    ((6, DEC), (1, STD), True),
])
def test_function_check(a, y, ok):
    con = hump().rules[0].constraints[0]
    assert con.turning(1) and not con.turning(0) and not con.turning(2)
    assert check(con, a, y) == ok


def test_function_flat_and_monotone_points():
    m = model(Q("a", line("a0", "a1", "a2")), Q("y", line("y0", "y1", "y2")),
              rules_=[rules.rule("flat", rules.function("a", "y", [("a0", "y0"), ("a1", "y0")])),
                      rules.rule("rise", rules.function("a", "y", [("a0", "y0"), ("a1", "y1"), ("a2", "y2")])),
                      rules.rule("wide", rules.function("a", "y", [("a0", "y0"), ("a1", "y2")]))])
    flat, rise, wide = (r.constraints[0] for r in m.rules)
    assert check(flat, (1, INC), (0, STD)) and not check(flat, (1, INC), (0, INC))
    assert not check(flat, (1, INC), (1, STD))
    assert not rise.turning(1)
    assert check(rise, (2, INC), (2, INC)) and not check(rise, (2, INC), (2, STD))
    assert check(rise, (2, DEC), (2, DEC))
    assert check(wide, (1, INC), (2, INC))  # y may pass y1 while a is inside the segment


@pytest.mark.parametrize("semantics", ["bratko", "kuipers"])
def test_turning_point_passed_without_stopping(semantics):
    m = hump()
    p = problem(m, {"a": "a0/inc"}, {"a": "a2"}, semantics=semantics)
    at_turn = ((2, INC), (2, STD))  # a at a1 moving on, y at its maximum and std
    depth = 0  # under kuipers this is state 2, a time-point
    assert StateSpace(p).successors(at_turn, depth) == [((3, INC), (1, DEC))]
    moving = [((0, INC), (0, INC)), ((1, INC), (1, INC)), at_turn, ((3, INC), (1, DEC)), ((4, INC), (0, DEC))]
    assert V.validate_states(p, moving).valid
    result = cpqplan.plan(p)
    assert result.status is Status.SOLVED_OPTIMALLY and result.plan.length == 4
    assert cpqplan.validate_plan(p, result.plan).valid
    assert not V.validate_states(p, [*moving[:2], ((2, INC), (2, INC)), *moving[3:]]).valid


# --- load checks ---------------------------------------------------------------------------------
@pytest.mark.parametrize("quantities, con, message", [
    ([Q("x", SIGNED), Q("y", SIGNED), Q("z", line("a", "b"))], rules.mult("x", "y", "z"), "zero landmark"),
    ([Q("x", SIGNED), Q("v", line("a", "b"))], rules.deriv("x", "v"), "zero landmark"),
    ([Q("x", SIGNED, unit="cm"), Q("y", SIGNED, unit="s"), Q("z", SIGNED, unit="cm")],
     rules.add("x", "y", "z"), "dimension"),
    ([Q("x", SIGNED, unit="cm"), Q("y", SIGNED, unit="s")], rules.minus("x", "y"), "dimension"),
    ([Q("x", SIGNED, unit="cm"), Q("y", SIGNED, unit="cm"), Q("z", SIGNED, unit="cm")],
     rules.mult("x", "y", "z"), "is not"),
    ([Q("a", line("a0", "a1")), Q("y", line("lo", "hi"))],
     rules.function("a", "y", [("a1", "lo"), ("a0", "hi")]), "strictly increasing"),
    ([Q("x", SIGNED), Q("y", SIGNED)], rules.mplus("x", "y", corr=[("zero", "nope")]), "no landmark"),
    ([Q("x", SIGNED)], rules.mplus("x", "w"), "unknown quantity"),
])
def test_constraint_checks_at_load(quantities, con, message):
    with pytest.raises(ModelError) as info:
        model(*quantities, rules_=[rules.rule("r", con)])
    assert message in "\n".join(info.value.details)


def test_mult_dimensions_accepted():
    con = only_constraint(rules.mult("x", "y", "z"), Q("x", SIGNED, unit="cm"), Q("y", SIGNED, unit="cm"),
                          Q("z", SIGNED, unit="cm**2"))
    assert isinstance(con, C.Mult)


@pytest.mark.parametrize("when, con, transition, message", [
    ("prev.x = a", rules.constant("x"), False, "only allowed in a transition rule"),
    ("true", rules.constant("prev.x"), False, "only allowed in a transition rule"),
    ("x = a", rules.constant("next.x"), True, "write prev.x or next.x"),
    ("true", rules.mplus("prev.x", "next.y"), True, "same state"),
])
def test_prev_next_checks_at_load(when, con, transition, message):
    with pytest.raises(ModelError) as info:
        model(Q("x", line("a", "b")), Q("y", line("a", "b")), rules_=[rules.rule("r", con, when=when,
                                                                                   transition=transition)])
    assert message in "\n".join(info.value.details)


# === 6. rules, forbidden regions, path constraints ================================================
def test_state_rule_enforced_exactly_where_its_precondition_holds():
    m = model(Q("x", line("l0", "l1", "l2")), Q("y", line("m0", "m1")),
              rules_=[rules.rule("hold", rules.constant("y"), when="x >= l1")])
    states = StateSpace(problem(m, {}, {"x": "l2"})).initial_states()
    assert all(s[1][1] == STD for s in states if s[0][0] >= 2)
    assert any(s[1][1] != STD for s in states if s[0][0] < 2)
    assert len(states) == 3 * 3 * 3 + 2 * 3 * 9  # x >= l1: y std only; x < l1: y free


def test_transition_rule_over_prev_and_next():
    m = model(Q("x", line("l0", "l1", "l2")), Q("s", line("m0", "m1"), discrete=True),
              rules_=[rules.rule("lock", rules.require("next.s = m0"), when="prev.x = l0 and next.x != l0",
                                 transition=True)])
    p = problem(m, {"x": "l0/std", "s": "m0"}, {"x": "l2"})
    space = StateSpace(p)
    start = ((0, STD), (0, STD))
    assert set(space.successors(start, 0)) == {((1, INC), (0, STD)), ((0, STD), (2, STD))}
    # never applied to an initial state alone
    assert ((0, STD), (2, STD)) in StateSpace(problem(m, {"x": "l0/std"}, {"x": "l2"})).initial_states()
    assert V.validate_states(p, [start, ((1, INC), (2, STD))]).kind == "constraint"


def test_transition_rule_constraint_on_prev_with_an_undecided_precondition():
    m = model(Q("x", line("a", "b", "c")), Q("y", line("a", "b")),
              rules_=[rules.rule("tr", rules.require("prev.y = a"), when="next.x != a", transition=True)])
    p = problem(m, {"x": "a/std", "y": "b/std"}, {"x": "c"})
    assert StateSpace(p).successors(((0, STD), (2, STD)), 0) == [((0, STD), (1, DEC))]


def test_transition_rule_constraint_on_prev_only():
    m = model(Q("x", line("a", "b", "c")), Q("y", line("a", "b")),
              rules_=[rules.rule("tr", rules.require("prev.y = a"), transition=True)])
    p = problem(m, {"x": "a/std", "y": "b/std"}, {"x": "c"})
    assert StateSpace(p).successors(((0, STD), (2, STD)), 0) == []


def test_constraint_without_quantities():
    m = model(Q("x", line("a", "b")), rules_=[rules.rule("r", rules.require("false"))])
    assert StateSpace(problem(m, {}, {"x": "b"})).initial_states() == []


def test_constraint_on_a_large_quantity_space():
    m = model(Q("x", [f"l{i}" for i in range(60)]), rules_=[rules.rule("r", rules.require("x = l0"))])
    assert len(StateSpace(problem(m, {}, {"x": "l5"})).initial_states()) == 3


def test_forbidden_region_and_never():
    m = three_line()
    assert cpqplan.plan(problem(m, {"x": "l0/std"}, {"x": "l2"})).plan.length == 4
    blocked = model(Q("x", line("l0", "l1", "l2")), forbidden=[("wall", "x = l1")])
    assert cpqplan.plan(problem(blocked, {"x": "l0/std"}, {"x": "l2"})).status is Status.UNSOLVABLE_PROVEN
    assert sorted(StateSpace(problem(blocked, {}, {"x": "l2"})).initial_states()) == [
        ((q, d),) for q in (0, 1, 3, 4) for d in (DEC, STD, INC)]
    never = problem(m, {"x": "l0/std"}, {"x": "l2"}, never=["x = l1"])
    assert cpqplan.plan(never).status is Status.UNSOLVABLE_PROVEN


def test_always():
    m = three_line()
    assert cpqplan.plan(problem(m, {"x": "l1/std"}, {"x": "l0"})).plan.length == 2
    p = problem(m, {"x": "l1/std"}, {"x": "l0"}, always=["dir(x) != dec"])
    assert cpqplan.plan(p).status is Status.UNSOLVABLE_PROVEN


def test_sometime_and_the_latch():
    m = three_line()
    assert cpqplan.plan(problem(m, {"x": "l1/std"}, {"x": "l1/std"})).plan.length == 0
    result = cpqplan.plan(problem(m, {"x": "l1/std"}, {"x": "l1/std"}, sometime=["x = l2"]))
    assert result.plan.length == 4 and result.plan.states[2] == ((4, STD),)
    task = PlanningTask(problem(m, {"x": "l1/std"}, {"x": "l1/std"}, sometime=["x = l2", "x = l0"]))
    assert task.initial_nodes()[0].sometime == 0
    assert task._mask(((4, STD),), 0) == 0b01 and task._mask(((0, STD),), 0b01) == 0b11


# === 7. conditions ==============================================================================
@pytest.mark.parametrize("text, node", [
    ("x in [l0, l1]", K.MagIn(0, 0, 0, 2)),
    ("x in (l0, l2]", K.MagIn(0, 0, 1, 4)),
    ("x in [l0, l2)", K.MagIn(0, 0, 0, 3)),
    ("x in (l0, l1)", K.MagIn(0, 0, 1, 1)),
    ("x = l1", K.MagIn(0, 0, 2, 2)),
    ("x != l1", K.Not(K.MagIn(0, 0, 2, 2))),
    ("x < l1", K.MagIn(0, 0, 0, 1)),
    ("x <= l1", K.MagIn(0, 0, 0, 2)),
    ("x > l1", K.MagIn(0, 0, 3, 4)),
    ("x >= l1", K.MagIn(0, 0, 2, 4)),
    ("x < l0", K.Const(False)),
    ("x > l2", K.Const(False)),
    ("dir(x) in {inc, std}", K.DirIn(0, 0, frozenset({INC, STD}))),
    ("dir(x) = dec", K.DirIn(0, 0, frozenset({DEC}))),
    ("dir(x) != dec", K.DirIn(0, 0, frozenset({INC, STD}))),
    ("true", K.Const(True)),
])
def test_condition_atoms(text, node):
    assert three_line().condition(text) == node


def test_condition_precedence_and_evaluation():
    m = model(Q("x", line("l0", "l1", "l2")), Q("y", line("m0", "m1")))
    cond = m.condition("not x = l0 and y = m0 or dir(y) = inc")
    truth = {(qx, qy, dy): cond.holds(lambda s, q, v=((qx, 0), (qy, dy)): v[q])
             for qx in range(5) for qy in range(3) for dy in SIGNS}
    assert truth == {(qx, qy, dy): ((qx != 0 and qy == 0) or dy == INC) for qx, qy, dy in truth}
    grouped = m.condition("not (x = l0 and y = m0)")
    assert isinstance(grouped, K.Not) and isinstance(grouped.item, K.And)


def test_transition_conditions():
    m = model(Q("x", line("l0", "l1", "l2")))
    cond = m.condition("prev.x = l0 and next.x > l0", transition=True)
    assert cond.refs() == {(-1, 0), (0, 0)}
    assert cond.holds(lambda step, q: (0, 0) if step == -1 else (1, 1))
    assert not cond.holds(lambda step, q: (1, 1))


@pytest.mark.parametrize("text, transition, message", [
    ("y = l0", False, "unknown quantity"),
    ("x = l7", False, "no landmark"),
    ("x in (l1, l1)", False, "empty"),
    ("prev.x = l0", False, "only allowed in a transition rule"),
    ("x = l0", True, "write prev.x or next.x"),
    ("x == l0", False, "cannot parse"),
])
def test_condition_errors(text, transition, message):
    with pytest.raises(ModelError, match=message):
        three_line().condition(text, transition=transition)


# === 8. goal latch ==============================================================================
def test_plan_ends_at_the_first_goal_state():
    m = three_line()
    result = cpqplan.plan(problem(m, {"x": "l0/inc"}, {"x": "l1"}))
    assert result.plan.states[:2] == [((0, INC),), ((1, INC),)] and result.plan.length == 2
    assert result.plan.states[2][0][0] == 2  # ends on reaching l1, whatever the direction
    p = problem(m, {"x": "l0/inc"}, {"x": "[l1, l2]"})
    longer = [((0, INC),), ((1, INC),), ((2, INC),), ((3, INC),)]
    verdict = V.validate_states(p, longer)
    assert not verdict.valid and verdict.kind == "goal" and verdict.state == 2
    assert V.validate_states(p, longer[:3]).valid


def test_kuipers_plans_end_on_a_time_point():
    m = three_line()
    p = problem(m, {"x": "l0/std"}, {"x": "l0..l1/inc"}, semantics="kuipers")
    assert V.validate_states(p, [((0, STD),), ((1, INC),), ((1, INC),)]).valid
    verdict = V.validate_states(p, [((0, STD),), ((1, INC),)])
    assert not verdict.valid and verdict.kind == "goal"


def test_goal_test_needs_parity_and_sometime():
    m = three_line()
    task = PlanningTask(problem(m, {"x": "l0/std"}, {"x": "l0..l1"}, semantics="kuipers", sometime=["x = l0"]))
    state = ((1, INC),)
    assert task.is_goal(Node(state, None, 0, 1))
    assert not task.is_goal(Node(state, None, 1, 1))
    assert not task.is_goal(Node(state, None, 0, 0))


# === 9. witness semantics ======================================================================
def test_grid_rounds_to_nearest_with_halves_away_from_zero():
    q = model(Q("x", [{"a": -2.5}, {"b": 0.5}, {"c": 2.5}, {"d": 4.6}, {"e": 7.4}])).quantity("x")
    assert [q.grid(k) for k in range(5)] == [-3, 1, 3, 5, 7]
    fine = model(Q("y", [{"a": 0}, {"b": 0.25}], resolution=0.1)).quantity("y")
    assert fine.grid(1) == 3  # 0.25 / 0.1 = 2.4999999999999996 in floating point: still the half, so 3


def test_grid_converts_units():
    level = bathtub().model.quantity("level")
    assert level.grid(1) == 500  # 50 cm at 1 mm
    q = model(Q("x", [{"zero": 0}, {"top": "h"}], unit="cm", resolution="1 mm"),
              parameters={"h": "0.2 m"}).quantity("x")
    assert q.values[1] == pytest.approx(20) and q.grid(1) == 200


def test_witness_bounds():
    q = model(Q("x", [{"zero": 0}, "mid", {"top": 10}, "inf"])).quantity("x")
    assert [q.bounds(m) for m in range(6)] == [(0, 0), (1, 9), (1, 9), (1, 9), (10, 10), (11, math.inf)]
    neg = model(Q("y", ["minf", {"zero": 0}])).quantity("y")
    assert neg.bounds(1) == (-math.inf, -1)
    free = model(Q("z", line("a", "b"))).quantity("z")
    assert free.bounds(0) == (-math.inf, math.inf) and free.bounds(1) == (-math.inf, math.inf)


@pytest.mark.parametrize("landmarks, resolution, discrete, ok", [
    ([{"a": 0}, {"b": 1}], 1, False, False),
    ([{"a": 0}, {"b": 2}], 1, False, True),
    ([{"a": 0}, "mid", {"b": 3}], 1, False, False),
    ([{"a": 0}, "mid", {"b": 4}], 1, False, True),
    ([{"a": 0}, {"b": 1}], 1, True, True),
    ([{"a": 0}, "mid", {"b": 1}], 1, True, False),
    ([{"a": 0}, "mid", {"b": 2}], 1, True, True),
    ([{"a": 0}, {"b": 0.14}], 0.1, False, False),
    ([{"a": 0}, {"b": 0.16}], 0.1, False, True),
])
def test_too_coarse_resolution_rejected(landmarks, resolution, discrete, ok):
    spec = Q("x", landmarks, resolution=resolution, discrete=discrete)
    if ok:
        model(spec)
    else:
        with pytest.raises(ModelError) as info:
            model(spec)
        assert "too coarse" in "\n".join(info.value.details)


@pytest.mark.parametrize("landmarks, message", [
    ([{"a": 0}, {"b": 0}], "not increasing"),
    ([{"a": 3}, {"b": 1}], "not increasing"),
    ([{"a": 0}, {"m": math.inf}, {"b": 5}], "only the first or last landmark may be infinite"),
])
def test_landmark_values_checked_at_load(landmarks, message):
    with pytest.raises(ModelError) as info:
        model(Q("x", landmarks))
    assert message in "\n".join(info.value.details)


def test_landmark_named_inf_in_the_middle_rejected():
    with pytest.raises(ModelError):
        model(Q("x", ["a", "inf", "b"]))


def test_integer_forms():
    same = model(Q("x", SIGNED), Q("y", SIGNED), Q("z", SIGNED), rules_=[rules.rule("r", rules.add("x", "y", "z"))])
    form = linear_form(same, same.rules[0].constraints[0])
    assert form.coefs == ((0, 1), (1, 1), (2, -1)) and form.tol == 2
    mixed = model(Q("x", SIGNED, unit="cm", resolution="1 mm"), Q("y", SIGNED, unit="m", resolution="1 cm"),
                  Q("z", SIGNED, unit="cm", resolution="1 mm"), rules_=[rules.rule("r", rules.add("x", "y", "z"))])
    form = linear_form(mixed, mixed.rules[0].constraints[0])
    assert form.coefs == ((0, 1), (1, 10), (2, -1)) and form.tol == 11
    neg = model(Q("x", SIGNED, unit="cm", resolution="1 mm"), Q("y", SIGNED, unit="cm", resolution="1 cm"),
                rules_=[rules.rule("r", rules.minus("x", "y"))])
    form = linear_form(neg, neg.rules[0].constraints[0])
    assert form.coefs == ((0, 1), (1, 10)) and form.tol == 1
    area = model(Q("x", SIGNED, unit="cm"), Q("y", SIGNED, unit="cm"), Q("z", SIGNED, unit="cm**2", resolution=2),
                 rules_=[rules.rule("r", rules.mult("x", "y", "z"))])
    pf = product_form(area, area.rules[0].constraints[0])
    assert (pf.a, pf.b) == (2, 1)


def fill_plan():
    p = bathtub("fill_to_top")
    result = cpqplan.plan(p)
    assert result.status is Status.SOLVED_OPTIMALLY
    return p, result.plan


# amount, level, outflow, inflow, netflow (units: 0.1 l, 1 mm, 0.01 l/s, 0.01 l/s, 0.01 l/s)
GOOD_WITNESSES = [(0, 0, 0, 200, 200), (500, 250, 100, 200, 100), (1000, 500, 200, 200, 0)]


def test_witnesses_validated_and_inside_the_engines_boxes():
    p, plan = fill_plan()
    assert V.validate_states(p, plan.states, GOOD_WITNESSES).valid
    for box, w in zip(plan.bounds, GOOD_WITNESSES, strict=True):
        assert all(lo <= v <= hi for (lo, hi), v in zip(box, w, strict=True))


@pytest.mark.parametrize("netflow0, ok", [(202, True), (198, True), (203, False), (197, False)])
def test_sum_tolerance_one_unit_per_operand(netflow0, ok):
    p, plan = fill_plan()
    witnesses = [(0, 0, 0, 200, netflow0), *GOOD_WITNESSES[1:]]
    verdict = V.validate_states(p, plan.states, witnesses)
    assert verdict.valid == ok
    if not ok:
        assert verdict.kind == "witness" and verdict.state == 0


def test_witness_outside_its_magnitude():
    p, plan = fill_plan()
    bad = [GOOD_WITNESSES[0], (1000, 250, 100, 200, 100), GOOD_WITNESSES[2]]  # amount at full inside (zero, full)
    verdict = V.validate_states(p, plan.states, bad)
    assert verdict.kind == "witness" and "outside its magnitude" in verdict.message


def test_witness_against_its_directions():
    p, plan = fill_plan()
    # netflow is dec in states 0 and 1: it may not grow (199 -> 200), though every sum holds
    bad = [(0, 0, 0, 200, 199), (500, 250, 1, 200, 200), GOOD_WITNESSES[2]]
    verdict = V.validate_states(p, plan.states, bad)
    assert verdict.kind == "witness" and "against its directions" in verdict.message


@pytest.mark.parametrize("d_prev, d_next, expected", [
    (STD, STD, "="),
    (INC, INC, ">="), (INC, STD, ">="), (STD, INC, ">="),
    (DEC, DEC, "<="), (DEC, STD, "<="), (STD, DEC, "<="),
    (INC, DEC, "free"), (DEC, INC, "free"),
])
def test_direction_order_table(d_prev, d_next, expected):
    assert order(d_prev, d_next) == expected


def one_line_kuipers(rules_=()):
    m = model(Q("x", [{"zero": 0}, {"top": 100}]), Q("v", SIGNED), rules_=list(rules_))
    return problem(m, {"x": "zero/std"}, {"x": "zero..top/inc"}, semantics="kuipers", quantitative=True)


def test_orders_are_non_strict_strictness_from_magnitudes():
    p = problem(model(Q("x", [{"zero": 0}, {"top": 100}])), {"x": "zero/std"}, {"x": "zero..top/inc"},
                semantics="kuipers", quantitative=True)
    states = [((0, STD),), ((1, INC),), ((1, INC),)]
    assert V.validate_states(p, states, [(0,), (5,), (5,)]).valid       # inc twice, witness kept
    assert not V.validate_states(p, states, [(0,), (5,), (4,)]).valid   # inc: never smaller
    assert not V.validate_states(p, states, [(0,), (0,), (0,)]).valid   # leaving a known landmark changes it


def test_deriv_and_function_have_no_numeric_meaning():
    p = one_line_kuipers([rules.rule("r", rules.deriv("x", "v"))])
    states = [((0, STD), (2, STD)), ((1, INC), (3, INC)), ((1, INC), (3, INC))]
    # x is increasing at a positive rate 1000, yet its witness need not change
    assert V.validate_states(p, states, [(0, 0), (5, 7), (5, 1000)]).valid
    # y = f(a) rises from 0 at 0 deg to 100 at 90 deg: no envelope ties y's witness to a's
    m = model(Q("a", [{"a0": 0}, {"a1": 90}, {"a2": 180}, {"a3": 270}]), Q("y", [{"lo": 0}, {"hi": 100}]),
              rules_=[rules.rule("f", rules.function("a", "y", [("a0", "lo"), ("a1", "hi"), ("a2", "lo")]))])
    hp = problem(m, {"a": "a0/inc"}, {"a": "a1"}, quantitative=True)
    states = [((0, INC), (0, INC)), ((1, INC), (1, INC)), ((2, INC), (2, STD))]
    assert V.validate_states(hp, states, [(0, 0), (1, 99), (90, 100)]).valid
    assert not V.validate_states(hp, states, [(0, 0), (1, 100), (90, 100)]).valid  # magnitudes still count


def test_pairwise_orders_only_for_constraints_enforced_in_both_states():
    m = model(Q("x", SIGNED), Q("y", SIGNED), rules_=[rules.rule("r", rules.mplus("x", "y"))])
    con = m.rules[0].constraints[0]
    assert pair_key(con) == ("M", 0, 1, 1)
    # directions inc -> dec make the direction order free, so only the pairwise rule orders the pair
    states = [((3, INC), (3, INC)), ((3, DEC), (3, DEC))]
    wrong_way = [(5, 5), (6, 4)]
    with pytest.raises(V._Broken, match="wrong order"):
        V._witness_ok(m, states, wrong_way, [[con], [con]], V._resolutions(m))
    V._witness_ok(m, states, wrong_way, [[], [con]], V._resolutions(m))
    V._witness_ok(m, states, [(5, 5), (6, 6)], [[con], [con]], V._resolutions(m))


def test_propagator_pairwise_monotone_rule():
    m = model(Q("x", [{"zero": 0}, {"a": 10}, {"b": 20}]), Q("y", SIGNED),
              rules_=[rules.rule("r", rules.mplus("x", "y"))])
    con = m.rules[0].constraints[0]
    prop = Propagator(m)
    prev, nxt = ((1, INC), (3, INC)), ((3, DEC), (3, DEC))  # x certainly increased: [11, 19] > [1, 9]
    prev_box = ((1, 9), (5, 7))
    assert prop.step(prev, prev_box, [con], nxt, [con]) == ((11, 19), (5, math.inf))
    assert prop.step(prev, prev_box, [], nxt, [con]) == ((11, 19), (1, math.inf))
    mm = model(Q("x", [{"zero": 0}, {"a": 10}, {"b": 20}]), Q("y", SIGNED),
               rules_=[rules.rule("r", rules.mminus("x", "y"))])
    anti = mm.rules[0].constraints[0]
    assert Propagator(mm).step(prev, prev_box, [anti], nxt, [anti]) == ((11, 19), (1, 7))


def test_constant_pair_keeps_the_witness():
    m = model(Q("x", [{"zero": 0}, {"top": 100}]), rules_=[rules.rule("r", rules.constant("x"))])
    con = m.rules[0].constraints[0]
    assert pair_key(con) == ("C", 0)
    states = [((1, INC),), ((1, INC),)]  # outside the qualitative rules, so that only the pair orders
    with pytest.raises(V._Broken, match="witness changed"):
        V._witness_ok(m, states, [(5,), (6,)], [[con], [con]], V._resolutions(m))
    V._witness_ok(m, states, [(5,), (6,)], [[], [con]], V._resolutions(m))
    assert Propagator(m).step(states[0], ((5, 7),), [con], states[1], [con]) == ((5, 7),)
    assert Propagator(m).step(states[0], ((5, 7),), [], states[1], [con]) == ((5, 99),)


# === 10. interval propagation ===================================================================
def sum_model():
    return model(Q("x", [{"zero": 0}, {"a": 10}]), Q("y", [{"zero": 0}, {"b": 10}]),
                 Q("z", [{"zero": 0}, {"c": 4}, {"big": 100}, "inf"]),
                 rules_=[rules.rule("r", rules.add("x", "y", "z"))])


def test_propagation_narrows_a_sum():
    m = sum_model()
    prop, active = Propagator(m), list(m.rules[0].constraints)
    state = ((1, STD), (1, STD), (1, STD))
    assert prop.magnitude_box(state) == ((1, 9), (1, 9), (1, 3))
    assert prop.initial(state, active) == ((1, 4), (1, 4), (1, 3))   # x <= z - y + 2 = 4
    assert prop.initial(state, []) == ((1, 9), (1, 9), (1, 3))       # only enforced forms narrow
    assert prop.initial(((0, STD), (0, STD), (1, STD)), active) == ((0, 0), (0, 0), (1, 2))
    assert prop.initial(((0, STD), (0, STD), (2, STD)), active) is None  # 0 + 0 = 4 is out of tolerance


def test_propagation_carries_direction_orders():
    m = model(Q("x", [{"zero": 0}, {"top": 100}]))
    prop = Propagator(m)
    assert prop.step(((1, INC),), ((40, 60),), [], ((1, INC),), []) == ((40, 99),)
    assert prop.step(((1, DEC),), ((40, 60),), [], ((1, STD),), []) == ((1, 60),)
    assert prop.step(((1, STD),), ((40, 60),), [], ((1, STD),), []) == ((40, 60),)
    assert prop.step(((1, INC),), ((40, 60),), [], ((1, DEC),), []) == ((1, 99),)


def test_mult_narrows_z():
    m = model(Q("x", [{"zero": 0}, {"a": 10}]), Q("y", [{"zero": 0}, {"b": 10}]),
              Q("z", [{"zero": 0}, {"c": 1000}]), rules_=[rules.rule("r", rules.mult("x", "y", "z"))])
    box = Propagator(m).initial(((2, STD), (2, STD), (1, STD)), list(m.rules[0].constraints))
    assert box == ((10, 10), (10, 10), (79, 121))  # |z - 100| <= 10 + 10 + 1


def test_quantitative_check_prunes_impossible_plans():
    m = sum_model()
    goal = {"z": "big"}
    initial = {"x": "zero/std", "y": "zero/std", "z": "zero/std"}
    qualitative = cpqplan.plan(problem(m, initial, goal))
    assert qualitative.status is Status.SOLVED_OPTIMALLY
    assert cpqplan.plan(problem(m, initial, goal, quantitative=True)).status is Status.UNSOLVABLE_PROVEN


def test_only_enforced_constraints_count_numerically():
    m = model(Q("x", [{"zero": 0}, {"a": 10}]), Q("y", [{"zero": 0}, {"b": 10}]),
              Q("z", [{"zero": 0}, {"c": 4}, {"big": 100}, "inf"]), Q("s", line("s0", "s1"), discrete=True),
              rules_=[rules.rule("low", rules.add("x", "y", "z"), when="z < big"),
                      rules.rule("tr", rules.constant("next.s"), rules.require("prev.s = s0"), transition=True)])
    low = m.rules[0].constraints[0]
    space = StateSpace(problem(m, {}, {"z": "big"}))
    below, at_big = ((1, INC), (1, INC), (3, INC), (0, STD)), ((1, INC), (1, INC), (4, INC), (0, STD))
    assert space.active(below) == [low] and space.active(at_big) == []
    # with a predecessor, the transition rule's next-state constraints are enforced in the state too
    assert [c.text for c in space.active(at_big, below)] == ["constant(next.s)"]
    # so z may leave the sum's reach once the sum is no longer enforced
    initial = {"x": "zero/std", "y": "zero/std", "z": "zero/std", "s": "s0"}
    result = cpqplan.plan(problem(m, initial, {"z": "big"}, quantitative=True))
    assert result.status is Status.SOLVED_OPTIMALLY
    assert cpqplan.plan(problem(sum_model(), {k: v for k, v in initial.items() if k != "s"}, {"z": "big"},
                                quantitative=True)).status is Status.UNSOLVABLE_PROVEN


def test_nodes_keyed_on_state_box_parity_and_mask():
    s = ((1, INC),)
    base = Node(s, ((1, 5),), 0, 0)
    assert base == Node(s, ((1, 5),), 0, 0)
    assert len({base, Node(s, ((1, 6),), 0, 0), Node(s, ((1, 5),), 1, 0), Node(s, ((1, 5),), 0, 1)}) == 4


# === 11. QMD ===================================================================================
def theta():
    return model(Q("theta", [{"mpi": "-pi"}, {"mhalf": "-pi/2"}, {"zero": 0}, {"half": "pi/2"}, {"pi": "pi"}],
                   resolution=0.01)).quantity("theta")


def lands(i, j):
    """Landmarks strictly between landmarks i and j."""
    return max(abs(j - i) - 1, 0)


def test_qmd_worked_example():
    q = theta()
    assert qmd(4, STD, parse_value("pi/std", q), q) == 4
    p = problem(model(Q("theta", ["mpi", "mhalf", "zero", "half", "pi"])), {"theta": "zero/std"}, {"theta": "pi/std"})
    assert cpqplan.plan(p).plan.length == 4


@pytest.mark.parametrize("i, j", [(i, j) for i in range(5) for j in range(5) if i <= j])
def test_qmd_equals_the_papers_four_cases(i, j):
    q = theta()
    names = q.landmarks
    if i < j:
        assert qmd(2 * i, STD, parse_value(f"{names[j]}/std", q), q) == 2 + 2 * lands(i, j)
        assert qmd(2 * i + 1, STD, parse_value(f"{names[j]}/std", q), q) == 1 + 2 * lands(i, j)
    if j < 4:
        assert qmd(2 * i, STD, parse_value(f"{names[j]}..{names[j + 1]}/std", q), q) == 1 + 2 * lands(i, j + 1)
        assert qmd(2 * i + 1, STD, parse_value(f"{names[j]}..{names[j + 1]}/std", q), q) == 2 * lands(i, j + 1)


def test_qmd_special_cases():
    q = theta()
    assert qmd(4, STD, parse_value("zero/std", q), q) == 0
    assert qmd(5, STD, parse_value("zero..half", q), q) == 0
    assert qmd(4, INC, parse_value("zero/std", q), q) == 1           # right magnitude, wrong direction
    assert qmd(0, STD, parse_value("[zero, pi]", q), q) == 4          # nearest goal magnitude
    assert qmd(2, INC, parse_value("*/std", q), q) == 1
    s = model(Q("s", line("a", "b", "c", "d"), discrete=True)).quantity("s")
    assert qmd(0, STD, parse_value("d", s), s) == 3                   # halved for a discrete quantity
    assert qmd(0, STD, parse_value("b", s), s) == 1


def _reachable(space, starts, kuipers):
    seen = {(s, 0) for s in starts}
    queue = deque(seen)
    edges = []
    while queue:
        state, parity = queue.popleft()
        for nxt in space.successors(state, parity):
            key = (nxt, 1 - parity if kuipers else 0)
            edges.append(((state, parity), key))
            if key not in seen:
                seen.add(key)
                queue.append(key)
    return seen, edges


@pytest.mark.parametrize("semantics", ["bratko", "kuipers"])
def test_maxqmd_admissible_and_consistent_totalqmd_not(semantics):
    p = bathtub(semantics=semantics, quantitative=False)
    p = cpqplan.build_problem(p.model, Scenario(initial={"amount": "zero", "inflow": "if/std"},
                                                goal={"amount": "full/std", "level": "top/std"},
                                                options=Options(semantics=semantics, quantitative=False)))
    space = StateSpace(p)
    hmax = make_heuristic("max", p.goal, p.model.quantities)
    htotal = make_heuristic("total", p.goal, p.model.quantities)
    nodes, edges = _reachable(space, space.initial_states(), semantics == "kuipers")
    for (s, _), (t, _) in edges:
        assert hmax(s) <= 1 + hmax(t)
    assert all(hmax(s) == 0 for s, _ in nodes if p.goal_holds(s))
    start = space.initial_states()[0]
    length = cpqplan.plan(p).plan.length
    assert hmax(start) <= length < htotal(start)
    assert ADMISSIBLE == {"max": True, "zero": True, "total": False}


# === 12. search statuses =========================================================================
def test_statuses():
    assert cpqplan.plan(bathtub()).status is Status.SOLVED_OPTIMALLY
    assert cpqplan.plan(bathtub(), search="bfs").status is Status.SOLVED_OPTIMALLY
    assert cpqplan.plan(bathtub(), heuristic="zero").status is Status.SOLVED_OPTIMALLY
    total = cpqplan.plan(bathtub(), heuristic="total")
    assert total.status is Status.SOLVED_SATISFICING and total.plan is not None
    blocked = problem(model(Q("x", line("l0", "l1", "l2")), forbidden=[("wall", "x = l1")]),
                      {"x": "l0/std"}, {"x": "l2"})
    for search in ("astar", "bfs"):
        assert cpqplan.plan(blocked, search=search).status is Status.UNSOLVABLE_PROVEN
        assert cpqplan.plan(bathtub(), search=search, max_depth=1).status is Status.UNSOLVABLE_INCOMPLETELY
        assert cpqplan.plan(bathtub(), search=search, timeout=0.0).status is Status.TIMEOUT
        assert cpqplan.plan(bathtub(), search=search, max_nodes=0).status is Status.MEMOUT
    far = problem(three_line(), {"x": "l0/std"}, {"x": "l2"})
    assert cpqplan.plan(far, max_expansions=1).status is Status.UNSOLVABLE_INCOMPLETELY
    assert cpqplan.plan(far, max_expansions=10).status is Status.SOLVED_OPTIMALLY
    assert cpqplan.plan(bathtub(horizon=1)).status is Status.UNSOLVABLE_INCOMPLETELY
    assert cpqplan.plan(bathtub(horizon=2)).status is Status.SOLVED_OPTIMALLY


def test_astar_orders_by_f_then_h():
    from cpqplan.engines.explicit.search import astar_ordering
    assert astar_ordering(2, 3) == (5, 3)
    p = problem(model(Q("theta", ["mpi", "mhalf", "zero", "half", "pi"])), {"theta": "zero/std"}, {"theta": "pi/std"})
    informed = cpqplan.plan(p, heuristic="max")
    # MaxQMD is exact along the straight path: A* expands only its four non-goal states
    assert informed.stats["expanded"] == 4
    assert cpqplan.plan(p, heuristic="zero").stats["expanded"] > 4


# === 13. simulation ============================================================================
def ends(sim):
    return sorted((b.end, tuple(b.plan.states)) for b in sim.behaviours)


def test_bathtub_behaviours():
    sim = cpqplan.simulate(bathtub(), 10)
    assert sim.counts() == {"quiescent": 3}
    assert sorted(b.plan.label(len(b.plan.states) - 1, 1) for b in sim.behaviours) == [
        "top..inf/std", "top/std", "zero..top/std"]


def test_behaviour_ends():
    p = problem(three_line(), {"x": "l0..l1/std"}, {"x": "l2"})
    sim = cpqplan.simulate(p, 3)
    s = {"i/std": (1, STD), "i/inc": (1, INC), "i/dec": (1, DEC), "l1/std": (2, STD), "l1/inc": (2, INC),
         "j/inc": (3, INC), "l0/dec": (0, DEC), "l0/std": (0, STD)}

    def path(*names):
        return tuple((s[n],) for n in names)

    assert ends(sim) == sorted([
        ("cycle", path("i/std", "i/inc", "i/std")),
        ("cut", path("i/std", "i/inc", "l1/inc", "j/inc")),
        ("quiescent", path("i/std", "i/inc", "l1/std")),
        ("cycle", path("i/std", "i/dec", "i/std")),
        ("no successor", path("i/std", "i/dec", "l0/dec")),
        ("quiescent", path("i/std", "i/dec", "l0/std")),
    ])


def test_quiescent_initial_state_is_not_an_end():
    p = problem(model(Q("x", line("l0", "l1"))), {"x": "l0/std"}, {"x": "l1"})
    assert ends(cpqplan.simulate(p, 5)) == [
        ("no successor", (((0, STD),), ((1, INC),), ((2, INC),))),
        ("quiescent", (((0, STD),), ((1, INC),), ((1, STD),))),
        ("quiescent", (((0, STD),), ((1, INC),), ((2, STD),))),
    ]
    assert cpqplan.simulate(p, 0).counts() == {"cut": 1}


def test_simulation_hold_controls():
    m = model(Q("u", line("off", "on"), control=True), Q("x", line("l0", "l1")),
              rules_=[rules.rule("r", rules.mplus("u", "x"))])
    p = problem(m, {"u": "off/std", "x": "l0/std"}, {"x": "l1"})
    held = cpqplan.simulate(p, 3, hold_controls=True)
    assert all(st[0] == (0, STD) for b in held.behaviours for st in b.plan.states)
    assert cpqplan.simulate(p, 3).counts() == held.counts()  # holding the controls is the default
    assert any(st[0] != (0, STD) for b in cpqplan.simulate(p, 3, hold_controls=False).behaviours
               for st in b.plan.states)

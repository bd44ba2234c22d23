"""Differential tests: the explicit engine, the CP-SAT engine and the validator on random small models.

Hypothesis generates small models (2-3 quantities of 2-4 landmarks, optional ``minf``/``inf`` ends, zero
landmarks, numeric values, a control or a discrete quantity; 1-3 state rules with random preconditions
and M+, M-, sum, minus, mult, deriv, constant, function (points only) or require; optionally a
transition rule over ``prev.``/``next.``, a forbidden region, ``sometime``/``never`` path conditions)
and problems (complete or partial initial states, partial goals, horizons 0..6). They require
(docs/semantics.md):

1. qualitatively (``quantitative: false``), under ``bratko`` and ``kuipers``: breadth-first search and
   A* with MaxQMD at ``max_depth=H`` and CP-SAT at horizon H find the same shortest length, or none of
   them finds a plan; an inconsistent initial state is a ``ProblemError`` from both engines or neither;
2. quantitatively: the CP-SAT plan carries witnesses and passes the validator, and
   ``qualitative length <= explicit length <= CP-SAT length`` (the explicit box check is a relaxation
   of the witness semantics, which CP-SAT checks exactly). Where the explicit engine is shorter, or
   CP-SAT says no witnesses fit the initial state, an independent witness search (a small CP-SAT model
   written here from section 9, judged by the validator) must not find witnesses that CP-SAT missed;
3. every plan from either engine passes the independent validator.

``tests/corpus/*.yaml`` are regression models; each scenario carries its horizon and semantics in its
options and may state the expected outcome in its ``doc`` (``expect: N``, ``expect: none`` or
``expect: inconsistent``; ``xfail: REASON`` in the model's doc marks a known defect). Every scenario
goes through the same comparison. ``CPQPLAN_DIFFERENTIAL_SCALE=20`` multiplies the example counts for
a long bug hunt.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from pathlib import Path

import pytest
from hypothesis import HealthCheck, assume, given, note, settings
from hypothesis import event as hypothesis_event
from hypothesis import strategies as st
from hypothesis.control import currently_in_test_context
from ortools.sat.python import cp_model

import cpqplan
from cpqplan import rules
from cpqplan.engines import cpsat
from cpqplan.engines.explicit.planner import PlanningTask
from cpqplan.engines.explicit.states import StateSpace
from cpqplan.model import constraints as C
from cpqplan.model.conditions import DIR_NAMES
from cpqplan.model.spec import Options, PathConstraints, Scenario
from cpqplan.status import Status
from cpqplan.validate import validate_states
from cpqplan.witness_search import add_direction_order

CORPUS = Path(__file__).parent / "corpus"
CPSAT = cpsat.SolverOptions(workers=1)
NAMES = ("x", "y", "z")
INFINITE = ("minf", "inf")
DIRS = ("inc", "std", "dec")
SCALE = float(os.environ.get("CPQPLAN_DIFFERENTIAL_SCALE", "1"))  # e.g. 20 for a long bug hunt
SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                                       HealthCheck.data_too_large])
WITNESS_CAP = 1000  # witness range beyond the known landmark values, in the independent witness search
NO_PLAN = (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY)


# --- generated quantities ----------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class Q:
    """A generated quantity, with just enough of the semantics to write valid labels and conditions."""

    name: str
    landmarks: tuple[str, ...]
    values: tuple[int | None, ...]
    control: bool = False
    discrete: bool = False

    @property
    def n(self) -> int:
        return len(self.landmarks)

    def infinite(self, k: int) -> bool:
        return self.landmarks[k] in INFINITE

    def reachable(self, m: int) -> bool:
        return not self.discrete if m % 2 else not self.infinite(m // 2)

    @property
    def mags(self) -> list[int]:
        return [m for m in range(2 * self.n - 1) if self.reachable(m)]

    @property
    def finite(self) -> list[int]:
        return [k for k in range(self.n) if not self.infinite(k)]

    @property
    def zero(self) -> int | None:
        for k, (name, value) in enumerate(zip(self.landmarks, self.values, strict=True)):
            if value == 0 or (value is None and name == "zero"):
                return k
        return None

    def label(self, m: int) -> str:
        if m % 2 == 0:
            return self.landmarks[m // 2]
        return f"{self.landmarks[m // 2]}..{self.landmarks[m // 2 + 1]}"

    def spec(self) -> cpqplan.Quantity:
        lms = [name if value is None else {name: value} for name, value in zip(self.landmarks, self.values,
                                                                                strict=True)]
        return cpqplan.Quantity(name=self.name, landmarks=lms, control=self.control, discrete=self.discrete)


def event(message: str) -> None:
    """Count an event in Hypothesis' statistics (a no-op in the corpus test)."""
    if currently_in_test_context():
        hypothesis_event(message)


def one_in(n: int):
    """True with probability about 1/n."""
    return st.integers(0, n - 1).map(lambda i: i == 0)


@st.composite
def quantities(draw, name: str, numeric: bool, control: bool) -> Q:
    n = draw(st.integers(2, 4))
    discrete = draw(one_in(8))
    lo_inf = not discrete and draw(one_in(3))
    hi_inf = not discrete and draw(one_in(2))
    if n - lo_inf - hi_inf < 1:
        lo_inf = False
    f = n - lo_inf - hi_inf
    zpos = None if draw(one_in(4 if numeric else 2)) else draw(st.integers(0, f - 1))
    finite = ["zero" if k == zpos else f"{name}{k}" for k in range(f)]
    values: list[int | None] = [None] * f
    if numeric:
        gaps = draw(st.lists(st.integers(2, 5), min_size=f - 1, max_size=f - 1))
        start = draw(st.integers(-8, 8)) if zpos is None else -sum(gaps[:zpos])
        values = [start + sum(gaps[:k]) for k in range(f)]
        known = draw(st.lists(st.integers(0, 3).map(bool), min_size=f, max_size=f))  # 3 in 4 are known
        values = [v if keep else None for v, keep in zip(values, known, strict=True)]
    landmarks = (["minf"] if lo_inf else []) + finite + (["inf"] if hi_inf else [])
    values = ([None] if lo_inf else []) + values + ([None] if hi_inf else [])
    return Q(name, tuple(landmarks), tuple(values), control, discrete)


# --- conditions --------------------------------------------------------------------------------
@st.composite
def atoms(draw, qs: list[Q], prefixes: tuple[str, ...]) -> str:
    q = draw(st.sampled_from(qs))
    ref = draw(st.sampled_from(prefixes)) + q.name
    kind = draw(st.sampled_from(["in", "in", "in", "cmp", "cmp", "cmp", "dir", "dir", "dir", "true"]))
    if kind == "true":
        return "true"
    if kind == "in":
        ka = draw(st.integers(0, q.n - 1))
        kb = draw(st.integers(ka, q.n - 1))
        lo_open, hi_open = draw(st.booleans()), draw(st.booleans())
        if 2 * ka + lo_open > 2 * kb - hi_open:
            lo_open = hi_open = False
        return f"{ref} in {'(' if lo_open else '['}{q.landmarks[ka]}, {q.landmarks[kb]}{')' if hi_open else ']'}"
    if kind == "cmp":
        op = draw(st.sampled_from(["=", "=", "!=", "<", "<=", ">", ">="]))
        return f"{ref} {op} {draw(st.sampled_from(q.landmarks))}"
    form = draw(st.sampled_from(["=", "!=", "in"]))
    if form == "in":
        dirs = draw(st.lists(st.sampled_from(DIRS), min_size=1, max_size=2, unique=True))
        return f"dir({ref}) in {{{', '.join(dirs)}}}"
    return f"dir({ref}) {form} {draw(st.sampled_from(DIRS))}"


@st.composite
def conditions(draw, qs: list[Q], prefixes: tuple[str, ...] = ("",), depth: int = 2) -> str:
    shape = draw(st.sampled_from(["atom", "atom", "and", "or", "not"])) if depth > 0 else "atom"
    if shape == "atom":
        return draw(atoms(qs, prefixes))
    a = draw(conditions(qs, prefixes, depth - 1))
    if shape == "not":
        return f"not ({a})"
    b = draw(conditions(qs, prefixes, depth - 1))
    return f"({a}) {shape} ({b})"


# --- constraints and rules ---------------------------------------------------------------------
@st.composite
def constraints(draw, qs: list[Q], transition: bool = False, frozen: bool = False, numeric: bool = False):
    """A constraint; ``frozen``: it holds everywhere, so ``constant`` (which freezes a quantity for good)
    is rare."""
    nq = len(qs)
    if transition and draw(one_in(3)):
        return rules.require(draw(conditions(qs, ("prev.", "next."))))
    pre = draw(st.sampled_from(["next.", "next.", "prev."])) if transition else ""
    zeros = [i for i, q in enumerate(qs) if q.zero is not None]
    kinds = ["M+", "M+", "M-", "minus"] + ([] if frozen and draw(st.integers(0, 3).map(bool)) else ["constant"])
    if zeros:
        kinds += ["deriv", "deriv"]
    if nq == 3:
        kinds += ["sum", "sum"] + (["sum"] * 3 if numeric else [])
    if numeric:
        kinds += ["minus"]
    if len(zeros) == 3:
        kinds += ["mult"] * (3 if numeric else 1)
    kinds += ["function"]
    if not transition:
        kinds += ["require"]
    kind = draw(st.sampled_from(kinds))
    order = draw(st.permutations(range(nq)))
    x, y, z = (qs[i] for i in (*order, order[0])[:3])
    arg = lambda q: pre + q.name  # noqa: E731
    if kind == "require":
        return rules.require(draw(conditions(qs)))
    if kind == "constant":
        lm = draw(st.none() | st.sampled_from([x.landmarks[k] for k in x.finite]))
        return rules.constant(arg(x), lm)
    if kind == "function":  # y = f(x) through 2-3 points with strictly increasing x landmarks
        ks = sorted(draw(st.lists(st.integers(0, x.n - 1), min_size=2, max_size=3, unique=True)))
        return rules.function(arg(x), arg(y), [(x.landmarks[k], draw(st.sampled_from(y.landmarks))) for k in ks])
    if kind == "deriv":
        y = qs[draw(st.sampled_from(zeros))]
        x = draw(st.sampled_from([q for q in qs if q is not y]))
        return rules.deriv(arg(x), arg(y))
    corr = ()
    if kind in ("M+", "M-", "minus") and draw(one_in(2 if kind != "minus" else 4)):
        corr = ((draw(st.sampled_from(x.landmarks)), draw(st.sampled_from(y.landmarks))),)
    if kind in ("sum", "mult") and draw(one_in(4)):
        corr = ((draw(st.sampled_from(x.landmarks)), draw(st.sampled_from(y.landmarks)),
                 draw(st.sampled_from(z.landmarks))),)
    make = {"M+": rules.mplus, "M-": rules.mminus, "minus": rules.minus}
    if kind in make:
        return make[kind](arg(x), arg(y), corr=corr)
    return (rules.add if kind == "sum" else rules.mult)(arg(x), arg(y), arg(z), corr=corr)


@st.composite
def model_specs(draw, numeric: bool) -> tuple[list[Q], cpqplan.Model]:
    nq = draw(st.sampled_from([2, 3, 3] if numeric else [2, 3]))
    control = draw(st.none() | st.integers(0, nq - 1))
    qs = [draw(quantities(NAMES[i], numeric, i == control)) for i in range(nq)]
    rule_list = []
    for i in range(draw(st.integers(1, 3))):
        when = draw(conditions(qs) if draw(st.integers(0, 2).map(bool)) else st.just("true"))
        cons = draw(st.lists(constraints(qs, frozen=when == "true", numeric=numeric), min_size=1, max_size=2))
        rule_list.append(rules.rule(f"r{i}", *cons, when=when))
    if draw(one_in(3)):
        when = draw(st.just("true") | conditions(qs, ("prev.", "next.")))
        cons = draw(st.lists(constraints(qs, transition=True, numeric=numeric), min_size=1, max_size=2))
        rule_list.append(rules.rule("step", *cons, when=when, transition=True))
    forbidden = []
    if draw(one_in(3)):
        region = f"({draw(conditions(qs, depth=1))}) and ({draw(conditions(qs, depth=1))})"
        forbidden.append(cpqplan.Forbidden(name="region", when=region))
    spec = cpqplan.Model(name="random", quantities=[q.spec() for q in qs], rules=rule_list, forbidden=forbidden)
    return qs, spec


# --- problems ----------------------------------------------------------------------------------
@st.composite
def value_texts(draw, q: Q, complete: bool = False, goal: bool = False) -> str:
    dirs = ("std",) if q.discrete else DIRS
    if complete:
        return f"{q.label(draw(st.sampled_from(q.mags)))}/{draw(st.sampled_from(dirs))}"
    forms = ["point", "point/dir", "/dir", "range", "point/{dirs}"] + (["point"] * 2 if goal else ["point/dir"])
    form = draw(st.sampled_from(forms))
    point = q.label(draw(st.sampled_from(q.mags)))
    if form == "point":
        return point
    if form == "point/dir":
        return f"{point}/{draw(st.sampled_from(dirs))}"
    if form == "/dir":
        return f"/{draw(st.sampled_from(dirs))}"
    if form == "point/{dirs}":
        chosen = draw(st.lists(st.sampled_from(dirs), min_size=1, max_size=2, unique=True))
        return f"{point}/{{{', '.join(chosen)}}}"
    ka = draw(st.integers(0, q.n - 1))
    kb = draw(st.integers(ka, q.n - 1))
    lo_open, hi_open = draw(st.booleans()), draw(st.booleans())
    lo, hi = 2 * ka + lo_open, 2 * kb - hi_open
    if lo > hi or not any(q.reachable(m) for m in range(lo, hi + 1)):
        return point
    text = f"{'(' if lo_open else '['}{q.landmarks[ka]}, {q.landmarks[kb]}{')' if hi_open else ']'}"
    return text + (f"/{draw(st.sampled_from(dirs))}" if draw(st.booleans()) else "")


@st.composite
def scenarios(draw, qs: list[Q], model: cpqplan.CompiledModel) -> Scenario:
    path = PathConstraints(sometime=[draw(conditions(qs, depth=1))] if draw(one_in(6)) else [],
                           never=[draw(conditions(qs, depth=1))] if draw(one_in(8)) else [])
    dummy_goal = {qs[0].name: "*"}
    size = draw(st.sampled_from([1, 1, 2, len(qs)]))
    goal_qs = draw(st.lists(st.sampled_from(qs), min_size=1, max_size=size, unique_by=lambda q: q.name))
    initial = {}
    if draw(st.booleans()):  # complete
        # mostly a consistent state (found by the explicit engine's state solver; the engines still have
        # to agree on it), sometimes any state
        probe = cpqplan.build_problem(model, Scenario(goal=dummy_goal, path=path))
        consistent = StateSpace(probe).initial_states() if draw(st.integers(0, 4).map(bool)) else []
        if consistent:
            state = draw(st.sampled_from(consistent))
            initial = {q.name: f"{q.label(m)}/{DIR_NAMES[d]}" for q, (m, d) in zip(qs, state, strict=True)}
        else:
            initial = {q.name: draw(value_texts(q, complete=True)) for q in qs}
    else:
        for q in qs:  # a goal quantity is mostly given, and mostly as one value
            if draw(st.integers(0, 4 if q in goal_qs else 1).map(bool)):
                initial[q.name] = draw(value_texts(q, complete=q in goal_qs and draw(st.booleans())))
    goal, walked = {}, 0
    if draw(st.integers(0, 3).map(bool)):
        # most goals are taken from the end of a random walk (under one semantics, the rules of the
        # model, by the explicit engine's successor generator), so that many problems have plans
        semantics = draw(st.sampled_from(["bratko", "kuipers"]))
        probe = cpqplan.build_problem(model, Scenario(initial=initial, goal=dummy_goal, path=path,
                                                      options=Options(semantics=semantics)))
        space = StateSpace(probe)
        starts = space.initial_states()
        if starts:
            state = start = draw(st.sampled_from(starts))
            for depth in range(draw(st.integers(1, 6))):
                successors = space.successors(state, depth)
                if not successors:
                    break
                state, walked = draw(st.sampled_from(successors)), depth + 1
            moved = [q for i, q in enumerate(qs) if state[i] != start[i]]
            for q in draw(st.lists(st.sampled_from(moved), min_size=1, max_size=size, unique_by=lambda q: q.name)
                          ) if moved else []:
                m, d = state[NAMES.index(q.name)]
                same_mag = m == start[NAMES.index(q.name)][0]
                goal[q.name] = q.label(m) + (f"/{DIR_NAMES[d]}" if same_mag or draw(st.booleans()) else "")
    if not goal:
        goal = {q.name: draw(value_texts(q, goal=True)) for q in goal_qs}
    horizon = draw(st.integers(0, 6) | st.integers(max(walked, 3), 6))  # mostly long enough for the walk
    return Scenario(name="s", initial=initial, goal=goal, path=path, options=Options(horizon=horizon))


@st.composite
def cases(draw, numeric: bool) -> cpqplan.Model:
    """A model spec with one scenario ``s`` (its options give the horizon; semantics are set later)."""
    qs, spec = draw(model_specs(numeric))
    model = cpqplan.compile_model(spec)
    return spec.model_copy(update={"scenarios": {"s": draw(scenarios(qs, model))}})


def with_options(spec: cpqplan.Model, **options) -> cpqplan.Model:
    scenario = spec.scenarios["s"]
    opts = scenario.options.model_copy(update=options)
    return spec.model_copy(update={"scenarios": {"s": scenario.model_copy(update={"options": opts})}})


def build(spec: cpqplan.Model) -> tuple[cpqplan.Problem, int]:
    """The problem of the spec's one scenario, and its horizon."""
    (scenario,) = spec.scenarios.values()
    model = cpqplan.compile_model(spec)
    return cpqplan.build_problem(model, scenario), scenario.options.horizon


# --- running and comparing the engines ---------------------------------------------------------
def explicit(problem, horizon, search="bfs", heuristic="max"):
    try:
        return cpqplan.plan(problem, search=search, heuristic=heuristic, max_depth=horizon)
    except cpqplan.ProblemError as exc:
        return exc


def constraint_programming(problem, horizon):
    try:
        return cpsat.plan(problem, horizon, options=CPSAT)
    except cpqplan.ProblemError as exc:
        return exc


def failed(result) -> bool:
    return isinstance(result, cpqplan.ProblemError)


def length(result) -> int | None:
    """The plan length, or None for no plan (statuses are checked to be final)."""
    assert result.status in (Status.SOLVED_OPTIMALLY, *NO_PLAN), f"{result.engine}: {result.status} {result.reason}"
    assert (result.plan is not None) == result.status.solved, result
    return None if result.plan is None else result.plan.length


def show_state(problem, state) -> str:
    return "(" + ", ".join(f"{q.label(m)}/{DIR_NAMES[d]}" for q, (m, d) in zip(problem.model.quantities, state,
                                                                             strict=True)) + ")"


def show(problem, result) -> str:
    if failed(result):
        return f"ProblemError: {result}"
    if result.plan is None:
        return f"{result.engine}: {result.status.value} ({result.reason})"
    states = [", ".join(result.plan.label(i, q) for q in range(len(problem.model.quantities)))
              for i in range(len(result.plan.states))]
    wit = f" witnesses {result.plan.witnesses}" if result.plan.witnesses is not None else ""
    return f"{result.engine}: length {result.plan.length}: " + " -> ".join(f"({s})" for s in states) + wit


def check_plan(problem, result, horizon) -> None:
    """Requirement 3: a returned plan is within the horizon and passes the validator. The explicit engine's
    plans of a quantitative problem come from a relaxation (its boxes): they must pass qualitatively, and
    exactly whenever the independent witness search finds witnesses for their states."""
    if failed(result) or result.plan is None:
        return
    assert result.plan.length <= horizon, show(problem, result)
    verdict = cpqplan.validate_plan(problem, result.plan)
    if result.engine.startswith("explicit") and problem.quantitative and not verdict.valid:
        assert verdict.kind == "witness", f"validator rejects {show(problem, result)}: {verdict}"
        qualitative = cpqplan.validate_plan(dataclasses.replace(problem, quantitative=False),
                                            dataclasses.replace(result.plan, quantitative=False))
        assert qualitative.valid, f"validator rejects {show(problem, result)}: {qualitative}"
        found = independent_witnesses(problem, result.plan.states)
        assert found is None, f"the validator finds no witnesses for {show(problem, result)}, but {found} exist"
        return
    assert verdict.valid, f"validator rejects {show(problem, result)}: {verdict}"


def compare_qualitative(problem, horizon) -> int | str | None:
    """Requirement 1 (and 3): the common shortest length, None, or "inconsistent"."""
    bfs = explicit(problem, horizon)
    cp = constraint_programming(problem, horizon)
    assert failed(bfs) == failed(cp), f"initial-state error disagreement:\n{show(problem, bfs)}\n{show(problem, cp)}"
    if failed(bfs):
        return "inconsistent"
    astar = explicit(problem, horizon, "astar", "max")
    for result in (bfs, astar, cp):
        check_plan(problem, result, horizon)
    lengths = {r.engine: length(r) for r in (bfs, astar, cp)}
    assert len(set(lengths.values())) == 1, (
        f"shortest lengths differ at horizon {horizon}: {lengths}\n"
        + "\n".join(show(problem, r) for r in (bfs, astar, cp)))
    if cp.status == Status.UNSOLVABLE_PROVEN and bfs.status != Status.UNSOLVABLE_PROVEN:
        unbounded = cpqplan.plan(problem, search="bfs", max_depth=None)
        assert unbounded.plan is None, f"CP-SAT proved unsolvable, but {show(problem, unbounded)}"
    return lengths[bfs.engine]


def independent_witnesses(problem, states) -> list[tuple[int, ...]] | None:
    """Witnesses for one fixed state sequence, searched with a small CP-SAT model written here from
    docs/semantics.md section 9 (not the engine's compilation), or None if there are none. Whatever it
    finds is then judged by the validator. Resolutions must be 1 (as in every generated model)."""
    qs = problem.model.quantities
    assert all(q.resolution == 1 and q.unit == "1" for q in qs), "integer forms written for resolution 1 only"
    m = cp_model.CpModel()
    w = []
    for i, state in enumerate(states):
        row = []
        for q in qs:
            lo, hi = q.bounds(state[q.index][0])
            known = [g for g in (q.grid(k) for k in range(q.n_landmarks)) if g is not None] or [0]
            lo = int(lo) if lo != -math.inf else min(known) - WITNESS_CAP
            hi = int(hi) if hi != math.inf else max(known) + WITNESS_CAP
            row.append(m.new_int_var(lo, hi, f"w{i}_{q.name}"))
        w.append(row)
    for i, state in enumerate(states):
        prev = states[i - 1] if i else None

        def get(step, q, state=state, prev=prev):
            return state[q] if step == 0 else prev[q]

        active = [con for rule in problem.model.rules if rule.when.holds(get) for con in rule.constraints]
        if prev is not None:
            active += [con for rule in problem.model.transition_rules if rule.when.holds(get)
                       for con in rule.constraints if all(step == 0 for step, _ in con.refs)]
        for con in active:
            if isinstance(con, C.Sum):
                expr = w[i][con.x[1]] + w[i][con.y[1]] - w[i][con.z[1]]
                m.add(expr <= 2)
                m.add(expr >= -2)
            elif isinstance(con, C.Minus):
                m.add(w[i][con.x[1]] + w[i][con.y[1]] <= 1)
                m.add(w[i][con.x[1]] + w[i][con.y[1]] >= -1)
            elif isinstance(con, C.Mult):
                wx, wy, wz = (w[i][r[1]] for r in (con.x, con.y, con.z))
                big = 4 * WITNESS_CAP ** 2
                prod, ax, ay = (m.new_int_var(-big, big, "") for _ in range(3))
                m.add_multiplication_equality(prod, [wx, wy])
                m.add_abs_equality(ax, wx)
                m.add_abs_equality(ay, wy)
                m.add(wz - prod <= ax + ay + 1)
                m.add(prod - wz <= ax + ay + 1)
        if prev is not None:
            for q in qs:
                add_direction_order(m, w[i - 1][q.index], w[i][q.index], prev[q.index][1], state[q.index][1])
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    if solver.solve(m) not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    return [tuple(solver.value(v) for v in row) for row in w]


def witnessed(problem, states) -> list[tuple[int, ...]] | None:
    """Witnesses for ``states`` that the validator accepts (the goal waived: ``states`` may be a prefix)."""
    found = independent_witnesses(problem, states)
    if found is None:
        return None
    anywhere = dataclasses.replace(problem, goal={}, sometime=())
    return found if validate_states(anywhere, list(states), found).valid else None


def compare_quantitative(problem, horizon) -> int | str | None:
    """Requirement 2 (and 3): the CP-SAT length (exact witness semantics), None, or "inconsistent"."""
    qual = explicit(dataclasses.replace(problem, quantitative=False), horizon)
    bfs = explicit(problem, horizon)
    cp = constraint_programming(problem, horizon)
    both = f"\n{show(problem, bfs)}\n{show(problem, cp)}"
    if failed(qual):  # qualitatively inconsistent: every engine must say so
        assert failed(bfs) and failed(cp), "qualitatively inconsistent initial state not reported" + both
        return "inconsistent"
    if failed(bfs):  # no box for any completion: then there are no witnesses either
        assert failed(cp), "explicit: no witnesses fit the initial state, CP-SAT found some" + both
        assert "witness" in str(bfs), bfs
        return "inconsistent"
    if failed(cp):  # the box check is a relaxation: the explicit engine may still plan
        assert "witness" in str(cp), cp
        check_plan(problem, bfs, horizon)
        event("quantitative: CP-SAT finds no witnesses for the initial state, the explicit boxes do")
        for node in PlanningTask(problem).initial_nodes()[:30]:
            found = witnessed(problem, [node.state])
            assert found is None, (f"CP-SAT says no witnesses fit the initial state, but "
                                   f"{show_state(problem, node.state)} with witnesses {found[0]} passes the validator"
                                   + both)
        return "inconsistent"
    astar = explicit(problem, horizon, "astar", "max")
    check_plan(dataclasses.replace(problem, quantitative=False), qual, horizon)
    for result in (bfs, astar, cp):
        check_plan(problem, result, horizon)
    if cp.plan is not None:
        assert cp.plan.witnesses is not None and len(cp.plan.witnesses) == len(cp.plan.states), show(problem, cp)
    inf = horizon + 1
    lq, lb, la, lc = ((length(r) if length(r) is not None else inf) for r in (qual, bfs, astar, cp))
    assert lb == la, f"BFS and A*-max disagree on the quantitative problem: {lb} vs {la}" + both
    assert lq <= lb <= lc, (f"expected qualitative {lq} <= explicit {lb} <= CP-SAT {lc} (inf = {inf})\n"
                            + show(problem, qual) + both)
    if lb < lc:
        # legal (a relaxation), unless the explicit plan's own states admit witnesses: then a plan of
        # length lb exists and CP-SAT missed it
        event("quantitative: the explicit relaxation finds a shorter plan than CP-SAT")
        found = independent_witnesses(problem, bfs.plan.states)
        if found is not None:
            verdict = cpqplan.validate_plan(problem, dataclasses.replace(bfs.plan, witnesses=found))
            assert not verdict.valid, (f"CP-SAT missed a plan of length {lb}: the explicit plan with witnesses "
                                       f"{found} passes the validator" + both)
    if lq < lb:
        event("quantitative: the numeric layer lengthens (or removes) the explicit plan")
    return None if lc == inf else lc


def compare(problem, horizon):
    return (compare_quantitative if problem.quantitative else compare_qualitative)(problem, horizon)


def run_case(spec: cpqplan.Model, semantics: str, quantitative: bool):
    spec = with_options(spec, semantics=semantics, quantitative=quantitative)
    note(cpqplan.dump_yaml(spec))
    problem, horizon = build(spec)
    outcome = compare(problem, horizon)
    event(f"{semantics}: " + ("no plan" if outcome is None else "inconsistent initial state"
                              if outcome == "inconsistent" else "length 0" if outcome == 0 else "plan, length >= 1"))
    return outcome


# --- the properties ----------------------------------------------------------------------------
@settings(max_examples=int(200 * SCALE), **SETTINGS)
@given(spec=st.booleans().flatmap(cases))
def test_qualitative_shortest_lengths_agree(spec):
    outcomes = [run_case(spec, semantics, quantitative=False) for semantics in ("bratko", "kuipers")]
    assert ("inconsistent" in outcomes) == (outcomes == ["inconsistent"] * 2)  # the rules decide, not the tables
    assume("inconsistent" not in outcomes)


@settings(max_examples=int(150 * SCALE), **SETTINGS)
@given(spec=cases(numeric=True))
def test_quantitative_cpsat_plans_validate_and_are_never_shorter(spec):
    outcomes = [run_case(spec, semantics, quantitative=True) for semantics in ("bratko", "kuipers")]
    assume("inconsistent" not in outcomes)


@settings(max_examples=int(50 * SCALE), **SETTINGS)
@given(spec=st.booleans().flatmap(cases), growth=st.sampled_from(["linear", "geometric"]),
       semantics=st.sampled_from(["bratko", "kuipers"]), transitions=st.sampled_from(["clauses", "table"]))
def test_plan_auto_finds_the_breadth_first_length(spec, growth, semantics, transitions):
    """Either transition encoding (the default support clauses, or allowed-pairs tables) finds BFS's length."""
    spec = with_options(spec, semantics=semantics, quantitative=False)
    note(cpqplan.dump_yaml(spec))
    problem, horizon = build(spec)
    bfs = explicit(problem, horizon)
    try:
        auto = cpsat.plan_auto(problem, max_horizon=horizon, growth=growth,
                               options=dataclasses.replace(CPSAT, transitions=transitions))
    except cpqplan.ProblemError as exc:
        auto = exc
    assert failed(auto) == failed(bfs), f"{show(problem, bfs)}\n{show(problem, auto)}"
    assume(not failed(bfs))
    check_plan(problem, auto, horizon)
    assert length(auto) == length(bfs), f"{show(problem, bfs)}\n{show(problem, auto)}"


# --- the regression corpus ---------------------------------------------------------------------
EXPECT = re.compile(r"expect:\s*(\d+|none|inconsistent)")


def corpus_files():
    """Every corpus model; a model whose ``doc`` has ``xfail: REASON`` is a known defect (strict xfail)."""
    out = []
    for path in sorted(CORPUS.glob("*.yaml")):
        known = re.search(r"xfail:\s*(.+?)(?:\. |$)", cpqplan.load_spec(path).doc)
        marks = [pytest.mark.xfail(strict=True, raises=AssertionError, reason=known.group(1))] if known else []
        out.append(pytest.param(path, marks=marks, id=path.stem))
    return out


@pytest.mark.parametrize("path", corpus_files())
def test_corpus(path):
    spec = cpqplan.load_spec(path)
    model = cpqplan.compile_model(spec, source=str(path))
    assert spec.scenarios, f"{path.name} has no scenario"
    broken = []
    for scenario in spec.scenarios.values():
        problem = cpqplan.build_problem(model, scenario)
        try:
            outcome = compare(problem, scenario.options.horizon)
        except AssertionError as exc:
            broken.append(f"{scenario.name}: {exc}")
            continue
        expected = EXPECT.search(scenario.doc)
        if expected and str(outcome).lower() != expected.group(1):
            broken.append(f"{scenario.name}: expected {expected.group(1)}, got {outcome}")
    assert not broken, f"{path.name}:\n" + "\n".join(broken)

"""The independent plan validator.

It re-reads a plan (states by their labels) and checks it against the semantics of
docs/semantics.md with code of its own: it evaluates conditions, constraints, transitions and
witnesses itself and calls none of the engines' checking code, so a bug in an engine cannot hide
behind the same bug here. It reports the first broken rule.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

from .errors import CpqplanError
from .model import conditions as K
from .model import constraints as C
from .model.compiled import CompiledModel, compile_model
from .model.problem import Problem
from .model.quantity import Quantity
from .plan import FORMAT, VERSION, Plan, parse_label
from .status import Status
from .witness_search import REACH, Undecided, find_witnesses, search_bounds

V = tuple[int, int]


@dataclass
class Verdict:
    valid: bool
    kind: str = ""
    state: int | None = None
    message: str = ""

    def __str__(self) -> str:
        if self.valid:
            return "VALID"
        where = f" at state {self.state}" if self.state is not None else ""
        return f"INVALID ({self.kind}{where}): {self.message}"

    def to_dict(self) -> dict[str, Any]:
        return {"valid": self.valid, "kind": self.kind or None, "state": self.state, "message": self.message}


class _Broken(Exception):
    def __init__(self, kind: str, state: int | None, message: str) -> None:
        super().__init__(message)
        self.verdict = Verdict(False, kind, state, message)


# --- reading a plan --------------------------------------------------------------------------
def states_from_dict(model: CompiledModel, data: dict[str, Any]) -> list[tuple[V, ...]]:
    """Turn the plan file's labelled states into (magnitude, direction) tuples."""
    out = []
    for i, labelled in enumerate(data["states"]):
        if not isinstance(labelled, dict):
            raise _Broken("format", i, "a state must map quantity names to MAG/DIR labels")
        missing = [q.name for q in model.quantities if q.name not in labelled]
        extra = [n for n in labelled if n not in model.index]
        if missing or extra:
            raise _Broken("format", i, f"quantities do not match the model (missing: {missing}, unknown: {extra})")
        state = []
        for q in model.quantities:
            try:
                mag, direction = parse_label(labelled[q.name])
                state.append((_magnitude(q, mag), K.DIRECTIONS[direction]))
            except ValueError as exc:
                raise _Broken("format", i, f"{q.name}: {exc}") from exc
        out.append(tuple(state))
    return out


def _magnitude(q: Quantity, text: str) -> int:
    if ".." in text:
        a, b = text.split("..", 1)
        if not (q.has_landmark(a) and q.has_landmark(b)) or q.landmark_index(b) != q.landmark_index(a) + 1:
            raise ValueError(f"{text!r} is not an interval between adjacent landmarks of {q.name}")
        return 2 * q.landmark_index(a) + 1
    if not q.has_landmark(text):
        raise ValueError(f"{q.name} has no landmark {text!r}")
    return 2 * q.landmark_index(text)


# --- the checks ------------------------------------------------------------------------------
def _cond(c: K.Condition, cur: tuple[V, ...], prev: tuple[V, ...] | None) -> bool:
    """Evaluate a compiled condition from its structure (not through the engines' evaluator)."""
    match c:
        case K.Const(value=value):
            return value
        case K.MagIn(step=step, qty=qty, lo=lo, hi=hi):
            q = (cur if step == 0 else prev)[qty][0]  # type: ignore[index]
            return lo <= q <= hi
        case K.DirIn(step=step, qty=qty, dirs=dirs):
            return (cur if step == 0 else prev)[qty][1] in dirs  # type: ignore[index]
        case K.Not(item=item):
            return not _cond(item, cur, prev)
        case K.And(items=items):
            return all(_cond(i, cur, prev) for i in items)
        case K.Or(items=items):
            return any(_cond(i, cur, prev) for i in items)
    raise TypeError(f"unknown condition node {c!r}")


def _side(q: int, landmark: int) -> int:
    """-1 below the landmark, 0 at it, +1 above."""
    at = 2 * landmark
    return 0 if q == at else (1 if q > at else -1)


def _signs_can_add(a: int, b: int, c: int) -> bool:
    """Can numbers with signs a and b sum to a number of sign c?"""
    if a * b < 0:
        return True
    return c == (a or b)


def _constraint_ok(con: C.Constraint, cur: tuple[V, ...], prev: tuple[V, ...] | None) -> bool:
    def val(ref: C.Ref) -> V:
        return (cur if ref[0] == 0 else prev)[ref[1]]  # type: ignore[index]

    match con:
        case C.Monotone(x=x, y=y, sign=s, corr=corr):
            (qx, dx), (qy, dy) = val(x), val(y)
            return dx * s == dy and all(_side(qx, a) * s == _side(qy, b) for a, b in corr)
        case C.Minus(x=x, y=y, corr=corr):
            (qx, dx), (qy, dy) = val(x), val(y)
            return dx == -dy and all(_side(qx, a) == -_side(qy, b) for a, b in corr)
        case C.Sum(x=x, y=y, z=z, corr=corr):
            (qx, dx), (qy, dy), (qz, dz) = val(x), val(y), val(z)
            return _signs_can_add(dx, dy, dz) and all(
                _signs_can_add(_side(qx, a), _side(qy, b), _side(qz, c)) for a, b, c in corr)
        case C.Mult(x=x, y=y, z=z, zeros=(zx, zy, zz), corr=corr):
            (qx, dx), (qy, dy), (qz, dz) = val(x), val(y), val(z)
            sx, sy, sz = _side(qx, zx), _side(qy, zy), _side(qz, zz)
            if sz != sx * sy or not _signs_can_add(dx * sy, sx * dy, dz):
                return False
            for a, b, c in corr:
                ra, rb, rc = _side(qx, a), _side(qy, b), _side(qz, c)
                if ra == rb == 0 and rc != 0:
                    return False
                if min(sx, sy) > 0 and a >= zx and b >= zy and not _signs_can_add(ra, rb, rc):
                    return False
            return True
        case C.Deriv(x=x, y=y, zero=zero):
            return val(x)[1] == _side(val(y)[0], zero)
        case C.Constant(x=x, landmark=lm):
            q, d = val(x)
            return d == 0 and (lm is None or q == 2 * lm)
        case C.Function():
            return _function_ok(con, val(con.x), val(con.y))
        case C.Require(condition=cond):
            return _cond(cond, cur, prev)
    raise TypeError(f"unknown constraint {con!r}")


def _function_ok(con: C.Function, xv: V, yv: V) -> bool:
    (qx, dx), (qy, dy) = xv, yv
    pts = con.points
    slopes = [(b[1] > a[1]) - (b[1] < a[1]) for a, b in itertools.pairwise(pts)]
    xs = [2 * p[0] for p in pts]
    if qx < xs[0] or qx > xs[-1]:
        return True
    if qx in xs:
        i = xs.index(qx)
        if qy != 2 * pts[i][1]:
            return False
        turning = 0 < i < len(pts) - 1 and slopes[i - 1] * slopes[i] < 0
        if turning or dx == 0:
            return dy == 0
        seg = i if dx > 0 else i - 1
        seg = max(0, min(seg, len(slopes) - 1))
        return dy == slopes[seg] * dx
    seg = next(i for i in range(len(slopes)) if xs[i] < qx < xs[i + 1])
    ya, yb = 2 * pts[seg][1], 2 * pts[seg + 1][1]
    if slopes[seg] == 0:
        return qy == ya and dy == 0
    return min(ya, yb) < qy < max(ya, yb) and dy == slopes[seg] * dx


def _step_ok(a: V, b: V, q: Quantity, semantics: str, from_point: bool) -> bool:
    """Is a -> b a legal move of one quantity? (Written as rules, not as the engines' tables.)"""
    (qa, da), (qb, db) = a, b
    if q.discrete:
        return db == 0 and abs(qb - qa) in (0, 2)
    at_landmark, moved = qa % 2 == 0, qb - qa
    if abs(moved) > 1:
        return False
    if semantics == "kuipers" and not from_point:
        # interval -> time-point: a landmark value stays (std); an interval value may stay or reach an end
        if at_landmark:
            return da == 0 and moved == 0 and db == 0
        if da == 0:
            return moved == 0 and db == 0
        return (moved == 0 and db in (da, 0)) or (moved == da and db in (da, 0))
    if at_landmark:
        if da == 0:
            return db == moved  # stay std, or leave upwards increasing / downwards decreasing
        return moved == da and db == da
    if da == 0:
        return moved == 0
    if semantics == "kuipers":  # time-point -> interval: an interval value keeps moving
        return moved == 0 and db == da
    return moved in (0, da) and db in (da, 0)


def _relative(res: list[Fraction]) -> list[Fraction]:
    """Resolutions of one dimension as exact multiples of the first: 0.1 deg and 1 deg are 1 : 10, which
    their SI values (times pi / 180, as floats) only approximate."""
    return [Fraction(float(r / res[0])).limit_denominator(10**6) for r in res]


def _resolutions(model: CompiledModel) -> list[Fraction]:
    """Each quantity's resolution in SI units, as an exact fraction (section 9.2's integer forms)."""
    return [Fraction(q.resolution * f).limit_denominator(10**9)
            for q, f in zip(model.quantities, model.si_factors, strict=True)]


def _witness_ok(plan_model: CompiledModel, states: list[tuple[V, ...]], witnesses: list[tuple[int, ...]],
                active: list[list[C.Constraint]], res: list[Fraction]) -> None:
    for i, (state, w) in enumerate(zip(states, witnesses, strict=True)):
        for q in plan_model.quantities:
            lo, hi = q.bounds(state[q.index][0])
            if not lo <= w[q.index] <= hi:
                raise _Broken("witness", i, f"{q.name} = {w[q.index]} is outside its magnitude "
                                            f"{q.label(state[q.index][0])} ([{lo}, {hi}] units)")
        for con in active[i]:
            if isinstance(con, C.Sum):
                rx, ry, rz = _relative([res[r[1]] for r in (con.x, con.y, con.z)])
                x, y, z = (w[con.x[1]] * rx, w[con.y[1]] * ry, w[con.z[1]] * rz)
                if abs(z - x - y) > rx + ry:
                    raise _Broken("witness", i, f"{con.text} does not hold for the witness values")
            elif isinstance(con, C.Minus):
                rx, ry = _relative([res[r[1]] for r in (con.x, con.y)])
                if abs(w[con.x[1]] * rx + w[con.y[1]] * ry) > rx:
                    raise _Broken("witness", i, f"{con.text} does not hold for the witness values")
            elif isinstance(con, C.Function):
                forms = con.envelope_at(state[con.x[1]][0])
                if any(a * w[con.x[1]] + b * w[con.y[1]] > c for a, b, c in forms):
                    raise _Broken("witness", i, f"{con.text}: the witness values leave the function's envelope")
            elif isinstance(con, C.Mult):
                wx, wy, wz = (w[r[1]] for r in (con.x, con.y, con.z))
                rx, ry, rz = (res[r[1]] for r in (con.x, con.y, con.z))
                if abs(wz * rz - wx * rx * wy * ry) > rx * ry * (abs(wx) + abs(wy)) + rz:
                    raise _Broken("witness", i, f"{con.text} does not hold for the witness values")
    for i in range(1, len(states)):
        for q in plan_model.quantities:
            a, b = witnesses[i - 1][q.index], witnesses[i][q.index]
            dirs = {states[i - 1][q.index][1], states[i][q.index][1]}
            wrong = (dirs == {0} and a != b) or (1 in dirs and -1 not in dirs and b < a) or \
                    (-1 in dirs and 1 not in dirs and b > a)
            if wrong:
                raise _Broken("witness", i, f"{q.name} goes from {a} to {b}, against its directions")
        for con in active[i]:
            if not any(_same_pair(con, other) for other in active[i - 1]):
                continue
            if isinstance(con, C.Constant) and witnesses[i - 1][con.x[1]] != witnesses[i][con.x[1]]:
                raise _Broken("witness", i, f"{con.text} enforced in both states but the witness changed")
            if isinstance(con, C.Monotone):
                dx = witnesses[i][con.x[1]] - witnesses[i - 1][con.x[1]]
                dy = witnesses[i][con.y[1]] - witnesses[i - 1][con.y[1]]
                if dx * dy * con.sign < 0:
                    raise _Broken("witness", i, f"{con.text}: the witnesses change in the wrong order")


def _same_pair(a: C.Constraint, b: C.Constraint) -> bool:
    if isinstance(a, C.Monotone) and isinstance(b, C.Monotone):
        return (a.x[1], a.y[1], a.sign) == (b.x[1], b.y[1], b.sign)
    return isinstance(a, C.Constant) and isinstance(b, C.Constant) and a.x[1] == b.x[1]


def _check(problem: Problem, states: list[tuple[V, ...]], witnesses: list[tuple[int, ...]] | None,
           reach_goal: bool = True) -> None:
    model = problem.model
    active_all: list[list[C.Constraint]] = []
    sometime_seen = [False] * len(problem.sometime)
    for i, state in enumerate(states):
        prev = states[i - 1] if i > 0 else None
        for q in model.quantities:
            mag, d = state[q.index]
            if not (0 <= mag <= q.top) or not q.reachable(mag) or (q.discrete and d != 0):
                raise _Broken("magnitude", i, f"{q.name} cannot be {q.label(mag) if 0 <= mag <= q.top else mag}"
                                              f"/{K.DIR_NAMES[d]}")
        active: list[C.Constraint] = []
        for rule in model.rules:
            if _cond(rule.when, state, None):
                for con in rule.constraints:
                    if not _constraint_ok(con, state, None):
                        raise _Broken("constraint", i, f"rule {rule.name!r}: {con.text} does not hold")
                    active.append(con)
        if prev is not None:
            if problem.semantics == "bratko" and state == prev:
                raise _Broken("transition", i, "the state repeats its predecessor (no stutter)")
            for q in model.quantities:
                if not _step_ok(prev[q.index], state[q.index], q, problem.semantics, (i - 1) % 2 == 0):
                    raise _Broken("transition", i, f"{q.name} cannot move from "
                                  f"{q.label(prev[q.index][0])}/{K.DIR_NAMES[prev[q.index][1]]} to "
                                  f"{q.label(state[q.index][0])}/{K.DIR_NAMES[state[q.index][1]]}")
            for rule in model.transition_rules:
                if _cond(rule.when, state, prev):
                    for con in rule.constraints:
                        if not _constraint_ok(con, state, prev):
                            raise _Broken("constraint", i, f"transition rule {rule.name!r}: {con.text} does not hold")
                        if all(step == 0 for step, _ in con.refs):
                            active.append(con)
        for region in model.forbidden:
            if _cond(region.when, state, None):
                raise _Broken("forbidden", i, f"the state is in forbidden region {region.name!r}")
        for cond in problem.never:
            if _cond(cond, state, None):
                raise _Broken("path", i, f"never({cond.text}) is broken")
        for cond in problem.always:
            if not _cond(cond, state, None):
                raise _Broken("path", i, f"always({cond.text}) is broken")
        for k, cond in enumerate(problem.sometime):
            sometime_seen[k] |= _cond(cond, state, None)
        goal_here = all(vs.contains(*state[q]) for q, vs in problem.goal.items()) and all(sometime_seen) and (
            problem.semantics == "bratko" or i % 2 == 0)
        if goal_here and i < len(states) - 1:
            raise _Broken("goal", i, "the goal already holds here: a plan ends at the first goal state")
        active_all.append(active)
    for q, vs in problem.initial.items():
        if not vs.contains(*states[0][q]):
            raise _Broken("initial", 0, f"{model.quantities[q].name} does not match the initial state")
    last = len(states) - 1
    if reach_goal and not all(vs.contains(*states[last][q]) for q, vs in problem.goal.items()):
        raise _Broken("goal", last, "the last state does not satisfy the goal")
    if reach_goal and not all(sometime_seen):
        raise _Broken("path", last, "a sometime condition never held")
    if reach_goal and problem.semantics == "kuipers" and last % 2 == 1:
        raise _Broken("goal", last, "under kuipers a plan ends on a time-point (an even state index)")
    res = _resolutions(model)
    if witnesses is None and problem.quantitative:
        try:
            witnesses = find_witnesses(model, states, active_all, res)
        except Undecided as exc:  # not shown valid, so not VALID; but not shown to have none either
            raise _Broken("witness", None, f"undecided: {exc}, so the states' witnesses are neither found nor "
                                           "ruled out") from exc
        if witnesses is None:
            low = {q.name: search_bounds(q) for q in model.quantities}
            raise _Broken("witness", None, "the problem is quantitative and no witness values fit these states "
                                           "(the validator searched each quantity within its known values "
                                           f"extended by {REACH} spans: {_ranges(low)})")
    if witnesses is not None:
        _witness_ok(model, states, witnesses, active_all, res)


def _ranges(bounds: dict[str, tuple[int, int]], most: int = 3) -> str:
    shown = [f"{n} [{lo}, {hi}]" for n, (lo, hi) in list(bounds.items())[:most]]
    return ", ".join(shown) + (", ..." if len(bounds) > most else "")




def validate_states(problem: Problem, states: list[tuple[V, ...]],
                    witnesses: list[tuple[int, ...]] | None = None, *, reach_goal: bool = True) -> Verdict:
    """Check a state sequence (and its witnesses) against ``problem``; for a quantitative problem without
    witnesses the validator searches for them. ``reach_goal`` False checks a trajectory that need not end in
    the goal (a closest approach)."""
    try:
        _check(problem, states, witnesses, reach_goal)
    except _Broken as broken:
        return broken.verdict
    return Verdict(True)


def validate_plan(problem: Problem, plan: Plan | dict[str, Any], *, reach_goal: bool = True) -> Verdict:
    """VALID, or INVALID with the first broken rule. Accepts a Plan or a plan file's JSON.

    Everything is judged against ``problem``: the semantics and the numeric layer are the problem's, and
    every field of the plan (its header, actions and ranges, witnesses, boxes, the other plans of ``--all``)
    must agree with the problem and with the plan's own states."""
    if isinstance(plan, Plan):
        data, parameters = plan.to_dict(), plan.model.parameters
    elif isinstance(plan, dict):
        data, parameters = plan, None
    else:
        return Verdict(False, "format", None, "not a plan: give a Plan or a plan file's JSON")
    try:
        _check_header(problem, data, parameters, reach_goal)
        states = states_from_dict(problem.model, data)
        witnesses = _table(problem.model, data, "witnesses", len(states), _integer)
        bounds = _table(problem.model, data, "bounds", len(states), _box_row)
        _check_boxes(problem.model, states, bounds, witnesses)
        _check(problem, states, witnesses, reach_goal)
        _check_actions(problem.model, data, states, witnesses, bounds)
        _check_other_plans(problem, data, len(states) - 1)
    except _Broken as broken:
        return broken.verdict
    return Verdict(True)


# --- the plan file's own fields ----------------------------------------------------------------
FIELDS = frozenset({"format", "version", "model", "scenario", "set", "semantics", "quantitative", "status",
                    "length", "time_steps", "quantities", "states", "actions", "bounds", "witnesses", "stats",
                    "validation", "all_plans", "provenance"})
PLAN_STATUSES = frozenset({Status.SOLVED_OPTIMALLY.value, Status.SOLVED_SATISFICING.value})


def _header(field: str, message: str) -> _Broken:
    return _Broken("header", None, f"{field}: {message}")


def _check_header(problem: Problem, data: dict[str, Any], parameters: dict[str, Any] | None,
                  reach_goal: bool) -> None:
    """Every field a plan file states about itself must be true of ``problem`` and of its states."""
    model = problem.model
    if not isinstance(data.get("states"), list) or not data["states"]:
        raise _Broken("format", None, "not a plan: a plan file's JSON is a mapping with a list of \"states\"")
    if data.get("model") != model.name:
        raise _Broken("format", None, f"the plan is for model {data.get('model')!r}, not {model.name!r}")
    unknown = sorted(str(k) for k in data if k not in FIELDS)
    if unknown:
        raise _header(unknown[0], "not a field of a cpqplan plan")
    if data.get("format") != FORMAT or data.get("version") != VERSION:
        raise _header("format", f"not a cpqplan plan of version {VERSION} (\"format\": \"{FORMAT}\")")
    expected = {
        "scenario": problem.scenario,
        "semantics": problem.semantics,
        "quantitative": problem.quantitative,
        "length": len(data["states"]) - 1,
        "time_steps": (len(data["states"]) - 1) // 2 if problem.semantics == "kuipers" else None,
        "quantities": [q.name for q in model.quantities],
    }
    if data.get("scenario") is None:  # a plan made from a problem of no name (by hand, or in Python)
        del expected["scenario"]
    for field, value in expected.items():
        given = data.get(field)
        if given != value or type(given) is not type(value):
            raise _header(field, f"the plan says {given!r}, the problem (or the plan's states) {value!r}")
    status = data.get("status")
    if status is not None and (not isinstance(status, str) or status not in {s.value for s in Status}):
        raise _header("status", f"{status!r} is not a planner status")
    if reach_goal and status is not None and status not in PLAN_STATUSES:
        raise _header("status", f"{status} says the plan does not reach the goal")
    for field, kind in (("stats", dict), ("validation", dict), ("all_plans", list), ("actions", list),
                        ("provenance", dict)):
        if field in data and not isinstance(data[field], kind):
            raise _header(field, f"must be a {kind.__name__}")
    _check_parameters(problem, data.get("set", {}), parameters)


def _check_parameters(problem: Problem, given: Any, parameters: dict[str, Any] | None) -> None:
    """The parameter values the plan was made with must be the problem's."""
    if parameters is None:
        if not isinstance(given, dict) or not all(isinstance(v, str | int | float) and not isinstance(v, bool)
                                                  for v in given.values()):
            raise _header("set", "must map parameter names to values")
        try:
            parameters = compile_model(problem.model.spec, given, source=problem.model.source).parameters
        except CpqplanError as exc:
            raise _header("set", f"the plan's parameters do not fit the model: {exc.reason}") from exc
    for name, value in problem.model.parameters.items():
        mine = parameters.get(name)
        if mine is None or not _same_quantity(mine, value):
            raise _header("set", f"the plan was made with {name} = {mine}, the problem has {value}")


def _same_quantity(a: Any, b: Any) -> bool:
    try:
        x, y = a.to_base_units().magnitude, b.to_base_units().magnitude
    except Exception:  # pint: dimensions differ
        return False
    return math.isclose(x, y, rel_tol=1e-9, abs_tol=1e-12) or (math.isnan(x) and math.isnan(y))


def _table(model: CompiledModel, data: dict[str, Any], field: str, rows: int, read: Any) -> list[tuple] | None:
    """``witnesses`` or ``bounds``: absent, or one row per state naming every quantity."""
    table = data.get(field)
    if table is None:
        return None
    if not isinstance(table, list) or len(table) != rows:
        raise _Broken("format", None, f"{field}: there must be one row per state ({rows})")
    out = []
    for i, row in enumerate(table):
        if not isinstance(row, dict) or set(row) != set(model.index):
            raise _Broken("format", i, f"{field}: a row must name every quantity of the model, and only those")
        try:
            out.append(tuple(read(row[q.name]) for q in model.quantities))
        except (TypeError, ValueError) as exc:
            raise _Broken("format", i, f"{field}: {exc}") from exc
    return out


def _integer(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{value!r} is not a whole number of resolution units")
    return value


def _box_row(value: Any) -> tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise ValueError(f"{value!r} is not a pair [low, high]")
    lo, hi = (-math.inf if value[0] is None else _integer(value[0]), math.inf if value[1] is None
              else _integer(value[1]))
    if lo > hi:
        raise ValueError(f"the box {value!r} is empty")
    return lo, hi


def _check_boxes(model: CompiledModel, states: list[tuple[V, ...]], bounds: list[tuple] | None,
                 witnesses: list[tuple[int, ...]] | None) -> None:
    """A box lies within its magnitude's bounds and holds the witness, when both are given."""
    for i, box in enumerate(bounds or ()):
        for q, (lo, hi) in zip(model.quantities, box, strict=True):
            mlo, mhi = q.bounds(states[i][q.index][0])
            if lo < mlo or hi > mhi:
                raise _Broken("witness", i, f"the box of {q.name} [{lo}, {hi}] leaves its magnitude "
                                            f"{q.label(states[i][q.index][0])} ([{mlo}, {mhi}] units)")
            if witnesses is not None and not lo <= witnesses[i][q.index] <= hi:
                raise _Broken("witness", i, f"{q.name} = {witnesses[i][q.index]} lies outside its box")


def _check_actions(model: CompiledModel, data: dict[str, Any], states: list[tuple[V, ...]],
                   witnesses: list[tuple[int, ...]] | None, bounds: list[tuple] | None) -> None:
    """The actions (and their numeric ranges) are recomputed from the states and compared."""
    if "actions" not in data:
        raise _header("actions", "missing")
    plan = Plan(model, states, witnesses=witnesses, bounds=bounds)
    expected = plan.to_dict()["actions"]
    given = data["actions"]
    for k in range(max(len(given), len(expected))):
        mine = given[k] if k < len(given) else None
        if k >= len(expected) or mine != expected[k]:
            want = expected[k] if k < len(expected) else "no such action"
            raise _Broken("action", None, f"action {k + 1}: the plan says {mine!r}, its states give {want!r}")


def _check_other_plans(problem: Problem, data: dict[str, Any], length: int) -> None:
    """``--all``'s other plans of the minimal length are plans of the problem too."""
    for k, labelled in enumerate(data.get("all_plans") or ()):
        if not isinstance(labelled, list) or len(labelled) != length + 1:
            raise _Broken("format", None, f"all_plans[{k}]: not a list of {length + 1} states")
        try:
            _check(problem, states_from_dict(problem.model, {"states": labelled}), None, True)
        except _Broken as broken:
            raise _Broken(broken.verdict.kind, broken.verdict.state,
                          f"all_plans[{k}]: {broken.verdict.message}") from None

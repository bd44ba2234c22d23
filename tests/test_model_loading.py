"""Loading models: schema and semantic checks with file/field/reason, units, extends, round trip."""

from __future__ import annotations

import math
import pickle

import pytest

import cpqplan
from cpqplan import rules
from cpqplan.errors import ModelError, ProblemError

TANK = """
name: tank
parameters:
  height: 2 m
quantities:
  level:
    landmarks: [zero: 0, top: height, inf]
    unit: cm
  inflow:
    landmarks: [zero: 0, inf]
    unit: cm/s
rules:
  - name: fill
    constraints:
      - deriv(level, inflow)
scenarios:
  up:
    initial: {level: zero/inc}
    goal: {level: top}
"""


def test_landmark_expressions_convert_units(write_model):
    model = cpqplan.load_model(write_model(TANK))
    assert model.quantity("level").values == (0.0, 200.0, None)
    assert model.quantity("level").grid(1) == 200
    tall = cpqplan.load_model(write_model(TANK), {"height": "350cm"})
    assert tall.quantity("level").values[1] == 350.0


def test_malformed_yaml_names_file_and_line(write_model):
    path = write_model("name: x\nquantities: [a, b\n")
    with pytest.raises(ModelError) as err:
        cpqplan.load_model(path)
    assert str(path) in err.value.message() and "line" in err.value.message()
    assert err.value.exit_code == 3


def test_schema_errors_are_all_listed_with_field_paths(write_model):
    path = write_model("""
        name: bad
        quantities:
          x: {landmarks: [a], unit: cm}
          y: {landmarks: [a, b], colour: red}
        """)
    with pytest.raises(ModelError) as err:
        cpqplan.load_model(path)
    text = err.value.message()
    assert "quantities.x.landmarks" in text and "at least 2" in text
    assert "quantities.y.colour" in text and "Extra inputs" in text


def test_unknown_quantity_in_rule(write_model):
    path = write_model(TANK.replace("deriv(level, inflow)", "M+(level, outflow)"))
    expected = r"rules\[0\]\(fill\)\.constraints\[0\] M\+\(level, outflow\): unknown quantity 'outflow'"
    with pytest.raises(ModelError, match=expected):
        cpqplan.load_model(path)


def test_unknown_landmark_in_precondition(write_model):
    path = write_model(TANK.replace("- name: fill", "- name: fill\n    when: level in [zero, rim]"))
    with pytest.raises(ModelError, match=r"rules\[0\]\(fill\)\.when: .*no landmark 'rim'"):
        cpqplan.load_model(path)


def test_unordered_landmarks(write_model):
    path = write_model(TANK.replace("[zero: 0, top: height, inf]", "[zero: 0, top: -height, inf]"))
    expected = r"quantities.level.landmarks: values are not increasing: zero = 0 but top = -200"
    with pytest.raises(ModelError, match=expected):
        cpqplan.load_model(path)


def test_too_coarse_resolution_is_rejected(write_model):
    path = write_model(TANK.replace("unit: cm\n  inflow", "unit: cm\n    resolution: 2 m\n  inflow"))
    with pytest.raises(ModelError, match=r"too coarse.*between zero and top"):
        cpqplan.load_model(path)


@pytest.mark.parametrize("old,new,reason", [
    ("[zero: 0, inf]\n    unit: cm/s", "[low: 1, inf]\n    unit: cm/s", "needs a zero landmark on 'inflow'"),
    ("deriv(level, inflow)", "sum(level, inflow)", "sum takes 3 arguments, got 2"),
    ("deriv(level, inflow)", "wobble(level, inflow)", "unknown constraint kind 'wobble'"),
    ("- deriv(level, inflow)", "- M+(level, inflow): [[zero, zero, zero]]", "has 2 landmarks"),
    ("- deriv(level, inflow)", "- M+(level, inflow): [[top, nowhere]]", "quantity 'inflow' has no landmark 'nowhere'"),
    ("- deriv(level, inflow)", "- sum(level, inflow, level)", "must share a dimension"),
], ids=["deriv_needs_zero", "sum_arity", "unknown_kind", "corr_width", "corr_names", "sum_units"])
def test_bad_constraints_are_named(write_model, old, new, reason):
    with pytest.raises(ModelError, match=reason):
        cpqplan.load_model(write_model(TANK.replace(old, new)))


def test_unknown_parameter_override(write_model):
    with pytest.raises(ModelError, match=r"set.width: unknown parameter \(parameters: height\)"):
        cpqplan.load_model(write_model(TANK), {"width": "3 m"})
    with pytest.raises(ModelError, match=r"set.height: 3.0 kg cannot be converted to m"):
        cpqplan.load_model(write_model(TANK), {"height": "3 kg"})


def test_unsafe_expression_is_refused(write_model):
    path = write_model(TANK.replace("top: height", "top: __import__('os').getcwd()"))
    with pytest.raises(ModelError, match=r"landmarks\[1\]\(top\)"):
        cpqplan.load_model(path)


def test_extends_adds_and_overrides(write_model):
    write_model(TANK, "base.yaml")
    path = write_model("""
        extends: base.yaml
        name: tall_tank
        parameters:
          height: 5 m
        rules:
          - name: drain
            constraints: [constant(inflow)]
        """, "child.yaml")
    model = cpqplan.load_model(path)
    assert model.name == "tall_tank"
    assert model.quantity("level").values[1] == 500.0
    assert [r.name for r in model.rules] == ["fill", "drain"]


def test_extends_cycle_is_an_error(write_model):
    write_model("extends: b.yaml\nname: a\n", "a.yaml")
    path = write_model("extends: a.yaml\nname: b\n", "b.yaml")
    with pytest.raises(ModelError, match="cycle"):
        cpqplan.load_model(path)


def test_python_api_round_trips_through_yaml(tmp_path):
    model = cpqplan.Model(
        name="api",
        parameters={"h": "1 m"},
        quantities=[cpqplan.Quantity(name="x", landmarks=["zero", {"top": "h"}, "inf"], unit="cm"),
                    cpqplan.Quantity(name="v", landmarks=["minf", {"zero": 0}, "inf"], unit="cm/s")],
        rules=[rules.rule("move", rules.deriv("x", "v"), when="x in [zero, top)"),
               rules.rule("rim", rules.constant("v", "zero"), when="x = top")],
        scenarios={"go": cpqplan.Scenario(initial={"x": "zero/inc"}, goal={"x": "top"})},
    )
    text = cpqplan.dump_yaml(model)
    path = tmp_path / "api.yaml"
    path.write_text(text)
    again = cpqplan.load_spec(path)
    assert again == model
    result = cpqplan.plan(cpqplan.load_problem(path, "go"))
    assert result.status is cpqplan.Status.SOLVED_OPTIMALLY and result.plan.length == 2


def test_inconsistent_initial_state_names_the_constraint(write_model):
    path = write_model(TANK.replace("initial: {level: zero/inc}", "initial: {level: zero/inc, inflow: zero/std}"))
    problem = cpqplan.load_problem(path, "up")
    with pytest.raises(ProblemError, match=r"rule 'fill': deriv\(level, inflow\)"):
        cpqplan.plan(problem)


def test_goal_with_missing_landmark(write_model):
    path = write_model(TANK.replace("goal: {level: top}", "goal: {level: brim}"))
    with pytest.raises(ProblemError, match=r"scenarios.up.goal.level: quantity 'level' has no landmark 'brim'"):
        cpqplan.load_problem(path, "up")


def test_goal_on_unknown_quantity_and_bad_direction(write_model):
    path = write_model(TANK.replace("goal: {level: top}", "goal: {depth: top}"))
    with pytest.raises(ProblemError, match="unknown quantity 'depth'"):
        cpqplan.load_problem(path, "up")
    path = write_model(TANK.replace("goal: {level: top}", "goal: {level: top/up}"))
    with pytest.raises(ProblemError, match="unknown direction 'up'"):
        cpqplan.load_problem(path, "up")


def test_goal_on_infinite_landmark(write_model):
    path = write_model(TANK.replace("goal: {level: top}", "goal: {level: inf}"))
    with pytest.raises(ProblemError, match="no reachable magnitude"):
        cpqplan.load_problem(path, "up")


NAMED = """
name: named
conditions:
  beyond_b: x > b
  fast_beyond: beyond_b and dir(x) = inc
%s
quantities:
  v: {landmarks: [minf, zero: 0, inf], unit: m/s, control: true}
  x: {landmarks: [a: 0, b: 10, c: 20], unit: m}
rules:
  - {name: move, constraints: ["deriv(x, v)"]}
  - name: no_turning_back
    transition: true
    when: prev.fast_beyond
    constraints: [{require: "next.beyond_b"}]
scenarios:
  go: {initial: {x: a/std, v: zero/std}, goal: {x: c}}
"""


def test_named_conditions_expand_in_state_and_transition_rules(write_model):
    model = cpqplan.load_model(write_model(NAMED % ""))
    cond = model.condition("fast_beyond")
    b = model.quantity("x").landmark_index("b")
    assert cond.holds(lambda step, q: (2 * b + 1, 1) if q == 1 else (0, 0))
    assert not cond.holds(lambda step, q: (2 * b + 1, 0) if q == 1 else (0, 0))
    assert model.transition_rules[0].when.refs() == frozenset({(-1, 1)})  # prev.fast_beyond reads prev.x


@pytest.mark.parametrize("extra,field,reason", [
    ("  loop: loop or x = a", "conditions.loop", "cycle"),
    ("  bad: y > b", "conditions.bad", "unknown quantity 'y'"),
    ("  worse: y", "conditions.worse", "unknown quantity or named condition 'y'"),
    ("  x: x > b", "conditions.x", "share a quantity's name"),
    ("  odd: prev.x > b", "conditions.odd", "bare quantities"),
])
def test_named_condition_errors_name_the_field(write_model, extra, field, reason):
    with pytest.raises(ModelError) as err:
        cpqplan.load_model(write_model(NAMED % extra))
    assert any(field in d and reason in d for d in err.value.details), err.value.details


@pytest.mark.parametrize(("expr", "fast"), [("F * sin(phi)", True), ("F * cos(phi) - 2 * cm", True),
                                            ("5", False)])
def test_function_expressions_evaluate_on_floats_only_where_they_agree_with_units(expr, fast):
    """The float form of a declared function (parsed once, SI floats) replaces the unit-checked one only
    where both give the same values; "5" means 5 cm with units but 5 m on SI floats."""
    from cpqplan.expressions import FloatFunction
    from cpqplan.model.compiled import _function_of
    from cpqplan.model.quantity import Quantity
    from cpqplan.units import parse_quantity

    phi = Quantity(name="phi", landmarks=("m90", "zero", "p90"), values=(-90.0, 0.0, 90.0), unit="deg",
                   resolution=1.0)
    h = Quantity(name="h", landmarks=("mF", "zero", "F"), values=(-30.0, 0.0, 30.0), unit="cm", resolution=0.1)
    params = {"F": parse_quantity("30 cm")}
    f = _function_of(expr, phi, h, params)
    assert isinstance(f, FloatFunction) is fast
    assert pickle.loads(pickle.dumps(f))(40.0) == f(40.0)  # compiled models go to worker processes
    expected = {"F * sin(phi)": 30 * math.sin(math.radians(40)),
                "F * cos(phi) - 2 * cm": 30 * math.cos(math.radians(40)) - 2, "5": 5.0}[expr]
    assert f(40.0) == pytest.approx(expected, rel=1e-12)


def test_a_problem_records_the_parameters_its_model_was_compiled_with(write_model):
    path = write_model(TANK.replace("  up:\n", "  up:\n    set: {height: 3 m}\n"))
    problem = cpqplan.load_problem(path, "up")
    assert dict(problem.overrides) == {"height": "3 m"} and problem.model.quantity("level").values[1] == 300.0
    spec = cpqplan.load_spec(path)
    with pytest.raises(ProblemError, match=r"scenarios.up.set: the model was compiled without the scenario's "
                                           r"parameters \(height\)"):
        cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["up"])
    built = cpqplan.build_problem(cpqplan.compile_model(spec, {"height": "3 m"}), spec.scenarios["up"])
    assert cpqplan.solve(built, workers=1).plan.overrides == {"height": "3 m"}


def test_a_name_given_twice_is_an_error_in_yaml_and_in_python(write_model):
    twice = "  level:\n    landmarks: [zero: 0, inf]\n    unit: cm\n  inflow:\n"
    path = write_model(TANK.replace("  inflow:\n", twice))
    with pytest.raises(ModelError, match=r"line \d+, column \d+: malformed YAML: the key 'level' is given twice"):
        cpqplan.load_model(path)
    q = cpqplan.Quantity(name="x", landmarks=[{"a": 0}, {"b": 1}], unit="K")
    with pytest.raises(ValueError, match="the name 'x' is given twice"):
        cpqplan.Model(name="m", quantities=[q, q])
    with pytest.raises(ValueError, match="Ellipsis is not a record with a name"):
        cpqplan.Model(name="m", quantities=[q, ...])

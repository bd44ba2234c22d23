"""Hostile input never reaches a traceback: every bad file, value or size answers with its documented exit
code and a message naming the file and the field (issue 32, items 3, 5 and 6; README, "Limits").

The concrete cases come first, one parametrised test per kind; then property-based tests feed random bytes,
random YAML trees and random plan JSON to the loader, the validator and the command line, which may only
answer with a cpqplan error (a documented exit code) and may write nothing but the output asked for.
"""

from __future__ import annotations

import json
import os
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import cpqplan
from conftest import MODELS
from cpqplan.errors import ArgumentError, CpqplanError, ModelError, PlanFileError, ProblemError
from cpqplan.generators import MAX_TANKS, tanks
from cpqplan.importers.aspqsim import import_aspqsim
from cpqplan.jsonfile import MAX_JSON_BYTES, MAX_NESTING, MIB, read_text
from cpqplan.model.loader import MAX_MODEL_BYTES, read_yaml
from cpqplan.plan import read_plan_file
from cpqplan.validate import validate_plan
from test_cli_files import run, text

TUB = (MODELS / "bathtub.yaml").read_text()
# a valid plan of the bathtub's fill scenario (`cpqplan plan bathtub -o ...`, its stats left out), to mutate
PLAN = Path(__file__).parent / "corpus" / "hostile" / "bathtub_fill_plan.json"
TOP = "top: tub_height"  # the landmark value the expression cases replace
MODEL_EXIT, PROBLEM_EXIT, PLAN_FILE_EXIT = ModelError.exit_code, ProblemError.exit_code, PlanFileError.exit_code
# what a command may answer with: README, "Exit codes"; 16 (INTERNAL_ERROR) is a defect, 1 an escaped exception
DOCUMENTED_EXITS = {0, 2, 3, 4, 5, 6, 8, 10, 11, 12, 13, 14, 15}
FAST = settings(max_examples=50, deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


def tub(old: str, new: str) -> str:
    """The bathtub model with one piece of text replaced (which must be there)."""
    assert old in TUB
    return TUB.replace(old, new)


def model_error(path: Path) -> ModelError:
    with pytest.raises(ModelError) as caught:
        cpqplan.load_problem(path, "fill_to_top")
    return caught.value


# --- bytes that are not UTF-8 text, files that are not files, sizes beyond the limits -------------------
UNDECODABLE = {
    "binary": b"\x7fELF\x02\x01\x01\x00\x00\x00",
    "latin-1": "name: x\ndoc: café\n".encode("latin-1"),
    "utf-16 with BOM": "name: x\n".encode("utf-16"),
    "utf-16 without BOM": "name: x\n".encode("utf-16-le"),
    "utf-16 big-endian, BOM": b"\xfe\xff" + "name: x\n".encode("utf-16-be"),
}


@pytest.mark.parametrize("kind", sorted(UNDECODABLE))
@pytest.mark.parametrize("command,code", [(("plan", "{path}"), MODEL_EXIT),
                                          (("validate", "bathtub", "{path}"), PLAN_FILE_EXIT),
                                          (("plan", "bathtub", "--problem", "{path}"), PROBLEM_EXIT)])
def test_undecodable_bytes_are_an_input_error_naming_file_and_line(tmp_path, kind, command, code):
    path = tmp_path / "input.txt"
    path.write_bytes(UNDECODABLE[kind])
    result = run(*[part.format(path=path) for part in command])
    assert result.exit_code == code
    assert f"{path}: line " in text(result) and ("not UTF-8 text" in text(result) or "NUL bytes" in text(result))


def test_a_byte_order_mark_before_utf8_text_is_read(tmp_path):
    path = tmp_path / "tub.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + TUB.encode())
    assert cpqplan.load_model(path).name == "bathtub"


@contextmanager
def fifo(tmp_path: Path) -> Iterator[Path]:
    path = tmp_path / "fifo.yaml"
    os.mkfifo(path)
    yield path


@pytest.mark.parametrize("command,code,reason", [
    (("plan", "/dev/zero"), MODEL_EXIT, f"larger than {MAX_MODEL_BYTES // MIB} MiB"),
    (("validate", "bathtub", "/dev/zero"), PLAN_FILE_EXIT, f"larger than {MAX_JSON_BYTES // MIB} MiB"),
    (("plan", "{fifo}"), MODEL_EXIT, "must be a YAML mapping"),
    (("validate", "bathtub", "{fifo}"), PLAN_FILE_EXIT, "not valid JSON"),
    (("plan", "{dir}"), MODEL_EXIT, "cannot read the file: it is a folder"),
    (("validate", "bathtub", "{dir}"), PLAN_FILE_EXIT, "cannot read the plan file: it is a folder"),
])
def test_a_device_fifo_or_folder_is_answered_at_once(tmp_path, command, code, reason):
    """A FIFO nobody writes to reads as empty instead of blocking; /dev/zero stops at the limit."""
    with fifo(tmp_path) as path:
        args = [part.format(fifo=path, dir=tmp_path) for part in command]
        outcome: dict[str, Any] = {}
        worker = threading.Thread(target=lambda: outcome.update(result=run(*args)), daemon=True)
        worker.start()
        worker.join(30)
        assert not worker.is_alive(), "the command still reads"
    result = outcome["result"]
    assert result.exit_code == code
    assert reason in text(result) and args[-1] in text(result)


def test_a_fifo_with_a_writer_is_read_to_its_end(tmp_path):
    """What the writer wrote before it closed is read (another reader holds the FIFO open meanwhile)."""
    with fifo(tmp_path) as path:
        holder = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
        writer = os.open(path, os.O_WRONLY)
        os.write(writer, TUB.encode())
        os.close(writer)
        try:
            assert cpqplan.load_model(path).name == "bathtub"
        finally:
            os.close(holder)


@pytest.mark.parametrize("limit,read,error,what", [
    (MAX_MODEL_BYTES, read_yaml, ModelError, "the file"),
    (MAX_MODEL_BYTES, lambda p: import_aspqsim(p, p), ModelError, "the file"),
    (MAX_JSON_BYTES, read_plan_file, PlanFileError, "the plan file"),
])
def test_a_file_beyond_the_size_limit_is_refused_before_it_is_parsed(tmp_path, limit, read, error, what):
    path = tmp_path / "big"
    with path.open("wb") as sparse:
        sparse.truncate(limit + 1)
    with pytest.raises(error, match=f"{path}: {what} is larger than {limit // MIB} MiB"):
        read(path)


def test_a_file_at_the_size_limit_is_read(tmp_path):
    path = tmp_path / "tub.yaml"
    path.write_text(TUB)
    assert read_text(path, len(TUB.encode()), ModelError) == TUB
    with pytest.raises(ModelError, match="larger than"):
        read_text(path, len(TUB.encode()) - 1, ModelError)


def test_the_largest_generated_model_fits_well_within_the_model_file_limit():
    per_tank = len(cpqplan.dump_yaml(tanks(40))) / 40
    assert per_tank * MAX_TANKS <= MAX_MODEL_BYTES / 2


# --- nesting ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("depth", [MAX_NESTING + 1, 20_000])
@pytest.mark.parametrize("read,error,wrap", [
    (read_yaml, ModelError, lambda inner: f"name: x\ndoc: {inner}\n"),
    (read_plan_file, PlanFileError, lambda inner: f'{{"format": "cpqplan.plan", "states": {inner}}}'),
])
def test_deep_nesting_is_an_input_error(tmp_path, depth, read, error, wrap):
    """Just beyond the limit (the nesting check) and far beyond it (the parser's own recursion)."""
    path = tmp_path / "deep"
    path.write_text(wrap("[" * depth + "]" * depth))
    with pytest.raises(error, match=f"{path}: the data is nested more than {MAX_NESTING} levels deep"):
        read(path)


def test_nesting_at_the_limit_is_read(tmp_path):
    path = tmp_path / "deep.yaml"
    depth = MAX_NESTING - 1  # inside the top-level mapping
    path.write_text("name: x\ndoc: " + "[" * depth + "]" * depth + "\n")
    assert read_yaml(path)["name"] == "x"


@pytest.mark.parametrize("body", ["name: &a [*a]", "name: x\nquantities: &q {x: *q}",
                                  "a: &b [1, 2]\nc: [*b, *b, *b]\nd: &e [*b, *e]"])
def test_a_yaml_alias_that_contains_itself_is_a_model_error(tmp_path, body):
    path = tmp_path / "cycle.yaml"
    path.write_text(body + "\n")
    with pytest.raises(ModelError, match=f"{path}: (the data contains itself|.*unconstructable recursive node)"):
        read_yaml(path)


def test_shared_yaml_aliases_are_measured_once(tmp_path):
    """A billion-laughs file is linear to measure: each alias level is the same list."""
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9)}]" for i in range(1, 30)]
    path = tmp_path / "laughs.yaml"
    path.write_text("\n".join(lines) + "\n")
    assert len(read_yaml(path)) == 30


# --- expressions that are not finite real numbers --------------------------------------------------------
@pytest.mark.parametrize("value,reason", [
    ("1/0", "division by zero"),
    ("tub_height / (tub_height - 50 * cm)", "division by zero"),
    ("1 cm / 0", "unknown unit"),
    ("50 * cm; 3", "is not one expression"),
    ("x = 50", "is not one expression"),
    ("\"'a' * 1000000000\"", "is not a number or a quantity"),
    ("+".join(["cm"] * 5000), "nested too deeply"),
    ("sqrt(-1) * cm", "a root of a negative number is not a real number"),
    ("(-8) ** (1/3) * cm", "a root of a negative number is not a real number"),
    ("abs((-1) ** 0.5) * cm", "a root of a negative number is not a real number"),
    ("1e300 cm", "resolution units from zero"),
    ("1e15 cm", "resolution units from zero"),
    ("10**10**10", "exponent too large"),
    ("(10**100)**100 * cm", "Numerical result out of range"),
    ("1e400 cm", "is not a finite number"),
    ("1e308*10*cm", "is not a finite number"),
    ("1e308 * 10 * cm", "is not a finite number"),
    (".nan", "is not a finite number"),
    ("1" + "0" * 400, "is not a finite number"),
    ("true", "a boolean is not a number"),
    ("[1, 2]", "Input should be"),
])
def test_a_landmark_value_that_is_not_a_finite_number_names_the_landmark(write_model, value, reason):
    error = model_error(write_model(tub(TOP, f"top: {value}")))
    assert error.exit_code == MODEL_EXIT and error.source.endswith("model.yaml")
    assert any(reason in d and "quantities.level.landmarks" in d for d in error.details), error.message()


@pytest.mark.parametrize("old,new,field", [
    ("tub_height: {default: 50 cm}", "tub_height: {default: .nan}", "parameters.tub_height"),
    ("tub_height: {default: 50 cm}", "tub_height: {default: .inf}", "parameters.tub_height"),
    ("tub_height: {default: 50 cm}", "tub_height: {default: -.inf}", "parameters.tub_height"),
    ("tub_height: {default: 50 cm}", "tub_height: {default: 1e999 cm}", "parameters.tub_height"),
    ("tub_height: {default: 50 cm}", "tub_height: {default: true}", "parameters.tub_height.default"),
    ("tub_height: {default: 50 cm}", "tub_height: {default: sqrt(0 - 4) * cm}", "parameters.tub_height"),
    ("capacity: {default: 100 l,", "capacity: {default: 1 l / 0,", "parameters.capacity"),
    ("capacity: {default: 100 l,", "capacity: {default: 100 * l / 0,", "parameters.capacity"),
    ("resolution: 1 mm", "resolution: .nan", "quantities.level.resolution"),
    ("resolution: 1 mm", "resolution: .inf", "quantities.level.resolution"),
    ("resolution: 1 mm", "resolution: 1e-300 mm", "quantities.level.landmarks[1](top)"),
    ("resolution: 1 mm", "resolution: true", "quantities.level.resolution"),
    ("{quantitative: false}", "{quantitative: false, horizon: true}", "scenarios.fill.options.horizon"),
    ("goal: {level: top/std}\n    options", "set: {tub_height: .nan}\n    goal: {level: top/std}\n    options",
     "set.tub_height"),
    ("goal: {level: top/std}\n    options", "set: {tub_height: true}\n    goal: {level: top/std}\n    options",
     "scenarios.fill.set.tub_height"),
])
def test_a_parameter_resolution_or_option_that_is_not_a_number_names_its_field(write_model, old, new, field):
    path = write_model(tub(old, new))
    with pytest.raises(ModelError) as caught:
        cpqplan.load_problem(path, "fill")
    assert caught.value.source == str(path)
    assert any(d.startswith(f"{field}:") for d in caught.value.details), caught.value.message()


def test_a_failed_parameter_is_reported_once_not_at_every_use(write_model):
    error = model_error(write_model(tub("tub_height: {default: 50 cm}", "tub_height: {default: .nan}")))
    assert len(error.details) == 1 and error.details[0].startswith("parameters.tub_height:")


@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf"), True, None, [1], 10**400,
                                   "1e999 cm", "nan", "sqrt(-1) * cm"])
def test_a_library_override_that_is_not_a_finite_number_names_the_parameter(value):
    with pytest.raises(ModelError) as caught:
        cpqplan.load_problem(cpqplan.shipped_model("bathtub"), overrides={"tub_height": value})
    assert caught.value.exit_code == MODEL_EXIT and caught.value.source.endswith("bathtub.yaml")
    assert [d.split(":")[0] for d in caught.value.details] == ["set.tub_height"]


@pytest.mark.parametrize("value", ["nan", "inf", "1e999cm", "sqrt(-1)*cm", "1/0"])
def test_a_set_on_the_command_line_that_is_not_a_finite_number_exits_3(value):
    result = run("plan", "bathtub", "--set", f"tub_height={value}")
    assert result.exit_code == MODEL_EXIT and "bathtub (shipped model)" in text(result)
    assert "set.tub_height:" in text(result)


def test_a_literal_infinite_value_still_marks_the_last_landmark_infinite(write_model):
    """Documented (docs/semantics.md, "Infinite landmarks"): ``.inf`` means what the name ``inf`` means."""
    model = cpqplan.load_model(write_model(tub("[zero: 0, top: tub_height, inf]", "[zero: 0, top: tub_height, "
                                                                                    "hi: .inf]")))
    assert model.quantity("level").infinite(2)


# --- names the state notation cannot carry ----------------------------------------------------------------
BAD_NAMES = ["a..b", "a/b", "a,b", "a b", "[a]", "(a)", "{a}", "a*", "a.b", "1a", "", " a", "a\tb", "ä"]


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_quantity_name_the_notation_cannot_carry_is_a_model_error(write_model, name):
    error = model_error(write_model(tub("  netflow:", f"  {json.dumps(name)}:")))
    assert f"quantities.{name}: {name!r} is not a quantity name" in "\n".join(error.details)


@pytest.mark.parametrize("name", BAD_NAMES)
def test_a_landmark_name_the_notation_cannot_carry_is_a_model_error(write_model, name):
    error = model_error(write_model(tub("[minf, zero: 0, inf]", f"[minf, zero: 0, {json.dumps(name)}]")))
    assert f"quantities.netflow.landmarks[2]: {name!r} is not a landmark name" in "\n".join(error.details)


@pytest.mark.parametrize("name", ["0", "-inf", "+inf", "2.5", "_x", "x_1", "-1"])
def test_a_number_or_a_signed_name_is_a_landmark_name(write_model, name):
    model = cpqplan.load_model(write_model(tub("[minf, zero: 0, inf]", f"[minf, zero: 0, {json.dumps(name)}]")))
    assert model.quantity("netflow").landmarks[2] == name


def test_a_parameter_name_expressions_cannot_name_is_a_model_error(write_model):
    error = model_error(write_model(tub("  inflow_rate:", '  "inflow rate":')))
    assert any(d.startswith("parameters.inflow rate: 'inflow rate' is not a parameter name") for d in error.details)


def test_a_model_with_a_bad_name_never_gets_as_far_as_a_plan(tmp_path, write_model):
    """The issue's case: ``a..b`` used to plan, and then cpqplan rejected its own plan."""
    path = write_model(tub("[zero: 0, top: tub_height, inf]", '[zero: 0, "a..b": tub_height, inf]')
                       .replace("[full, top]", "[full, a..b]"))
    result = run("plan", str(path), "-o", str(tmp_path / "plan.json"))
    assert result.exit_code == MODEL_EXIT and "quantities.level.landmarks[1]: 'a..b'" in text(result)
    assert not (tmp_path / "plan.json").exists()


# --- ASPQSIM files that hold no model ----------------------------------------------------------------------
LANDMARKS = "landmark(x,zero).\nlandmark(x,top).\nadjacent_landmark(x,zero,top).\n"
GOAL = "goal(x,land(top),std).\n"


@pytest.mark.parametrize("db,goals,file,field", [
    ("", GOAL, "db", "qvar"),
    ("% only a comment\n#const n=3.\n", GOAL, "db", "qvar"),
    (LANDMARKS, GOAL, "db", "qvar"),
    ("qvar(x).\n" + LANDMARKS, "", "goals", "goal"),
    ("qvar(x).\n" + LANDMARKS, "% nothing\ninit(x,land(zero),std).\n", "goals", "goal"),
    ("qvar(" + "f(" * 5000 + "x" + ")" * 5000 + ").\n", GOAL, "db", None),
    ("qvar(x).\n" + LANDMARKS, "goal(x,land(top),std).\x00", "goals", "line 1"),
])
def test_an_aspqsim_file_without_a_model_is_a_model_error(tmp_path, db, goals, file, field):
    paths = {"db": tmp_path / "db_x.lp", "goals": tmp_path / "goals_x.lp"}
    paths["db"].write_text(db)
    paths["goals"].write_text(goals)
    with pytest.raises(ModelError) as caught:
        import_aspqsim(paths["db"], paths["goals"])
    assert caught.value.source == str(paths[file]) and caught.value.field == field
    result = run("import-aspqsim", str(paths["db"]), str(paths["goals"]), "-o", str(tmp_path / "x.yaml"))
    assert result.exit_code == MODEL_EXIT and not (tmp_path / "x.yaml").exists()


# --- generator sizes ----------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [0, -1, MAX_TANKS + 1, 10**6, 2.5, True, "3"])
def test_a_cascade_beyond_the_generator_limit_is_an_argument_error(n):
    with pytest.raises(ArgumentError, match=f"a cascade has 1 to {MAX_TANKS} tanks") as caught:
        tanks(n)
    assert caught.value.field == "n" and caught.value.exit_code == 2


def test_generate_beyond_the_limit_exits_2_and_writes_nothing(tmp_path):
    result = run("generate", "tanks", str(MAX_TANKS + 1), "-o", str(tmp_path / "t.yaml"))
    assert result.exit_code == 2 and f"1 to {MAX_TANKS} tanks" in text(result)
    assert list(tmp_path.iterdir()) == []


# --- properties: random bytes, YAML trees and plan JSON ----------------------------------------------------
SCHEMA_KEYS = ["name", "doc", "extends", "parameters", "quantities", "conditions", "rules", "forbidden", "costs",
               "scenarios", "default_scenario", "landmarks", "unit", "resolution", "control", "discrete",
               "default", "when", "transition", "constraints", "initial", "goal", "set", "path", "options",
               "semantics", "quantitative", "horizon", "always", "never", "sometime", "level", "amount",
               "zero", "top", "inf", "format", "version", "states", "witnesses", "bounds", "actions"]
SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-10**30, 10**30), st.floats(allow_nan=True),
                    st.text(max_size=12), st.sampled_from(["zero/std", "top/inc", "zero..top/dec", "10 cm",
                                                           "M+(amount, level)", "level = top", "1/0", "inf"]))
KEYS = st.one_of(st.sampled_from(SCHEMA_KEYS), st.text(max_size=6))
TREES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEYS, inner, max_size=4),
                     max_leaves=25)
TUB_TREE = yaml.safe_load(TUB)
PLAN_TREE = json.loads(PLAN.read_text())


def replaced(tree: Any, path: list[int], value: Any) -> Any:
    """``tree`` with the subtree that ``path`` picks (indices taken modulo each container's size) replaced."""
    if not path or not isinstance(tree, dict | list) or not tree:
        return value
    keys = list(tree) if isinstance(tree, dict) else list(range(len(tree)))
    key = keys[path[0] % len(keys)]
    copy = dict(tree) if isinstance(tree, dict) else list(tree)
    copy[key] = replaced(tree[key], path[1:], value)
    return copy


def mutations(tree: Any) -> st.SearchStrategy:
    """``tree`` with one random subtree replaced by a random tree (most stay near the valid original)."""
    return st.builds(replaced, st.just(tree), st.lists(st.integers(0, 30), max_size=6), TREES)


MODEL_TREES = st.one_of(TREES, st.dictionaries(st.sampled_from(SCHEMA_KEYS), TREES, max_size=6), mutations(TUB_TREE))
PLAN_TREES = st.one_of(TREES, mutations(PLAN_TREE))


def as_yaml(tree: Any) -> str:
    """``tree`` as YAML in its own key order (the order of quantities is the order of a plan's columns)."""
    return yaml.safe_dump(tree, sort_keys=False)


@contextmanager
def scratch() -> Iterator[Path]:
    with tempfile.TemporaryDirectory() as folder:
        yield Path(folder)


def only_cpqplan_errors(call, *args: Any) -> Any:
    """``call(*args)``, or None if it raised a cpqplan error; any other exception fails the test."""
    try:
        return call(*args)
    except CpqplanError as exc:
        assert exc.exit_code in DOCUMENTED_EXITS and exc.source, exc.message()
        return None


@FAST
@given(st.binary(max_size=200))
def test_random_bytes_give_only_cpqplan_errors(data):
    with scratch() as folder:
        path = folder / "input"
        path.write_bytes(data)
        only_cpqplan_errors(cpqplan.load_model, path)
        only_cpqplan_errors(read_plan_file, path)
        only_cpqplan_errors(import_aspqsim, path, path)


@FAST
@given(MODEL_TREES)
def test_random_yaml_trees_give_a_model_or_only_cpqplan_errors(tree):
    with scratch() as folder:
        path = folder / "model.yaml"
        path.write_text(as_yaml(tree))
        only_cpqplan_errors(cpqplan.load_model, path)
        only_cpqplan_errors(cpqplan.load_problem, path)


@FAST
@given(PLAN_TREES)
@example({**PLAN_TREE, "status": []})  # validate.py: `status not in {...}` hashes it
@example({**PLAN_TREE, "set": {"tub_height": float("nan")}})
def test_random_plan_json_gives_a_verdict_or_only_cpqplan_errors(tree):
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"))
    with scratch() as folder:
        path = folder / "plan.json"
        path.write_text(json.dumps(tree))
        read = only_cpqplan_errors(read_plan_file, path)
        if read is not None:
            verdict = only_cpqplan_errors(validate_plan, problem, read)
            assert verdict is None or isinstance(verdict.valid, bool)


def listing(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


@settings(max_examples=20, deadline=None, database=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.one_of(st.tuples(st.just("plan"), MODEL_TREES), st.tuples(st.just("validate"), PLAN_TREES)))
@example(("validate", {**PLAN_TREE, "status": []}))
def test_the_command_line_answers_random_input_with_a_documented_code_and_writes_only_its_output(case):
    command, tree = case
    with scratch() as folder:
        model = folder / "model.yaml"
        model.write_text(as_yaml(tree if command == "plan" else TUB_TREE))
        plan = folder / "plan.json"
        plan.write_text(json.dumps(tree))
        before = listing(folder)
        out = folder / "out" / "plan.json"
        args = (["plan", str(model), "--horizon", "6", "--timeout", "5", "-o", str(out)] if command == "plan"
                else ["validate", str(model), str(plan), "--json"])
        cwd = os.getcwd()
        os.chdir(folder)
        try:
            result = run(*args)
        finally:
            os.chdir(cwd)
        assert result.exit_code in DOCUMENTED_EXITS, result.output
        assert listing(folder) - before <= {"out", "out/plan.json"}

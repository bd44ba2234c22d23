"""The CP-SAT engine answers where it used to stall, and stops at its time limit while building the model.

``tests/corpus/stalls/*.yaml`` are models on which CP-SAT ran for seconds to minutes (found by the
differential soak, ``benchmarks/soak.py``); each file's ``doc`` says what stalled. Every scenario states the
explicit engine's answer (``expect: N`` or ``expect: none``); CP-SAT must give the same length (or no plan)
with witnesses the validator accepts, within a generous limit. How fast they now solve is measured by
``benchmarks/bench_limits.py``, not asserted here. docs/cpsat.md, "Fixing the witnesses" and "Deadlines".
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

import cpqplan
from cpqplan.engines import cpsat
from cpqplan.engines.cpsat.deadline import Deadline, OutOfTime
from cpqplan.engines.cpsat.solve import check_initial
from cpqplan.generators import tanks
from cpqplan.status import Status

STALLS = Path(__file__).parent / "corpus" / "stalls"
GENEROUS = cpsat.SolverOptions(workers=1, timeout=20)
EXPECT = re.compile(r"expect:\s*(\d+|none)")


def stall_cases() -> list:
    return [pytest.param(path, name, id=f"{path.stem}-{name}")
            for path in sorted(STALLS.glob("*.yaml")) for name in cpqplan.load_spec(path).scenarios]


def expected_length(path: Path, scenario: str) -> int | None:
    answer = EXPECT.search(cpqplan.load_spec(path).scenarios[scenario].doc).group(1)
    return None if answer == "none" else int(answer)


@pytest.mark.parametrize(("path", "scenario"), stall_cases())
def test_stall_model_gets_the_explicit_engines_answer(path, scenario):
    problem = cpqplan.load_problem(path, scenario)
    horizon = problem.horizon
    expected = expected_length(path, scenario)
    explicit = cpqplan.plan(problem, search="bfs", max_depth=horizon)
    assert (None if explicit.plan is None else explicit.plan.length) == expected, "the corpus answer is stale"
    result = cpsat.plan(problem, horizon, options=GENEROUS)
    if expected is None:
        assert result.status in (Status.UNSOLVABLE_PROVEN, Status.UNSOLVABLE_INCOMPLETELY), result
        return
    assert result.status is Status.SOLVED_OPTIMALLY, result
    assert result.plan.length == expected
    assert cpqplan.validate_plan(problem, result.plan).valid


def test_the_stall_corpus_covers_both_answers():
    answers = {expected_length(path, name) is None for path, name in (case.values for case in stall_cases())}
    assert answers == {True, False}


def bathtub() -> cpqplan.Problem:
    return cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")


def test_a_long_horizon_times_out_while_building():
    began = time.monotonic()
    result = cpsat.plan(bathtub(), 4096, options=cpsat.SolverOptions(workers=1, timeout=0.5))
    assert result.status is Status.TIMEOUT and "building the model" in result.reason
    assert time.monotonic() - began < 0.5 + 2  # stops at the limit; the margin is for a loaded machine


def test_growing_horizons_share_one_deadline():
    spec = tanks(20)  # the shortest plan has 42 transitions: 41 horizons without one come first
    problem = cpqplan.build_problem(cpqplan.compile_model(spec), spec.scenarios["fill"])
    began = time.monotonic()
    result = cpsat.plan_auto(problem, start=1, max_horizon=4096, growth="linear",
                             options=cpsat.SolverOptions(workers=1, timeout=1))
    assert result.status is Status.TIMEOUT and result.reason.startswith("no plan within 1 s")
    assert len(result.stats["horizons"]) >= 2
    assert time.monotonic() - began < 1 + 2


def test_the_initial_state_check_answers_to_the_deadline():
    with pytest.raises(OutOfTime):
        check_initial(bathtub(), deadline=Deadline(0))
    check_initial(bathtub(), deadline=Deadline(10))  # consistent: no error


def test_a_count_cut_short_while_building_is_incomplete():
    count = cpsat.count_plans(bathtub(), 2, options=cpsat.SolverOptions(workers=1, timeout=0))
    assert count == (0, [], False)
    assert cpsat.count_plans(bathtub(), 2, options=cpsat.SolverOptions(workers=1, timeout=10)).complete

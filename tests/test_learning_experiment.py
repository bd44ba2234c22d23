"""`cpqplan experiment learning` at a small scale: both arms, the output files, resuming, Dask."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
from typer.testing import CliRunner

from cpqplan.errors import DataFileError
from cpqplan.experiments import learning as L
from cpqplan_cli.app import app

SMALL = L.Config(heights=("10",), approach2=False, seeds=2, budget=8, chains=2, max_time=45.0)


def test_median_trials_counts_failures_as_beyond_the_budget():
    assert L.median_trials([1, 1, 3]) == 1
    assert L.median_trials([1, 3, None, None]) is None
    assert L.median_trials([2, 4, None]) == 4
    assert L.median_trials([]) is None


def test_bad_flags_exit_2():
    runner = CliRunner()
    assert runner.invoke(app, ["experiment", "learning", "--executor", "threads"]).exit_code == 2
    assert runner.invoke(app, ["experiment", "learning", "--executor", "dask"]).exit_code == 2
    assert runner.invoke(app, ["experiment", "learning", "--heights", "ten"]).exit_code == 2


@pytest.fixture(scope="module")
def reports():
    return L.prepare(SMALL)


@pytest.mark.slow
def test_with_the_plan_the_first_trial_climbs_and_without_it_none_does(reports, tmp_path):
    log = tmp_path / "runs.jsonl"
    runs = L.run(SMALL, reports, log=log)
    assert [r.key for r in runs] == L.jobs(SMALL, reports)
    by = {(r.arm, r.seed): r for r in runs}
    for seed in range(SMALL.seeds):
        assert by["plan", seed].success and by["plan", seed].trials == 1
        assert not by["none", seed].success and by["none", seed].count == SMALL.budget
        assert by["none", seed].best_reward < 100 < by["plan", seed].best_reward
        assert by["plan", seed].perturbation == by["none", seed].perturbation  # the same robot for both arms
    summaries = L.summarise(runs)
    verdict = L.verdicts(summaries, SMALL.budget)["10"]
    assert verdict["approach1"] and verdict["plan_median_ok"] and verdict["baseline_ok"] and verdict["met"]
    L.write(tmp_path, SMALL, runs, summaries, {})
    rows = (tmp_path / "learning.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * SMALL.seeds and rows[0].startswith("height,approach,arm,seed")
    data = json.loads((tmp_path / "learning.json").read_text())
    assert data["format"] == "cpqplan.learning" and len(data["runs"]) == 4 and data["commit"]
    assert (tmp_path / "learning.png").stat().st_size > 10_000
    # resuming: everything is in the log, nothing runs again, the same runs come back
    again = L.run(SMALL, reports, log=log, on_run=lambda r: pytest.fail("a finished job ran again"))
    assert [(r.key, r.trials, r.curve) for r in again] == [(r.key, r.trials, r.curve) for r in runs]
    # runs made with other settings are not reused: another budget makes every run again
    assert len(L.finished(SMALL, reports, log)) == 4
    assert L.finished(replace(SMALL, budget=SMALL.budget + 1), reports, log) == {}
    # an append cut short by an interruption drops only that run; a damaged line before it is an error
    lines = log.read_text().splitlines()
    log.write_text("\n".join([*lines[:-1], lines[-1][:40]]))
    assert len(L.finished(SMALL, reports, log)) == 3
    L._drop_fragment(log)  # as a resumed run does first: the next run is appended on a line of its own
    assert log.read_text().endswith("}\n") and len(L.load_runs(log)) == 3
    log.write_text("\n".join([lines[0][:40], *lines[1:]]) + "\n")
    with pytest.raises(DataFileError, match=r"runs\.jsonl: line 1: not valid JSON"):
        L.load_runs(log)
    log.write_text("[1, 2]\n" + "\n".join(lines) + "\n")
    with pytest.raises(DataFileError, match="line 1: not a learner run"):
        L.load_runs(log)


@pytest.mark.slow
def test_the_runs_on_a_dask_cluster_equal_the_serial_ones(reports):
    distributed = pytest.importorskip("distributed")
    config = L.Config(heights=("10",), approach2=False, seeds=1, budget=4, chains=2, max_time=30.0)
    serial = L.run(config, reports)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        remote = L.run(config, reports, executor="dask", scheduler=cluster.scheduler_address)
    assert [(r.key, r.success, r.trials, r.curve) for r in remote] == \
        [(r.key, r.success, r.trials, r.curve) for r in serial]

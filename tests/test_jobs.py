"""cpqplan.jobs: the same jobs give the same results in-process, in local processes and on a Dask cluster."""

from __future__ import annotations

import os

import pytest

from cpqplan.errors import CpqplanError, ExecutorError
from cpqplan.jobs import DaskExecutor, Executor, ProcessExecutor, make_executor


def scaled(context, item):
    """A job: the context's factor times the item, and the worker's process id."""
    if item < 0:
        raise ValueError(f"negative item {item}")
    return context["factor"] * item, os.getpid()


CONTEXT = {"factor": 3}


def test_serial_runs_lazily_in_this_process():
    with make_executor("serial", context=CONTEXT) as ex:
        assert type(ex) is Executor and not ex.parallel
        assert [r for r, _ in ex.map(scaled, range(5))] == [0, 3, 6, 9, 12]
        runs = ex.as_completed(scaled, [1, -1])
        assert next(runs) == (0, (3, os.getpid()))  # the failing second job has not run yet
        with pytest.raises(ValueError, match="negative"):
            next(runs)


def test_processes_give_the_serial_results_in_item_order():
    with make_executor("processes", workers=2, context=CONTEXT) as ex:
        assert isinstance(ex, ProcessExecutor) and ex.parallel
        out = ex.map(scaled, range(8))
        done = sorted(i for i, _ in ex.as_completed(scaled, range(8)))
        with pytest.raises(ValueError, match="negative"):
            ex.map(scaled, [2, -2])
    assert [r for r, _ in out] == [3 * i for i in range(8)]
    assert done == list(range(8))
    assert os.getpid() not in {pid for _, pid in out}
    assert isinstance(make_executor("processes", workers=1), Executor)  # one worker: in-process


def test_bad_executor_choices_are_clear_errors():
    with pytest.raises(CpqplanError, match="unknown executor 'threads'"):
        make_executor("threads")
    with pytest.raises(CpqplanError, match="scheduler address"):
        make_executor("dask")


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as local:
        yield local


@pytest.mark.slow
def test_dask_local_cluster_on_loopback_gives_the_serial_results(cluster):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    with make_executor("dask", scheduler=cluster.scheduler_address, context=CONTEXT) as ex:
        assert isinstance(ex, DaskExecutor) and ex.parallel and ex.workers == 2
        out = ex.map(scaled, range(10))
        with pytest.raises(ValueError, match="negative"):
            ex.map(scaled, [-3])
    assert [r for r, _ in out] == [3 * i for i in range(10)]
    assert os.getpid() not in {pid for _, pid in out}


def test_unreachable_scheduler_is_a_clear_error():
    pytest.importorskip("distributed")
    with pytest.raises(ExecutorError, match="cannot reach the Dask scheduler") as err:
        DaskExecutor(CONTEXT, scheduler="tcp://127.0.0.1:9", timeout=1.0)
    assert err.value.exit_code == 9


@pytest.mark.slow
def test_a_horizon_sweep_on_dask_gives_the_rows_of_local_processes(cluster):
    from cpqplan.experiments.sweep import sweep
    from cpqplan.shipped import shipped_model

    def rows(**how):
        out = sweep(shipped_model("two_tanks"), [1, 2, 3, 4, 6], progress=False, **how)
        return [(r.horizon, r.status, r.length) for r in out]

    local = rows(jobs=2)
    assert local[0][1] != "SOLVED_OPTIMALLY" and any(status == "SOLVED_OPTIMALLY" for _, status, _ in local)
    assert rows(executor="dask", scheduler=cluster.scheduler_address) == local


def test_cli_refuses_dask_without_a_scheduler():
    from typer.testing import CliRunner

    from cpqplan_cli.app import app

    result = CliRunner().invoke(app, ["sweep", "bathtub", "--horizons", "1:3", "--executor", "dask"])
    assert result.exit_code == 2 and "--scheduler" in result.output
    result = CliRunner().invoke(app, ["experiment", "heights", "--executor", "cluster"])
    assert result.exit_code == 2 and "choose one of" in result.output and "cluster" in result.output

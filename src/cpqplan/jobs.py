"""Where independent jobs run: in this process, in local worker processes, or on a Dask cluster.

Sweeps, experiments and learning trials all go through this one interface. A job is ``fn(context, item)``
with ``fn`` a module-level function; ``context`` (plans, problems, robots: whatever every job shares) is
shipped to each worker once, not with every item:

```python
with make_executor("processes", workers=2, context=shared) as ex:
    results = ex.map(job, items)                 # in item order
    for index, result in ex.as_completed(job, items): ...   # as they finish (progress, incremental output)
```

| kind | runs on | context shipped by |
|---|---|---|
| ``serial`` | this process | nothing (kept on the executor) |
| ``processes`` | `concurrent.futures.ProcessPoolExecutor` (``workers`` processes) | the pool's initializer |
| ``dask`` | a `distributed.Client` on ``scheduler`` (``tcp://HOST:PORT``) | ``Client.scatter(broadcast=True)`` |

Dask is optional (``pip install 'cpqplan[dask]'``); its workers must be able to import cpqplan.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from typing import Any

from .arguments import whole
from .errors import ArgumentError, ExecutorError

KINDS = ("serial", "processes", "dask")
Job = Callable[[Any, Any], Any]

_CONTEXT: list[Any] = [None]  # a worker process's copy of the context (set by the pool's initializer)


def _install(context: Any) -> None:
    _CONTEXT[0] = context


def _call(fn: Job, item: Any) -> Any:
    return fn(_CONTEXT[0], item)


class Executor:
    """Runs ``fn(context, item)`` over items (module docstring); a context manager that frees its workers."""

    kind = "serial"

    def __init__(self, context: Any = None, workers: int = 1) -> None:
        self.context = context
        self.workers = max(1, int(workers))

    @property
    def parallel(self) -> bool:
        """Do submitted jobs run concurrently (so a caller should submit a batch, not one at a time)?"""
        return False

    def as_completed(self, fn: Job, items: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        """``(index, result)`` pairs in the order the jobs finish; a job's exception is raised here. In-process:
        lazily, so a caller may stop early without running the rest."""
        for i, item in enumerate(items):
            yield i, fn(self.context, item)

    def map(self, fn: Job, items: Iterable[Any]) -> list[Any]:
        """Results in item order."""
        items = list(items)
        out: list[Any] = [None] * len(items)
        for i, result in self.as_completed(fn, items):
            out[i] = result
        return out

    def close(self) -> None:
        """Free the workers (nothing to free in-process)."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _Pooled(Executor):
    """Submits every job at once and collects them as they finish."""

    @property
    def parallel(self) -> bool:
        return True

    def _submit(self, fn: Job, item: Any) -> Any:
        raise NotImplementedError

    def _completed(self, futures: list[Any]) -> Iterator[Any]:
        raise NotImplementedError

    def as_completed(self, fn: Job, items: Iterable[Any]) -> Iterator[tuple[int, Any]]:
        futures = [self._submit(fn, item) for item in items]
        index = {id(f): i for i, f in enumerate(futures)}
        for f in self._completed(futures):
            yield index[id(f)], f.result()


class ProcessExecutor(_Pooled):
    """Local worker processes; starting them (importing MuJoCo, receiving the context) takes about a second."""

    kind = "processes"

    def __init__(self, context: Any = None, workers: int = 2) -> None:
        super().__init__(context, workers)
        self.pool = ProcessPoolExecutor(self.workers, initializer=_install, initargs=(context,))

    def _submit(self, fn: Job, item: Any) -> Future:
        return self.pool.submit(_call, fn, item)

    def _completed(self, futures: list[Any]) -> Iterator[Any]:
        return as_completed(futures)

    def close(self) -> None:
        self.pool.shutdown(cancel_futures=True)


class DaskExecutor(_Pooled):
    """Jobs on a Dask distributed cluster; the context is scattered to every worker once."""

    kind = "dask"

    def __init__(self, context: Any = None, *, scheduler: str, workers: int | None = None,
                 timeout: float = 10.0) -> None:
        try:
            from distributed import Client
        except ImportError as exc:
            raise ExecutorError("the dask executor needs the 'distributed' package: pip install 'cpqplan[dask]'") \
                from exc
        try:
            self.client = Client(scheduler, timeout=timeout, set_as_default=False)
        except (OSError, ValueError) as exc:
            raise ExecutorError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from exc
        n = workers or max(1, sum(w.get("nthreads", 1) for w in self.client.scheduler_info()["workers"].values()))
        super().__init__(context, n)
        # in a list: scatter sends a dict's values one by one, the context must stay one object
        self._context = self.client.scatter([context], broadcast=True, hash=False)[0]

    def _submit(self, fn: Job, item: Any) -> Any:
        return self.client.submit(fn, self._context, item, pure=False)

    def _completed(self, futures: list[Any]) -> Iterator[Any]:
        from distributed import as_completed as dask_completed

        return dask_completed(futures, loop=self.client.loop)

    def close(self) -> None:
        self.client.close()


def make_executor(kind: str = "serial", *, workers: int = 1, scheduler: str | None = None,
                  context: Any = None) -> Executor:
    """The executor ``kind`` (``KINDS``); ``processes`` with one worker is ``serial``; ``dask`` needs
    ``scheduler``."""
    if kind not in KINDS:
        raise ArgumentError(f"unknown executor {kind!r}; choose one of {', '.join(KINDS)}", field="executor")
    whole("workers", workers)
    if scheduler and kind != "dask":
        raise ArgumentError(f"a scheduler address is for the dask executor, not {kind!r}", field="scheduler")
    if kind == "dask":
        if not scheduler:
            raise ArgumentError("the dask executor needs a scheduler address (--scheduler tcp://HOST:PORT)")
        return DaskExecutor(context, scheduler=scheduler, workers=workers if workers > 1 else None)
    if kind == "processes" and workers > 1:
        return ProcessExecutor(context, workers)
    return Executor(context, 1)

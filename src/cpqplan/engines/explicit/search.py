"""Best-first and breadth-first search over a three-method task (pyperplan's shape).

A task gives ``initial_nodes()``, ``is_goal(node)`` and ``successors(node)``; nodes are hashable.
A* variants differ only in the ordering function passed in: ``f = g + h`` with ties to lower h.
"""

from __future__ import annotations

import heapq
import itertools
import resource
import time
from collections import deque
from collections.abc import Callable, Hashable, Iterable
from dataclasses import dataclass, field
from typing import Protocol

from ...status import Status


class Task(Protocol):
    def initial_nodes(self) -> Iterable[Hashable]: ...
    def is_goal(self, node: Hashable) -> bool: ...
    def successors(self, node: Hashable) -> Iterable[Hashable]: ...
    def cost(self, node: Hashable) -> int: ...  # the node's state cost (0 without costs)


@dataclass
class Limits:
    timeout: float | None = None
    max_expansions: int | None = None
    max_nodes: int = 2_000_000
    max_depth: int | None = None
    max_memory_mb: float | None = None  # peak resident memory of the process


@dataclass
class SearchResult:
    status: Status
    path: list[Hashable] = field(default_factory=list)
    expanded: int = 0
    generated: int = 0
    seconds: float = 0.0
    reason: str = ""


def astar_ordering(g: int, h: float) -> tuple[float, float]:
    return (g + h, h)


def best_first(task: Task, heuristic: Callable[[Hashable], float], limits: Limits, *, optimal: bool,
               ordering: Callable[[int, float], tuple] = astar_ordering) -> SearchResult:
    """A* when ``heuristic`` is admissible (re-opens a node reached by a cheaper path)."""
    start = time.perf_counter()
    counter = itertools.count()
    open_list: list = []
    best_g: dict[Hashable, int] = {}
    parent: dict[Hashable, Hashable | None] = {}
    result = SearchResult(Status.UNSOLVABLE_PROVEN)
    depth: dict[Hashable, int] = {}
    for node in task.initial_nodes():
        result.generated += 1
        g0 = task.cost(node)
        if node not in best_g or g0 < best_g[node]:
            best_g[node], parent[node], depth[node] = g0, None, 0
            heapq.heappush(open_list, (ordering(g0, heuristic(node)), next(counter), g0, node))
    cut = False
    while open_list:
        _, _, g, node = heapq.heappop(open_list)
        if g > best_g[node]:
            continue
        if task.is_goal(node):
            result.status = Status.SOLVED_OPTIMALLY if optimal else Status.SOLVED_SATISFICING
            result.path = _path(parent, node)
            break
        stop = _check_limits(result, limits, start, len(best_g))
        if stop:
            return _finish(result, start)
        if limits.max_depth is not None and depth[node] >= limits.max_depth:
            cut = True
            continue
        result.expanded += 1
        for child in task.successors(node):
            result.generated += 1
            g2 = g + 1 + task.cost(child)  # one per transition plus the state's cost
            if child not in best_g or g2 < best_g[child]:
                best_g[child], parent[child], depth[child] = g2, node, depth[node] + 1
                heapq.heappush(open_list, (ordering(g2, heuristic(child)), next(counter), g2, child))
    else:
        if cut:
            result.status, result.reason = Status.UNSOLVABLE_INCOMPLETELY, "no plan within the depth bound"
        else:
            result.reason = "the reachable state space is exhausted"
    return _finish(result, start)


def breadth_first(task: Task, limits: Limits) -> SearchResult:
    """Shortest plan by layers; the goal test is on generation."""
    start = time.perf_counter()
    result = SearchResult(Status.UNSOLVABLE_PROVEN)
    parent: dict[Hashable, Hashable | None] = {}
    depth: dict[Hashable, int] = {}
    queue: deque = deque()
    for node in task.initial_nodes():
        result.generated += 1
        if node not in parent:
            parent[node], depth[node] = None, 0
            if task.is_goal(node):
                result.status, result.path = Status.SOLVED_OPTIMALLY, [node]
                return _finish(result, start)
            queue.append(node)
    cut = False
    while queue:
        node = queue.popleft()
        if _check_limits(result, limits, start, len(parent)):
            return _finish(result, start)
        if limits.max_depth is not None and depth[node] >= limits.max_depth:
            cut = True
            continue
        result.expanded += 1
        for child in task.successors(node):
            result.generated += 1
            if child in parent:
                continue
            parent[child], depth[child] = node, depth[node] + 1
            if task.is_goal(child):
                result.status, result.path = Status.SOLVED_OPTIMALLY, _path(parent, child)
                return _finish(result, start)
            queue.append(child)
    if cut:
        result.status, result.reason = Status.UNSOLVABLE_INCOMPLETELY, "no plan within the depth bound"
    else:
        result.reason = "the reachable state space is exhausted"
    return _finish(result, start)


def _check_limits(result: SearchResult, limits: Limits, start: float, stored: int) -> bool:
    if limits.timeout is not None and time.perf_counter() - start > limits.timeout:
        result.status, result.reason = Status.TIMEOUT, f"no plan within {limits.timeout:g} s"
        return True
    if limits.max_expansions is not None and result.expanded >= limits.max_expansions:
        result.status = Status.UNSOLVABLE_INCOMPLETELY
        result.reason = f"expansion limit of {limits.max_expansions} reached"
        return True
    if stored > limits.max_nodes:
        result.status, result.reason = Status.MEMOUT, f"more than {limits.max_nodes} search nodes stored"
        return True
    if limits.max_memory_mb is not None and result.expanded % 256 == 0:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux
        if peak > limits.max_memory_mb:
            result.status = Status.MEMOUT
            result.reason = f"peak memory {peak:.0f} MiB over {limits.max_memory_mb:g} MiB"
            return True
    return False


def _finish(result: SearchResult, start: float) -> SearchResult:
    result.seconds = time.perf_counter() - start
    return result


def _path(parent: dict[Hashable, Hashable | None], node: Hashable) -> list[Hashable]:
    path = [node]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])  # type: ignore[arg-type]
    return path[::-1]

"""The explicit-state planner: QSIM successors, interval propagation, A*/breadth-first search.

A search node is the qualitative state, its witness box (when quantitative constraints are on), the
time-point/interval parity (``kuipers``) and which ``sometime`` conditions have held so far. Nodes
are keyed on all four, so two paths reaching one qualitative state with different bounds stay apart.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal, get_args

from ... import arguments
from ...model.problem import PROBLEM, Problem
from ...plan import Plan
from ...semantics.intervals import Box, Propagator
from ...status import Status
from .heuristics import ADMISSIBLE, make_heuristic
from .search import Limits, best_first, breadth_first
from .states import State, StateSpace

Search = Literal["astar", "bfs"]


@dataclass(frozen=True)
class Node:
    state: State
    box: Box | None
    parity: int
    sometime: int


@dataclass
class PlanResult:
    status: Status
    plan: Plan | None
    engine: str
    stats: dict[str, Any] = field(default_factory=dict)
    reason: str = ""


class PlanningTask:
    """The three-method task the search functions need, over one problem."""

    def __init__(self, problem: Problem, space: StateSpace | None = None) -> None:
        self.problem = problem
        self.space = space or StateSpace(problem)
        self.propagator = Propagator(problem.model) if problem.quantitative else None
        self.full = (1 << len(problem.sometime)) - 1
        self.kuipers = problem.semantics == "kuipers"

    def _mask(self, state: State, mask: int) -> int:
        def get(step: int, q: int) -> tuple[int, int]:
            return state[q]

        for i, cond in enumerate(self.problem.sometime):
            if cond.holds(get):
                mask |= 1 << i
        return mask

    def initial_nodes(self) -> list[Node]:
        nodes = []
        states = self.space.initial_states()
        if not states:
            raise self.problem.initial_error(self.space.explain_initial())
        for state in states:
            box = None
            if self.propagator is not None:
                box = self.propagator.initial(state, self.space.active(state))
                if box is None:
                    continue
            nodes.append(Node(state, box, 0, self._mask(state, 0)))
        if not nodes:
            raise self.problem.initial_error()
        return nodes

    def cost(self, node: Node) -> int:
        return self.problem.model.state_cost(node.state)

    def is_goal(self, node: Node) -> bool:
        return (node.parity == 0 and node.sometime == self.full and self.problem.goal_holds(node.state))

    def successors(self, node: Node) -> list[Node]:
        out = []
        parity = 1 - node.parity if self.kuipers else 0
        prev_active = self.space.active(node.state) if self.propagator is not None else []
        for state in self.space.successors(node.state, node.parity):
            box = None
            if self.propagator is not None:
                box = self.propagator.step(node.state, node.box, prev_active, state,
                                           self.space.active(state, node.state))
                if box is None:
                    continue
            out.append(Node(state, box, parity, self._mask(state, node.sometime)))
        return out


def plan(problem: Problem, *, search: Search = "astar", heuristic: str = "max", timeout: float | None = None,
         max_expansions: int | None = None, max_depth: int | None = None,
         max_nodes: int = 2_000_000, max_memory_mb: float | None = None) -> PlanResult:
    """Find a shortest plan (A* with MaxQMD or zero, or BFS), or say why there is none."""
    arguments.instance("problem", problem, Problem, PROBLEM)
    arguments.choice("search", search, get_args(Search))
    arguments.choice("heuristic", heuristic, tuple(ADMISSIBLE))
    if max_depth is not None:
        arguments.horizon("max_depth", max_depth, auto=False)
    arguments.limits(timeout, max_expansions, max_memory_mb, max_nodes)
    task = PlanningTask(problem)
    limits = Limits(timeout, max_expansions, max_nodes, max_depth if max_depth is not None else problem.horizon,
                    max_memory_mb)
    if search == "bfs":
        result, name = breadth_first(task, limits), "explicit/bfs"
        if result.status is Status.SOLVED_OPTIMALLY and problem.model.costs:
            result.status, result.reason = Status.SOLVED_SATISFICING, "breadth-first ignores the state costs"
    else:
        h = make_heuristic(heuristic, problem.goal, problem.model.quantities)
        result = best_first(task, lambda n: h(n.state), limits, optimal=ADMISSIBLE[heuristic])
        name = f"explicit/astar-{heuristic}"
    stats = {"engine": name, "expanded": result.expanded, "generated": result.generated,
             "seconds": round(result.seconds, 6)}
    found = None
    if result.status.solved:
        nodes: list[Node] = result.path  # type: ignore[assignment]
        if problem.model.costs:
            stats["objective"] = {"length": len(nodes) - 1,
                                  "cost": len(nodes) - 1 + sum(problem.model.state_cost(n.state) for n in nodes)}
        found = Plan(problem.model, [n.state for n in nodes], problem.semantics, problem.quantitative,
                     problem.scenario, dict(problem.overrides),
                     bounds=[n.box for n in nodes] if problem.quantitative else None)
    return PlanResult(result.status, found, name, stats, result.reason)

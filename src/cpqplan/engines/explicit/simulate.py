"""Qualitative simulation: every behaviour from the initial state(s) up to a depth.

A behaviour is a path that ends at a quiescent state (every quantity std), at a state with no
successor, at a state already on the path (a cycle), or at the depth bound (cut).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from ... import arguments
from ...model.problem import PROBLEM, Problem
from ...plan import Plan
from .planner import Node, PlanningTask

End = Literal["quiescent", "no successor", "cycle", "cut"]


@dataclass
class Behaviour:
    plan: Plan
    end: End


@dataclass
class Simulation:
    behaviours: list[Behaviour]
    states_generated: int
    truncated: bool = False

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for b in self.behaviours:
            out[b.end] = out.get(b.end, 0) + 1
        return out


def simulate(problem: Problem, depth: int, *, hold_controls: bool = True,
             max_behaviours: int = 100_000) -> Simulation:
    """All behaviours up to ``depth`` transitions.

    By default the control quantities keep their initial values (QSIM under one action, as the
    paper's planner runs it); ``hold_controls=False`` lets them move like every other quantity.
    """
    arguments.instance("problem", problem, Problem, PROBLEM)
    arguments.horizon("depth", depth, auto=False)
    arguments.whole("max_behaviours", max_behaviours)
    arguments.flag("hold_controls", hold_controls)
    task = PlanningTask(problem)
    behaviours: list[Behaviour] = []
    generated = 0
    controls = problem.model.controls

    def record(path: list[Node], end: End) -> None:
        if len(behaviours) >= max_behaviours:
            return
        states = [n.state for n in path]
        bounds = [n.box for n in path] if problem.quantitative else None
        behaviours.append(Behaviour(Plan(problem.model, states, problem.semantics, problem.quantitative,
                                         problem.scenario, dict(problem.overrides), bounds=bounds), end))

    def children(node: Node, fixed: dict[int, tuple[int, int]] | None) -> list[Node]:
        if fixed is None:
            return task.successors(node)
        keep = set(task.space.successors(node.state, node.parity, fixed))
        return [n for n in task.successors(node) if n.state in keep]

    def walk(path: list[Node], fixed: dict[int, tuple[int, int]] | None) -> None:
        nonlocal generated
        if len(behaviours) >= max_behaviours:
            return
        node = path[-1]
        if task.space.is_quiescent(node.state) and len(path) > 1:
            return record(path, "quiescent")
        if len(path) - 1 >= depth:
            return record(path, "cut")
        kids = children(node, fixed)
        generated += len(kids)
        if not kids:
            return record(path, "no successor")
        on_path = {(n.state, n.parity) for n in path}
        for kid in kids:
            if (kid.state, kid.parity) in on_path:
                record([*path, kid], "cycle")
            else:
                walk([*path, kid], fixed)

    for start in task.initial_nodes():
        fixed = {c: start.state[c] for c in controls} if hold_controls else None
        walk([start], fixed)
    return Simulation(behaviours, generated, len(behaviours) >= max_behaviours)

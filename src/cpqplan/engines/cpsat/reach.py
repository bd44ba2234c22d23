"""Layered reachability: which values each quantity can take at each step (a sound over-approximation).

Layer 0 holds the initial values; layer t+1 holds layer t's values (states copy once the goal holds)
and every transition-table successor of them, filtered to a fixpoint by the state rules: a value stays
only if it has a support among the other quantities' values of that layer. Like a planning graph
without mutexes it never loses a real plan, so

1. every value outside its layer can be fixed false in the CP-SAT model (a much smaller model),
2. the first layer holding the goal's values is a proven lower bound on the plan length, and
3. once the layers stop changing without holding the goal, no horizon has a plan (UNSOLVABLE_PROVEN).
"""

from __future__ import annotations

from ...model.problem import Problem
from ...semantics import transitions
from ..explicit.states import StateSpace

Value = tuple[int, int]
Layer = list[set[Value]]


class Reachability:
    def __init__(self, problem: Problem, space: StateSpace | None = None) -> None:
        self.problem = problem
        self.space = space or StateSpace(problem)
        doms = self.space.initial_domains()
        self.layers: list[Layer] = []
        self.fixpoint: int | None = None  # first t with layer t+1 == layer t
        if self.space.propagate(doms, None, self.space.state_items) is not None:
            self.layers.append([set(d) for d in doms])

    @property
    def possible(self) -> bool:
        """False when no initial state satisfies the state rules even in the relaxation."""
        return bool(self.layers)

    def layer(self, t: int) -> Layer:
        while len(self.layers) <= t:
            self._extend()
        return self.layers[t]

    def _extend(self) -> None:
        t = len(self.layers) - 1
        last = self.layers[-1]
        if self.fixpoint is not None and self.problem.semantics == "bratko":
            self.layers.append(last)
            return
        nxt = []
        for q, values in zip(self.problem.model.quantities, last, strict=True):
            cands = {v for value in values
                     for v in transitions.successors(value, q.top, self.problem.semantics, t, q.discrete)
                     if q.reachable(v[0])}
            nxt.append(sorted(cands | values))
        self.space.propagate(nxt, None, self.space.state_items)  # cannot empty: layer t's values persist
        layer = [set(d) for d in nxt]
        if self.fixpoint is None and layer == last and (self.problem.semantics == "bratko" or self._stable(layer)):
            self.fixpoint = t
        self.layers.append(layer)

    def _stable(self, layer: Layer) -> bool:
        """Under kuipers the tables alternate: a fixpoint needs two equal layers in a row."""
        return len(self.layers) >= 2 and self.layers[-2] == layer

    def goal_possible(self, t: int) -> bool:
        p = self.problem
        if p.semantics == "kuipers" and t % 2 == 1:
            return False
        layer = self.layer(t)
        return all(any(p.goal[x].contains(*v) for v in layer[x]) for x in p.goal)

    def first_goal_layer(self, max_horizon: int) -> int | None:
        """The first step <= max_horizon whose layer may satisfy the goal; None if there is none."""
        if not self.possible:
            return None
        for t in range(max_horizon + 1):
            if self.goal_possible(t):
                return t
            if self.fixpoint is not None and t > self.fixpoint + 2:
                return None
        return None

    def unreachable(self, max_horizon: int) -> bool:
        """Proven: no horizon at all has a plan (the layers reached a fixpoint without the goal)."""
        return self.first_goal_layer(max_horizon) is None and (not self.possible or self.fixpoint is not None)

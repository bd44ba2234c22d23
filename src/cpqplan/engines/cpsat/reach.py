"""Layered reachability: which values each quantity can take at each step (a sound over-approximation).

Layer 0 holds the initial values; layer t+1 holds layer t's values (states copy once the goal holds)
and every transition-table successor of them, filtered to a fixpoint by the state rules: a value stays
only if it has a support among the other quantities' values of that layer. Like a planning graph
without mutexes it never loses a real plan, so

1. every value outside its layer can be fixed false in the CP-SAT model (a much smaller model),
2. the first layer holding the goal's values is a proven lower bound on the plan length, and
3. once the layers stop changing without holding the goal, no horizon has a plan (UNSOLVABLE_PROVEN).

For a fixed horizon H, ``window(H)`` also runs the layers backwards from the goal: the state at step
t either is the goal state (copied to the end by the latch) or has a successor in step t+1's window,
so a value that can neither satisfy the goal nor reach step t+1's window is dropped. The goal's
values must be met by step H, so this is sound for every plan of length <= H.
"""

from __future__ import annotations

from ...model.problem import Problem
from ...semantics import transitions
from ..explicit.states import StateSpace
from .deadline import NO_DEADLINE, Deadline

Value = tuple[int, int]
Layer = list[set[Value]]


class Reachability:
    def __init__(self, problem: Problem, space: StateSpace | None = None) -> None:
        self.problem = problem
        self.space = space or StateSpace(problem)
        doms = self.space.initial_domains()
        self.layers: list[Layer] = []
        self.fixpoint: int | None = None  # first t with layer t+1 == layer t
        self._windows: dict[int, list[Layer]] = {}
        self._keys: list[int] = []  # per step, the first step whose forward layer equals this one's
        self._goals: dict[int, Layer] = {}  # goal_values by forward layer key
        self._steps: dict[tuple, Layer] = {}  # backward steps by (layer key, parity, the window ahead)
        # the clock the layers are computed against: the engine sets it per call, as one Reachability serves
        # every horizon of a run; a layer is only stored once complete, so a time-out leaves no half layer
        self.deadline: Deadline = NO_DEADLINE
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
        self.deadline.check()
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

    def window(self, horizon: int) -> list[Layer]:
        """Per step 0..horizon, the values of a plan of length <= horizon (forward layers, then backward)."""
        if horizon not in self._windows:
            self._windows[horizon] = self._backward(horizon)
        return self._windows[horizon]

    def window_possible(self, horizon: int) -> bool:
        """False when the backward pass empties a step: no plan of length <= horizon."""
        return all(all(d) for d in self.window(horizon))

    def _backward(self, horizon: int) -> list[Layer]:
        window: list[Layer] = [[] for _ in range(horizon + 1)]
        window[horizon] = self._goal_values(horizon)
        for t in range(horizon - 1, -1, -1):
            self.deadline.check()
            window[t] = self._back_step(t, window[t + 1])
        return window

    def _key(self, t: int) -> int:
        """Equal forward layers share a key: once the layers saturate, every later step has the same, so
        the backward steps of all horizons are computed once (they depend on nothing else)."""
        while len(self._keys) <= t:
            n = len(self._keys)
            same = n > 0 and self.layer(n) == self.layer(n - 1)
            self._keys.append(self._keys[-1] if same else n)
        return self._keys[t]

    def _goal_values(self, t: int) -> Layer:
        """Step t's values that satisfy the goal (a latched plan may end there)."""
        key = self._key(t)
        if key not in self._goals:
            p = self.problem
            doms = [sorted(v for v in d if x not in p.goal or p.goal[x].contains(*v))
                    for x, d in enumerate(self.layer(t))]
            if self.space.propagate(doms, None, self.space.state_items) is None:
                doms = [[] for _ in doms]
            self._goals[key] = [set(d) for d in doms]
        return self._goals[key]

    def _back_step(self, t: int, ahead: Layer) -> Layer:
        """Step t's values that satisfy the goal or have a successor in step t + 1's window ``ahead``."""
        p = self.problem
        parity = t % 2 if p.semantics == "kuipers" else 0
        key = (self._key(t), parity, tuple(frozenset(d) for d in ahead))
        if key not in self._steps:
            goal = self._goal_values(t)
            doms = []
            for x, (q, values) in enumerate(zip(p.model.quantities, self.layer(t), strict=True)):
                keep = goal[x] | {v for v in values if any(
                    w in ahead[x] for w in transitions.successors(v, q.top, p.semantics, t, q.discrete))}
                doms.append(sorted(keep))
            if self.space.propagate(doms, None, self.space.state_items) is None:
                doms = [[] for _ in doms]
            self._steps[key] = [set(d) for d in doms]
        return self._steps[key]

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

"""Metropolis–Hastings over a `PolicySpace` (docs/learning.md).

``K`` chains. Round 0 evaluates the start: with ``start="policy"`` (or ``"centre"``) one trial, the derived
(refined) policy's point, which every chain adopts; with ``start="random"`` one uniform point per chain. Each
later round, every chain ``k`` draws from its own generator a proposal

    y = reflect(x_k + step · width ⊙ N(0, I))          (fixed, zero-width parameters stay put)

and a uniform ``u``; the proposal is accepted when ``log u < (R(y) − R(x_k)) / temperature``. The Gaussian
proposal is symmetric and reflection at the bounds keeps it so, so the chains sample ``exp(R / T)`` restricted
to the box. Defaults: ``step`` 0.1 of each range, ``temperature`` 5 reward points (a proposal 5 points worse
is accepted with probability 1/e; the reward's failure scale is 0..60, reward.py).

**Trial order.** The trials of a round are counted chain 0, chain 1, ..., chain K−1; the run stops at the
first success (``stop_at_success``) or when ``budget`` trials are counted. Rollouts are deterministic
(MuJoCo), so a seed gives the same trial sequence whether a round's proposals are evaluated one by one
(``workers=1``, lazily: nothing after a success is simulated) or together through a `cpqplan.jobs` executor
(local processes or Dask). Proposals drawn
but not counted (the budget or a success ended the round) are undrawn: the chain's generator is restored to
its state before the round, so a resumed run draws them again.

**Resume.** `Sampler.state_dict` / `save` hold the chains' points, rewards and generator states, the trial
count, the history and the best point, as JSON; `Sampler.load` continues exactly where ``save`` stopped.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..arguments import positive, whole
from ..errors import ArgumentError, DataFileError
from ..jsonfile import read_json
from ..writing import write_text
from .space import PolicySpace

TEMPERATURE = 5.0
STEP = 0.1
STARTS = ("policy", "centre", "random")


@dataclass(frozen=True)
class Evaluation:
    """What a trial's rollout gives the sampler (the rollout itself stays in the worker)."""

    reward: float
    success: bool
    reason: str
    last_action: int
    reached: float  # how far the rollout got (the executor's own measure: the Negotiator's largest x, cm)
    time_to_goal: float | None
    peak_pitch: float
    peak_impact: float
    sim_time: float
    wall_time: float


# --------------------------------------------------------------------------- the sampler

Evaluate = Callable[[Sequence[Sequence[float]]], list[Evaluation]]


@dataclass
class Trial:
    trial: int  # 1-based, in the fixed interleaved order
    round: int
    chain: int  # -1: the shared start point of round 0
    reward: float
    success: bool
    accepted: bool
    reason: str
    last_action: int
    reached: float
    x: list[float]


class Sampler:
    """K Metropolis–Hastings chains over ``space`` (module docstring)."""

    def __init__(self, space: PolicySpace, *, chains: int = 4, seed: int = 0, temperature: float = TEMPERATURE,
                 step: float = STEP, start: str = "policy", stop_at_success: bool = True) -> None:
        if start not in STARTS:
            raise ArgumentError(f"start must be one of {', '.join(STARTS)}, not {start!r}", field="start")
        whole("chains", chains)
        whole("seed", seed, least=0)
        positive("temperature", temperature)
        positive("step", step)
        self.space = space
        self.n_chains = chains
        self.seed = seed
        self.temperature = temperature
        self.step = step
        self.start = start
        self.stop_at_success = stop_at_success
        self.rngs = [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(chains)]
        self.points: list[list[float] | None] = [None] * chains
        self.rewards: list[float | None] = [None] * chains
        self.round = 0
        self.next_chain = 0  # the first chain of the current round not yet counted (a run ended mid-round)
        self.trials: list[Trial] = []
        self.success_trial: int | None = None
        self.wall_time = 0.0
        self.evaluations = 0
        self.on_trial: Callable[[Trial], None] | None = None

    # ----- bookkeeping
    @property
    def count(self) -> int:
        return len(self.trials)

    @property
    def done(self) -> bool:
        return self.stop_at_success and self.success_trial is not None

    @property
    def best(self) -> Trial | None:
        return max(self.trials, key=lambda t: t.reward, default=None)

    @property
    def rewards_history(self) -> list[float]:
        return [t.reward for t in self.trials]

    # ----- one round's proposals
    def _proposals(self) -> list[tuple[int, list[float], float]]:
        """(chain, point, log u) in counting order."""
        space = self.space
        if self.round == 0:
            if self.start == "random":
                return [(k, space.uniform(self.rngs[k]).tolist(), 0.0) for k in range(self.next_chain, self.n_chains)]
            x = space.initial() if self.start == "policy" else space.centre()
            return [(-1, x.tolist(), 0.0)]
        width = space.width
        out = []
        for k in range(self.next_chain, self.n_chains):
            rng = self.rngs[k]
            noise = rng.standard_normal(len(space))
            u = rng.random()
            y = space.reflect(np.asarray(self.points[k]) + self.step * width * noise)
            out.append((k, y.tolist(), -math.inf if u <= 0 else math.log(u)))
        return out

    def _count(self, chain: int, x: list[float], log_u: float, ev: Evaluation) -> None:
        if chain < 0:  # the shared start: every chain begins there
            self.points = [list(x) for _ in range(self.n_chains)]
            self.rewards = [ev.reward] * self.n_chains
            accepted = True
        elif self.points[chain] is None:  # a random start
            self.points[chain], self.rewards[chain] = list(x), ev.reward
            accepted = True
        else:
            accepted = log_u < (ev.reward - self.rewards[chain]) / self.temperature
            if accepted:
                self.points[chain], self.rewards[chain] = list(x), ev.reward
        self.trials.append(Trial(self.count + 1, self.round, chain, ev.reward, ev.success, bool(accepted),
                                 ev.reason, ev.last_action, ev.reached, list(x)))
        if ev.success and self.success_trial is None:
            self.success_trial = self.count
        if self.on_trial is not None:
            self.on_trial(self.trials[-1])

    def run(self, evaluate: Evaluate, budget: int, on_trial: Callable[[Trial], None] | None = None) -> Sampler:
        """Count trials until ``budget`` (in total, earlier runs included) or the first success; ``on_trial``
        sees each counted trial (progress bars)."""
        began = time.perf_counter()
        self.on_trial = on_trial
        lazy = not getattr(evaluate, "parallel", False)
        while not self.done and self.count < budget:
            saved = [rng.bit_generator.state for rng in self.rngs]
            proposals = self._proposals()
            take = proposals[:budget - self.count]
            counted = 0
            if lazy:
                for chain, x, log_u in take:
                    ev = evaluate([x])[0]
                    self.evaluations += 1
                    self._count(chain, x, log_u, ev)
                    counted += 1
                    if self.done:
                        break
            else:
                evs = evaluate([x for _, x, _ in take])
                self.evaluations += len(take)
                for (chain, x, log_u), ev in zip(take, evs, strict=True):
                    self._count(chain, x, log_u, ev)
                    counted += 1
                    if self.done:
                        break
            if counted < len(proposals):  # undraw what was not counted: a resumed run draws it again
                first = proposals[counted][0]
                for k in range(max(first, 0), self.n_chains):
                    self.rngs[k].bit_generator.state = saved[k]
                self.next_chain = max(first, 0)
                break
            self.round += 1
            self.next_chain = 0
        self.wall_time += time.perf_counter() - began
        return self

    # ----- persistence
    def state_dict(self) -> dict[str, Any]:
        return {
            "version": 2, "names": self.space.names, "with_plan": self.space.with_plan,
            "space": _fingerprint(self.space),
            "chains": self.n_chains, "seed": self.seed, "temperature": self.temperature, "step": self.step,
            "start": self.start, "stop_at_success": self.stop_at_success, "round": self.round,
            "next_chain": self.next_chain,
            "points": self.points, "rewards": self.rewards,
            "rng_states": [rng.bit_generator.state for rng in self.rngs],
            "success_trial": self.success_trial, "trials": [asdict(t) for t in self.trials],
            "wall_time": self.wall_time, "evaluations": self.evaluations,
        }

    def save(self, path: str | Path) -> Path:
        return write_text(path, json.dumps(self.state_dict()))

    @classmethod
    def from_state(cls, space: PolicySpace, state: dict[str, Any]) -> Sampler:
        """The sampler ``state_dict`` saved; ArgumentError unless it was saved for this very space (the same
        parameters, ranges and starting point: the same plan and robot, not just the same names)."""
        if state.get("version") != 2:
            raise ArgumentError("not a sampler saved by this version (it records no policy space)", field="version")
        if state.get("names") != space.names or state.get("space") != _fingerprint(space):
            raise ArgumentError("the saved sampler belongs to another policy space (another plan, robot or "
                                "refinement)", field="space")
        s = cls(space, chains=state["chains"], seed=state["seed"], temperature=state["temperature"],
                step=state["step"], start=state["start"], stop_at_success=state["stop_at_success"])
        s.round = state["round"]
        s.next_chain = state.get("next_chain", 0)
        s.points = [None if p is None else [float(v) for v in p] for p in state["points"]]
        s.rewards = [None if r is None else float(r) for r in state["rewards"]]
        for rng, st in zip(s.rngs, state["rng_states"], strict=True):
            rng.bit_generator.state = st
        s.success_trial = state["success_trial"]
        s.trials = [Trial(**t) for t in state["trials"]]
        s.wall_time = state.get("wall_time", 0.0)
        s.evaluations = state.get("evaluations", 0)
        return s

    @classmethod
    def load(cls, space: PolicySpace, path: str | Path) -> Sampler:
        """`from_state` of a saved file; a file that cannot be read, is not a sampler or belongs to another
        space is a DataFileError naming it."""
        state = read_json(Path(path), DataFileError, "the saved sampler")
        if not isinstance(state, dict):
            raise DataFileError("not a saved sampler (a JSON object)", source=str(path))
        try:
            return cls.from_state(space, state)
        except ArgumentError as exc:
            raise DataFileError(exc.reason, source=str(path), field=exc.field) from exc
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise DataFileError(f"a damaged saved sampler ({type(exc).__name__}: {exc})", source=str(path)) from exc


def _fingerprint(space: PolicySpace) -> list[list[Any]]:
    """What identifies a policy space: per parameter its name, range and starting value (rounded, as JSON
    keeps them), so a sampler resumes only on the plan and robot it was saved for."""
    return [[p.name, round(float(p.low), 9), round(float(p.high), 9), round(float(p.initial), 9)]
            for p in space.parameters]

"""Values for the quantities the robot has no sensor for, from the model's own functions and sums.

A model may name quantities that are not measured: the statics-aware Negotiator's centre-of-mass terms
(ka, ke, kk, comy, kax, kex, kx, comx) are declared as functions with an expression, and sums, of measured
ones. Each tick, before the abstraction, each of them gets the value its defining constraint gives:

- ``y = f(x)`` for a function with an expression;
- the missing term of ``x + y = z`` for a sum;
- ``-x`` for a minus.

The constraints are taken from the rules whose conditions hold on the quantities already known, in the
model's order, until none is missing. They read the measured quantities as the abstraction sees them: a value
within its band of a landmark counts as the landmark's value (``snap``). So a derived term is exactly at its
landmark where the plan's correspondences put it (ke = 0 while the pitch reads zero) and strictly inside an
interval where they do (ke < 0 at any pitch that reads positive, though only 0.7 mm at 10 deg): the abstraction
then reads derived quantities with a hair's band, not a sensor's.

A quantity that no rule defines this tick (its rules' conditions all fail, e.g. a heading-dependent term while
the robot turns between headings) keeps its last value and is *stale* that tick: the model says nothing of
it there, so the executor does not wait for it (matching.py). A quantity that no constraint could ever define
is a model error when execution starts, and the error names it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

from ..errors import ModelError
from ..model import constraints as C
from ..model.compiled import CompiledModel
from ..model.conditions import Condition
from ..units import si_factor, unit

Qualitative = Callable[[str, float], tuple[int, int]]  # (name, value) -> (magnitude, direction)
Snap = Callable[[str, float], float]  # (name, value) -> the landmark's value if the value reads at one, else the value


@dataclass(frozen=True)
class Derivation:
    target: int
    inputs: tuple[int, ...]
    when: Condition
    compute: Callable[[Sequence[float]], float]  # the inputs' SI values -> the target's SI value


def _derivations(model: CompiledModel) -> list[Derivation]:
    out = []
    for rule in model.rules:
        for con in rule.constraints:
            match con:
                case C.Function(x=(0, x), y=(0, y), fn=fn) if fn is not None:
                    qx, qy = model.quantities[x], model.quantities[y]
                    sx, sy = si_factor(unit(qx.unit)), si_factor(unit(qy.unit))
                    out.append(Derivation(y, (x,), rule.when, lambda v, f=fn, sx=sx, sy=sy: f(v[0] / sx) * sy))
                case C.Sum(x=(0, x), y=(0, y), z=(0, z)):
                    out += [Derivation(z, (x, y), rule.when, lambda v: v[0] + v[1]),
                            Derivation(x, (z, y), rule.when, lambda v: v[0] - v[1]),
                            Derivation(y, (z, x), rule.when, lambda v: v[0] - v[1])]
                case C.Minus(x=(0, x), y=(0, y)):
                    out += [Derivation(y, (x,), rule.when, lambda v: -v[0]),
                            Derivation(x, (y,), rule.when, lambda v: -v[0])]
    return out


class Derived:
    """Fills in a model's unmeasured quantities, tick after tick, given the names the robot measures."""

    def __init__(self, model: CompiledModel, measured: set[str]) -> None:
        self.names = [q.name for q in model.quantities]
        self.scales = [si_factor(unit(q.unit)) for q in model.quantities]  # SI inside: a sum may mix cm and m
        self.missing = [i for i, name in enumerate(self.names) if name not in measured]
        self.derivations = [d for d in _derivations(model) if d.target in self.missing]
        self.last: dict[int, float] = {}
        self.stale: set[str] = set()  # the derived quantities no rule defined on the last tick
        reachable = {i for i, name in enumerate(self.names) if name in measured}
        grew = True
        while grew:
            new = {d.target for d in self.derivations if d.target not in reachable and set(d.inputs) <= reachable}
            reachable |= new
            grew = bool(new)
        if undefined := [self.names[i] for i in self.missing if i not in reachable]:
            raise ModelError(f"the robot does not measure {', '.join(undefined)}, and no function with an "
                             "expression, sum or minus of the model defines it from what it measures",
                             source=model.source, field="quantities")

    @property
    def derived_names(self) -> list[str]:
        return [self.names[i] for i in self.missing]

    def fill(self, obs: Mapping[str, float], qualitative: Qualitative, snap: Snap | None = None) -> dict[str, float]:
        """``obs`` with a value (in the model's units) for every quantity of the model, computed from the
        measured values as ``snap`` reads them."""
        out = dict(obs)
        if not self.missing:  # the robot measures them all (the kinematic model): nothing to do each tick
            return out
        read = snap or (lambda name, value: value)
        known = {i: read(name, obs[name]) * self.scales[i] for i, name in enumerate(self.names) if name in obs}

        def get(step: int, q: int) -> tuple[int, int]:
            if q not in known:
                raise KeyError(q)
            return qualitative(self.names[q], known[q] / self.scales[q])

        grew = True
        while grew:
            grew = False
            for d in self.derivations:
                if d.target in known or any(i not in known for i in d.inputs) or not _holds(d.when, get):
                    continue
                value = d.compute([known[i] for i in d.inputs])
                if math.isfinite(value):
                    known[d.target] = value
                    grew = True
        self.stale = {self.names[i] for i in self.missing if i not in known}
        for i in self.missing:
            value = known.get(i, self.last.get(i, 0.0))
            self.last[i] = value
            out[self.names[i]] = value / self.scales[i]
        return out


def _holds(when: Condition, get: Callable[[int, int], tuple[int, int]]) -> bool:
    try:
        return when.holds(get)
    except KeyError:  # the condition reads a quantity not known yet this tick
        return False

"""How a control quantity acts on another quantity, read off the model: the sign and the number of integrations.

A feedback skill holds a quantity ``q`` at a landmark through a control ``u`` (docs/execution.md, "Skills").
The law's sign and form come from the model's constraints in the rules active in the plan's state, followed
from ``u`` to ``q`` along the shortest chain of relations:

- ``M+(a, b)`` / ``M-(a, b)``: a change of either moves the other the same / the opposite way;
- ``minus(a, b)``: opposite; ``sum(x, y, z)`` (x + y = z): z with x and with y, x with z and against y;
- ``mult(x, y, z)`` (x * y = z): z with x as y's sign (none where y is zero), and the other way round;
- ``function(x, y)``: the sign of the segment x is on, both ways;
- ``deriv(x, v)``: v drives x through one integration (not the other way: a rate follows no position).

A quantity that is integrated (the ``x`` of an active ``deriv``) is a state of the system: it changes only
through its rate, so no algebraic relation moves it (in ``psi = phi + beta`` with ``deriv(phi, omega)``, a
change of ``beta`` moves ``psi``, not ``phi``).

The chain's sign product says which way ``u`` pushes ``q``; its count of integrations (the *order*) says what
the law feeds back: order 0 or 1 the error alone, order 2 (a force on a position) the error and the rate (a PD
law). No chain (the model does not relate them) means no feedback through that control.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

from ..model import constraints as C
from ..model.compiled import CompiledModel

Edge = tuple[int, int, int, int]  # (from quantity, to quantity, sign, integrations)


@dataclass(frozen=True)
class Influence:
    """``control`` moves ``quantity`` with ``sign`` through ``order`` integrations."""

    control: str
    quantity: str
    sign: int
    order: int


def _segment_sign(con: C.Function, magnitude: int) -> int:
    """The sign of the function's slope where x is at ``magnitude`` (0 at a turning point)."""
    xs = [p[0] for p in con.points]
    for i, shape in enumerate(con.shapes):
        if 2 * xs[i] <= magnitude <= 2 * xs[i + 1]:
            return shape
    return 0


def _side(magnitude: int, zero: int) -> int:
    """+1 / -1 / 0: a magnitude above, below or at the zero landmark (index ``zero``)."""
    return (magnitude > 2 * zero) - (magnitude < 2 * zero)


def _active(model: CompiledModel, state: Sequence[tuple[int, int]]) -> list[C.Constraint]:
    return [con for rule in model.rules if not rule.transition and rule.when.holds(lambda step, i: state[i])
            for con in rule.constraints]


def edges_in(model: CompiledModel, state: Sequence[tuple[int, int]]) -> list[Edge]:
    """The relations of the rules active in ``state``, as signed edges (module docstring); nothing moves a
    quantity the active rules hold constant, and only its rate moves an integrated one."""
    active = _active(model, state)
    constant = {con.x[1] for con in active if isinstance(con, C.Constant)}
    integrated = {con.x[1] for con in active if isinstance(con, C.Deriv)}
    return [edge for edge in _relations(model, state)
            if edge[1] not in constant and not (edge[1] in integrated and edge[3] == 0)]


def _relations(model: CompiledModel, state: Sequence[tuple[int, int]]) -> list[Edge]:
    out: list[Edge] = []
    for con in _active(model, state):
        match con:
            case C.Monotone(x=(0, a), y=(0, b), sign=s):
                out += [(a, b, s, 0), (b, a, s, 0)]
            case C.Minus(x=(0, a), y=(0, b)):
                out += [(a, b, -1, 0), (b, a, -1, 0)]
            case C.Sum(x=(0, x), y=(0, y), z=(0, z)):
                out += [(x, z, 1, 0), (y, z, 1, 0), (z, x, 1, 0), (y, x, -1, 0), (z, y, 1, 0), (x, y, -1, 0)]
            case C.Function(x=(0, x), y=(0, y)):
                s = _segment_sign(con, state[x][0])
                if s:
                    out += [(x, y, s, 0), (y, x, s, 0)]
            case C.Mult(x=(0, x), y=(0, y), z=(0, z), zeros=zeros):
                sx, sy = (_side(state[i][0], zero) for i, zero in ((x, zeros[0]), (y, zeros[1])))
                out += [(a, b, s, 0) for a, b, s in ((x, z, sy), (z, x, sy), (y, z, sx), (z, y, sx)) if s]
            case C.Deriv(x=(0, x), y=(0, v)):
                out.append((v, x, 1, 1))
    return out


def influence(model: CompiledModel, state: Sequence[tuple[int, int]], control: str,
              quantity: str) -> Influence | None:
    """How ``control`` acts on ``quantity`` in ``state`` (module docstring), or None. The chain does not pass
    through other control quantities (they are held by their own commands)."""
    start, goal = model.index[control], model.index[quantity]
    controls = {q.index for q in model.quantities if q.control}
    edges: dict[int, list[Edge]] = {}
    for edge in edges_in(model, state):
        edges.setdefault(edge[0], []).append(edge)
    seen = {start: (1, 0)}
    queue = deque([start])
    while queue:
        node = queue.popleft()
        sign, order = seen[node]
        if node == goal:
            return Influence(control, quantity, sign, order)
        for _, to, s, k in edges.get(node, []):
            if to not in seen and to not in controls:
                seen[to] = (sign * s, order + k)
                queue.append(to)
    return None

"""Forward interval propagation on the witness grid (the explicit engine's quantitative check).

Each state carries a box: per quantity, integer bounds that contain every witness value some valid
witness sequence could give it. Bounds start from the magnitude, are narrowed by the enforced
``sum``/``minus``/``mult`` forms (bounds consistency, to a fixpoint), and are carried to the next
state through the direction order and the pairwise M+/M-/constant orders. Every step is sound, so
the check is a relaxation of the witness semantics: a plan with a valid witness always passes.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Sequence

from ..model import constraints as C
from ..model.compiled import CompiledModel
from .witness import LinearForm, ProductForm, linear_form, order, pair_key, product_form

INF = math.inf
Bounds = tuple[float, float]
Box = tuple[Bounds, ...]
State = tuple[tuple[int, int], ...]
MAX_ROUNDS = 20


class Propagator:
    """Interval propagation for one model (forms are computed once)."""

    def __init__(self, model: CompiledModel) -> None:
        self.model = model
        self._forms: dict[C.Constraint, LinearForm | ProductForm] = {}
        # per quantity, its magnitudes' bounds (asked for every quantity of every successor)
        self._bounds = [[q.bounds(m) for m in range(q.top + 1)] for q in model.quantities]

    def _form(self, con: C.Constraint) -> LinearForm | ProductForm | None:
        if con not in self._forms:
            if isinstance(con, C.Sum | C.Minus):
                self._forms[con] = linear_form(self.model, con)
            elif isinstance(con, C.Mult):
                self._forms[con] = product_form(self.model, con)
            else:
                return None
        return self._forms[con]

    def magnitude_box(self, state: State) -> Box:
        return tuple([bounds[m] for bounds, (m, _) in zip(self._bounds, state, strict=True)])

    def initial(self, state: State, active: Iterable[C.Constraint]) -> Box | None:
        return self.narrow(list(self.magnitude_box(state)), active)

    def step(self, prev: State, prev_box: Box, prev_active: Sequence[C.Constraint], state: State,
             active: Sequence[C.Constraint]) -> Box | None:
        """The box of ``state`` reached from ``prev`` (None: no witness can exist)."""
        box = list(self.magnitude_box(state))
        for i, ((_, dp), (_, dn)) in enumerate(zip(prev, state, strict=True)):
            lo, hi = box[i]
            plo, phi = prev_box[i]
            rule = order(dp, dn)
            if rule in ("=", ">="):
                lo = max(lo, plo)
            if rule in ("=", "<="):
                hi = min(hi, phi)
            box[i] = (lo, hi)
        both = {pair_key(c) for c in prev_active} & {pair_key(c) for c in active}
        both.discard(None)
        for key in both:
            if key[0] == "C":
                i = key[1]
                box[i] = (max(box[i][0], prev_box[i][0]), min(box[i][1], prev_box[i][1]))
        result = self.narrow(box, active)
        if result is None:
            return None
        box = list(result)
        for key in both:
            if key[0] == "M":
                _, x, y, sign = key
                for a, b, s in ((x, y, sign), (y, x, sign)):
                    up = box[a][0] > prev_box[a][1]  # a certainly increased
                    down = box[a][1] < prev_box[a][0]  # a certainly decreased
                    if (up and s > 0) or (down and s < 0):
                        box[b] = (max(box[b][0], prev_box[b][0]), box[b][1])
                    if (down and s > 0) or (up and s < 0):
                        box[b] = (box[b][0], min(box[b][1], prev_box[b][1]))
        return self.narrow(box, active)

    def narrow(self, box: list[Bounds], active: Iterable[C.Constraint]) -> Box | None:
        """Bounds consistency to a fixpoint: a form runs again only when a quantity it reads changed
        (at most 2 * MAX_ROUNDS runs of each form on average; narrowing is sound wherever it stops)."""
        if any(lo > hi for lo, hi in box):
            return None
        forms = [f for f in (self._form(c) for c in active) if f is not None]
        readers: dict[int, list[int]] = {}
        for i, form in enumerate(forms):
            for q in form.reads:
                readers.setdefault(q, []).append(i)
        queue = deque(range(len(forms)))
        queued = [True] * len(forms)
        # twice the runs of MAX_ROUNDS full rounds: the work list re-runs a form after its own narrowings
        # too, so on a box that does not converge it needs more runs to get as far as the rounds did
        budget = 2 * MAX_ROUNDS * len(forms)
        while queue and budget:
            budget -= 1
            i = queue.popleft()
            queued[i] = False
            form = forms[i]
            changed = _narrow_linear(form, box) if isinstance(form, LinearForm) else _narrow_product(form, box)
            if changed is None:
                return None
            for q in changed:
                for j in readers.get(q, ()):
                    if not queued[j]:
                        queued[j] = True
                        queue.append(j)
        return tuple(box)


def _narrow_linear(form: LinearForm, box: list[Bounds]) -> list[int] | None:
    """Bounds consistency for ``-tol <= Σ c w <= tol``: the quantities it narrowed, None if empty.

    The sums of the other terms' bounds are the total minus the term; infinite bounds (all of one sign
    in each sum) are counted instead of added, since inf - inf is nan."""
    tol = form.tol
    terms = []
    lo_sum = hi_sum = 0
    lo_inf = hi_inf = 0
    for q, c in form.coefs:
        lo, hi = box[q]
        t_lo, t_hi = (lo * c, hi * c) if c > 0 else (hi * c, lo * c)
        terms.append((q, c, t_lo, t_hi))
        if t_lo == -INF:
            lo_inf += 1
        else:
            lo_sum += t_lo
        if t_hi == INF:
            hi_inf += 1
        else:
            hi_sum += t_hi
    if (not lo_inf and lo_sum > tol) or (not hi_inf and hi_sum < -tol):
        return None
    changed = []
    for q, c, t_lo, t_hi in terms:
        rest_lo = -INF if lo_inf - (t_lo == -INF) else lo_sum - (t_lo if t_lo != -INF else 0)
        rest_hi = INF if hi_inf - (t_hi == INF) else hi_sum - (t_hi if t_hi != INF else 0)
        # c*w in [-tol - rest_hi, tol - rest_lo]
        lo_cw, hi_cw = -tol - rest_hi, tol - rest_lo
        if c > 0:
            new = (_ceil(lo_cw / c), _floor(hi_cw / c))
        else:
            new = (_ceil(hi_cw / c), _floor(lo_cw / c))
        lo, hi = max(box[q][0], new[0]), min(box[q][1], new[1])
        if (lo, hi) != box[q]:
            if lo > hi:
                return None
            box[q] = (lo, hi)
            changed.append(q)
    return changed


def _narrow_product(form: ProductForm, box: list[Bounds]) -> list[int] | None:
    """Narrow z from x*y (x and y are not narrowed back: sound, and enough for a relaxation)."""
    (xlo, xhi), (ylo, yhi) = box[form.x], box[form.y]
    if math.inf in (abs(xlo), abs(xhi), abs(ylo), abs(yhi)):
        return []
    products = [a * b for a in (xlo, xhi) for b in (ylo, yhi)]
    slack = form.b * (max(abs(xlo), abs(xhi)) + max(abs(ylo), abs(yhi))) + form.a
    lo = _ceil((form.b * min(products) - slack) / form.a)
    hi = _floor((form.b * max(products) + slack) / form.a)
    zlo, zhi = max(box[form.z][0], lo), min(box[form.z][1], hi)
    if zlo > zhi:
        return None
    changed = [form.z] if (zlo, zhi) != box[form.z] else []
    box[form.z] = (zlo, zhi)
    return changed


def _ceil(v: float) -> float:
    return v if math.isinf(v) else math.ceil(v - 1e-9)


def _floor(v: float) -> float:
    return v if math.isinf(v) else math.floor(v + 1e-9)

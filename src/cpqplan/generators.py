"""Model families of any size, for scaling measurements.

``tanks(n)`` is the N-tank cascade: a controlled inflow fills tank 1, each tank drains into the next
once its level passes ``half`` (below it the outlet is dry), and the goal is the last tank reaching
``full`` while rising. It has the shape of ASPQSIM's tanks_N examples, written here from the
physics; its minimal plan grows linearly with n.
"""

from __future__ import annotations

from . import arguments
from .errors import ArgumentError
from .model.spec import Constraint, Model, Quantity, Rule, Scenario

FLOW = [{"zero": 0}, {"max": 10}]
# the most tanks a cascade has: 3001 quantities, a 0.65 MiB file (a third of the most a model file may hold,
# MAX_MODEL_BYTES) made in ~3 s and ~170 MB; beyond, the generator and loading grow without use
MAX_TANKS = 1000


def tanks(n: int, *, quantitative: bool = False) -> Model:
    """The cascade of ``n`` tanks (1 to MAX_TANKS; else an ArgumentError naming ``n``)."""
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_TANKS:
        raise ArgumentError(f"a cascade has 1 to {MAX_TANKS} tanks, not {n!r}", field="n")
    arguments.flag("quantitative", quantitative)
    quantities = {"inflow": Quantity(name="inflow", landmarks=FLOW, control=True)}
    rules = []
    for i in range(1, n + 1):
        source = "inflow" if i == 1 else f"outflow{i - 1}"
        quantities[f"level{i}"] = Quantity(name=f"level{i}", landmarks=[{"zero": 0}, {"half": 50}, {"full": 100}])
        quantities[f"outflow{i}"] = Quantity(name=f"outflow{i}", landmarks=FLOW)
        quantities[f"netflow{i}"] = Quantity(name=f"netflow{i}", landmarks=[{"min": -10}, {"zero": 0}, {"max": 10}])
        rules += [
            Rule(name=f"tank{i}", constraints=[
                Constraint(kind="M+", args=(f"netflow{i}", f"level{i}")),
                Constraint(kind="sum", args=(f"netflow{i}", f"outflow{i}", source)),
                Constraint(kind="deriv", args=(f"level{i}", f"netflow{i}"))]),
            Rule(name=f"tank{i}_dry", when=f"level{i} in [zero, half)",
                 constraints=[Constraint(kind="constant", args=(f"outflow{i}", "zero"))]),
            Rule(name=f"tank{i}_outlet", when=f"level{i} in (half, full]",
                 constraints=[Constraint(kind="M+", args=(f"outflow{i}", f"level{i}"),
                                         corr=(("zero", "half"), ("max", "full")))]),
        ]
    initial = {"inflow": "zero/std", **{f"level{i}": "zero/std" for i in range(1, n + 1)}}
    scenario = Scenario(name="fill", doc=f"fill the last of {n} tanks", initial=initial,
                        goal={f"level{n}": "full/inc"},
                        options={"semantics": "kuipers", "quantitative": quantitative})
    return Model(name=f"tanks_{n}", doc=f"a cascade of {n} tanks (generated)", quantities=quantities,
                 rules=rules, scenarios={"fill": scenario}, default_scenario="fill")

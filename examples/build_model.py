"""Build a model in Python, save it as YAML, and plan with it (a heated room, control: heater power)."""

import tempfile
from pathlib import Path

import cpqplan
from cpqplan import rules

model = cpqplan.Model(
    name="room",
    parameters={"t_out": "5 degC", "t_comfort": "20 degC", "p_max": "2 kW"},
    quantities=[
        cpqplan.Quantity(name="power", landmarks=[{"off": 0}, {"full": "p_max"}], unit="kW",
                         resolution="10 W", control=True),
        cpqplan.Quantity(name="gap", landmarks=[{"zero": 0}, {"comfort": "t_comfort - t_out"}, "inf"],
                         unit="K", resolution="0.1 K",
                         doc="room temperature above the outside temperature"),
        cpqplan.Quantity(name="loss", landmarks=[{"zero": 0}, "inf"], unit="kW", resolution="10 W"),
        cpqplan.Quantity(name="net", landmarks=["minf", {"zero": 0}, "inf"], unit="kW", resolution="10 W"),
    ],
    rules=[
        rules.rule("heat", rules.mplus("gap", "loss", corr=[("zero", "zero")]),
                   rules.add("net", "loss", "power"), rules.deriv("gap", "net")),
    ],
    scenarios={"warm_up": cpqplan.Scenario(initial={"power": "off/std", "gap": "zero/std"},
                                           goal={"gap": "comfort"})},
)

path = Path(tempfile.mkdtemp()) / "room.yaml"
path.write_text(cpqplan.dump_yaml(model))
problem = cpqplan.load_problem(path, "warm_up")
result = cpqplan.plan(problem)
print(result.status.value, "in", result.plan.length, "transitions,", len(result.plan.actions()), "actions")
for action in result.plan.actions():
    print(action.number, action.controls, "states", action.start, "to", action.end)
print(cpqplan.validate_plan(problem, result.plan))

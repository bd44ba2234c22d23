"""Load a shipped model, plan for one of its scenarios, and print the plan."""

import cpqplan

problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
result = cpqplan.plan(problem)
print(result.status.value, "in", result.plan.length, "transitions")
for i in range(len(result.plan.states)):
    print(i, result.plan.label(i, problem.model.index["level"]))
print(cpqplan.validate_plan(problem, result.plan))

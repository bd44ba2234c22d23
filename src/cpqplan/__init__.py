"""cpqplan: qualitative planning with quantitative constraints.

Load or build a QSIM model, state a problem, and plan::

    import cpqplan
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    result = cpqplan.solve(problem)                  # CP-SAT, growing horizon
    print(result.status, result.plan.length)
    result = cpqplan.plan(problem)                   # the explicit engine: A* with MaxQMD
"""

from __future__ import annotations

from . import rules
from .engines.explicit import plan, simulate
from .errors import CpqplanError, ModelError, PlanFileError, ProblemError
from .model.compiled import CompiledModel, compile_model
from .model.loader import dump_yaml, load_model, load_spec
from .model.problem import Problem, build_problem, load_problem
from .model.spec import Forbidden, Landmark, Model, Parameter, Quantity, Rule, Scenario
from .plan import Plan
from .shipped import shipped_model, shipped_models
from .solve import solve
from .status import Status
from .validate import Verdict, validate_plan

__version__ = "0.1.0"

__all__ = [
    "CompiledModel", "CpqplanError", "Forbidden", "Landmark", "Model", "ModelError", "Parameter", "Plan",
    "PlanFileError", "Problem", "ProblemError", "Quantity", "Rule", "Scenario", "Status", "Verdict",
    "build_problem", "compile_model", "dump_yaml", "load_model", "load_problem", "load_spec", "plan",
    "rules", "shipped_model", "shipped_models", "simulate", "solve", "validate_plan",
]

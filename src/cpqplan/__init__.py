"""cpqplan: qualitative planning with quantitative constraints.

Load or build a QSIM model, state a problem, and plan::

    import cpqplan
    problem = cpqplan.load_problem(cpqplan.shipped_model("bathtub"), "fill")
    result = cpqplan.solve(problem)                  # CP-SAT, growing horizon
    print(result.status, result.plan.length)
    result = cpqplan.plan(problem)                   # the explicit engine: A* with MaxQMD
"""

from __future__ import annotations

import sys
import types
from importlib import import_module
from typing import TYPE_CHECKING, Any

# name -> the module that defines it: imported on first use, so that ``import cpqplan.errors`` (the command
# line's start) does not load the engines, pint and the rest
_EXPORTS = {
    "rules": ".rules", "plan": ".engines.explicit", "simulate": ".engines.explicit",
    "CpqplanError": ".errors", "ModelError": ".errors", "PlanFileError": ".errors", "ProblemError": ".errors",
    "CompiledModel": ".model.compiled", "compile_model": ".model.compiled",
    "dump_yaml": ".model.loader", "load_model": ".model.loader", "load_spec": ".model.loader",
    "Problem": ".model.problem", "build_problem": ".model.problem", "load_problem": ".model.problem",
    "Forbidden": ".model.spec", "Landmark": ".model.spec", "Model": ".model.spec", "Parameter": ".model.spec",
    "Quantity": ".model.spec", "Rule": ".model.spec", "Scenario": ".model.spec",
    "Plan": ".plan", "shipped_model": ".shipped", "shipped_models": ".shipped", "solve": ".solve",
    "Status": ".status", "Verdict": ".validate", "validate_plan": ".validate",
}

if TYPE_CHECKING:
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


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'cpqplan' has no attribute {name!r}")
    module = import_module(_EXPORTS[name], __name__)
    value = module if name == "rules" else getattr(module, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


class _Package(types.ModuleType):
    """The package, whose functions ``plan`` and ``solve`` share their names with modules (plan.py, solve.py):
    importing such a module sets the package's attribute to it, which would hide the function; the function
    keeps the name (the module stays reachable by ``from cpqplan.plan import ...``, through sys.modules)."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in _FUNCTIONS and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


_FUNCTIONS = ("plan", "solve")
sys.modules[__name__].__class__ = _Package


__version__ = "0.1.0"

__all__ = [
    "CompiledModel", "CpqplanError", "Forbidden", "Landmark", "Model", "ModelError", "Parameter", "Plan",
    "PlanFileError", "Problem", "ProblemError", "Quantity", "Rule", "Scenario", "Status", "Verdict",
    "build_problem", "compile_model", "dump_yaml", "load_model", "load_problem", "load_spec", "plan",
    "rules", "shipped_model", "shipped_models", "simulate", "solve", "validate_plan",
]

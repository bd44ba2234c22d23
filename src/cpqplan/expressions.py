"""Safe evaluation of arithmetic expressions over model parameters (never ``eval``).

Landmark values and parameter defaults may be written as ``x_step + f_length``, ``2*h``, ``pi/2 * rad``
or ``20 cm``. Names resolve to parameters first, then to the constants ``pi`` and ``e``, then to units.
"""

from __future__ import annotations

import ast
import math
import numbers
import operator
import warnings
from collections.abc import Callable, Mapping

import pint
import simpleeval

from .units import finite, looks_like_quantity, magnitude_in, parse_quantity, registry, si_factor


class Unresolved(ValueError):
    """An expression names a parameter that has an error of its own: that error is reported, so callers
    collecting problems skip this one."""


def _real(value: pint.Quantity | float) -> pint.Quantity | float:
    """``value``, if it is real: a power of a negative number (``sqrt(-1)``, ``(-8)**(1/3)``) is complex."""
    if isinstance(getattr(value, "magnitude", value), complex):
        raise ValueError("a root of a negative number is not a real number")
    return value


def _numbers(*operands: object) -> None:
    """Arithmetic takes numbers (NumPy's too: a plant's readings) and quantities only: ``'a' * 10**9`` would
    build a gigabyte string."""
    for x in operands:
        if isinstance(x, bool) or not isinstance(x, numbers.Real | pint.Quantity):
            raise ValueError(f"{x!r} is not a number or a quantity")


def _arithmetic(op: Callable) -> Callable:
    def checked(*operands):
        _numbers(*operands)
        return op(*operands)

    return checked


def _power(base, exponent):
    _numbers(base, exponent)
    if abs(float(getattr(exponent, "magnitude", exponent))) > 100:
        raise ValueError("exponent too large")
    if isinstance(base, int):  # a float power overflows with an error; an integer one grows without bound
        base = float(base)
    return _real(operator.pow(base, exponent))


FUNCTIONS = {
    "sqrt": lambda x: _power(x, 0.5),
    "abs": abs,
    "min": min,
    "max": max,
    "sin": lambda x: math.sin(_radians(x)),
    "cos": lambda x: math.cos(_radians(x)),
    "tan": lambda x: math.tan(_radians(x)),
    # inverse functions give radians as plain numbers (a plant's expression readings, in SI)
    "asin": lambda x: math.asin(_ratio(x)),
    "acos": lambda x: math.acos(_ratio(x)),
    "atan": lambda x: math.atan(_ratio(x)),
}
CONSTANTS = {"pi": math.pi, "e": math.e}


# plain arithmetic only: the operands are numbers and pint quantities, never strings or containers
OPERATORS = {
    ast.Add: _arithmetic(operator.add),
    ast.Sub: _arithmetic(operator.sub),
    ast.Mult: _arithmetic(operator.mul),
    ast.Div: _arithmetic(operator.truediv),
    ast.Pow: _power,
    ast.USub: _arithmetic(operator.neg),
    ast.UAdd: _arithmetic(operator.pos),
}


def _parse(text: str) -> ast.AST:
    """The one expression ``text`` is (simpleeval would evaluate the first of ``a; b`` and ignore ``x = 1``
    with a warning); Python's own syntax warnings stay quiet, the error says what is wrong."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)
            body = ast.parse(text).body
    except RecursionError as exc:
        raise ValueError(f"cannot evaluate {text[:40]!r}...: nested too deeply") from exc
    if len(body) != 1 or not isinstance(body[0], ast.Expr):
        raise ValueError(f"{text!r} is not one expression")
    return body[0]


def _ratio(x: pint.Quantity | float) -> float:
    """The plain number of a dimensionless value: an inverse function's argument."""
    if isinstance(x, pint.Quantity):
        return float(x.to("dimensionless").magnitude)
    return float(x)


def _radians(x: pint.Quantity | float) -> float:
    if isinstance(x, pint.Quantity):
        return float(x.to("rad").magnitude)
    return float(x)


def evaluate(expression: str | float | int,
             parameters: Mapping[str, pint.Quantity | None]) -> pint.Quantity | float:
    """Evaluate ``expression`` to a finite number or quantity; raises ValueError with a readable reason on
    any failure (``Unresolved`` if it names a parameter given as None: one whose own value failed)."""
    if isinstance(expression, bool):
        raise ValueError("a boolean is not a number")
    if isinstance(expression, int | float):
        return finite(expression, repr(expression))
    if not isinstance(expression, str):
        raise ValueError(f"{expression!r} is not a number, a number with a unit or an expression")
    text = expression.strip()
    if looks_like_quantity(text):
        return _checked(parse_quantity(text), text)

    def resolve(node):  # simpleeval name handler
        name = node.id
        if name in parameters:
            if parameters[name] is None:
                raise Unresolved(f"parameter {name!r} has an error")
            return parameters[name]
        if name in CONSTANTS:
            return CONSTANTS[name]
        try:
            return registry().Quantity(1, name)
        except (pint.UndefinedUnitError, AttributeError, ValueError) as exc:
            raise ValueError(f"unknown name {name!r} (not a parameter, constant or unit)") from exc

    evaluator = simpleeval.SimpleEval(operators=OPERATORS, functions=FUNCTIONS, names=resolve)
    try:
        value = evaluator.eval(text, previously_parsed=_parse(text))
    except ValueError:
        raise
    except (simpleeval.InvalidExpression, SyntaxError, RecursionError) as exc:
        raise ValueError(f"cannot evaluate {text!r}: {exc}") from exc
    except pint.DimensionalityError as exc:
        raise ValueError(f"units do not match in {text!r}: {exc}") from exc
    except (TypeError, ZeroDivisionError, OverflowError) as exc:
        raise ValueError(f"cannot evaluate {text!r}: {exc}") from exc
    if isinstance(value, bool) or not isinstance(value, int | float | pint.Quantity):
        raise ValueError(f"{text!r} does not evaluate to a number")
    return _checked(value, text)


def _checked(value: pint.Quantity | float, text: str) -> pint.Quantity | float:
    """``value`` with a finite, real magnitude (a plain number as a float)."""
    if isinstance(value, pint.Quantity):
        finite(_real(value).magnitude, text)
        return value
    return finite(_real(value), text)


def _si(value: pint.Quantity | float) -> float:
    return float(value.to_base_units().magnitude) if isinstance(value, pint.Quantity) else float(value)


class UnitFunction:
    """``expression`` as a function of one variable: x in ``x_unit`` to the result in ``y_unit``, with units
    checked on every call (a class, not a closure, so compiled models pickle for worker processes)."""

    def __init__(self, expression: str, parameters: Mapping[str, pint.Quantity], variable: str,
                 x_unit: pint.Unit, y_unit: pint.Unit) -> None:
        self.expression, self.parameters, self.variable = expression, dict(parameters), variable
        self.x_unit, self.y_unit = x_unit, y_unit

    def __call__(self, x: float) -> float:
        value = evaluate(self.expression, {**self.parameters, self.variable: registry().Quantity(x, self.x_unit)})
        return magnitude_in(value, self.y_unit)


class FloatExpression:
    """An expression of several variables on plain floats: parsed once, every name in SI base units, each
    variable scaled from its unit and the result to ``y_unit``. Where an expression is evaluated thousands of
    times (a function's envelope, a plant's readings every tick) a pint evaluation (~0.2 ms) is too slow. A bare
    number means "in the result's unit" to `evaluate` but "in SI" here, so callers use it only where the two
    agree."""

    def __init__(self, expression: str, parameters: Mapping[str, pint.Quantity],
                 variables: Mapping[str, pint.Unit], y_unit: pint.Unit) -> None:
        self.expression = str(expression).strip()
        self.names = {name: _si(value) for name, value in parameters.items()}
        self.scales = {name: si_factor(u) for name, u in variables.items()}
        self.y_scale = si_factor(y_unit)
        self._parsed: tuple[simpleeval.SimpleEval, ast.AST] | None = None

    def __getstate__(self) -> dict:
        return {**self.__dict__, "_parsed": None}

    def _resolve(self, node):
        if node.id in self.names:
            return self.names[node.id]
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        return _si(registry().Quantity(1, node.id))

    def __call__(self, values: Mapping[str, float]) -> float:
        if self._parsed is None:
            evaluator = simpleeval.SimpleEval(operators=OPERATORS, functions=FUNCTIONS, names=self._resolve)
            self._parsed = (evaluator, evaluator.parse(self.expression))
        evaluator, tree = self._parsed
        for name, scale in self.scales.items():
            self.names[name] = values[name] * scale
        return float(evaluator.eval("", previously_parsed=tree)) / self.y_scale


class FloatFunction:
    """`UnitFunction` on plain floats (a `FloatExpression` of its one variable): a function's envelope samples
    it thousands of times."""

    def __init__(self, expression: str, parameters: Mapping[str, pint.Quantity], variable: str,
                 x_unit: pint.Unit, y_unit: pint.Unit) -> None:
        self.expression, self.variable = str(expression).strip(), variable
        self._float = FloatExpression(expression, parameters, {variable: x_unit}, y_unit)

    def __call__(self, x: float) -> float:
        return self._float({self.variable: x})

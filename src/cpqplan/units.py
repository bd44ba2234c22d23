"""Units: one pint registry for the whole library, and parsing of user values like ``20cm``."""

from __future__ import annotations

import math
import re
from functools import cache

import pint

# a number (not followed by an exponent it failed to take, as in ``1e308*10``) and an optional unit
_NUMBER_WITH_UNIT = re.compile(r"^\s*([-+]?(\d+(\.\d*)?|\.\d+)([eE][-+]?\d+)?)(?![eE][-+]?\d)"
                               r"\s*([A-Za-z_°][\w/*^ .°]*)?\s*$")


@cache
def registry() -> pint.UnitRegistry:
    """The shared registry (cached on disk by pint, so start-up stays fast)."""
    return pint.UnitRegistry(cache_folder=":auto:", autoconvert_offset_to_baseunit=True)


def unit(name: str) -> pint.Unit:
    """Parse a unit name (``cm``, ``deg``, ``cm/s``, ``1`` for dimensionless)."""
    if name.strip() in ("", "1", "dimensionless"):
        return registry().dimensionless
    try:
        return registry().Unit(name)
    except Exception as exc:  # pint's parser fails on bad text with TokenError, AssertionError, KeyError, ...
        raise ValueError(f"unknown unit {name!r}") from exc


def si_factor(target: pint.Unit) -> float:
    """The SI base-unit value of one ``target`` (0.01 for cm, pi/180 for deg)."""
    return float(registry().Quantity(1, target).to_base_units().magnitude)


def finite(number: float | int, text: str) -> float:
    """``number`` as a float, if it is finite (``text`` shows it in the message): NaN, infinity and an overflow
    (``1e999``, an integer too large for a float) are refused."""
    try:
        value = float(number)
    except OverflowError:
        value = math.inf
    if not math.isfinite(value):
        shown = text if len(text) <= 40 else f"{text[:30]}... ({len(text)} characters)"
        raise ValueError(f"{shown} is not a finite number (NaN, infinite, or too large)")
    return value


def looks_like_quantity(text: str) -> bool:
    """True for a plain number with an optional unit, such as ``20cm`` or ``0.2 m``."""
    return bool(_NUMBER_WITH_UNIT.match(text))


def parse_quantity(text: str) -> pint.Quantity:
    """Parse ``20cm``, ``0.2 m`` or ``90 deg`` into a pint quantity (a bare number is dimensionless)."""
    match = _NUMBER_WITH_UNIT.match(text)
    if not match:
        raise ValueError(f"not a number with a unit: {text!r}")
    number, unit_text = float(match.group(1)), match.group(5)
    return registry().Quantity(number, unit(unit_text) if unit_text else registry().dimensionless)


def magnitude_in(value: pint.Quantity | float, target: pint.Unit) -> float:
    """The magnitude of ``value`` in ``target`` units, finite; a bare number is taken to be in ``target``."""
    if not isinstance(value, pint.Quantity):
        return finite(value, str(value))
    if value.dimensionless and target.dimensionality:
        # a dimensionless result in a quantity with a unit: the number is meant in that unit
        return finite(value.magnitude, str(value.magnitude))
    try:
        return finite(value.to(target).magnitude, f"{value:~P} in {target:~P}")
    except pint.DimensionalityError as exc:
        raise ValueError(f"{value:~P} cannot be converted to {target:~P}") from exc


def shown(value: pint.Quantity | float) -> str:
    """A value as a model file writes it: the magnitude to 4 significant digits, then the unit's symbol."""
    magnitude, units = (value.magnitude, f"{value.units:~P}") if isinstance(value, pint.Quantity) else (value, "")
    return f"{magnitude:.4g} {units}".strip()

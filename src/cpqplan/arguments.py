"""Checks of the numbers library calls take, each an ArgumentError (exit code 2) that names the argument."""

from __future__ import annotations

import math
from typing import Any

from .errors import ArgumentError


def whole(name: str, value: Any, least: int = 1) -> int:
    """``value`` if it is a whole number >= ``least`` (not a bool, not a float)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise ArgumentError(f"{name} must be a whole number >= {least}, not {value!r}", field=name)
    return value


def positive(name: str, value: Any, *, zero: bool = False, field: str | None = None) -> float:
    """``value`` if it is a finite number > 0 (>= 0 with ``zero``); NaN and infinity are refused. The error's
    field is ``name`` unless ``field`` says otherwise (one entry of a mapping argument)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value) \
            or value < 0 or (value == 0 and not zero):
        least = ">= 0" if zero else "> 0"
        raise ArgumentError(f"{name} must be a finite number {least}, not {value!r}", field=field or name)
    return float(value)

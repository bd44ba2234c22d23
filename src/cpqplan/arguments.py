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


MAX_HORIZON = 4096  # the longest plan any engine is asked for, in transitions: it bounds the model's size
MAX_SEED = 2**31 - 1  # CP-SAT's random seed is a 32-bit integer


def within(name: str, value: Any, low: float, high: float, what: str = "") -> float:
    """A real number in [low, high] (NaN and booleans are not); ``what`` names it in the message."""
    if isinstance(value, bool) or not (isinstance(value, int | float) and low - 1e-12 <= value <= high + 1e-12):
        raise ArgumentError(f"{what or name} {value!r} outside [{low:g}, {high:g}]", field=name)
    return float(value)


def horizon(name: str, value: Any, *, auto: bool = True) -> Any:
    """A number of transitions from 0 to MAX_HORIZON (or 'auto' and None where ``auto``)."""
    if auto and value in (None, "auto"):
        return value
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_HORIZON:
        more = ", 'auto' or None" if auto else ""
        raise ArgumentError(f"{value!r}: a number of transitions from 0 to {MAX_HORIZON}{more}", field=name)
    return value


def seed(value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_SEED:
        raise ArgumentError(f"the seed must be a whole number from 0 to {MAX_SEED}, not {value!r}", field="seed")
    return value


def limits(timeout: Any = None, max_expansions: Any = None, max_memory_mb: Any = None,
           max_nodes: Any = None) -> None:
    """The budgets a search takes: each None (no limit) or a finite number >= 0 (0: stop at once), whole
    numbers for counts; a memory budget must be > 0."""
    if timeout is not None:
        positive("timeout", timeout, zero=True)
    if max_memory_mb is not None:
        positive("max_memory_mb", max_memory_mb)
    for name, value in (("max_expansions", max_expansions), ("max_nodes", max_nodes)):
        if value is not None:
            whole(name, value, least=0)


def choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ArgumentError(f"{value!r}: choose one of {', '.join(choices)}", field=name)
    return value


def flag(name: str, value: Any) -> bool | None:
    """None or a bool (a string such as 'yes' is refused, not stored)."""
    if value is not None and not isinstance(value, bool):
        raise ArgumentError(f"{name} must be True, False or None, not {value!r}", field=name)
    return value


def instance(name: str, value: Any, kind: type, what: str) -> Any:
    """``value`` if it is a ``kind`` (``what`` says where one comes from: "a Problem (cpqplan.load_problem)")."""
    if not isinstance(value, kind):
        raise ArgumentError(f"{name} must be {what}, not {type(value).__name__}", field=name)
    return value

"""Evenly spaced step heights, the grid the height sweep and the envelope both start from."""

from __future__ import annotations

from ..arguments import positive
from ..errors import ArgumentError


def even_grid(start: float, stop: float, step: float) -> list[float]:
    """start, start + step, ... up to stop (inclusive, to 1e-9), rounded to 1e-6 cm; ArgumentError for a
    bound that is not finite, a step that is not positive, or stop below start."""
    positive("start", start, zero=True)
    positive("stop", stop, zero=True)
    positive("step", step)
    if stop < start:
        raise ArgumentError(f"stop {stop:g} is below start {start:g}", field="stop")
    return [round(start + i * step, 6) for i in range(int((stop - start) / step + 1e-9) + 1)]

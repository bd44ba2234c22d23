"""The clock of one engine call, so that ``timeout`` covers building the model as well as solving it.

CP-SAT's own time limit starts when the solve does; building a long horizon's model (or its reachability
layers) can take longer than the whole limit. The builders call ``check`` per step, quantity and rule, which
raises ``OutOfTime`` once the limit has passed; the entry points turn that into ``Status.TIMEOUT``.
"""

from __future__ import annotations

import time


class OutOfTime(Exception):
    """The deadline passed before an answer: while a model was being built, or in the initial-state check."""


class Deadline:
    """An absolute end time on the monotonic clock (None: no limit)."""

    def __init__(self, seconds: float | None) -> None:
        self.seconds = seconds
        self.end = None if seconds is None else time.monotonic() + seconds

    def left(self) -> float | None:
        """Seconds left (never below 0), or None without a limit."""
        return None if self.end is None else max(self.end - time.monotonic(), 0.0)

    def check(self) -> None:
        """Raise OutOfTime once the limit has passed: cheap (one clock read), so it may run per step."""
        if self.end is not None and time.monotonic() >= self.end:
            raise OutOfTime(f"no answer within {self.seconds:g} s: the time ran out building the model")


NO_DEADLINE = Deadline(None)

"""Planner result statuses (named as in unified-planning) and their CLI exit codes."""

from __future__ import annotations

from enum import StrEnum


class Status(StrEnum):
    """How a planning run ended; its command-line exit code (README, "Exit codes") is 0 for any plan and
    distinct for each way of having none."""

    SOLVED_OPTIMALLY = "SOLVED_OPTIMALLY"
    SOLVED_SATISFICING = "SOLVED_SATISFICING"
    UNSOLVABLE_PROVEN = "UNSOLVABLE_PROVEN"
    UNSOLVABLE_INCOMPLETELY = "UNSOLVABLE_INCOMPLETELY"
    TIMEOUT = "TIMEOUT"
    MEMOUT = "MEMOUT"
    UNSUPPORTED_PROBLEM = "UNSUPPORTED_PROBLEM"
    INTERNAL_ERROR = "INTERNAL_ERROR"

    @property
    def solved(self) -> bool:
        return self in (Status.SOLVED_OPTIMALLY, Status.SOLVED_SATISFICING)

    @property
    def exit_code(self) -> int:
        return STATUS_EXIT_CODES[self]


STATUS_EXIT_CODES: dict[Status, int] = {
    Status.SOLVED_OPTIMALLY: 0,
    Status.SOLVED_SATISFICING: 0,  # a plan, as Fast Downward's 0: the status says it is not proven shortest
    Status.UNSOLVABLE_PROVEN: 11,
    Status.UNSOLVABLE_INCOMPLETELY: 12,
    Status.TIMEOUT: 13,
    Status.MEMOUT: 14,
    Status.UNSUPPORTED_PROBLEM: 15,
    Status.INTERNAL_ERROR: 16,
}

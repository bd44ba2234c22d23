"""Error classes for bad input, each with the CLI exit code documented in the README.

Every error names where the problem is (file, field path) and why, so a user can fix the input
without reading a traceback.
"""

from __future__ import annotations


class CpqplanError(Exception):
    """Base class: a user-facing error with an exit code."""

    exit_code = 1
    kind = "error"

    def __init__(self, reason: str, *, source: str | None = None, field: str | None = None,
                 details: list[str] | None = None) -> None:
        self.reason = reason
        self.source = source
        self.field = field
        self.details = details or []
        super().__init__(self.message())

    def message(self) -> str:
        where = ": ".join(part for part in (self.source, self.field) if part)
        head = f"{where}: {self.reason}" if where else self.reason
        return "\n".join([head, *(f"  - {d}" for d in self.details)])


class ModelError(CpqplanError):
    """A model file is malformed or inconsistent (schema, names, landmark order, units)."""

    exit_code = 3
    kind = "model error"


class ProblemError(CpqplanError):
    """A planning problem is bad: unknown scenario, inconsistent initial state, impossible goal."""

    exit_code = 4
    kind = "problem error"


class PlanFileError(CpqplanError):
    """A plan file cannot be read or does not follow the plan format."""

    exit_code = 5
    kind = "plan file error"


class OutputError(CpqplanError):
    """An output file or folder cannot be written (permissions, a file in the way, a full disk)."""

    exit_code = 8
    kind = "output error"


class ArgumentError(CpqplanError, ValueError):
    """A library call got an argument it cannot take (an unknown engine, a negative horizon, ...); the
    command line reports the same as a bad command line."""

    exit_code = 2
    kind = "bad argument"


class DataFileError(PlanFileError):
    """An experiment's output read back (an envelope's JSON) is unreadable or not in its format."""

    kind = "data file error"


class ExecutorError(CpqplanError):
    """The jobs cannot run where they were sent (a Dask scheduler that cannot be reached)."""

    exit_code = 9
    kind = "executor error"

"""What made an output file: the versions of cpqplan and of the libraries its numbers depend on (read from
the installed packages' metadata, nothing imported), and the command line that ran."""

from __future__ import annotations

import platform
from importlib import metadata
from typing import Any

SETTINGS = ("workers", "seed")  # the planner's settings (in a result's stats) that decide its plan
PACKAGES = ("cpqplan", "ortools", "numpy", "cvxpy", "clarabel", "mujoco", "dm_control")


def versions() -> dict[str, str]:
    """Python's and each of ``PACKAGES``' installed version (``"not installed"`` for an absent extra)."""
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def provenance(**settings: Any) -> dict[str, Any]:
    """The record an output file carries: the settings that decide the result (``workers``, ``seed``) and
    the versions (the command line adds the command it ran: ``cpqplan_cli.common.invocation``)."""
    return {**settings, "versions": versions()}


def of_result(stats: dict[str, Any] | None) -> dict[str, Any]:
    """The provenance of a planner result: its settings (``SETTINGS``, from its stats) and the versions."""
    return provenance(**{k: stats[k] for k in SETTINGS if stats and k in stats})

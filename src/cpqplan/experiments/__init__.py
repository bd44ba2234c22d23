"""Experiments: horizon and parameter sweeps (and, later, the paper's tables)."""

from .sweep import SweepRow, parse_horizons, sweep, write_csv

__all__ = ["SweepRow", "parse_horizons", "sweep", "write_csv"]

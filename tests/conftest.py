from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "models"


# The small classic models every engine test runs on; the Negotiator has its own tests (test_negotiator.py).
CLASSIC_MODELS = ("ball", "bathtub", "heater", "two_tanks")


@pytest.fixture
def write_model(tmp_path: Path):
    """Write a YAML model (dedented) into tmp_path and return its path."""

    def write(text: str, name: str = "model.yaml") -> Path:
        path = tmp_path / name
        path.write_text(textwrap.dedent(text))
        return path

    return write


WALL = """
name: wall
quantities:
  x: {landmarks: [a: 0, b: 10, c: 20], unit: m}
  v: {landmarks: [minf, zero: 0, inf], unit: m/s, control: true}
rules:
  - name: move
    constraints: ["deriv(x, v)"]
forbidden:
  - {name: wall, when: "x = b"}
scenarios:
  cross: {initial: {x: a/std, v: zero/std}, goal: {x: c}}
"""


@pytest.fixture
def wall_model(write_model) -> Path:
    """A model whose goal lies behind a forbidden landmark: no plan exists, at any horizon."""
    return write_model(WALL, "wall.yaml")


STUCK_TANK = """
name: tank
quantities:
  level: {landmarks: [zero: 0, top: 10], unit: cm}
  inflow: {landmarks: [zero: 0, inf], unit: cm/s}
rules:
  - name: fill
    constraints: ["deriv(level, inflow)"]
scenarios:
  s: {initial: {level: zero/inc, inflow: zero/std}, goal: {level: top}}
"""


@pytest.fixture
def stuck_tank(write_model) -> Path:
    """A model whose initial state breaks its one rule: the level rises with no inflow."""
    return write_model(STUCK_TANK, "tank.yaml")

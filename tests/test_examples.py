"""The examples run as a user would run them, and print what they promise."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parents[1] / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(script):
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "SOLVED_OPTIMALLY" in proc.stdout
    assert proc.stdout.rstrip().endswith("VALID")


def test_there_are_examples():
    assert {p.stem for p in EXAMPLES} >= {"plan_bathtub", "build_model"}

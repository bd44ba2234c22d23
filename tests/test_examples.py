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


ROOT = Path(__file__).resolve().parents[1]


def python_blocks(path: Path) -> list[str]:
    """The ```python blocks of a markdown file."""
    parts = path.read_text().split("```python\n")[1:]
    return [part.split("```", 1)[0] for part in parts]


@pytest.mark.parametrize("doc,expected", [
    ("README.md", ["SOLVED_OPTIMALLY 2", "VALID"]),
    ("docs/modelling.md", ["name: room", "quantities:"]),
])
def test_documented_python_runs_and_prints_what_the_comments_say(doc, expected, tmp_path):
    blocks = [b for b in python_blocks(ROOT / doc) if "import cpqplan" in b or "from cpqplan import" in b]
    script = tmp_path / "snippet.py"
    script.write_text(blocks[0])  # the first: the library's introduction
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert all(text in proc.stdout for text in expected)

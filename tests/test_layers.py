"""The package's layers and the command line's (pyproject.toml, [tool.importlinter]; docs/architecture.md):
each imports only the layers below it, checked by import-linter on the source tree."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LINT = Path(sys.executable).parent / "lint-imports"


@pytest.mark.skipif(not (ROOT / "pyproject.toml").exists(), reason="an installed package, not a checkout")
def test_every_layer_imports_only_the_layers_below_it():
    command = str(LINT) if LINT.exists() else shutil.which("lint-imports")
    assert command is not None, "import-linter is in the test extra"
    done = subprocess.run([command, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:]
    assert "2 kept, 0 broken" in done.stdout

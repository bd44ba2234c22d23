"""Every third-party module the package imports is declared, and the tested set pins every declared one
within its range."""

from __future__ import annotations

import ast
import importlib.metadata as metadata
import re
import sys
import tomllib
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
OWN = {"cpqplan", "cpqplan_cli"}


def imported(folders: list[Path]) -> set[str]:
    """Top-level names of the modules imported anywhere under ``folders`` (absolute imports only), less the
    folders' own modules (a test imports its conftest, a benchmark the shared timing module)."""
    out, local = set(), set()
    for folder in folders:
        for path in folder.rglob("*.py"):
            local.add(path.stem)
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    out |= {a.name.split(".")[0] for a in node.names}
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    out.add(node.module.split(".")[0])
    return out - local - OWN - set(sys.stdlib_module_names) - {"__future__"}


def declared() -> dict[str, Requirement]:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    reqs = [*project["dependencies"], *(r for extra in project["optional-dependencies"].values() for r in extra)]
    return {canonicalize_name(Requirement(r).name): Requirement(r) for r in reqs}


def test_every_imported_package_is_declared() -> None:
    owners = metadata.packages_distributions()
    names = declared()
    missing = {}
    for module in sorted(imported([ROOT / "src", ROOT / "cli", ROOT / "tests", ROOT / "benchmarks"])):
        dists = {canonicalize_name(d) for d in owners.get(module, [])}
        if not dists & set(names):
            missing[module] = sorted(dists)
    assert missing == {}


@pytest.mark.skipif(not (ROOT / "constraints.txt").exists(), reason="an installed package, not a checkout")
def test_the_tested_set_pins_every_declared_dependency_within_its_range() -> None:
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if match := re.fullmatch(r"([A-Za-z0-9_.\-]+)==(\S+)", line.strip()):
            pins[canonicalize_name(match[1])] = match[2]
    for name, req in declared().items():
        assert name in pins, f"{name} is not pinned in constraints.txt"
        assert req.specifier.contains(pins[name], prereleases=True), f"{name}=={pins[name]} is outside {req}"

"""Output paths: checked while the command line is parsed, before any work, and written atomically.

A path that cannot be written is a bad command-line value (exit 2) when it can be told in advance: a
folder where a file is wanted, a file where a folder is wanted, a parent that is a file or not
writable. What only shows when writing (a full disk, a read-only file system) is an OutputError (exit 8),
and the temporary file is removed, so no partial output is left either way.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

import typer

from cpqplan.errors import OutputError


def _blocked(folder: Path) -> str | None:
    """Why files cannot be made in ``folder`` (created if missing), or None."""
    probe = folder
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    if not probe.is_dir():
        return f"{probe} is a file, not a folder"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"{probe} is not writable"
    return None


def output_file(path: Path | None) -> Path | None:
    """Typer callback for an option naming a file to write."""
    if path is None:
        return None
    if path.is_dir():
        raise typer.BadParameter(f"{path} is a folder: give a file name")
    why = _blocked(path.parent)
    if why:
        raise typer.BadParameter(f"cannot write {path}: {why}")
    return path


def output_folder(path: Path | None) -> Path | None:
    """Typer callback for an option naming a folder to write files into."""
    if path is None:
        return None
    if path.exists() and not path.is_dir():
        raise typer.BadParameter(f"{path} is a file, not a folder")
    why = _blocked(path)
    if why:
        raise typer.BadParameter(f"cannot write into {path}: {why}")
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: Path, text: str) -> None:
    """Write ``text`` through a temporary file renamed into place, with the usual permissions."""
    tmp: str | None = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except OSError as exc:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
        raise OutputError(exc.strerror or str(exc), source=str(path)) from exc


def write_json(path: Path, data: Any) -> None:
    write_text(path, json.dumps(data, indent=2) + "\n")

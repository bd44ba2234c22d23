"""Output paths: checked while the command line is parsed, before any work.

A path that cannot be written is a bad command-line value (exit 2) when it can be told in advance: a
folder where a file is wanted, a file where a folder is wanted, a parent that is a file or not
writable. What only shows when writing (a full disk, a read-only file system) is an OutputError (exit 8),
and the temporary file is removed (`cpqplan.writing`), so no partial output is left either way.

The checks follow `cpqplan.writing`'s policy: a symlink is written through, so its target's folder is
checked; a device or FIFO (``/dev/stdout``, ``/dev/full``) is written through without a temporary file
beside it, so its folder need not be writable.
"""

from __future__ import annotations

import os
from pathlib import Path

import typer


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
    if path.exists() and not path.is_file():
        return path
    why = _blocked(Path(os.path.realpath(path)).parent)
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

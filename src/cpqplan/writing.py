"""Files written atomically: a file is made under a temporary name beside its target and renamed into
place, so a failed or interrupted write (a full disk, a crash in a plotting library) leaves no partial file.

Every writer cpqplan has (JSON and CSV, matplotlib figures, GIFs, stills and MP4s) goes through `atomic`.
The temporary name keeps the suffix of the name given, because matplotlib, PIL and ffmpeg choose the format
by it.

What is already at the target is never replaced by something else, because users name targets like
``/dev/stdout``, a FIFO or a link on purpose:

- a symlink is written through: the file it points to (made if the link dangles) is written atomically,
  and the link stays a link;
- a device, FIFO or socket is written through too: the content is made in a temporary folder, then its
  bytes are copied into the target (no rename, nothing left beside it). A FIFO that nobody reads is an
  error at once rather than a hang; a failed copy (``/dev/full``) may have passed part of the bytes on;
- a folder is refused.

Every failure is an OutputError naming the target (exit 8 on the command line).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .errors import OutputError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic(path: str | Path) -> Iterator[Path]:
    """A temporary path to write ``path``'s content to; when the block ends it is renamed onto ``path``
    (parents created, the usual permissions) or copied into it (see the module's docstring), and removed
    if the block raises. An OSError becomes an OutputError naming ``path``."""
    path = Path(path)
    try:
        try:
            mode: int | None = path.stat().st_mode  # a symlink's target, if there is one
        except FileNotFoundError:
            mode = None
        if mode is not None and stat.S_ISDIR(mode):
            raise OutputError("is a folder, not a file", source=str(path))
        if mode is None or stat.S_ISREG(mode):
            with _replacing(Path(os.path.realpath(path)), path.suffix) as tmp:
                yield tmp
        else:
            with _through(path, mode) as tmp:
                yield tmp
    except OSError as exc:
        raise OutputError(exc.strerror or str(exc), source=str(path)) from exc


@contextmanager
def _replacing(path: Path, suffix: str) -> Iterator[Path]:
    """The rename: a regular file (or none yet) at ``path``; ``suffix`` is the one of the name given, which
    a link's target may lack."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=suffix or ".tmp")
    os.close(fd)
    tmp: Path | None = Path(name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
        tmp = None
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)


@contextmanager
def _through(path: Path, mode: int) -> Iterator[Path]:
    """The copy: a device, FIFO or socket at ``path``, whose folder (``/dev``) gets no temporary file."""
    with tempfile.TemporaryDirectory(prefix="cpqplan-") as folder:
        tmp = Path(folder) / path.name
        tmp.touch()
        yield tmp
        with tmp.open("rb") as src, os.fdopen(_open_through(path, mode), "wb") as dst:
            shutil.copyfileobj(src, dst)


def _open_through(path: Path, mode: int) -> int:
    """A blocking descriptor to write ``path``; opened non-blocking, so that a FIFO without a reader fails
    instead of waiting for one."""
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK | os.O_NOCTTY)
    except OSError as exc:
        if exc.errno == errno.ENXIO and stat.S_ISFIFO(mode):
            raise OutputError("nobody is reading the FIFO", source=str(path)) from exc
        raise
    os.set_blocking(fd, True)
    return fd


def write_text(path: str | Path, text: str) -> Path:
    with atomic(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json(path: str | Path, data: Any, indent: int | None = 2) -> Path:
    return write_text(path, json.dumps(data, indent=indent) + "\n")


def save_figure(fig: Any, path: str | Path, dpi: int) -> Path:
    """Save a matplotlib figure atomically (the format from the suffix) and close it."""
    import matplotlib.pyplot as plt

    try:
        with atomic(path) as tmp:
            # the format from the target's suffix (matplotlib's default, PNG, without one)
            fig.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".").lower() or "png")
    finally:
        plt.close(fig)
    return Path(path)

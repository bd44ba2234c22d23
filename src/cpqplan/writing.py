"""Files written atomically: each is made under a temporary name beside its target and renamed into place,
so a failed or interrupted write (a full disk, a crash in a plotting library) leaves no partial file.

Every writer cpqplan has (JSON and CSV, matplotlib figures, GIFs, stills and MP4s) goes through `atomic`.
The temporary name keeps the target's suffix, because matplotlib, PIL and ffmpeg choose the format by it.
"""

from __future__ import annotations

import json
import os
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
    """A temporary path to write ``path``'s content to; renamed onto ``path`` (parents created, the usual
    permissions) when the block ends, removed if it raises. An OSError becomes an OutputError naming ``path``."""
    path = Path(path)
    tmp: Path | None = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix or ".tmp")
        os.close(fd)
        tmp = Path(name)
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
        tmp = None
    except OSError as exc:
        raise OutputError(exc.strerror or str(exc), source=str(path)) from exc
    finally:
        if tmp is not None:
            tmp.unlink(missing_ok=True)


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

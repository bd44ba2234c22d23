"""Reading the files cpqplan is given: a bounded read of UTF-8 text, and the JSON files cpqplan writes
(plans, envelopes) read back, with errors that name the file.

Every input file is read through ``read_text``: at most a documented number of bytes (README, "Limits"),
as UTF-8, and parsed data may nest at most ``MAX_NESTING`` levels. A device or FIFO is read as a stream
up to the same limit (``/dev/zero`` is "too large" at once; a FIFO nobody writes to reads as empty), so no
input makes a command read forever or fill memory.
"""

from __future__ import annotations

import errno
import json
import os
import stat
from pathlib import Path
from typing import Any

from .errors import CpqplanError

MIB = 2**20
MAX_JSON_BYTES = 64 * MIB  # a plan file: 4097 states of ~200 quantities with witnesses and boxes
MAX_NESTING = 100  # containers inside containers; cpqplan's own files nest fewer than 10 levels


def read_text(path: Path, limit: int, error: type[CpqplanError], *, source: str | None = None,
              what: str = "the file") -> str:
    """The text of ``path``: at most ``limit`` bytes of UTF-8 (a byte-order mark is dropped). Anything else,
    a folder or an unreadable path is ``error`` naming the file as ``source`` (default: the path)."""
    source = source or str(path)
    try:
        data = _read_bytes(path, limit)
    except OSError as exc:
        raise error(f"cannot read {what}: {exc.strerror or exc}", source=source) from exc
    if data is None:
        raise error(f"{what} is larger than {limit / MIB:g} MiB, the most cpqplan reads", source=source)
    if b"\x00" in data:
        line = data.count(b"\n", 0, data.index(b"\x00")) + 1
        raise error("not text: it holds NUL bytes (binary data, or UTF-16: save the file as UTF-8)",
                    source=source, field=f"line {line}")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        hint = "UTF-16" if data[:2] in (b"\xff\xfe", b"\xfe\xff") else "another encoding"
        raise error(f"not UTF-8 text: byte 0x{data[exc.start]:02x} at offset {exc.start} (is it {hint}? "
                    "save the file as UTF-8)", source=source, field=f"line {line}") from exc


def _read_bytes(path: Path, limit: int) -> bytes | None:
    """Up to ``limit`` bytes of ``path``, or None if it holds more. Opening never blocks (a FIFO without a
    writer opens at once); reading waits for a writer that is there."""
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_NOCTTY)
    try:
        if stat.S_ISDIR(os.fstat(fd).st_mode):
            raise IsADirectoryError(errno.EISDIR, "it is a folder")
        os.set_blocking(fd, True)
    except OSError:
        os.close(fd)
        raise
    with open(fd, "rb") as stream:
        data = stream.read(limit + 1)
    return data if len(data) <= limit else None


def check_nesting(data: Any, error: type[CpqplanError], source: str) -> None:
    """``error`` if ``data`` nests containers deeper than MAX_NESTING or contains itself (a YAML alias can make
    it do so). Shared containers (YAML aliases) are measured once, so this is linear in the file."""
    if not isinstance(data, dict | list):
        return
    depth: dict[int, int | None] = {}  # None: being measured (an ancestor of the current node)
    stack: list[tuple[Any, bool]] = [(data, False)]
    while stack:
        node, measured = stack.pop()
        children = [c for c in (node.values() if isinstance(node, dict) else node) if isinstance(c, dict | list)]
        if measured:
            depth[id(node)] = 1 + max((depth[id(c)] or 0 for c in children), default=0)
            if depth[id(node)] > MAX_NESTING:
                break
            continue
        if id(node) in depth:
            if depth[id(node)] is None:
                raise error("the data contains itself (a YAML alias inside its own anchor)", source=source)
            continue
        depth[id(node)] = None
        stack.append((node, True))
        stack.extend((c, False) for c in children)
    if (depth[id(data)] or MAX_NESTING + 1) > MAX_NESTING:
        raise too_deep(error, source)


def too_deep(error: type[CpqplanError], source: str) -> CpqplanError:
    """The error for data nested deeper than MAX_NESTING (also when the parser itself runs out of stack)."""
    return error(f"the data is nested more than {MAX_NESTING} levels deep", source=source)


def read_json(path: Path, error: type[CpqplanError], what: str) -> Any:
    """The parsed JSON in ``path``; ``error`` (naming the file, and the line for bad JSON) if it cannot be
    read or parsed. ``what`` names the file in the message ("the plan file")."""
    text = read_text(path, MAX_JSON_BYTES, error, what=what)
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise error(f"not valid JSON: {exc.msg}", source=str(path),
                    field=f"line {exc.lineno}, column {exc.colno}") from exc
    except RecursionError as exc:
        raise too_deep(error, str(path)) from exc
    check_nesting(data, error, str(path))
    return data

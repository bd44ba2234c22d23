"""Reading back the JSON files cpqplan writes (plans, envelopes), with errors that name the file."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .errors import CpqplanError


def read_json(path: Path, error: type[CpqplanError], what: str) -> Any:
    """The parsed JSON in ``path``; ``error`` (naming the file, and the line for bad JSON) if it cannot be
    read or parsed. ``what`` names the file in the message ("the plan file")."""
    try:
        return json.loads(path.read_text())
    except OSError as exc:
        raise error(f"cannot read {what}: {exc.strerror}", source=str(path)) from exc
    except json.JSONDecodeError as exc:
        raise error(f"not valid JSON: {exc.msg}", source=str(path),
                    field=f"line {exc.lineno}, column {exc.colno}") from exc

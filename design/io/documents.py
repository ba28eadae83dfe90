"""JSON documents (command summaries, optima, benchmark results), written atomically."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from pardesign.io.atomic import write_text


def dumps(doc: Any) -> str:
    """The JSON text of ``doc`` (numpy scalars converted to floats)."""
    return json.dumps(doc, indent=2, default=float) + "\n"


def write_json(doc: Any, path: str | os.PathLike) -> Path:
    """Write ``doc`` as JSON to ``path`` atomically."""
    return write_text(path, dumps(doc))

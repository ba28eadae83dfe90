"""JSON documents (command summaries, optima, benchmark results), written atomically.

Strict JSON only: a value that is not a finite number (NaN, +-Infinity) is written as
``null``, and the document lists each such place with what it was under
``"null_values"`` (a JSON pointer to the reason), so that strict parsers read every file
and no information is lost. A document written to a file gets its ``"provenance"``
(``pardesign.provenance``) unless it has one.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from pardesign.io.atomic import write_text
from pardesign.provenance import provenance

NULL_REASONS = {"nan": "NaN: undefined here (e.g. a mean over no feasible pose)",
                "inf": "+Infinity: unbounded (e.g. the stiffness of a rigid direction)",
                "-inf": "-Infinity: unbounded below"}
"""What a ``null`` written in place of a non-finite number was."""


def _strict(value: Any, pointer: str, nulls: dict[str, str]) -> Any:
    if isinstance(value, dict):
        return {str(k): _strict(v, f"{pointer}/{str(k).replace('~', '~0').replace('/', '~1')}", nulls) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_strict(v, f"{pointer}/{i}", nulls) for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _strict(value.tolist(), pointer, nulls)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        if math.isfinite(v):
            return v
        nulls[pointer or "/"] = NULL_REASONS["nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")]
        return None
    return value


def strict(doc: Any) -> Any:
    """``doc`` with numpy values converted and non-finite numbers replaced by ``null``
    (listed under ``"null_values"`` when ``doc`` is a dict)."""
    nulls: dict[str, str] = {}
    out = _strict(doc, "", nulls)
    if nulls and isinstance(out, dict):
        out["null_values"] = nulls
    return out


def dumps(doc: Any) -> str:
    """The strict JSON text of ``doc`` (see the module docstring)."""
    return json.dumps(strict(doc), indent=2, allow_nan=False, default=float) + "\n"


def write_json(doc: Any, path: str | os.PathLike) -> Path:
    """Write ``doc`` as strict JSON to ``path`` atomically, with its provenance."""
    if isinstance(doc, dict) and "provenance" not in doc:
        doc = {**doc, "provenance": provenance()}
    return write_text(path, dumps(doc))

"""Comparing two ``reproduce`` runs (``reproduce --compare OLD``): every number of their
JSON summaries within a relative tolerance, timings aside."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any


TIMING_KEYS = ("seconds", "speedup", "time", "ratio", "evaluations", "iterations", "starts", "provenance")
"""Summary keys that measure or describe the run, not the result: not compared."""


def compare_summaries(old_dir: Path, new_dir: Path, rel_tol: float = 1e-6) -> list[str]:
    """Differences between the JSON summaries of two ``reproduce`` runs: numbers beyond
    ``rel_tol`` (relative; 1e-12 absolute near zero), keys, lengths and texts (paths of
    the two directories aside). Timings and solver counters are not compared."""
    problems: list[str] = []

    def walk(a: Any, b: Any, where: str) -> None:
        if any(k in where.rsplit(".", 1)[-1].lower() for k in TIMING_KEYS):
            return
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) ^ set(b)):
                problems.append(f"{where}.{k}: only in the {'old' if k in a else 'new'} run")
            for k in sorted(set(a) & set(b)):
                walk(a[k], b[k], f"{where}.{k}")
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                problems.append(f"{where}: {len(a)} entries, now {len(b)}")
            for i, (u, v) in enumerate(zip(a, b)):
                walk(u, v, f"{where}[{i}]")
        elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and not isinstance(b, bool):
            if not (math.isclose(a, b, rel_tol=rel_tol, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b))):
                problems.append(f"{where}: {a!r}, now {b!r}")
        elif isinstance(a, str) and isinstance(b, str):
            if a.replace(str(old_dir), "") != b.replace(str(new_dir), ""):
                problems.append(f"{where}: {a!r}, now {b!r}")
        elif a != b:
            problems.append(f"{where}: {a!r}, now {b!r}")

    import json

    for old in sorted(Path(old_dir).glob("*.json")):
        if old.name == "bench.json":
            continue  # timings: compared by `bench --compare`
        new = Path(new_dir) / old.name
        if not new.exists():
            problems.append(f"{old.name}: not written by the new run")
            continue
        walk(json.loads(old.read_text()), json.loads(new.read_text()), old.name)
    return problems

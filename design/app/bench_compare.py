"""Comparing two ``bench`` documents (``bench --compare OLD``): the values must not move and
the speed ratios must not fall beyond their tolerances; a fallen ratio is measured again."""

from __future__ import annotations

import math
from typing import Any

SCHEMA = "pardesign-bench/1"
"""The format of a benchmark document."""


VALUE_TOLERANCE = 1e-6  # relative change of a case's "value"
RATIO_DROP = 0.5  # a speed ratio may fall to half of the old one before it is a regression
REMEASURE = 2  # a case whose ratio fell is measured this many more times; its best ratio counts


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def document_problems(doc: Any) -> list[str]:
    """What makes ``doc`` not a benchmark document to compare against (empty: fine)."""
    if not isinstance(doc, dict):
        return [f"a benchmark document is a JSON object, not {type(doc).__name__}"]
    if doc.get("schema") != SCHEMA:
        return [f"schema must be {SCHEMA!r} (got {doc.get('schema')!r})"]
    cases = doc.get("cases")
    if not isinstance(cases, list) or not cases:
        return ["'cases' must be a non-empty list"]
    problems = []
    for i, c in enumerate(cases):
        if not isinstance(c, dict) or not isinstance(c.get("name"), str):
            problems.append(f"case {i} has no name")
            continue
        if not (_number(c.get("ratio")) and c["ratio"] > 0):
            problems.append(f"{c['name']}: ratio {c.get('ratio')!r} is not a positive number")
        if "value" in c and not _number(c["value"]):
            problems.append(f"{c['name']}: value {c['value']!r} is not a finite number")
    return problems


def ratio_regressions(old: dict, new: dict) -> list[str]:
    """Names of the cases measured in both whose ratio fell by more than ``RATIO_DROP``
    (or is not a number)."""
    new_cases = {c["name"]: c for c in new["cases"]}
    out = []
    for c in old["cases"]:
        n = new_cases.get(c["name"])
        if n is not None and not (_number(n.get("ratio")) and n["ratio"] >= RATIO_DROP * c["ratio"]):
            out.append(c["name"])
    return out


def compare(old: dict, new: dict) -> list[str]:
    """Regressions of ``new`` against ``old``: changed or non-finite values, speed ratios
    that fell by more than ``RATIO_DROP`` (or are not numbers), cases that disappeared.
    A quick run and a full one are compared on the cases measured in both."""
    problems = document_problems(old) + document_problems(new)
    if problems:
        return problems
    both_kinds = bool(old.get("quick")) == bool(new.get("quick"))
    new_cases = {c["name"]: c for c in new["cases"]}
    for c in old["cases"]:
        n = new_cases.get(c["name"])
        if n is None:
            if both_kinds:
                problems.append(f"{c['name']}: missing from the new run")
            continue
        if "value" in c:
            if not _number(n.get("value")):
                problems.append(f"{c['name']}: value {n.get('value')!r} is not a finite number")
            else:
                scale = max(abs(c["value"]), 1e-300)
                if abs(n["value"] - c["value"]) > VALUE_TOLERANCE * scale and not (abs(c["value"]) < 1e-9 and abs(n["value"]) < 1e-9):
                    problems.append(f"{c['name']}: value {n['value']:.10g} differs from {c['value']:.10g}")
        if c["name"] in ratio_regressions({"cases": [c]}, new):
            now = f"{n['ratio']:.3g}" if _number(n.get("ratio")) else f"{n.get('ratio')!r} (not a number)"
            problems.append(f"{c['name']}: speed ratio fell from {c['ratio']:.3g} to {now}")
    if not both_kinds and not any(c["name"] in new_cases for c in old["cases"]):
        problems.append("a quick and a full run share no case to compare")
    return problems

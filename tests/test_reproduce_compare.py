"""``reproduce --compare``: the comparison of two runs' JSON summaries."""

from __future__ import annotations

import json

from pardesign.app.reproduce import compare_summaries


def _write(directory, name, doc):
    directory.mkdir(exist_ok=True)
    (directory / name).write_text(json.dumps(doc))


def test_results_are_compared_and_timings_are_not(tmp_path):
    old, new = tmp_path / "old", tmp_path / "new"
    base = {"gci": 0.25, "design": {"r": 0.04}, "curve": [1.0, 2.0], "compute_seconds": 3.0, "path": str(old / "a.nc")}
    _write(old, "a.json", base)
    _write(new, "a.json", dict(base, gci=0.25 * (1 + 1e-8), compute_seconds=9.0, path=str(new / "a.nc")))
    assert compare_summaries(old, new, 1e-6) == []
    _write(new, "a.json", dict(base, gci=0.26, curve=[1.0], design={"r": 0.04, "L": 0.1}))
    problems = compare_summaries(old, new, 1e-6)
    assert "a.json.gci: 0.25, now 0.26" in problems
    assert "a.json.curve: 2 entries, now 1" in problems
    assert "a.json.design.L: only in the new run" in problems
    _write(old, "b.json", {"x": 1})
    assert "b.json: not written by the new run" in compare_summaries(old, new, 1e-6)

"""Strict JSON from every command: no NaN or Infinity anywhere (a strict parser reads
every document), and each ``null`` that stands for a non-finite number says what it was."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from pardesign.io.documents import dumps, write_json
from pardesign.testing import run_main

RESULTS = Path(__file__).resolve().parents[1] / "results"


def strict_load(text: str):
    """``json.loads`` that refuses NaN, Infinity and -Infinity."""
    def refuse(name: str):
        raise ValueError(f"non-standard JSON constant {name}")
    return json.loads(text, parse_constant=refuse)


def test_non_finite_numbers_become_null_with_their_reason(tmp_path):
    doc = {"mean": float("nan"), "k": [1.0, np.inf, -np.inf], "a/b": {"x": np.float64("nan")}, "n": np.int64(3), "ok": np.bool_(True)}
    back = strict_load(write_json(doc, tmp_path / "d.json").read_text())
    assert back["mean"] is None and back["k"] == [1.0, None, None] and back["a/b"]["x"] is None
    assert back["n"] == 3 and back["ok"] is True
    assert set(back["null_values"]) == {"/mean", "/k/1", "/k/2", "/a~1b/x"}
    assert back["null_values"]["/k/1"].startswith("+Infinity") and back["null_values"]["/mean"].startswith("NaN")
    with pytest.raises(ValueError, match="non-standard JSON constant NaN"):
        strict_load(json.dumps({"x": math.nan}))  # the parser used here does refuse them


@pytest.mark.parametrize("args", [
    ["list", "--json"],
    ["analyze", "ankle_uprs", "--json"],
    ["stiffness", "ankle_uprs", "--json"],  # rigid directions: infinite stiffness
    ["stiffness", "delta", "--json"],
])
def test_command_output_is_strict_json(args):
    res = run_main(*args)
    assert res.returncode == 0, res.stderr
    strict_load(res.stdout)


def test_rigid_stiffness_is_null_with_a_reason():
    doc = strict_load(run_main("stiffness", "ankle_uprs", "--json").stdout)
    assert doc["principal_stiffness"]["translational_N_per_m"] == [None, None, None]  # the spherical joint holds O


def test_optimum_file_is_strict_json(tmp_path):
    res = run_main("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--counts", "4",
                  "--starts", "2", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    doc = strict_load((tmp_path / "optimum.json").read_text())
    assert len(doc["result"]["start_reports"]) == 2
    assert all(s["status"] == "optimal" for s in doc["result"]["start_reports"])


@pytest.mark.parametrize("path", sorted(RESULTS.glob("*.json")), ids=lambda p: p.name)
def test_every_result_document_is_strict_json(path):
    strict_load(path.read_text())


def test_dumps_refuses_nothing_it_was_given():
    """Objects of any depth and numpy arrays are written (as lists)."""
    text = dumps({"m": np.arange(4.0).reshape(2, 2), "deep": [[{"v": np.float32(0.5)}]]})
    assert strict_load(text) == {"m": [[0.0, 1.0], [2.0, 3.0]], "deep": [[{"v": 0.5}]]}

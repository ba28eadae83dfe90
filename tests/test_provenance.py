"""Provenance in every output: the package version, the git commit of a checkout, the
command line, and the design, workspace and counts where the output has them."""

from __future__ import annotations

import json

import xarray as xr

import pardesign
from pardesign.testing import run_cli


def test_optimum_records_version_command_design_and_workspace(tmp_path):
    res = run_cli("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--set", "L=0.11",
                  "--counts", "4", "--starts", "1", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    p = json.loads((tmp_path / "optimum.json").read_text())["provenance"]
    assert p["pardesign"] == pardesign.__version__
    assert p["command"].startswith("pardesign optimize ankle_uprs") and "--set L=0.11" in p["command"]
    assert p["base_design"]["L"] == 0.11 and p["workspace_counts"] == 4
    assert set(p["workspace"]) == {"theta_x", "theta_y"}
    assert p["git_commit"] is None or len(p["git_commit"].split("+")[0]) == 40


def test_map_store_and_dynamics_csv_carry_their_provenance(tmp_path):
    res = run_cli("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--index", "gci", "--counts", "4", "--out", str(tmp_path / "m.zarr"))
    assert res.returncode == 0, res.stderr
    attrs = xr.open_zarr(tmp_path / "m.zarr", consolidated=False).attrs
    record = json.loads(attrs["provenance"])
    assert record["pardesign"] == pardesign.__version__ and record["command"].startswith("pardesign map ankle_uprs")
    assert attrs["workspace_counts"] == [4, 4] and "base_design" in attrs
    res = run_cli("dynamics", "ups3s", "--trajectory", "staicu_z", "--samples", "11", "--set", "l=0.8", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    side = json.loads((tmp_path / "ups3s_staicu_z.provenance.json").read_text())["provenance"]
    assert side["csv"] == "ups3s_staicu_z.csv" and side["design"]["l"] == 0.8 and side["samples"] == 11
    assert (tmp_path / "ups3s_staicu_z.csv").read_text().startswith("t [s],")  # the CSV itself stays plain

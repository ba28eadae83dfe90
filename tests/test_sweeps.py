"""Dask sweeps into Zarr: resume after SIGKILL, a worker killed mid-sweep, store checks.

Kills land at a known moment through the sweep's fault injection (``FAULT_ENV``), not on
a timer, and each test checks that the kill happened before it checks the recovery.
"""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
import xarray as xr

from pardesign import mechanisms
from pardesign.errors import SweepError
from pardesign.synthesis.sweeps import FAULT_ENV, read_sweep, run_sweep
from pardesign.testing import run_cli

ANKLE = mechanisms.get("ankle_uprs")
VARY = [("r", np.linspace(0.04, 0.08, 16)), ("L", np.linspace(0.08, 0.12, 16))]
ARGS = ["--vary", "r=0.04:0.08:16", "--vary", "L=0.08:0.12:16", "--index", "gci", "inertial_force", "--counts", "150"]


def _reference(tmp_path):
    ref = tmp_path / "reference.zarr"
    run_sweep(ANKLE, VARY, ["gci", "inertial_force"], ref, counts=150, workers=1, processes=False)
    return read_sweep(ref)


def _assert_same(a: xr.Dataset, b: xr.Dataset) -> None:
    for name in ("inv_kappa", "inv_kappa_inertial", "coverage"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    assert a["chunk_done"].values.all() and b["chunk_done"].values.all()


def test_a_sweep_killed_by_sigkill_resumes_to_the_uninterrupted_result(tmp_path, monkeypatch):
    store = tmp_path / "sweep.zarr"
    args = ["sweep", "ankle_uprs", *ARGS, "--threads", "--workers", "1", "--out", str(store)]
    monkeypatch.setenv(FAULT_ENV, "client:3")  # SIGKILL right after the third chunk is flagged
    killed = run_cli(*args, cwd=tmp_path)
    assert killed.returncode == -signal.SIGKILL, killed.stderr
    partial = xr.open_zarr(store, consolidated=False)["chunk_done"].values
    assert partial.sum() == 3 and partial.size == 16
    monkeypatch.delenv(FAULT_ENV)
    res = run_cli(*args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "16 chunks, 13 computed, 3 already done" in res.stdout
    _assert_same(read_sweep(store), _reference(tmp_path))


def test_a_worker_killed_mid_sweep_costs_a_retry_not_data(tmp_path, monkeypatch):
    from dask.distributed import Client, LocalCluster

    marker = tmp_path / "worker-died"
    monkeypatch.setenv(FAULT_ENV, f"5:{marker}")  # the worker that first takes chunk 5 dies
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            before = set(client.run(os.getpid).values())
        store = tmp_path / "sweep.zarr"
        res = run_sweep(ANKLE, VARY, ["gci", "inertial_force"], store, counts=150, scheduler=cluster.scheduler_address)
        with Client(cluster) as client:
            client.wait_for_workers(2, timeout=60)
            after = set(client.run(os.getpid).values())
    assert marker.exists(), "the fault was not injected"
    assert len(after - before) >= 1, "no worker was restarted: the kill did not land"
    assert res["computed"] == 16
    # chunk 5's only first attempt died with its worker: its values come from a retry
    _assert_same(read_sweep(store), _reference(tmp_path))


def test_a_store_of_another_sweep_is_refused(tmp_path):
    store = tmp_path / "s.zarr"
    run_sweep(ANKLE, [("r", np.linspace(0.04, 0.05, 2)), ("L", np.array([0.1]))], ["gci"], store, counts=8, workers=1, processes=False)
    with pytest.raises(SweepError, match="different sweep"):
        run_sweep(ANKLE, [("r", np.linspace(0.04, 0.06, 2)), ("L", np.array([0.1]))], ["gci"], store, counts=8, workers=1, processes=False)
    with pytest.raises(SweepError, match="must end in .zarr"):
        run_sweep(ANKLE, [("r", np.array([0.04]))], ["gci"], tmp_path / "s.nc", counts=8)


def test_a_sweep_on_a_path_the_mechanism_lacks_is_refused_before_it_starts(tmp_path):
    with pytest.raises(SweepError, match="no closed-form"):
        run_sweep(mechanisms.get("rpr3"), [("base_radius", np.array([0.5]))], ["gci"], tmp_path / "a.zarr", counts=2, path="closed-form")
    with pytest.raises(SweepError, match="needs the passive joints"):
        run_sweep(mechanisms.get("puu3"), [("R", np.array([0.5]))], ["type2_measure"], tmp_path / "b.zarr", counts=2, path="closed-form")
    assert not (tmp_path / "a.zarr").exists() and not (tmp_path / "b.zarr").exists()

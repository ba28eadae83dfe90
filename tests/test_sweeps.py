"""Dask sweeps into Zarr: resume after SIGKILL, a worker killed mid-sweep, store checks."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import xarray as xr

from design.sweeps import SweepError, read_sweep, run_sweep
from tests.test_cli import ROOT

VARY = [("r", np.linspace(0.04, 0.08, 16)), ("L", np.linspace(0.08, 0.12, 16))]
ARGS = ["--vary", "r=0.04:0.08:16", "--vary", "L=0.08:0.12:16", "--index", "gci", "inertial_force", "--counts", "150"]


def _reference(tmp_path):
    ref = tmp_path / "reference.zarr"
    run_sweep("ankle_uprs", VARY, ["gci", "inertial_force"], ref, counts=150, workers=1, processes=False)
    return read_sweep(ref)


def _assert_same(a: xr.Dataset, b: xr.Dataset) -> None:
    for name in ("inv_kappa", "inv_kappa_inertial", "coverage"):
        np.testing.assert_array_equal(a[name].values, b[name].values)
    assert a["chunk_done"].values.all() and b["chunk_done"].values.all()


def test_a_sweep_killed_by_sigkill_resumes_to_the_uninterrupted_result(tmp_path):
    store = tmp_path / "sweep.zarr"
    cmd = [sys.executable, "optimize.py", "sweep", "ankle_uprs", *ARGS, "--threads", "--workers", "1", "--out", str(store)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    done = 0
    while time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
        try:
            done = int(xr.open_zarr(store, consolidated=False)["chunk_done"].values.sum())
        except Exception:  # store not laid out yet
            continue
        if done >= 3:
            break
    assert proc.poll() is None, "the sweep finished before it could be killed; make it longer"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    partial = xr.open_zarr(store, consolidated=False)["chunk_done"].values
    assert 3 <= partial.sum() < partial.size
    res = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "already done" in res.stdout and int(res.stdout.split(" computed")[0].split()[-1]) < partial.size
    _assert_same(read_sweep(store), _reference(tmp_path))


def test_a_worker_killed_mid_sweep_costs_a_retry_not_data(tmp_path):
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            pids = list(client.run(os.getpid).values())
        store = tmp_path / "sweep.zarr"

        def kill_one() -> None:
            deadline = time.time() + 60
            while time.time() < deadline:
                try:
                    if xr.open_zarr(store, consolidated=False)["chunk_done"].values.sum() >= 2:
                        break
                except Exception:
                    pass
                time.sleep(0.05)
            os.kill(pids[0], signal.SIGKILL)

        killer = threading.Thread(target=kill_one)
        killer.start()
        res = run_sweep("ankle_uprs", VARY, ["gci", "inertial_force"], store, counts=150, scheduler=cluster.scheduler_address)
        killer.join()
        assert res["computed"] == 16
    _assert_same(read_sweep(store), _reference(tmp_path))


def test_a_store_of_another_sweep_is_refused(tmp_path):
    store = tmp_path / "s.zarr"
    run_sweep("ankle_uprs", [("r", np.linspace(0.04, 0.05, 2)), ("L", np.array([0.1]))], ["gci"], store, counts=8, workers=1, processes=False)
    with pytest.raises(SweepError, match="different sweep"):
        run_sweep("ankle_uprs", [("r", np.linspace(0.04, 0.06, 2)), ("L", np.array([0.1]))], ["gci"], store, counts=8, workers=1, processes=False)
    with pytest.raises(SweepError, match="must end in .zarr"):
        run_sweep("ankle_uprs", [("r", np.array([0.04]))], ["gci"], tmp_path / "s.nc", counts=8)

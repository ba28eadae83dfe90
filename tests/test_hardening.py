"""Bad input is one clear line and exit 2, before any work, and leaves nothing behind
(the cases of the hardening issue; each checks the message names the bad value).
Commands run in process (``run_main``); a subprocess only where a time-out is the point."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from pardesign.testing import run_cli, run_main

GCI = ["--index", "gci", "--counts", "4"]


def _refused(res, *fragments: str) -> None:
    assert res.returncode == 2, (res.returncode, res.stdout, res.stderr)
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    for f in fragments:
        assert f in res.stderr, res.stderr


@pytest.mark.parametrize("args, fragments", [
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:1", *GCI, "--out", "m.zarr"], ["N = 1", "needs LO = HI"]),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--set", "r=0.05", *GCI, "--out", "m.zarr"], ["r is both varied", "--set r=0.05"]),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:10000000", *GCI, "--out", "m.zarr"], ["10,000,000 designs", "at most 1,000,000"]),
    (["map", "puu3", "--index", "gci", "--counts", "2000", "--out", "m.zarr"], ["8,000,000,000 poses", "at most 1,000,000"]),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:1000", "--vary", "L=0.08:0.12:1000", "--index", "gci", "--counts", "200", "--out", "m.zarr"],
     ["1,000,000 designs x 40,000 poses", "pose evaluations"]),
    (["map", "puu3", "--index", "gci", "--workspace", "x=-0.1:0.1", "--workspace", "x=-0.2:0.2", "--out", "m.zarr"], ["--workspace x is given twice"]),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "/nonexistent-dir/m.zarr"], ["directory '/nonexistent-dir' does not exist"]),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "m.nc", "--png", "/nonexistent-dir/m.png"], ["--png", "does not exist"]),
    (["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--seed", "-1", "--out", "o"], ["--seed: '-1' must be a non-negative integer"]),
    (["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--starts", "1000000000", "--out", "o"], ["--starts 1000000000 must be in 1..1000"]),
    (["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--set", "r=0.05", "--out", "o"], ["r is both varied"]),
    (["optimize", "ups3s", "--objective", "gci", "--vary", "l=0.5:1", "--vary", "l1=0.15:0.4", "--vary", "l3=0.3:2",
      "--method", "grid", "--grid-points", "1000", "--out", "o"], ["1,000,000,000 designs"]),
    (["sweep", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--vary", "r=0.04:0.08:3", *GCI, "--out", "s.zarr"], ["--vary r is given twice"]),
    (["sweep", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "s.zarr", "--scheduler", "not an address"], ["is not a scheduler address"]),
    (["analyze", "ankle_uprs", "--pose=1e300,0"], ["1e+300 [rad or m] from home", "not reachable"]),
    (["sweep", "ankle_uprs", "--vary", "r=0.04:0.08:10000000", *GCI, "--threads", "--out", "s.zarr"], ["10,000,000 designs"]),
    (["stiffness", "puu3", "--actuator-stiffness", "1,,2,3"], ["'1,,2,3' has an empty item"]),
    (["stiffness", "puu3", "--pose", "0,0,-0.9,"], ["has an empty item"]),
    (["optimize", "puu3", "--objective", "gci", "--vary", "R=0.4:0.6", "--counts", "3", "--pareto", "gci:0", "--out", "o"],
     ["--pareto 'gci:0': N = 0 must be in 2..50"]),
    (["optimize", "puu3", "--objective", "gci", "--vary", "R=0.4:0.6", "--pareto", "nope:3", "--out", "o"], ["unknown index 'nope'"]),
    (["optimize", "puu3", "--objective", "gci", "--vary", "R=0.4:0.6", "--starts", "0", "--out", "o"], ["--starts 0 must be in 1..1000"]),
    (["optimize", "puu3", "--objective", "gci", "--vary", "R=0.4:0.6", "--seed", "1.5", "--out", "o"], ["'1.5' must be a non-negative integer"]),
    (["map", "puu3", "--index", "gci", "--min-coverage", "0.5", "--out", "w.zarr"], ["--min-coverage applies to design maps"]),
    (["map", "puu3", "--vary", "R=0.4:0.6:2", "--index", "gci", "--min-coverage", "abc", "--out", "w.zarr"], ["give a share of the workspace in 0..1"]),
    (["map", "puu3", "--vary", "R=0.4:0.6:2", "--index", "gci", "--png", "", "--out", "w.nc"], ["--png '' is empty"]),
    (["map", "puu3", "--vary", "R=0.6:0.4:2", "--index", "gci", "--out", "w.zarr"], ["LO must not exceed HI"]),
    (["check", "puu3", "--set", "R=0.3", "--set", "R=0.4"], ["--set R is given twice (0.3 and 0.4)"]),
    (["sweep", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--set", "r=0.05", *GCI, "--out", "s.zarr"], ["r is both varied"]),
])
def test_bad_input_is_refused_before_any_work(args, fragments, tmp_path):
    res = run_main(*args, cwd=tmp_path)
    _refused(res, *fragments)
    assert [p.name for p in tmp_path.iterdir()] == []  # nothing written, not even a temporary


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs /proc, a file system where nothing can be written")
def test_an_output_where_nothing_can_be_written_is_refused_before_the_work():
    _refused(run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "/proc/m.zarr"), "cannot write in '/proc'")
    _refused(run_main("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--out", "/proc/opt"), "cannot write in '/proc'")


def test_outputs_of_the_wrong_kind_are_refused(tmp_path):
    (tmp_path / "file.zarr").write_text("not a store")
    (tmp_path / "dir.png").mkdir()
    (tmp_path / "dir.nc").mkdir()
    _refused(run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "file.zarr", cwd=tmp_path), "is a file")
    _refused(run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "m.nc", "--png", "dir.png", cwd=tmp_path), "is a directory")
    _refused(run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "dir.nc", cwd=tmp_path), "is a directory")
    _refused(run_main("sweep", "ankle_uprs", "--vary", "r=0.04:0.08:3", *GCI, "--out", "file.zarr", cwd=tmp_path), "is a file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir.nc", "dir.png", "file.zarr"]


def test_a_sweep_refuses_stores_that_are_not_its_own(tmp_path):
    args = ["sweep", "ankle_uprs", *GCI, "--threads", "--workers", "1"]
    (tmp_path / "empty.zarr").mkdir()
    _refused(run_main(*args, "--vary", "r=0.04:0.08:3", "--out", "empty.zarr", cwd=tmp_path), "is not a sweep store")
    (tmp_path / "foreign.zarr").mkdir()
    (tmp_path / "foreign.zarr" / "zarr.json").write_text('{"zarr_format": 3, "node_type": "group", "attributes": {}}')
    _refused(run_main(*args, "--vary", "r=0.04:0.08:3", "--out", "foreign.zarr", cwd=tmp_path), "is not a sweep store of pardesign")
    res = run_main(*args, "--vary", "r=0.04:0.08:2", "--vary", "L=0.08:0.12:2", "--out", "s.zarr", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    _refused(run_main(*args, "--vary", "L=0.08:0.12:2", "--vary", "r=0.04:0.08:2", "--out", "s.zarr", cwd=tmp_path),
             "holds a sweep over (r, L); this one is over (L, r)")
    _refused(run_main(*args, "--vary", "r=0.04:0.08:2", "--out", "s.zarr", cwd=tmp_path), "this one is over (r)")
    _refused(run_main(*args, "--vary", "r=0.04:0.08:2", "--vary", "L=0.08:0.12:2", "--vary", "fork_radius=0.05:0.07:2", "--out", "s.zarr",
                     cwd=tmp_path), "this one is over (r, L, fork_radius)")
    _refused(run_main(*args, "--vary", "r=0.04:0.08:2", "--vary", "guide_offset=0:0.01:2", "--out", "s.zarr", cwd=tmp_path),
             "this one is over (r, guide_offset)")
    _refused(run_main(*args, "--vary", "r=0.04:0.09:2", "--vary", "L=0.08:0.12:2", "--out", "s.zarr", cwd=tmp_path), "r values differ")


def test_a_sweep_store_is_locked_while_a_sweep_writes_it(tmp_path):
    """The lock is made deterministic: one held by a live process (this one), then one
    left by a process that is gone."""
    args = ["sweep", "ankle_uprs", "--vary", "r=0.04:0.08:2", *GCI, "--threads", "--workers", "1", "--out", "s.zarr"]
    lock = tmp_path / ".s.zarr.lock"
    lock.write_text(str(os.getpid()))
    _refused(run_main(*args, cwd=tmp_path), f"another sweep (process {os.getpid()}) is writing s.zarr")
    assert not (tmp_path / "s.zarr").exists()
    lock.write_text("999999999")  # no such process: a killed sweep's lock is taken over
    res = run_main(*args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert not lock.exists() and (tmp_path / "s.zarr").is_dir()


def test_temporaries_of_a_killed_writer_are_removed_on_the_next_write(tmp_path):
    from pardesign.io.atomic import temporary_sibling, write_text

    target = tmp_path / "out.json"
    dead = tmp_path / f".out.json.999999999-deadbeef.tmp"
    dead.write_text("half")
    dead_dir = tmp_path / f".out.json.999999999-cafecafe.old"
    dead_dir.mkdir()
    mine = temporary_sibling(target)  # a live writer's (this process): kept
    mine.write_text("in progress")
    other = tmp_path / ".other.json.999999999-deadbeef.tmp"  # another target's: kept
    other.write_text("x")
    write_text(target, "{}")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([mine.name, other.name, "out.json"])


def test_a_failed_store_write_leaves_the_earlier_map_figure_and_page(tmp_path, monkeypatch):
    import argparse

    from pardesign.app.commands import mapping
    from pardesign.errors import StoreError
    from pardesign.io import stores

    pytest.importorskip("plotly")
    out, png, page = tmp_path / "m.nc", tmp_path / "m.png", tmp_path / "m.html"
    out.write_text("earlier store")
    png.write_bytes(b"earlier figure")
    page.write_text("earlier page")

    def failing(ds, path):
        raise StoreError(f"cannot write map store {str(path)!r}: disk full")

    monkeypatch.setattr(stores, "write_store", failing)
    args = argparse.Namespace(mechanism="ankle_uprs", vary=["r=0.04:0.08:2"], index=["gci"], set=None, workspace=None, counts="3",
                              characteristic_length=None, path=None, numeric=False, strict=False, mode=None, min_coverage=1.0, out=str(out), png=None,
                              slice=None, html=str(page))
    with pytest.raises(StoreError, match="disk full"):
        mapping.run_map(args)
    assert out.read_text() == "earlier store" and png.read_bytes() == b"earlier figure" and page.read_text() == "earlier page"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.html", "m.nc", "m.png"]


def test_continuation_far_from_home_is_refused_in_the_api():
    import pardesign
    from pardesign.errors import ClosureError

    mech = pardesign.Mechanism(pardesign.load("ankle_uprs"))
    with pytest.raises(ClosureError, match="beyond the 100") as info:
        pardesign.close(mech, [1e6, 0.0])
    assert info.value.reason == "unreachable"
    assert np.isinf(info.value.residual)


@pytest.mark.parametrize("steps, fragment", [(1e-300, "time step 1e-300 s outside"), (1e300, "time step 1e+300 s outside")])
def test_trajectory_time_steps_outside_a_sane_range_are_refused(steps, fragment, tmp_path):
    rows = "\n".join(f"{k * steps!r},{0.01 * k},0,0" for k in range(6))
    (tmp_path / "t.csv").write_text("t,alpha1,alpha2,alpha3\n" + rows + "\n")
    res = run_main("dynamics", "ups3s", "--trajectory", str(tmp_path / "t.csv"), "--out", str(tmp_path / "out"))
    _refused(res, fragment, "line 3")
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("wrench, fragment", [("1e308,0,0,0,0,0", "within +-1e+09"), ("nan,0,0,0,0,0", "six finite numbers")])
def test_a_wrench_beyond_the_model_is_refused(wrench, fragment):
    res = run_main("stiffness", "puu3", f"--wrench={wrench}", "--json")
    _refused(res, fragment)
    assert res.stdout == ""


def test_stiffness_text_prints_vectors_not_python_lists():
    res = run_main("stiffness", "puu3", "--wrench=10,0,0,0,0,0")
    assert res.returncode == 0, res.stderr
    line = next(l for l in res.stdout.splitlines() if "deflection" in l)
    assert "['" not in line and "'" not in line and "translation (" in line


def test_show_and_stiffness_take_a_rotation_vector_as_the_readme_says(tmp_path):
    res = run_main("show", "agile_eye", "--rotvec", "0.1,0,0", "--out", str(tmp_path / "s.png"))
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "s.png").stat().st_size > 5000
    _refused(run_main("show", "puu3", "--rotvec", "0.1,0,0", "--out", str(tmp_path / "t.png")), "puu3 is a translation mechanism")
    _refused(run_main("stiffness", "agile_eye", "--rotvec", "0.1,0,0", "--pose", "0,0,0"), "either --pose or --rotvec")


def test_messages_name_what_is_allowed():
    _refused(run_main("dynamics", "agile_eye", "--trajectory", "ankle_gait", "--out", "x"),
             "is for ankle_uprs, not agile_eye; for agile_eye: none built in")
    _refused(run_main("map", "ankle_uprs", "--index", "inertia_condition", "--out", "x.zarr"),
             "inertia_condition is a measure of the numeric (Pinocchio) path", "--numeric")


@pytest.mark.parametrize("command, names", [
    ("optimize", ["--objective", "inv_kappa", "stiffness_isotropy", "gci = inv_kappa", "multistart,ipopt,grid"]),
    ("map", ["inv_kappa_inertial", "type2_measure"]),
    ("sweep", ["kappa_acceleration"]),
    ("dynamics", ["ankle_gait for", "ankle_uprs", "staicu_general", "puu3_circle"]),
])
def test_help_lists_the_names_a_user_can_give(command, names):
    res = run_main(command, "--help")
    assert res.returncode == 0
    text = " ".join(res.stdout.split())  # argparse wraps lines
    for n in names:
        assert n in text, n


def _roll_to_zero(path: Path) -> Path:
    t = np.linspace(0.0, 1.0, 21)
    path.write_text("t,roll,pitch,yaw\n" + "\n".join(f"{float(a)!r},{0.2 * (1 - float(a))!r},0,0" for a in t) + "\n")
    return path


def test_dynamics_through_a_type2_singularity_is_flagged(tmp_path):
    """The coaxial SPM rolled from 0.2 rad to 0, a type-II singularity (the analysis says
    so at roll 0): the last sample is flagged in the CSV and on standard error."""
    import csv

    assert run_main("analyze", "spm_coaxial", "--pose", "0,0,0", "--json").stdout.count('"singular": true') >= 1
    res = run_main("dynamics", "spm_coaxial", "--trajectory", str(_roll_to_zero(tmp_path / "roll.csv")), "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert "1 of 21 samples at or near a type-II singularity" in res.stderr and "first at t = 1 s" in res.stderr
    rows = list(csv.DictReader((tmp_path / "spm_coaxial_roll.csv").read_text().splitlines()))
    assert [r["singular"] for r in rows] == ["0"] * 20 + ["1"]
    assert float(rows[-1]["actuation inverse condition"]) < 1e-9 < float(rows[0]["actuation inverse condition"])


def test_a_regular_trajectory_has_no_flag(tmp_path):
    import csv

    res = run_main("dynamics", "ups3s", "--trajectory", "staicu_z", "--samples", "21", "--out", str(tmp_path))
    assert res.returncode == 0 and "warning" not in res.stderr, res.stderr
    rows = list(csv.DictReader((tmp_path / "ups3s_staicu_z.csv").read_text().splitlines()))
    assert all(r["singular"] == "0" for r in rows)
    assert max(float(r["equilibrium residual [N or N m]"]) for r in rows) < 1e-9


def test_warm_starts_continue_on_the_working_mode_of_their_neighbour(rng):
    """Poses up to 0.6 rad apart on the coaxial SPM, each warm-started from the last: a
    direct Newton jump lands on another working mode of a leg now and then (the issue's
    0.348 -> 2.195 rad); the continuation from the neighbour changes working mode only
    where its path passes a type-I singularity (sampled inverse condition below 0.01),
    the one place a continuous motion can change it. The closed form, on the home
    branch, is the reference; starts already off it are skipped."""
    import pardesign
    from pardesign.errors import ClosureError, MechanismError
    from pardesign.kinematics import closure
    from pardesign.kinematics.velocity import velocity_analysis
    from pardesign.testing import random_design

    decl = pardesign.load("spm_coaxial")
    flips = {"direct": 0, "continued": 0}
    for _ in range(6):
        try:
            mech = pardesign.Mechanism(decl, random_design(decl, rng))
            prev = closure.inverse_kinematics(mech, mech.home_pose(), check_limits=False)
        except MechanismError:
            continue

        def off_branch(x, q) -> float:
            qa = np.asarray(decl.explicit_actuated_ik(list(x), mech.design), dtype=float).ravel()
            return float(np.abs((q[mech.model.actuated_q] - qa + np.pi) % (2 * np.pi) - np.pi).max())

        def least_type1_along(x0, q0, x1) -> float:
            n = int(np.ceil(np.abs(x1 - x0).max() / 0.05))
            q, least = q0, np.inf
            for k in range(1, n + 1):
                q = closure.inverse_kinematics(mech, x0 + (x1 - x0) * k / n, q_start=q, check_limits=False).q
                least = min(least, velocity_analysis(mech, q).type1.inverse_condition)
            return least

        for _ in range(40):
            x = mech.home_pose() + rng.uniform(-0.6, 0.6, 3)
            if off_branch(prev.pose, prev.q) > 1e-6:  # a start already off the closed form's branch: no reference
                prev = closure.inverse_kinematics(mech, mech.home_pose(), check_limits=False)
                continue
            for how, x_start in (("direct", None), ("continued", prev.pose)):
                try:
                    res = closure.inverse_kinematics(mech, x, q_start=prev.q, x_start=x_start, check_limits=False)
                except ClosureError:
                    continue
                if off_branch(x, res.q) > 1e-6:
                    flips[how] += 1
                    if how == "continued":
                        assert least_type1_along(prev.pose, prev.q, x) < 0.01
            try:
                prev = closure.inverse_kinematics(mech, x, check_limits=False)
            except ClosureError:
                pass
    assert flips["direct"] > flips["continued"]  # the jumps the continuation removes do occur


def test_actuator_stiffness_is_settable_and_printed():
    """With rigid links the Cartesian stiffness is linear in the actuator springs: doubling
    them doubles every principal stiffness; a count that fits no actuator set is refused."""
    import json

    one = json.loads(run_main("stiffness", "puu3", "--rigid-links", "--actuator-stiffness", "1e6", "--json").stdout)
    two = json.loads(run_main("stiffness", "puu3", "--rigid-links", "--actuator-stiffness", "2e6,2e6,2e6", "--json").stdout)
    assert [a["stiffness"] for a in two["model"]["actuator_stiffness"]] == [2e6] * 3
    k1 = np.array(one["principal_stiffness"]["translational_N_per_m"])
    k2 = np.array(two["principal_stiffness"]["translational_N_per_m"])
    np.testing.assert_allclose(k2, 2 * k1, rtol=1e-9)
    _refused(run_main("stiffness", "puu3", "--actuator-stiffness", "1e6,2e6"), "one positive value per actuator (3)")
    _refused(run_main("stiffness", "puu3", "--actuator-stiffness", "0"), "must be positive finite numbers")


def test_an_unreachable_scheduler_is_refused_before_the_store_is_laid_out(tmp_path):
    """Port 1 of this machine refuses connections: the client gives up after its 10 s
    timeout, with one line, and no store is left."""
    res = run_cli("sweep", "ankle_uprs", "--vary", "r=0.04:0.08:2", *GCI, "--out", "s.zarr", "--scheduler", "tcp://127.0.0.1:1",
                  cwd=tmp_path, timeout=120)
    _refused(res, "no Dask scheduler answers there")
    assert [p.name for p in tmp_path.iterdir()] == []


def test_a_numeric_workspace_of_absurd_size_ends_quickly(tmp_path):
    """A box of +-1e300 m: every pose but the middle one is refused before any
    continuation starts (no hang), and the map is written with those poses not feasible.
    (An angular box that wide is refused: it holds every orientation many times.)"""
    import xarray as xr

    res = run_cli("map", "puu3", "--index", "gci", "--numeric", "--workspace", "x=-1e300:1e300", "--counts", "3",
                  "--out", "w.zarr", cwd=tmp_path, timeout=120)
    assert res.returncode == 0, res.stderr
    reasons = xr.open_zarr(tmp_path / "w.zarr", consolidated=False)["reason_numeric"].values
    assert (reasons[[0, 2], :, :] != 0).all()  # x = -+6.7e299 m: not reached


def test_an_existing_directory_that_is_not_a_store_is_never_replaced(tmp_path):
    """A folder named like a store but holding the user's files: refused, files kept."""
    folder = tmp_path / "results.zarr"
    (folder / "sub").mkdir(parents=True)
    (folder / "notes.txt").write_text("precious")
    _refused(run_main("map", "puu3", "--vary", "R=0.4:0.6:2", *GCI, "--out", str(folder)), "is a directory that is not a Zarr store")
    assert (folder / "notes.txt").read_text() == "precious" and (folder / "sub").is_dir()


def test_a_trajectory_csv_with_a_byte_order_mark_is_read(tmp_path):
    """Spreadsheets write UTF-8 CSV with a byte-order mark: it is no part of the header."""
    rows = "\n".join(f"{0.1 * k!r},{0.01 * k!r},0,0" for k in range(6))
    (tmp_path / "bom.csv").write_bytes(("\ufefft,alpha1,alpha2,alpha3\n" + rows + "\n").encode("utf-8"))
    res = run_main("dynamics", "ups3s", "--trajectory", str(tmp_path / "bom.csv"), "--out", str(tmp_path / "out"))
    assert res.returncode == 0, res.stderr
    # the values read are the file's: the same as the file without its mark, and as written
    from pardesign import mechanisms
    from pardesign.io.trajectory_csv import from_csv

    (tmp_path / "plain.csv").write_text("t,alpha1,alpha2,alpha3\n" + rows + "\n")
    with_mark, plain = from_csv(tmp_path / "bom.csv", mechanisms.get("ups3s")), from_csv(tmp_path / "plain.csv", mechanisms.get("ups3s"))
    np.testing.assert_array_equal(with_mark.t, [0.1 * k for k in range(6)])
    np.testing.assert_array_equal(with_mark.x[:, 0], [0.01 * k for k in range(6)])
    np.testing.assert_array_equal(with_mark.x, plain.x)
    written = (tmp_path / "out" / "ups3s_bom.csv").read_text().splitlines()
    assert sum(1 for line in written if line and line[0].isdigit()) == 6  # one row of forces per sample

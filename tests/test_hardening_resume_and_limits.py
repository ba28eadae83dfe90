"""Hardening, second round: resumed stores that are read back, bounded work, no silent
wrong answer, no traceback (one test or more per case of the issue; each fails on the
code before it). Commands run in process (``run_main``) except where the exit code of a
real process or a hang is the point."""

from __future__ import annotations

import concurrent.futures
import os
import resource
import stat
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

import pardesign
from pardesign import mechanisms
from pardesign.errors import (DeclarationError, DesignParameterError, OutputWriteError, StoreError, SweepError,
                              TrajectoryError, WorkspaceError)
from pardesign.synthesis.sweeps import run_sweep
from pardesign.testing import run_cli, run_main


def _one_line_error(res, status: int, *fragments: str) -> str:
    assert res.returncode == status, (res.returncode, res.stdout, res.stderr)
    assert "Traceback" not in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr
    for f in fragments:
        assert f in res.stderr, res.stderr
    return res.stderr


# ---- 1. a resumed sweep reads its chunks back ---------------------------------------

SWEEP = [("r", np.linspace(0.04, 0.06, 5))]


def _sweep(store: Path) -> dict:
    return run_sweep(mechanisms.get("ankle_uprs"), SWEEP, ["gci"], store, counts=6, chunk=2, workers=1, processes=False)


def test_a_resumed_sweep_recomputes_damaged_and_deleted_chunks(tmp_path):
    from pardesign.synthesis.sweeps import read_sweep

    reference = tmp_path / "reference.zarr"
    assert _sweep(reference)["computed"] == 3
    store = tmp_path / "s.zarr"
    _sweep(store)
    (store / "inv_kappa" / "c" / "2").write_bytes(b"\x8f\x01garbage")  # no longer decodes
    (store / "coverage" / "c" / "1").unlink()  # would read back as NaN: "infeasible"
    with pytest.raises(StoreError, match="run the same sweep again"):
        read_sweep(store)
    summary = _sweep(store)
    assert (summary["computed"], summary["resumed_from"], summary["failed_verification"]) == (2, 1, 2)
    repaired, ref = read_sweep(store), read_sweep(reference)
    for name in ("inv_kappa", "coverage", "chunk_digest"):
        np.testing.assert_array_equal(repaired[name].values, ref[name].values)
    again = _sweep(store)  # now every chunk verifies
    assert (again["computed"], again["failed_verification"]) == (0, 0)


def test_a_sweep_store_without_checksums_is_recomputed_not_trusted(tmp_path):
    """A store of an earlier release (flags, no checksums): its chunks cannot be verified."""
    store = tmp_path / "s.zarr"
    _sweep(store)
    ds = xr.open_zarr(store, consolidated=False).load()
    old = tmp_path / "old.zarr"
    ds.drop_vars("chunk_digest").to_zarr(old, consolidated=False)
    assert _sweep(old)["failed_verification"] == 3


def test_the_resume_message_counts_what_failed_verification(tmp_path):
    args = ["sweep", "ankle_uprs", "--vary", "r=0.04:0.06:5", "--index", "gci", "--counts", "6", "--chunk", "2",
            "--threads", "--workers", "1", "--out", "s.zarr"]
    assert run_main(*args, cwd=tmp_path).returncode == 0
    (tmp_path / "s.zarr" / "inv_kappa" / "c" / "0").write_bytes(b"\x00" * 7)
    res = run_main(*args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "1 computed, 2 already done" in res.stdout and "1 chunk marked done failed verification" in res.stdout


# ---- 2-4. bounded work, regular files only --------------------------------------------

def test_dynamics_samples_are_bounded_before_any_work(tmp_path):
    res = run_main("dynamics", "ups3s", "--trajectory", "staicu_z", "--samples", "10000000", "--out", "d", cwd=tmp_path)
    _one_line_error(res, 2, "--samples 10000000 must be in 4..20000")
    assert list(tmp_path.iterdir()) == []


def test_sweep_workers_are_bounded_by_the_machine(tmp_path):
    res = run_main("sweep", "ankle_uprs", "--vary", "r=0.04:0.06:2", "--index", "gci", "--counts", "4", "--workers", "1000000",
                   "--out", "s.zarr", cwd=tmp_path)
    _one_line_error(res, 2, "workers 1000000", f"{os.cpu_count()} cores", "--scheduler")
    assert list(tmp_path.iterdir()) == []


def _trajectory_text(rows: int) -> str:
    return "t,alpha1,alpha2,alpha3\n" + "".join(f"{k * 1e-3!r},0,0,0\n" for k in range(rows))


def test_a_trajectory_of_too_many_rows_is_refused_naming_the_bound(tmp_path):
    (tmp_path / "long.csv").write_text(_trajectory_text(20_001))
    with pytest.raises(TrajectoryError, match="20,001 rows after the header; at most 20,000"):
        from pardesign.io.trajectory_csv import from_csv

        from_csv(tmp_path / "long.csv", mechanisms.get("ups3s"))


def test_a_trajectory_file_larger_than_the_bound_is_refused_unread(tmp_path):
    from pardesign.io.trajectory_csv import MAX_BYTES, from_csv

    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:  # sparse: its size is known without writing it
        fh.truncate(MAX_BYTES + 1)
    with pytest.raises(TrajectoryError, match=f"is {MAX_BYTES + 1:,} bytes; at most {MAX_BYTES:,}"):
        from_csv(big, mechanisms.get("ups3s"))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="FIFOs and /dev/zero")
def test_a_fifo_or_a_device_as_trajectory_is_refused_without_blocking(tmp_path):
    """A FIFO with no writer would block a plain open forever (a subprocess: a regression
    ends in its time-out, not in a hung suite); a link to /dev/zero would grow unbounded."""
    os.mkfifo(tmp_path / "pipe.csv")
    (tmp_path / "zero.csv").symlink_to("/dev/zero")
    res = run_cli("dynamics", "ups3s", "--trajectory", str(tmp_path / "pipe.csv"), "--out", str(tmp_path / "d"), timeout=60)
    _one_line_error(res, 2, "is a FIFO (named pipe); give a regular file")
    res = run_cli("dynamics", "ups3s", "--trajectory", str(tmp_path / "zero.csv"), "--out", str(tmp_path / "d"), timeout=60)
    _one_line_error(res, 2, "is a character device; give a regular file")


def test_a_trajectory_error_names_the_problem_not_the_file_contents(tmp_path):
    """A CSV that is a link to some other file: the message must not show its lines."""
    secret = tmp_path / "private.txt"
    secret.write_text("SECRET-TOKEN-123,abc\nsecond line,xyz\n")
    (tmp_path / "t.csv").symlink_to(secret)
    from pardesign.io.trajectory_csv import from_csv

    with pytest.raises(TrajectoryError) as info:
        from_csv(tmp_path / "t.csv", mechanisms.get("ups3s"))
    assert "SECRET" not in str(info.value) and "line 1" in str(info.value) and "column 1" in str(info.value)
    good_header = tmp_path / "rows.csv"
    good_header.write_text("t,alpha1,alpha2,alpha3\n0,0,0,0\n0.1,SECRET,0,0\n")
    with pytest.raises(TrajectoryError, match="line 3, column 2: not a number") as info:
        from_csv(good_header, mechanisms.get("ups3s"))
    assert "SECRET" not in str(info.value)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="FIFOs")
def test_an_mjcf_path_that_is_a_fifo_is_refused(tmp_path):
    os.mkfifo(tmp_path / "robot.xml")
    res = run_cli("check", str(tmp_path / "robot.xml"), timeout=60)  # a subprocess: a regression blocks, then times out
    _one_line_error(res, 2, "mechanism file", "is a FIFO")


# ---- 5, 11. the API checks what it is given -------------------------------------------

@pytest.fixture(scope="module")
def ankle_gci():
    return pardesign.WorkspaceMean(pardesign.load("ankle_uprs"), "gci", wrt=["r", "L"], counts=4)


@pytest.mark.parametrize("z", [[0.05], [0.05, 0.1, 999.0], 0.05, [[0.05, 0.1]], "0.05,0.1", [0.05, "x"]])
def test_a_design_vector_of_the_wrong_length_or_kind_is_refused(ankle_gci, z):
    with pytest.raises(DesignParameterError, match="2 numbers, one per r, L"):
        ankle_gci(z)


def test_a_design_vector_of_the_right_length_still_evaluates(ankle_gci):
    value, gradient = ankle_gci(np.array([0.05, 0.1]))
    assert np.isfinite(value) and gradient.shape == (2,)
    single = pardesign.WorkspaceMean(pardesign.load("ankle_uprs"), "gci", wrt=["r"], counts=4)
    assert single(0.05)[0] == single([0.05])[0] == value  # one parameter: a scalar is unambiguous


def test_api_misuse_is_a_project_error_naming_the_value():
    decl = pardesign.load("ankle_uprs")
    with pytest.raises(DeclarationError, match=r"not 'ankle_uprs' of type str; use pardesign.load\('ankle_uprs'\)"):
        pardesign.Mechanism("ankle_uprs", {"r": 0.05})  # type: ignore[arg-type]
    with pytest.raises(DeclarationError, match=r"an instance: AnkleUprs\(\)"):
        pardesign.Mechanism(type(decl), {})  # type: ignore[arg-type]
    with pytest.raises(DesignParameterError, match=r"mapping of parameter names to values, not a list \(\[0.05, 0.1\]\)"):
        pardesign.Mechanism(decl, [0.05, 0.1])  # type: ignore[arg-type]
    with pytest.raises(DesignParameterError, match="design parameter name 3 of ankle_uprs must be a str"):
        pardesign.Mechanism(decl, {3: 0.05})  # type: ignore[dict-item]
    with pytest.raises(DeclarationError, match="WorkspaceMean takes a mechanism declaration"):
        pardesign.WorkspaceMean("ankle_uprs", "gci", wrt=["r"])  # type: ignore[arg-type]
    with pytest.raises(DesignParameterError, match=r"wrt 'r' must be a list of design parameter names, e.g. \['r'\]"):
        pardesign.WorkspaceMean(decl, "gci", wrt="r")


def test_a_grid_of_absurd_size_is_refused_before_any_array(tmp_path):
    decl = pardesign.load("ankle_uprs")
    with pytest.raises(WorkspaceError, match="1,000,000,000,000 poses in the task grid of ankle_uprs; at most 1,000,000"):
        pardesign.WorkspaceMean(decl, "gci", wrt=["r"], counts=10**6)
    with pytest.raises(WorkspaceError, match="must be an integer or 2 integers"):
        pardesign.box_grid(decl, counts=2.5)  # type: ignore[arg-type]


def test_a_parameter_message_shows_plain_numbers():
    with pytest.raises(DesignParameterError) as info:
        pardesign.Mechanism(pardesign.load("ankle_uprs"), {"r": np.float64(7.0)})
    assert "r=7.0 is out of bounds" in str(info.value) and "np.float64" not in str(info.value)


# ---- 6. an option given twice ----------------------------------------------------------

@pytest.mark.parametrize("args, flag", [
    (["analyze", "ankle_uprs", "--pose", "0.1,0", "--pose", "0.2,0"], "--pose"),
    (["analyze", "spm_coaxial", "--rotvec", "0,0,0.1", "--rotvec=0,0,0.2"], "--rotvec"),
    (["map", "puu3", "--index", "gci", "--counts", "3", "--counts", "4", "--out", "m.zarr"], "--counts"),
    (["dynamics", "ups3s", "--trajectory", "staicu_z", "--trajectory", "staicu_x", "--out", "d"], "--trajectory"),
])
def test_an_option_given_twice_is_refused_not_overridden(args, flag, tmp_path):
    _one_line_error(run_main(*args, cwd=tmp_path), 2, f"{flag} is given twice", "give it once")
    assert list(tmp_path.iterdir()) == []


# ---- 7. an orientation box wider than a turn ------------------------------------------

def test_an_angular_range_wider_than_a_turn_is_refused(tmp_path):
    decl = pardesign.load("ankle_uprs")
    with pytest.raises(WorkspaceError, match=r"theta_x \[-7, 7\] rad is 14 rad wide, more than a full turn"):
        pardesign.box_grid(decl, [(-7.0, 7.0), (-0.3, 0.3)], counts=4)
    full_turn = pardesign.box_grid(decl, [(-np.pi, np.pi), (-0.3, 0.3)], counts=4)  # a whole turn is fine
    assert full_turn.size == 16
    res = run_main("map", "ankle_uprs", "--index", "gci", "--workspace", "theta_x=-7:7", "--counts", "4", "--out", "w.zarr",
                   cwd=tmp_path)
    _one_line_error(res, 2, "more than a full turn", "count some orientations twice")


# ---- 8. reproducible generic path under threads ---------------------------------------

def test_threads_sharing_a_generic_workspace_mean_get_their_serial_values_bit_for_bit():
    """The warm start is per thread: each thread's sequence of designs gives exactly what
    the same sequence gives alone on a fresh object (a shared warm start made the values
    depend on how the threads interleaved)."""
    decl = pardesign.load("fivebar")
    make = lambda: pardesign.WorkspaceMean(decl, "gci", wrt=["l1", "l2"], counts=6)  # noqa: E731
    rng = np.random.default_rng(7)
    sequences = [[np.array([0.25, 0.3]) + rng.uniform(-0.01, 0.01, 2) for _ in range(4)] for _ in range(4)]
    serial = []
    for seq in sequences:
        f = make()
        serial.append([f(z)[0] for z in seq])
    shared = make()
    with concurrent.futures.ThreadPoolExecutor(max_workers=4) as pool:
        threaded = list(pool.map(lambda seq: [shared(z)[0] for z in seq], sequences))
    assert threaded == serial


# ---- 9. a full disk -----------------------------------------------------------------

class _FileSizeLimit:
    """Writes past ``limit`` bytes fail (EFBIG, as a full disk fails with ENOSPC): the same
    write paths, deterministic, no file system to mount. Python ignores SIGXFSZ."""

    def __init__(self, limit: int):
        self.limit = limit

    def __enter__(self):
        self.saved = resource.getrlimit(resource.RLIMIT_FSIZE)
        resource.setrlimit(resource.RLIMIT_FSIZE, (self.limit, self.saved[1]))

    def __exit__(self, *exc):
        resource.setrlimit(resource.RLIMIT_FSIZE, self.saved)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_FSIZE")
@pytest.mark.parametrize("args, limit", [
    (["map", "ankle_uprs", "--vary", "r=0.04:0.06:3", "--index", "gci", "--counts", "4", "--out", "m.zarr"], 2000),
    (["map", "ankle_uprs", "--vary", "r=0.04:0.06:3", "--index", "gci", "--counts", "4", "--out", "m.nc"], 2000),
    (["sweep", "ankle_uprs", "--vary", "r=0.04:0.06:3", "--index", "gci", "--counts", "4", "--threads", "--workers", "1",
      "--out", "OUT.zarr"], 200),
    (["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.06", "--counts", "4", "--starts", "1",
      "--out", "o"], 2000),
    (["export", "ankle_uprs", "--format", "mjcf", "--out", "a.xml"], 2000),
])
def test_a_full_disk_is_one_line_and_leaves_the_previous_output(args, limit, tmp_path):
    # compiles outside the limit, and leaves an output to keep (a sweep would resume its
    # own store, so the sweep under the limit is a new one)
    first = run_main(*[a.replace("OUT", "first") for a in args], cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    before = {p.relative_to(tmp_path): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    with _FileSizeLimit(limit):
        res = run_main(*[a.replace("OUT", "second") for a in args], cwd=tmp_path)
    # the error is one line; before it, a long command may have reported its progress (indented lines)
    lines = res.stderr.rstrip("\n").splitlines()
    assert res.returncode == 3 and "Traceback" not in res.stderr, res.stderr
    assert lines[-1].startswith("error: cannot write") and "File too large" in lines[-1], res.stderr
    assert all(line.startswith("  ") for line in lines[:-1]), res.stderr
    after = {p.relative_to(tmp_path): p.read_bytes() for p in tmp_path.rglob("*") if p.is_file()}
    assert after == before  # no temporary left, nothing replaced by half of a new one


def test_a_sweep_chunk_that_cannot_be_written_stops_the_sweep_in_one_line_and_resumes(tmp_path, monkeypatch):
    """The chunk writes go to the store itself, not through a temporary: a full disk there
    stops the sweep with the chunks already written kept, and the next run resumes."""
    args = ["sweep", "ankle_uprs", "--vary", "r=0.04:0.06:3", "--index", "gci", "--counts", "4", "--threads", "--workers", "1",
            "--out", "s.zarr"]
    write = xr.Dataset.to_zarr
    calls = {"regions": 0}

    def full_after_one_chunk(self, *a, **k):
        if k.get("region") is not None and "chunk_done" not in self:
            calls["regions"] += 1
            if calls["regions"] == 2:
                raise OSError(28, "No space left on device")
        return write(self, *a, **k)

    monkeypatch.setattr(xr.Dataset, "to_zarr", full_after_one_chunk)
    res = run_main(*args, cwd=tmp_path)
    _one_line_error(res, 3, "cannot write chunk", "No space left on device", "the 1 chunks written before are kept")
    monkeypatch.setattr(xr.Dataset, "to_zarr", write)
    res = run_main(*args, cwd=tmp_path)
    assert res.returncode == 0 and "2 computed, 1 already done" in res.stdout, (res.stdout, res.stderr)


def test_atomic_output_names_the_target_not_its_temporary(tmp_path):
    from pardesign.io.atomic import atomic_output

    with pytest.raises(OutputWriteError, match=r"cannot write '.*result\.json': No space left on device; nothing was written"):
        with atomic_output(tmp_path / "result.json") as tmp:
            raise OSError(28, "No space left on device", str(tmp))
    assert list(tmp_path.iterdir()) == []


# ---- 10, 13. analyze prints what it computed ------------------------------------------

def test_analyze_prints_a_type_one_singular_pose_where_j_stays_defined():
    """Both five-bar arms stretched at home (|A_i P| = l1 + l2): J exists, its condition is infinite."""
    height = float(np.sqrt(0.55**2 - 0.1**2))
    res = run_main("analyze", "fivebar", "--set", f"home_height={height!r}")
    assert res.returncode == 0, res.stderr
    assert "type-I  sigma_min" in res.stdout and "condition number infinite: type-I singular" in res.stdout


def test_a_huge_rotation_vector_is_one_line_about_the_rotation_vector():
    res = run_main("analyze", "spm_coaxial", "--rotvec", "0,0,1e300")
    err = _one_line_error(res, 2, "rotation vector [0, 0, 1e+300] turns by 1e+300 rad", "at most 1000 rad")
    assert "RuntimeWarning" not in err and "np.float64" not in err


def test_numpy_warnings_before_an_error_are_not_printed():
    res = run_main("analyze", "ankle_uprs", "--pose=nan,0")
    _one_line_error(res, 2, "pose [nan, 0] is not finite")


# ---- 12. the local cluster shuts down quietly -------------------------------------------

def test_a_sweep_on_local_processes_ends_without_a_shutdown_traceback(tmp_path):
    """A regression guard: the shutdown race that logged ``CommClosedError`` could not be
    made to happen on purpose here, so this checks only the outcome."""
    res = run_cli("sweep", "ankle_uprs", "--vary", "r=0.04:0.06:2", "--index", "gci", "--counts", "4", "--workers", "2",
                  "--out", "s.zarr", cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr and "CommClosedError" not in res.stderr, res.stderr


# ---- 14. the compiled cache is trusted only when private -----------------------------

@pytest.fixture
def private_cache(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("PARDESIGN_CACHE", str(cache))
    return cache


def _tiny_function():
    import casadi as ca

    x = ca.SX.sym("x")
    return ca.Function("hardening_probe", [x], [2 * x + 1])


def test_a_cache_writable_by_others_is_not_used(private_cache):
    from pardesign.codegen import compiled

    private_cache.mkdir(mode=0o700)
    os.chmod(private_cache, 0o777)
    with pytest.warns(UserWarning, match="is not private: it is writable by others"):
        f, native = compiled(_tiny_function())
    assert not native and float(f(3.0)) == 7.0
    assert list(private_cache.iterdir()) == []  # nothing built or loaded there


def test_a_library_planted_beside_a_matching_checksum_is_rebuilt_not_loaded(private_cache):
    from pardesign.codegen import compiled

    f, native = compiled(_tiny_function())
    if not native:
        pytest.skip("no C compiler here: nothing is ever loaded from the cache")
    (lib,) = private_cache.glob("hardening_probe_*.so")
    own = lib.read_bytes()
    planted = b"\x7fELF planted by someone else" + b"\x00" * 64
    (private_cache / "planted").write_bytes(planted)
    os.replace(private_cache / "planted", lib)  # a new file: the loaded one stays mapped as it was
    import hashlib

    lib.with_name(lib.name + ".sha256").write_text(hashlib.sha256(planted).hexdigest())
    os.chmod(lib, 0o666)  # as a planting user would leave it: writable by others
    f, native = compiled(_tiny_function())
    assert native and float(f(3.0)) == 7.0
    assert lib.read_bytes() == own and not stat.S_IMODE(lib.stat().st_mode) & 0o022


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="changing a file's owner needs root")
def test_a_library_owned_by_another_user_is_not_loaded(private_cache):
    from pardesign.codegen import compiled, unsafe_reason

    compiled(_tiny_function())
    libs = list(private_cache.glob("hardening_probe_*.so"))
    if not libs:
        pytest.skip("no C compiler here")
    os.chown(libs[0], 65534, 65534)
    assert "belongs to user id 65534" in unsafe_reason(libs[0])
    f, native = compiled(_tiny_function())
    assert native and libs[0].stat().st_uid == os.geteuid()  # discarded and built again, as this user


# ---- misc found in the pass ------------------------------------------------------------

def test_sweep_settings_of_the_wrong_type_are_refused(tmp_path):
    with pytest.raises(SweepError, match="workers 1.5 must be an integer >= 1"):
        run_sweep(mechanisms.get("ankle_uprs"), SWEEP, ["gci"], tmp_path / "s.zarr", workers=1.5)  # type: ignore[arg-type]
    with pytest.raises(SweepError, match="chunk 0 must be an integer >= 1"):
        run_sweep(mechanisms.get("ankle_uprs"), SWEEP, ["gci"], tmp_path / "s.zarr", chunk=0)
    assert list(tmp_path.iterdir()) == []


# ---- found in a hostile pass over every command and entry point --------------------------

def _exported_fivebar(tmp_path: Path, *extra: str) -> Path:
    out = tmp_path / "f.xml"
    res = run_main("export", "fivebar", "--format", "mjcf", "--out", str(out), *extra)
    assert res.returncode == 0, res.stderr
    return out


def test_an_exported_box_is_the_box_the_file_reads_back_with(tmp_path):
    """`export --box` wrote the box, and the import used the borrowed mechanism's instead."""
    first = _exported_fivebar(tmp_path)
    boxed = tmp_path / "boxed.xml"
    assert run_main("export", str(first), "--box", "x=-0.01:0.01", "--box", "y=0.34:0.36", "--format", "mjcf",
                    "--out", str(boxed)).returncode == 0
    from pardesign.io.mjcf_import import from_mjcf

    assert from_mjcf(boxed).prescribed_workspace == ((-0.01, 0.01), (0.34, 0.36))
    res = run_main("map", str(boxed), "--index", "gci", "--counts", "2", "--out", "m.nc", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    grid = xr.open_dataset(tmp_path / "m.nc")
    np.testing.assert_allclose(grid["x"].values, [-0.005, 0.005])
    np.testing.assert_allclose(grid["y"].values, [0.345, 0.355])


@pytest.mark.parametrize("pattern, replacement, fragment", [
    (r'(<body name="A1"[^>]*?) pos="[^"]*"', r'\1 pos="-0.1 0"', "holds 2 numbers; it takes 3"),
    (r'(<body name="A1"[^>]*?) pos="[^"]*"', r'\1 pos="-0.1 0 0 7 8"', "holds 5 numbers; it takes 3"),
    (r'(<joint name="A1"[^>]*?) axis="[^"]*"', r'\1 axis="0 0 0"', "has zero length"),
    (r'(?<!bound)mass="[^"]*"', 'mass="-0.78"', "a mass is not negative"),
    (r'(?<!bound)mass="[^"]*"', 'mass="1e308"', "at most 1e+09"),
    (r'boundmass="[^"]*"', 'boundmass="-1e-12"', "a mass is not negative"),
    (r'(fullinertia|diaginertia)="[^"]*"', 'fullinertia="-1 -1 -1 0 0 0"', "is not an inertia"),
])
def test_mjcf_values_pinocchio_would_misread_are_refused(tmp_path, pattern, replacement, fragment):
    import re

    text = _exported_fivebar(tmp_path).read_text()
    changed = re.sub(pattern, replacement, text, count=1)
    assert changed != text
    (tmp_path / "bad.xml").write_text(changed)
    _one_line_error(run_main("analyze", str(tmp_path / "bad.xml")), 2, fragment)


def test_forces_that_overflow_are_refused_not_written_as_nan():
    from pardesign.analysis import dynamics, trajectories
    from pardesign.errors import NonFiniteResultError
    from pardesign.mechanisms.ups3s import Ups3s

    class Overweight(Ups3s):
        def build(self, b, p):
            body = b.body
            b.body = lambda joint, mass, *rest, **kw: body(joint, mass * 1e307, *rest, **kw)  # beyond floating point
            super().build(b, p)

    mech = pardesign.Mechanism(Overweight())
    with pytest.raises(NonFiniteResultError, match="joint forces at t = 0 s are not finite"):
        dynamics.inverse_dynamics(mech, trajectories.builtin("staicu_z", "ups3s", 11))


def test_a_stroke_margin_is_bounded_and_needs_strokes(tmp_path):
    from pardesign.errors import OptimizationError
    from pardesign.synthesis.optimization import Problem

    with pytest.raises(OptimizationError, match=r"stroke margin 1e\+200 must be a number in 0..1000"):
        Problem(mechanisms.get("ankle_uprs"), "gci", [("r", 0.04, 0.08)], stroke_margin=1e200)
    res = run_main("optimize", "fivebar", "--objective", "gci", "--vary", "l1=0.2:0.3", "--counts", "3", "--stroke-margin", "0.1",
                   "--out", "o", cwd=tmp_path)
    _one_line_error(res, 2, "turn fully and have no stroke")


def test_a_sweep_chunk_past_the_designs_is_clamped_not_allocated(tmp_path):
    summary = run_sweep(mechanisms.get("ankle_uprs"), SWEEP, ["gci"], tmp_path / "s.zarr", counts=4, chunk=10**11, workers=1,
                        processes=False)
    assert summary["chunks"] == 1
    assert xr.open_zarr(tmp_path / "s.zarr", consolidated=False).attrs["chunk"] == 5


def test_a_box_whose_width_overflows_is_refused():
    with pytest.raises(WorkspaceError, match="and a finite width"):
        pardesign.box_grid(pardesign.load("fivebar"), [(-1e308, 1e308), (0.3, 0.4)], counts=3)


def test_velocity_analysis_refuses_a_configuration_that_does_not_close():
    """An open chain's measures are not the mechanism's: zeros gave mobility 3 for the 2-DoF five-bar."""
    from pardesign.errors import ClosureError, PoseError

    mech = pardesign.Mechanism(pardesign.load("fivebar"))
    with pytest.raises(ClosureError, match="does not close the loops"):
        pardesign.velocity_analysis(mech, np.zeros(4))
    with pytest.raises(PoseError, match="expected a vector of nq = 4"):
        pardesign.velocity_analysis(mech, np.zeros(2))
    closed = pardesign.close(mech, [0.0, 0.35])
    assert pardesign.velocity_analysis(mech, list(closed.q)).mobility == 2  # a list of the right length is a configuration


def test_a_grid_of_another_mechanism_is_refused():
    fivebar, ankle = pardesign.load("fivebar"), pardesign.load("ankle_uprs")
    from pardesign.errors import IndexSetupError

    with pytest.raises(IndexSetupError, match=r"the grid is over \(theta_x, theta_y\) but fivebar's task is \(x, y\)"):
        pardesign.GlobalIndex(pardesign.index_model(fivebar), pardesign.box_grid(ankle, counts=3), ["gci"])


@pytest.mark.parametrize("call, error, fragment", [
    (lambda: pardesign.load(["fivebar"]), "UnknownMechanismError", "a mechanism name is a str"),
    (lambda: pardesign.load("robot.xml"), "UnknownMechanismError", "pardesign.io.from_mjcf('robot.xml')"),
    (lambda: pardesign.close("fivebar", [0, 0.35]), "DeclarationError", "close takes a Mechanism"),
    (lambda: pardesign.close(pardesign.load("fivebar"), [0, 0.35]), "DeclarationError", "close takes a Mechanism"),
    (lambda: pardesign.velocity_analysis(pardesign.load("fivebar"), np.zeros(4)), "DeclarationError", "takes a Mechanism"),
    (lambda: pardesign.box_grid("fivebar"), "DeclarationError", "box_grid takes a mechanism declaration"),
    (lambda: pardesign.index_model("fivebar"), "DeclarationError", "index_model takes a mechanism declaration"),
    (lambda: pardesign.index_model(pardesign.load("fivebar"), settings="x"), "IndexSetupError", "must be an IndexSettings"),
    (lambda: pardesign.WorkspaceMean(pardesign.load("fivebar"), ["gci"], wrt=["l1"]), "IndexSetupError", "one index name"),
    (lambda: pardesign.WorkspaceMean(pardesign.load("fivebar"), "gci", wrt=None), "DesignParameterError", "list of design parameter"),
    (lambda: pardesign.GlobalIndex(pardesign.load("fivebar"), None, ["gci"]), "IndexSetupError", "takes an index model"),
    (lambda: pardesign.GlobalIndex(pardesign.index_model(pardesign.load("fivebar")), None, ["gci"]), "IndexSetupError",
     "takes a task grid"),
    (lambda: pardesign.GlobalIndex(pardesign.index_model(pardesign.load("fivebar")), pardesign.box_grid(pardesign.load("fivebar"),
     counts=2), ["gci", "inv_kappa"]), "IndexSetupError", "is given twice (as inv_kappa)"),
])
def test_api_entry_points_refuse_wrong_arguments_with_project_errors(call, error, fragment):
    import pardesign.errors as errors

    with pytest.raises(getattr(errors, error)) as info:
        call()
    assert fragment in str(info.value)


def test_a_global_index_checks_its_designs():
    fivebar = pardesign.load("fivebar")
    gi = pardesign.GlobalIndex(pardesign.index_model(fivebar), pardesign.box_grid(fivebar, counts=2), ["gci"], gradient=False)
    assert gi.evaluate({}).values[0] == gi.evaluate(fivebar.resolve_design()).values[0]  # the defaults complete a design
    with pytest.raises(DesignParameterError, match="mapping of parameter names"):
        gi.evaluate([0.3])  # type: ignore[arg-type]
    with pytest.raises(DesignParameterError, match="must hold 4 finite numbers, one per d, l1, l2, home_height"):
        gi.evaluate_vector(np.full(3, 0.2))


@pytest.mark.parametrize("args, fragment", [
    (["analyze", "fivebar", "--json", "--json"], "--json is given twice"),
    (["map", "fivebar", "--vary", "l1=0.2:0.2:2", "--index", "gci", "--out", "m.zarr"], "2 values of one design (LO = HI)"),
    (["map", "fivebar", "--index", "gci", "inv_kappa", "--counts", "3", "--out", "m.nc"], "index 'inv_kappa' is given twice"),
    (["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--pareto", "gci:3", "--out", "o"],
     "not against itself"),
    (["stiffness", "fivebar", "--actuator-stiffness", "1e308"], "each spring must be in 1e-06..1e+15"),
])
def test_flags_that_would_be_ignored_or_doubled_are_refused(args, fragment, tmp_path):
    _one_line_error(run_main(*args, cwd=tmp_path), 2, fragment)
    assert list(tmp_path.iterdir()) == []


def test_samples_with_a_trajectory_file_and_two_boxes_for_a_file_are_refused(tmp_path):
    (tmp_path / "t.csv").write_text(_trajectory_text(6))
    res = run_main("dynamics", "ups3s", "--trajectory", str(tmp_path / "t.csv"), "--samples", "5", "--out", "d", cwd=tmp_path)
    _one_line_error(res, 2, "--samples 5 applies to built-in trajectories")
    f = _exported_fivebar(tmp_path)
    res = run_main("map", str(f), "--box", "x=-0.01:0.01", "--box", "y=0.34:0.36", "--workspace", "x=-0.01:0.01",
                   "--index", "gci", "--out", "w.nc", cwd=tmp_path)
    _one_line_error(res, 2, "--workspace and --box both give the task box")

"""Performance maps, stores, figures and the map/show/reproduce/bench commands."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pardesign import mechanisms
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import index_model
from pardesign.analysis.maps import workspace_map
from pardesign.errors import StoreError
from pardesign.io.stores import read_store, write_store
from pardesign.analysis.workspace import box_grid
from pardesign.testing import run_main as run


def _png_ok(path) -> bool:
    return path.exists() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 5000


def test_design_map_command_writes_a_store_and_a_figure(tmp_path):
    out = tmp_path / "ankle.nc"
    res = run("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--vary", "L=0.08:0.12:2", "--index", "gci", "inertial_force",
              "--counts", "12", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "best inv_kappa: r=0.04" in res.stdout
    ds = read_store(out)
    assert ds["inv_kappa"].dims == ("r", "L") and ds["r"].attrs["units"] == "m"
    assert ds.attrs["kind"] == "design map" and ds.attrs["mechanism"] == "ankle_uprs"
    assert list(ds.attrs["workspace_counts"]) == [12, 12] and "Haar" in ds.attrs["quadrature"]
    assert _png_ok(tmp_path / "ankle.png")
    # each entry is the global index of that design
    decl = mechanisms.get("ankle_uprs")
    design = decl.resolve_design({"r": 0.06, "L": 0.12})
    gi = GlobalIndex(index_model(decl, design), box_grid(decl, counts=12), ["inv_kappa"], gradient=False, native=False)
    assert float(ds["inv_kappa"].sel(r=0.06, L=0.12)) == pytest.approx(gi.evaluate(design).values[0], rel=1e-12)
    assert float(ds["coverage"].min()) == pytest.approx(1.0)


def test_workspace_map_command_writes_reasons_to_zarr(tmp_path):
    out = tmp_path / "spm.zarr"
    res = run("map", "spm_coaxial", "--set", "legs=4", "--index", "inv_kappa", "--counts", "6,6,2", "--out", str(out),
              "--png", str(tmp_path / "fig.png"), "--numeric")
    assert res.returncode == 0, res.stderr
    ds = read_store(out)
    assert ds["reason"].attrs["flag_meanings"].split()[3] == "singular"
    assert (ds["reason"].values == 3).all()  # the 4-leg coaxial SPM is singular everywhere
    assert (ds["reason_numeric"].values == 3).all() and (ds["type2_inverse_condition"].values < 1e-9).all()
    assert np.isnan(ds["inv_kappa"].values).all() and _png_ok(tmp_path / "fig.png")


@pytest.mark.parametrize("args, message", [
    (["--vary", "r=0.04:0.08"], "NAME=LO:HI:N"),
    (["--vary", "r=0.01:0.08:3"], "out of bounds"),
    (["--vary", "rho=1:2:3"], "unknown parameter 'rho'"),
    (["--index", "speed"], "unknown index 'speed'"),
    (["--workspace", "theta_z=0:1"], "unknown task coordinate 'theta_z'"),
    (["--counts", "ten"], "--counts"),
    (["--out", "map.csv"], "must end in .zarr or .nc"),
    (["--out", "/nonexistent/dir/map.nc"], "does not exist"),
])
def test_map_command_rejects_bad_input_in_one_line(args, message, tmp_path):
    base = {"--index": ["gci"], "--out": [str(tmp_path / "m.nc")]}
    for k in ("--index", "--out"):
        if k in args:
            base.pop(k)
    argv = ["map", "ankle_uprs", *args] + [v for k, vs in base.items() for v in (k, *vs)]
    res = run(*argv)
    assert res.returncode == 2 and message in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


def test_slice_draws_a_six_coordinate_map_cut_at_the_nearest_cells(tmp_path):
    """``--slice``: the figure of the Stewart platform's 2^6 map cut at z = 0.56 (cells 0.55
    and 0.65) and psi = 0.1 (cells +-0.0873); the store keeps every pose."""
    res = run("map", "stewart", "--index", "gci", "--counts", "2", "--slice", "z=0.56", "--slice", "psi=0.1",
              "--out", str(tmp_path / "m.nc"))
    assert res.returncode == 0, res.stderr
    assert "figure cut at z=0.55, psi=0.0872665 (the nearest cells)" in res.stdout
    assert read_store(tmp_path / "m.nc")["inv_kappa"].size == 64 and _png_ok(tmp_path / "m.png")


@pytest.mark.parametrize("args, message", [
    (["--slice", "q=0.6"], "'q' is not a task coordinate of this map; allowed: x, y, z, phi, theta, psi"),
    (["--slice", "z=2"], "the value must be a finite number in [0.5, 0.7]"),
    (["--slice", "z=nan"], "the value must be a finite number"),
    (["--slice", "z=0.6", "--slice", "z=0.55"], "--slice z is given twice"),
    (["--slice", "z"], "must be COORD=VALUE"),
    (["--workspace", "z=0.7:0.5", "--slice", "z=0.6"], "must have LO < HI"),
    ([arg for c in ("x=0", "y=0", "z=0.6", "phi=0", "theta=0", "psi=0") for arg in ("--slice", c)], "leave at least one"),
])
def test_bad_slices_are_refused_before_the_work(args, message, tmp_path):
    res = run("map", "stewart", "--index", "gci", "--counts", "2", *args, "--out", str(tmp_path / "m.nc"))
    assert res.returncode == 2 and message in res.stderr and "Traceback" not in res.stderr, res.stderr
    assert not (tmp_path / "m.nc").exists()


def test_a_failed_write_keeps_the_old_store_and_leaves_no_temporary(tmp_path, monkeypatch):
    decl = mechanisms.get("ankle_uprs")
    ds = workspace_map(decl, ["inv_kappa"], counts=4)
    path = write_store(ds, tmp_path / "w.nc")
    before = path.read_bytes()

    def disk_full(self, target, *args, **kwargs):  # half a file, then the device is full
        Path(target).write_bytes(before[: len(before) // 2])
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", disk_full)
    with pytest.raises(StoreError, match="No space left on device"):
        write_store(ds, path)
    assert path.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["w.nc"]
    with pytest.raises(StoreError, match="must end in .zarr or .nc"):
        write_store(ds, tmp_path / "w.h5")


def test_show_command_draws_every_mechanism(tmp_path, name):
    out = tmp_path / f"{name}.png"
    res = run("show", name, "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert _png_ok(out)
    res = run("show", name, "--pose", "9,9,9,9", "--out", str(out))
    assert res.returncode == 2 and "Traceback" not in res.stderr


def test_bench_quick_reports_ratios_in_a_stable_schema(tmp_path):
    out = tmp_path / "bench.json"
    res = run("bench", "--quick", "--json", str(out))
    assert res.returncode == 0, res.stderr
    doc = json.loads(out.read_text())
    assert doc["schema"] == "pardesign-bench/1"
    case = doc["cases"][0]
    assert case["poses"] >= 10_000 and case["seconds"] > 0 and case["baseline_seconds_per_pose"] > 0
    assert case["value"] == pytest.approx(case["baseline_value_coarse_grid"], rel=0.01)


def _bench_doc(value: float, ratio: float) -> dict:
    from pardesign.app import benchmark

    return {"schema": benchmark.SCHEMA, "cases": [{"name": "gci", "value": value, "ratio": ratio, "seconds": 1e-3,
                                                   "native": True, "baseline": "loop"}]}


@pytest.mark.parametrize("old, status, stream", [
    (_bench_doc(0.25, 100.0), 0, "no regression"),
    (_bench_doc(0.26, 100.0), 1, "REGRESSION gci: value"),
    (_bench_doc(0.25, 1000.0), 1, "REGRESSION gci: speed ratio fell"),
    ("not json", 2, "cannot read a benchmark document"),
])
def test_bench_compare_exit_status(tmp_path, monkeypatch, capsys, old, status, stream):
    """The exit status of ``bench --compare`` against documents that do and do not
    regress, with the run itself replaced by a fixed document (no timing involved)."""
    from pardesign.app import benchmark
    from pardesign.app.cli import main

    monkeypatch.setattr(benchmark, "run", lambda *args, **kwargs: _bench_doc(0.25, 100.0))
    monkeypatch.setattr(benchmark, "remeasure", lambda name: _bench_doc(0.25, 100.0)["cases"][0])
    old_path = tmp_path / "old.json"
    old_path.write_text(old if isinstance(old, str) else json.dumps(old))
    assert main(["bench", "--compare", str(old_path)]) == status
    captured = capsys.readouterr()
    assert stream in captured.out + captured.err


def test_coverage_is_exactly_one_where_every_pose_is_feasible_and_best_needs_it():
    """A 3-PUU design map with designs that lose part of the workspace: ``coverage == 1``
    holds exactly where the reasons of the closed form, evaluated apart at every pose,
    are all feasible; the best design is chosen among those (or at a lower threshold)."""
    from pardesign.analysis.indices import index_model
    from pardesign.analysis.maps import best_point, design_map
    from pardesign.analysis.workspace import box_grid
    from pardesign.model.kernel import Reason

    decl = mechanisms.get("puu3")
    vary = [("R", np.linspace(0.2, 0.9, 4)), ("phi", np.linspace(0.2, 1.5, 4))]
    ds = design_map(decl, vary, ["inv_kappa"], counts=4)
    coverage = ds["coverage"].values
    assert ((coverage > 0) & (coverage < 1)).any() and (coverage == 1).any()
    for i, R in enumerate(ds["R"].values):
        for j, phi in enumerate(ds["phi"].values):
            design = decl.resolve_design({"R": float(R), "phi": float(phi)})
            model = index_model(decl, design)
            grid = box_grid(decl, counts=4, design=design)
            _, reason = model.local_function(["inv_kappa"]).map(grid.size)(grid.points, model.parameter_vector(design))
            assert (coverage[i, j] == 1.0) == bool(np.all(np.asarray(reason) == int(Reason.FEASIBLE)))
    best = best_point(ds, "inv_kappa")
    assert best["coverage"] == 1.0
    v = ds["inv_kappa"].values
    assert best["inv_kappa"] == np.nanmax(np.where(coverage == 1, v, np.nan))
    anywhere = best_point(ds, "inv_kappa", min_coverage=0.0)
    assert anywhere["inv_kappa"] == np.nanmax(v)


def test_best_point_skips_a_better_design_that_covers_little():
    import xarray as xr

    from pardesign.analysis.maps import best_point

    ds = xr.Dataset({"gci": (("r",), np.array([0.9, 0.5, 0.4]), {"better": "higher"}),
                     "coverage": (("r",), np.array([0.02, 1.0, 1.0]))}, coords={"r": [1.0, 2.0, 3.0]})
    assert best_point(ds, "gci") == {"r": 2.0, "gci": 0.5, "coverage": 1.0}
    assert best_point(ds, "gci", 0.01)["r"] == 1.0
    ds["coverage"][:] = 0.5
    assert best_point(ds, "gci") is None


def test_map_refuses_a_coverage_threshold_outside_0_1(tmp_path):
    res = run("map", "ankle_uprs", "--vary", "r=0.04:0.08:3", "--index", "gci", "--min-coverage", "1.5", "--out", str(tmp_path / "m.zarr"))
    assert res.returncode == 2 and "--min-coverage: '1.5' must be a share of the workspace in 0..1" in res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "m.zarr").exists()


@pytest.mark.parametrize("old, fragment", [
    ([], "a benchmark document is a JSON object, not list"),
    ({"schema": "pardesign-bench/1"}, "'cases' must be a non-empty list"),
    ({"schema": "pardesign-bench/1", "cases": [{"name": "gci", "ratio": "fast"}]}, "gci: ratio 'fast' is not a positive number"),
    ({"schema": "pardesign-bench/1", "cases": [{"name": "gci", "ratio": 3.0, "value": "x"}]}, "value 'x' is not a finite number"),
])
def test_bench_compare_refuses_a_wrong_document_before_running(tmp_path, monkeypatch, capsys, old, fragment):
    from pardesign.app import benchmark
    from pardesign.app.cli import main

    ran = []
    monkeypatch.setattr(benchmark, "run", lambda *args, **kwargs: ran.append(1) or _bench_doc(0.25, 100.0))
    (tmp_path / "old.json").write_text(json.dumps(old))
    assert main(["bench", "--compare", str(tmp_path / "old.json")]) == 2
    assert fragment in capsys.readouterr().err and not ran


def test_bench_compare_flags_a_non_finite_new_ratio_or_value():
    from pardesign.app import benchmark

    old = _bench_doc(0.25, 100.0)
    for key in ("ratio", "value"):
        for bad in (float("nan"), None):
            new = _bench_doc(0.25, 100.0)
            new["cases"][0][key] = bad
            assert any("not a" in p for p in benchmark.compare(old, new)), (key, bad)


def test_a_false_regression_under_noise_is_cleared_by_measuring_again(tmp_path, monkeypatch, capsys):
    """A ratio that fell in one measurement (a loaded machine) and recovers when the case
    is measured again is not a regression; one that stays low is. The measurements are
    fixed sequences: no timing involved."""
    from pardesign.app import benchmark
    from pardesign.app.cli import main

    (tmp_path / "old.json").write_text(json.dumps(_bench_doc(0.25, 66.9)))
    monkeypatch.setattr(benchmark, "run", lambda *args, **kwargs: _bench_doc(0.25, 4.92))
    again = iter([30.0, 70.0])
    monkeypatch.setattr(benchmark, "remeasure", lambda name: _bench_doc(0.25, next(again))["cases"][0])
    assert main(["bench", "--compare", str(tmp_path / "old.json")]) == 0
    assert "no regression" in capsys.readouterr().out
    monkeypatch.setattr(benchmark, "remeasure", lambda name: _bench_doc(0.25, 5.0)["cases"][0])
    assert main(["bench", "--compare", str(tmp_path / "old.json")]) == 1
    assert "speed ratio fell from 66.9 to 5" in capsys.readouterr().err


def test_a_quick_run_is_compared_with_a_full_one_on_the_cases_of_both():
    from pardesign.app import benchmark

    full = {"schema": benchmark.SCHEMA, "quick": False, "cases": [{"name": "a", "value": 1.0, "ratio": 10.0}, {"name": "b", "ratio": 5.0}]}
    quick = {"schema": benchmark.SCHEMA, "quick": True, "cases": [{"name": "a", "value": 1.0, "ratio": 9.0}]}
    assert benchmark.compare(full, quick) == []
    assert benchmark.compare(dict(full, quick=True), quick) == ["b: missing from the new run"]
    other = {"schema": benchmark.SCHEMA, "quick": True, "cases": [{"name": "c", "ratio": 9.0}]}
    assert benchmark.compare(full, other) == ["a quick and a full run share no case to compare"]


def test_bench_names_an_unknown_mechanism_before_any_work():
    out = run("bench", "--mechanism", "ankle_uprs", "nosuch", "--quick")
    assert out.returncode == 2 and "unknown mechanism 'nosuch'; allowed: ankle_uprs" in out.stderr
    assert "Traceback" not in out.stderr


def test_bench_prints_every_kind_of_case(capsys):
    """Each case function's document prints as one line (a missing key would end a long run)."""
    from pardesign.app.commands.bench import print_case

    cases = [
        {"name": "g", "poses": 10, "native": True, "seconds": 1.0, "baseline": "b", "baseline_seconds_per_pose": 0.1,
         "baseline_seconds_full_grid": 1.0, "ratio": 1.0},
        {"name": "generic", "poses": 10, "native": True, "seconds": 1.0, "closed_form_seconds": 0.1, "generic_over_closed_form": 10.0,
         "baseline": "b", "baseline_seconds_per_pose": 0.1, "baseline_seconds_full_grid": 1.0, "ratio": 1.0},
        {"name": "link", "index": "i", "poses": 10, "native": True, "seconds": 1.0, "baseline": "b",
         "baseline_seconds_per_pose": 0.1, "ratio": 1.0, "value": 1.0},
        {"name": "trajectory", "samples": 10, "seconds": 1.0, "baseline": "b", "baseline_seconds": 0.5, "ratio": 0.5,
         "time_over_inverse_dynamics": 2.0},
        {"name": "dynamics", "samples": 10, "native": True, "seconds": 1.0, "baseline": "b", "baseline_seconds": 2.0, "ratio": 2.0,
         "max_relative_difference": 1e-12},
        {"name": "other", "seconds": 1.0, "baseline": "b", "ratio": 3.0},
    ]
    for case in cases:
        print_case(case)
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == len(cases)
    for line, case in zip(lines, cases):  # each case its own line, with its own numbers
        assert line.startswith(f"{case['name']}: "), line
        assert f"{case['seconds'] * 1e3:.1f}" in line or f"{case['seconds'] * 1e3:.3f}" in line, line
        if "time_over_inverse_dynamics" in case:
            assert f"{case['time_over_inverse_dynamics']:.2f} x" in line, line
        else:
            assert f"ratio {case['ratio']:.0f}" in line or f"ratio {case['ratio']:.3g}" in line, line
    assert "max relative difference 1.0e-12" in lines[4] and "(x10.0)" in lines[1]


@pytest.mark.parametrize("name, vary, path, rtol", [
    ("agile_eye", [("alpha1", 1.2, 1.9), ("alpha2", 1.2, 1.9)], "closed-form", 1e-13),
    ("fivebar", [("l1", 0.24, 0.27), ("l2", 0.29, 0.32)], "generic", 1e-9),
])
def test_a_design_map_on_two_threads_is_the_map_on_one(name, vary, path, rtol, monkeypatch):
    """The designs shared between two threads (fixed blocks, each thread's compiled calls
    on itself) give the one-thread map: every value (the generic path's warm starts differ
    at the closure's tolerance), every status, the same notes; each design computed once."""
    from pardesign.analysis import maps
    from pardesign.codegen import thread_limit

    decl = mechanisms.get(name)
    axes = [(n, np.linspace(lo, hi, 5)) for n, lo, hi in vary]
    monkeypatch.setenv("PARDESIGN_THREADS", "2")
    evaluated, threads = [], set()
    real = GlobalIndex.evaluate

    def counted(self, design):
        import threading

        evaluated.append(tuple(design[n] for n, _ in axes))
        threads.add(threading.current_thread().name)
        return real(self, design)

    monkeypatch.setattr(GlobalIndex, "evaluate", counted)
    with thread_limit(1):
        one = maps.design_map(decl, axes, ["inv_kappa"], counts=4, path=path)
    assert len(evaluated) == len(set(evaluated)) == 25
    evaluated.clear()
    two = maps.design_map(decl, axes, ["inv_kappa"], counts=4, path=path)
    assert sorted(evaluated) == sorted(set(evaluated)) and len(evaluated) == 25
    assert len(threads) == 3  # the first map in this thread, the second on two others
    np.testing.assert_allclose(two["inv_kappa"].values, one["inv_kappa"].values, rtol=rtol)
    assert np.isfinite(one["inv_kappa"].values).sum() >= 20
    for v in ["coverage", "design_status", "index_path"]:
        np.testing.assert_array_equal(two[v].values, one[v].values)
    assert two.attrs["path_notes"] == one.attrs["path_notes"]

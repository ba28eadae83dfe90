"""What a new user meets first: `list` shows the workspace and trajectories, a mistyped
name gets a suggestion, `optimize` reports its progress, a mixed-unit task on the 1 m
default characteristic length is warned about, and a mechanism without springs says how
to give them (commands in process)."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.trajectories import BUILTIN
from pardesign.testing import run_main


def test_list_shows_each_prescribed_workspace_and_its_trajectories():
    res = run_main("list", "--json")
    assert res.returncode == 0, res.stderr
    docs = {d["name"]: d for d in json.loads(res.stdout)}
    for name in mechanisms.names():
        decl = mechanisms.get(name)
        box = [(w["lower"], w["upper"]) for w in docs[name]["workspace"]]
        assert box == [tuple(map(float, b)) for b in decl.prescribed_workspace]
        assert [w["unit"] for w in docs[name]["workspace"]] == list(decl.task.units)
        assert docs[name]["trajectories"] == [t for t, (owner, _) in BUILTIN.items() if owner == name]
    text = run_main("list").stdout
    assert "workspace: theta_x in [-0.785398, 0.785398] [rad] (-45..45 deg)" in text
    assert "trajectories: ankle_gait" in text and "characteristic length 0.01 m" in text


@pytest.mark.parametrize("args, suggestion", [
    (["analyze", "ankel_uprs"], "unknown mechanism 'ankel_uprs' (did you mean 'ankle_uprs'?)"),
    (["analyze", "ankle_uprs", "--set", "rr=0.05"], "unknown parameter 'rr' for ankle_uprs (did you mean 'r'?)"),
    (["map", "puu3", "--index", "gcii", "--out", "m.zarr"], "unknown index 'gcii' (did you mean 'gci'?)"),
])
def test_a_mistyped_name_gets_a_suggestion(args, suggestion, tmp_path):
    res = run_main(*args, cwd=tmp_path)
    assert res.returncode == 2 and suggestion in res.stderr, res.stderr


def test_optimize_reports_every_start_and_phase(tmp_path):
    res = run_main("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--counts", "4", "--starts", "3",
                   "--out", "o", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    lines = res.stderr.splitlines()
    starts = [line for line in lines if re.match(r"\s+start \d/3: ", line)]
    assert len(starts) == 3, res.stderr
    doc = json.loads((tmp_path / "o" / "optimum.json").read_text())
    reported = [float(re.search(r"mean inv_kappa (\S+) at", line).group(1)) for line in starts]
    assert max(reported) == pytest.approx(doc["result"]["objective"], rel=1e-5)  # the lines are the starts' results
    assert any("checking the optimum on the Pinocchio path" in line for line in lines)


def _planar_file_without_its_mechanism(tmp_path):
    """The 3-RPR exported, with the metadata that names it removed: a planar task of a
    file that declares no characteristic length and no springs."""
    assert run_main("export", "rpr3", "--format", "mjcf", "--out", str(tmp_path / "r.xml")).returncode == 0
    text = re.sub(r'<text name="pardesign\.like"[^>]*/>', "", (tmp_path / "r.xml").read_text())
    (tmp_path / "plain.xml").write_text(text)
    return tmp_path / "plain.xml"


def test_a_mixed_unit_task_on_the_one_metre_default_is_warned_about(tmp_path):
    plain = _planar_file_without_its_mechanism(tmp_path)
    res = run_main("map", str(plain), "--index", "gci", "--counts", "3", "--out", "w.zarr", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert "warning: plain_xml: its task mixes lengths and angles and its characteristic length is 1 m" in res.stderr
    given = run_main("map", str(plain), "--index", "gci", "--counts", "3", "--characteristic-length", "0.2", "--out", "w.zarr",
                     cwd=tmp_path)
    assert given.returncode == 0 and "warning" not in given.stderr, given.stderr
    registered = run_main("map", "rpr3", "--index", "gci", "--counts", "3", "--out", "r.zarr", cwd=tmp_path)
    assert registered.returncode == 0 and "warning" not in registered.stderr  # the 3-RPR declares 0.2 m


def test_stiffness_without_springs_says_how_to_give_them(tmp_path):
    plain = _planar_file_without_its_mechanism(tmp_path)
    res = run_main("stiffness", str(plain), cwd=tmp_path)
    assert res.returncode == 2 and "declares no actuator stiffness" in res.stderr and "--actuator-stiffness" in res.stderr
    springs = run_main("stiffness", str(plain), "--actuator-stiffness", "1e6", "--json", cwd=tmp_path)
    assert springs.returncode == 0, springs.stderr
    reference = run_main("stiffness", "rpr3", "--actuator-stiffness", "1e6", "--json", cwd=tmp_path)
    a, b = json.loads(springs.stdout), json.loads(reference.stdout)
    # the file with the springs given is the registered 3-RPR with the same springs
    C, C_ref = np.array(a["compliance"], dtype=float), np.array(b["compliance"], dtype=float)
    assert C.shape == (6, 6) and math.isfinite(C[0, 0]) and C[0, 0] > 0  # 6x6 platform compliance
    np.testing.assert_allclose(C, C_ref, rtol=1e-9, atol=1e-12 * np.abs(C_ref).max())


def test_a_map_of_three_coordinates_is_drawn_as_slices_with_the_printed_best_in_one(tmp_path):
    """The figure of a 3-coordinate map showed one middle slice and that slice's own best
    (0.7083 at one phi), while the command printed the map's best (0.7805 at another)."""
    from pardesign.analysis.maps import best_point, workspace_map
    from pardesign.viz.plots import SLICES, _slices, plot_map

    ds = workspace_map(mechanisms.get("rpr3"), ["gci"], counts=[6, 6, 9])
    printed = best_point(ds, "inv_kappa")
    panels = _slices(ds, "inv_kappa", True, 1.0)
    assert len(panels) == SLICES
    starred = [(sel, best) for sel, best in panels if best is not None]
    assert len(starred) == 1 and starred[0][1] == printed  # one star, the printed best
    (sel, _), = starred
    assert ds["phi"].values[sel["phi"]] == printed["phi"]  # drawn in the slice that holds it
    cuts = [cut["phi"] for cut, _ in panels]
    assert cuts == sorted(set(cuts)) and len({0, 8} & set(cuts)) >= 1  # distinct slices spread to the range's ends
    plot_map(ds, tmp_path / "w.png")
    assert (tmp_path / "w.png").stat().st_size > 20_000


def test_the_numeric_measures_of_a_workspace_map_are_drawn(tmp_path, monkeypatch):
    """`map --numeric` put the type-I/II and inertia measures into the store only."""
    import pardesign.viz.plots as plots

    drawn: list[list[str]] = []
    original = plots.plot_map

    def recording(ds, path, *args, **kwargs):
        drawn.append(plots._index_vars(ds))
        return original(ds, path, *args, **kwargs)

    monkeypatch.setattr(plots, "plot_map", recording)
    res = run_main("map", "fivebar", "--index", "gci", "--numeric", "--counts", "4", "--out", "w.nc", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert drawn == [["inv_kappa", "type1_inverse_condition", "type2_inverse_condition", "inertia_condition"]]
    plain = run_main("map", "fivebar", "--index", "gci", "--counts", "4", "--out", "p.nc", cwd=tmp_path)
    assert plain.returncode == 0 and drawn[-1] == ["inv_kappa"]


def test_the_optimum_map_is_the_design_map_of_the_objective_where_it_is_drawn():
    """optimum.png comes from the problem's own grid functions: at every design it draws,
    its value is the design map's (the global index, built apart) of the same designs, and
    it blanks exactly the designs that lose part of the workspace."""
    from pardesign.analysis.maps import design_map
    from pardesign.synthesis import optimization as opt

    decl = mechanisms.get("agile_eye")
    vary = [("alpha1", 1.2, 1.9), ("alpha2", 1.2, 1.9)]
    problem = opt.Problem(decl, "gci", vary, counts=4)
    result = opt.solve(problem, "ipopt", check=False)
    ds = opt.optimum_map(problem, result, points=6)
    axes = [(n, ds[n].values) for n, _, _ in vary]
    reference = design_map(decl, axes, [problem.objective], dict(result.design), counts=4)
    drawn = np.isfinite(ds[problem.objective].values)
    complete = (reference["coverage"].values > 1 - 1e-9) & (reference["design_status"].values == 0)
    assert drawn.any() and (ds["excluded"].values == 0).sum() == drawn.sum()
    np.testing.assert_array_equal(drawn, complete)
    np.testing.assert_allclose(ds[problem.objective].values[drawn], reference[problem.objective].values[drawn], rtol=1e-9)


def test_the_optimum_map_excludes_each_design_by_the_constraint_it_violates():
    """optimum.png coloured designs that violate a constraint and starred the best of them."""
    from pardesign.analysis.maps import best_point, workspace_map
    from pardesign.synthesis import optimization as opt

    decl = mechanisms.get("ankle_uprs")
    problem = opt.Problem(decl, "gci", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], [opt.Constraint.parse("inv_kappa>=0.2")], counts=4)
    result = opt.solve(problem, "ipopt")
    ds = opt.optimum_map(problem, result, points=5)
    constraints = ds["excluded"].attrs["constraints"].split("; ")
    assert "inv_kappa>=0.2" in constraints
    code = 1 + constraints.index("inv_kappa>=0.2")
    for i, r in enumerate(ds["r"].values):
        for j, L in enumerate(ds["L"].values):
            ws = workspace_map(decl, ["inv_kappa"], {"r": float(r), "L": float(L)}, counts=4)  # the same grid, apart
            worst = float(np.nanmin(ws["inv_kappa"].values))
            excluded = int(ds["excluded"].values[i, j])
            if abs(worst - 0.2) > 1e-6:
                assert (excluded == code) == (worst < 0.2), (r, L, worst, excluded)
            assert np.isfinite(ds["inv_kappa"].values[i, j]) == (excluded == 0)
    best = best_point(ds, "inv_kappa")
    i, j = int(np.argmin(abs(ds["r"].values - best["r"]))), int(np.argmin(abs(ds["L"].values - best["L"])))
    assert ds["excluded"].values[i, j] == 0  # the star is on a design that meets every constraint


def test_a_flat_map_is_said_to_be_flat_not_coloured(tmp_path, monkeypatch):
    import xarray as xr

    import pardesign.viz.plots as plots

    texts: list[str] = []
    save = plots.save_figure

    def capture(fig, path):
        texts.extend(t.get_text() for ax in fig.axes for t in ax.texts)
        texts.extend(ax.get_ylabel() for ax in fig.axes)
        return save(fig, path)

    monkeypatch.setattr(plots, "save_figure", capture)
    a, b = np.linspace(0.04, 0.08, 5), np.linspace(0.08, 0.12, 5)
    flat = 0.015848 + 1e-10 * np.random.default_rng(1).standard_normal((5, 5))
    ds = xr.Dataset({"peak": (("r", "L"), flat, {"units": "N m", "better": "lower"}), "coverage": (("r", "L"), np.ones((5, 5)))},
                    coords={"r": ("r", a, {"units": "m"}), "L": ("L", b, {"units": "m"})},
                    attrs={"kind": "design map", "indices": "peak"})
    plots.plot_map(ds, tmp_path / "flat.png")
    assert any(t.startswith("flat: 0.015848") for t in texts), texts
    assert not any(t.startswith("peak [") for t in texts)  # no colour bar of rounding noise
    texts.clear()
    ds["peak"].values[:] = np.linspace(0.0158, 0.0160, 25).reshape(5, 5)
    plots.plot_map(ds, tmp_path / "varied.png")
    assert not any(t.startswith("flat") for t in texts) and any(t.startswith("peak [N m]") for t in texts)

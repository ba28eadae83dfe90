"""Assembly and working modes (``pardesign.kinematics.modes``) against a five-bar whose
four working modes and two assembly modes are written here in closed form from the
stated geometry alone (elbow angles from the law of cosines, the type-II sign from the
cross product of the distal links), and the generic and Pinocchio grid paths against it
and against each other."""

from __future__ import annotations


import numpy as np
import pytest

import pardesign
from pardesign.analysis.maps import design_map, workspace_map
from pardesign.errors import SignatureError
from pardesign.kinematics import closure, modes
from pardesign.kinematics.velocity import velocity_analysis
from pardesign.model.casadi_twin import twin_of
from pardesign.model.kernel import Reason
from pardesign.testing import reduced, run_main

SINGULAR_TOLERANCE = 1e-3  # IndexSettings' default: poses below it are "singular"


# ---- the independent five-bar ------------------------------------------------------
def fivebar_closed_form(P: np.ndarray, d: float, l1: float, l2: float, elbows: tuple[int, int] = (1, 1)) -> dict:
    """Working mode ``elbows`` (+1, +1: the declaration's "elbows out") at points ``P``
    (2 x N): reachability, the joint angles (theta_i from +x; psi_i of the distal link
    relative to the proximal one), the sign of the cross product of the distal links
    (zero exactly at a type-II singularity) and the inverse condition number of
    d theta / dP (from |P - E_i| = l2: d theta_i = w_i . dP / (l1 w_i . n_i))."""
    P = np.asarray(P, dtype=float)
    reach = np.ones(P.shape[1], dtype=bool)
    theta, psi, w = [], [], []
    for ax, sign in ((-d / 2, elbows[0]), (d / 2, -elbows[1])):
        u = P - np.array([[ax], [0.0]])
        s = np.hypot(u[0], u[1])
        c = (l1 ** 2 + s ** 2 - l2 ** 2) / (2 * l1 * s)
        reach &= np.abs(c) <= 1
        th = np.arctan2(u[1], u[0]) + sign * np.arccos(np.clip(c, -1, 1))
        elbow = np.array([ax + l1 * np.cos(th), l1 * np.sin(th)])
        wi = P - elbow
        theta.append(th)
        psi.append(np.angle(np.exp(1j * (np.arctan2(wi[1], wi[0]) - th))))
        w.append(wi)
    cross = w[0][0] * w[1][1] - w[0][1] * w[1][0]
    Jinv = np.zeros((P.shape[1], 2, 2))
    for i in range(2):
        normal = np.array([-np.sin(theta[i]), np.cos(theta[i])])
        with np.errstate(divide="ignore", invalid="ignore"):
            Jinv[:, i, :] = (w[i] / (l1 * (w[i] * normal).sum(axis=0))).T
    with np.errstate(invalid="ignore"):
        sv = np.linalg.svd(np.nan_to_num(Jinv), compute_uv=False)
        inv_kappa = np.where(sv[:, 0] > 0, sv[:, 1] / sv[:, 0], 0.0)
    return {"reach": reach, "theta": np.array(theta), "psi": np.array(psi), "type2_sign": np.sign(cross), "inv_kappa": inv_kappa}


def home_mode_feasible(points: np.ndarray, design: dict) -> np.ndarray:
    """Poses where the home's mode (elbows out, the home's type-II sign) exists and is not
    singular: the feasible set a grid path must find."""
    d, l1, l2 = design["d"], design["l1"], design["l2"]
    home = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), d, l1, l2)
    cf = fivebar_closed_form(points, d, l1, l2)
    return cf["reach"] & (cf["type2_sign"] == home["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)


def configuration(mech: pardesign.Mechanism, cf: dict, k: int) -> np.ndarray:
    q = np.zeros(mech.model.nq)
    for i in (1, 2):
        q[mech.model.joints[f"A{i}"].idx_q] = cf["theta"][i - 1][k]
        q[mech.model.joints[f"C{i}"].idx_q] = cf["psi"][i - 1][k]
    return q


@pytest.fixture(scope="module")
def fivebar():
    decl = pardesign.load("fivebar")
    return decl, decl.resolve_design()


# ---- the signature -------------------------------------------------------------------
def test_the_four_working_modes_and_both_assembly_modes_have_distinct_signatures(fivebar):
    decl, design = fivebar
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    P = np.array([[0.03, -0.05, 0.0], [0.33, 0.36, 0.30]])
    seen = {}
    for elbows in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        cf = fivebar_closed_form(P, design["d"], design["l1"], design["l2"], elbows)
        assert cf["reach"].all()
        for k in range(P.shape[1]):
            q = configuration(mech, cf, k)
            assert np.abs(mech.model.closure_residual(q)).max() < 1e-12  # the hand-written mode closes
            signs = modes.signature(mech, ref.structure, q)
            # the working signs follow the elbows, the assembly sign the distal links' cross product
            seen.setdefault(elbows, set()).add(tuple(signs[:2]))
            assert signs[2] * cf["type2_sign"][k] == ref.signs[2] * fivebar_closed_form(
                np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"])["type2_sign"][0]
    working = [next(iter(v)) for v in seen.values()]
    assert all(len(v) == 1 for v in seen.values())  # one working signature per working mode, at every pose
    assert len(set(working)) == 4


def test_signature_is_constant_along_a_path_without_singularity_and_stable_under_rounding(fivebar, rng):
    decl, design = fivebar
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    path = np.array([[0.0, 0.35]]) + np.linspace(0, 1, 25)[:, None] * np.array([[0.07, 0.04]])
    for res in closure.inverse_kinematics_path(mech, path):
        va = velocity_analysis(mech, res.q)
        assert min(va.type1.inverse_condition, va.type2.inverse_condition) > 0.05  # no singularity on the way
        signs = modes.signature(mech, ref.structure, res.q)
        assert (signs == ref.signs).all()
        noisy = res.q + rng.normal(scale=1e-10, size=res.q.size)
        assert (modes.signature(mech, ref.structure, noisy) == signs).all()


def test_signature_text_round_trips_and_malformed_text_is_refused(fivebar):
    decl, design = fivebar
    ref = modes.reference_mode(pardesign.Mechanism(decl, design))
    assert (ref.structure.parse(ref.text) == ref.signs).all()
    for bad in ("+-", "+-/+/-", "+x/-", "+-+/-", ""):
        with pytest.raises(SignatureError, match="working sign"):
            ref.structure.parse(bad)


def test_the_twin_reads_the_same_signature_as_pinocchio(name, rng):
    decl = pardesign.load(name)
    design = decl.resolve_design()
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    assert ref.structure.size >= 1
    twin = twin_of(decl, decl.structural_design(design))
    f = modes.mode_matrix_function(twin)
    pose = mech.home_pose() + 0.3 * pardesign.testing.pose_span(mech) * rng.uniform(-1, 1, mech.task.dim)
    q = closure.inverse_kinematics(mech, pose, check_limits=False).q
    G = modes.unvec(np.asarray(f(q, pose, twin.parameter_vector(design))), ref.structure.closure_rows
                    + modes.task_row_count(decl))
    assert np.abs(G[0] - modes.mode_matrix(mech, q)).max() < 1e-9
    assert (ref.structure.signatures(G)[0] == modes.signature(mech, ref.structure, q)).all()


# ---- grids in one mode -------------------------------------------------------------------
BOXES = {
    # the type-II curve and the outer (straight-arm) reach both cross the box
    "straight arms and type-II inside": [(-0.3, 0.3), (0.02, 0.56)],
    # home (0, 0.35) on the edge of the box
    "home on the edge": [(0.0, 0.25), (0.2, 0.35)],
    # home outside the box
    "home outside": [(0.12, 0.3), (0.05, 0.25)],
}


@pytest.mark.parametrize("box", list(BOXES))
def test_generic_grid_finds_exactly_the_home_mode_of_the_closed_form(fivebar, box):
    decl, design = fivebar
    n = 14 if reduced() else 24
    ds = workspace_map(decl, ["inv_kappa"], design, BOXES[box], n, path="generic")
    X, Y = np.meshgrid(ds["x"].values, ds["y"].values, indexing="ij")
    expected = home_mode_feasible(np.vstack([X.ravel(), Y.ravel()]), design)
    found = ds["reason"].values.ravel() == Reason.FEASIBLE
    assert expected.any()
    assert (found == expected).all(), f"{np.sum(found != expected)} poses differ"
    cf = fivebar_closed_form(np.vstack([X.ravel(), Y.ravel()]), design["d"], design["l1"], design["l2"])
    assert np.allclose(ds["inv_kappa"].values.ravel()[found], cf["inv_kappa"][found], rtol=0, atol=1e-9)


def test_the_other_assembly_mode_is_named_where_the_closure_crosses_the_type2_curve(fivebar):
    decl, design = fivebar
    ds = workspace_map(decl, ["inv_kappa"], design, BOXES["straight arms and type-II inside"], 14, path="generic")
    X, Y = np.meshgrid(ds["x"].values, ds["y"].values, indexing="ij")
    cf = fivebar_closed_form(np.vstack([X.ravel(), Y.ravel()]), design["d"], design["l1"], design["l2"])
    home = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"])
    other = cf["reach"] & (cf["type2_sign"] == -home["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)
    reason = ds["reason"].values.ravel()
    assert other.any()
    assert (reason[other] == Reason.OTHER_ASSEMBLY_MODE).all()
    assert (reason[~cf["reach"]] == Reason.UNREACHABLE).all()


@pytest.mark.parametrize("x", [(1e20, 2e20), (1e17, 2e17), (120.0, 121.0)])
def test_a_box_beyond_the_longest_continuation_is_unreachable_on_both_paths(fivebar, x):
    # the five-bar reaches 0.55 m from its base: nothing here closes. The generic grid
    # once called a box at 1e20 m feasible (its step count overflowed to no step at all).
    decl, design = fivebar
    ds = workspace_map(decl, ["inv_kappa"], design, [x, (0.3, 0.4)], 3, numeric=True, path="generic")
    assert (ds["reason"].values == Reason.UNREACHABLE).all()
    assert (ds["reason_numeric"].values == Reason.UNREACHABLE).all()
    assert np.isnan(ds["inv_kappa"].values).all()


def test_generic_and_pinocchio_paths_agree_pose_for_pose_on_every_shipped_default_workspace(name):
    decl = pardesign.load(name)
    counts = (4 if reduced() else 7) if decl.task.dim <= 3 else (2 if reduced() else 3)  # six coordinates: 2^6 or 3^6 poses
    ds = workspace_map(decl, ["inv_kappa"], counts=counts, numeric=True, path="generic")
    generic = ds["reason"].values == Reason.FEASIBLE
    numeric = ds["reason_numeric"].values == Reason.FEASIBLE
    assert (generic == numeric).all()
    assert ds.attrs["assembly_mode"] == modes.reference_mode(pardesign.Mechanism(decl, decl.resolve_design())).text


def test_design_map_along_a_proximal_length_stays_in_the_base_mode(fivebar):
    decl, design = fivebar
    box = BOXES["straight arms and type-II inside"]
    n = 12 if reduced() else 20
    values = np.linspace(0.2, 0.32, 4 if reduced() else 7)
    ds = design_map(decl, [("l1", values)], ["inv_kappa"], design, box, n, path="generic")
    grid = pardesign.box_grid(decl, box, n, design)
    base_home = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"])
    for k, l1 in enumerate(values):
        dk = dict(design, l1=float(l1))
        home = fivebar_closed_form(np.array([[0.0], [dk["home_height"]]]), dk["d"], dk["l1"], dk["l2"])
        if home["type2_sign"][0] != base_home["type2_sign"][0]:
            assert ds["design_status"].values[k] == 4  # the home itself is in the other assembly mode
            continue
        ok = home_mode_feasible(grid.points, dk)
        cf = fivebar_closed_form(grid.points, dk["d"], dk["l1"], dk["l2"])
        mean = np.sum(grid.weights[ok] * cf["inv_kappa"][ok]) / np.sum(grid.weights[ok])
        assert ds["design_status"].values[k] == 0
        assert abs(float(ds["inv_kappa"].values[k]) - mean) < 1e-9
        assert abs(float(ds["coverage"].values[k]) - np.sum(grid.weights[ok]) / grid.weights.sum()) < 1e-12


def test_map_command_reports_the_mode_and_strict_fails_on_disagreement(fivebar, tmp_path):
    decl, design = fivebar
    home = modes.reference_mode(pardesign.Mechanism(decl, design)).text
    out = tmp_path / "w.nc"
    args = ["map", "fivebar", "--index", "inv_kappa", "--workspace", "x=-0.3:0.3", "--workspace", "y=0.02:0.56",
            "--counts", "10", "--numeric", "--path", "generic", "--out", str(out)]
    run = run_main(*args, "--strict", cwd=tmp_path)
    assert f"assembly mode {home} (" in run.stdout and "other assembly mode" in run.stdout
    import xarray as xr

    with xr.open_dataset(out) as ds:
        differ = int((ds["reason"].values != ds["reason_numeric"].values).sum())
        assert ds.attrs["path_disagreements"] == differ
    assert run.returncode == (4 if differ else 0)
    if differ:
        assert f"disagree at {differ} poses" in run.stdout


def test_analyze_says_when_the_pose_is_reached_in_another_mode(fivebar, tmp_path):
    decl, design = fivebar
    # (0, 0.06) lies beyond the type-II curve of the home's working mode (the closed form says so)
    cf = fivebar_closed_form(np.array([[0.0, 0.0], [0.06, design["home_height"]]]), design["d"], design["l1"], design["l2"])
    assert cf["type2_sign"][0] == -cf["type2_sign"][1]
    home = modes.reference_mode(pardesign.Mechanism(decl, design)).text
    run = run_main("analyze", "fivebar", "--pose", "0,0.06", cwd=tmp_path)
    assert run.returncode == 0
    assert f"NOT the home's mode {home}" in run.stdout
    run = run_main("analyze", "fivebar", "--json", cwd=tmp_path)
    import json

    mode = json.loads(run.stdout)["assembly_mode"]
    assert mode["in_home_mode"] and mode["signature"] == mode["home_signature"]


# ---- another mode, asked for ---------------------------------------------------------------
def test_modes_lists_the_four_working_modes_of_the_five_bar_at_home(fivebar, tmp_path):
    decl, design = fivebar
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    home = np.array([[0.0], [design["home_height"]]])
    expected = set()
    for elbows in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        cf = fivebar_closed_form(home, design["d"], design["l1"], design["l2"], elbows)
        expected.add(ref.structure.format(modes.signature(mech, ref.structure, configuration(mech, cf, 0))))
    run = run_main("modes", "fivebar", "--json", cwd=tmp_path)
    import json

    found = json.loads(run.stdout)["configurations"]
    assert {c["signature"] for c in found} == expected and len(found) == 4  # one configuration per mode, turns folded
    assert [c["reached_from_home"] for c in found].count(True) == 1


def test_workspace_map_in_an_asked_mode_is_the_closed_form_of_that_mode(fivebar):
    decl, design = fivebar
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    home = np.array([[0.0], [design["home_height"]]])
    elbows_in = fivebar_closed_form(home, design["d"], design["l1"], design["l2"], (-1, -1))
    signature = ref.structure.format(modes.signature(mech, ref.structure, configuration(mech, elbows_in, 0)))
    assert signature != ref.text
    box = BOXES["straight arms and type-II inside"]
    ds = workspace_map(decl, ["inv_kappa"], design, box, 14 if reduced() else 24, mode=signature)
    assert ds.attrs["assembly_mode"] == signature and ds.attrs["index_path"] == "generic"
    X, Y = np.meshgrid(ds["x"].values, ds["y"].values, indexing="ij")
    cf = fivebar_closed_form(np.vstack([X.ravel(), Y.ravel()]), design["d"], design["l1"], design["l2"], (-1, -1))
    expected = cf["reach"] & (cf["type2_sign"] == elbows_in["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)
    found = ds["reason"].values.ravel() == Reason.FEASIBLE
    assert expected.any() and (found == expected).all(), f"{np.sum(found != expected)} poses differ"
    assert np.allclose(ds["inv_kappa"].values.ravel()[found], cf["inv_kappa"][found], rtol=0, atol=1e-9)


def test_design_map_in_an_asked_mode_is_the_closed_form_of_that_mode_at_every_design(fivebar):
    # elbows in (both legs flipped against the declared home): each design's home in that
    # mode is continued from the base design's, and every value is that mode's closed form
    decl, design = fivebar
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    elbows_in = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"], (-1, -1))
    signature = ref.structure.format(modes.signature(mech, ref.structure, configuration(mech, elbows_in, 0)))
    box = BOXES["straight arms and type-II inside"]
    n = 12 if reduced() else 20
    values = np.linspace(0.2, 0.32, 4 if reduced() else 7)
    ds = design_map(decl, [("l1", values)], ["inv_kappa"], design, box, n, mode=signature)
    assert ds.attrs["assembly_mode"] == signature and ds.attrs["assembly_mode_from"] == "asked"
    grid = pardesign.box_grid(decl, box, n, design)
    evaluated = 0
    for k, l1 in enumerate(values):
        dk = dict(design, l1=float(l1))
        home = fivebar_closed_form(np.array([[0.0], [dk["home_height"]]]), dk["d"], dk["l1"], dk["l2"], (-1, -1))
        if not home["reach"][0] or home["type2_sign"][0] != elbows_in["type2_sign"][0]:
            assert ds["design_status"].values[k] == 4
            continue
        cf = fivebar_closed_form(grid.points, dk["d"], dk["l1"], dk["l2"], (-1, -1))
        ok = cf["reach"] & (cf["type2_sign"] == home["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)
        assert ds["design_status"].values[k] == 0
        assert abs(float(ds["inv_kappa"].values[k]) - np.sum(grid.weights[ok] * cf["inv_kappa"][ok]) / np.sum(grid.weights[ok])) < 1e-9
        assert abs(float(ds["coverage"].values[k]) - np.sum(grid.weights[ok]) / grid.weights.sum()) < 1e-12
        evaluated += 1
    assert evaluated >= 3
    home_mode = design_map(decl, [("l1", values)], ["inv_kappa"], design, box, n, path="generic")
    assert not np.allclose(home_mode["inv_kappa"].values, ds["inv_kappa"].values, equal_nan=True)  # another mode indeed


def elbows_in_signature(decl, design) -> str:
    mech = pardesign.Mechanism(decl, design)
    ref = modes.reference_mode(mech)
    cf = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"], (-1, -1))
    return ref.structure.format(modes.signature(mech, ref.structure, configuration(mech, cf, 0)))


def test_a_sweep_in_an_asked_mode_is_that_modes_closed_form_and_resumes_only_in_it(fivebar, tmp_path):
    import xarray as xr

    from pardesign.errors import SweepError
    from pardesign.synthesis.sweeps import run_sweep

    decl, design = fivebar
    signature = elbows_in_signature(decl, design)
    values = np.array([0.22, 0.25, 0.28])
    store = tmp_path / "s.zarr"
    run_sweep(decl, [("l1", values)], ["inv_kappa"], store, counts=8, workers=1, processes=False, mode=signature)
    ds = xr.open_zarr(store, consolidated=False)
    assert ds.attrs["assembly_mode_asked"] == signature and ds.attrs["index_path"] == "generic"
    grid = pardesign.box_grid(decl, None, 8, design)
    for k, l1 in enumerate(values):
        dk = dict(design, l1=float(l1))
        cf = fivebar_closed_form(grid.points, dk["d"], dk["l1"], dk["l2"], (-1, -1))
        home = fivebar_closed_form(np.array([[0.0], [dk["home_height"]]]), dk["d"], dk["l1"], dk["l2"], (-1, -1))
        ok = cf["reach"] & (cf["type2_sign"] == home["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)
        assert ok.any()
        mean = np.sum(grid.weights[ok] * cf["inv_kappa"][ok]) / np.sum(grid.weights[ok])
        assert abs(float(ds["inv_kappa"].values[k]) - mean) < 1e-9
    with pytest.raises(SweepError, match="assembly_mode_asked"):  # the home mode's sweep does not resume this store
        run_sweep(decl, [("l1", values)], ["inv_kappa"], store, counts=8, workers=1, processes=False, path="generic")


def test_a_sweep_leaves_out_the_designs_whose_home_is_in_another_mode(fivebar, tmp_path):
    import xarray as xr

    from pardesign.synthesis.sweeps import run_sweep

    import dataclasses

    decl, design = fivebar
    decl = dataclasses.replace(decl, prescribed_workspace=tuple(BOXES["home outside"]))  # the box need not cross anything
    values = np.array([0.30, 0.36, 0.44, 0.48])  # the home crosses the type-II curve between 0.40 and 0.42 m
    run_sweep(decl, [("l1", values)], ["inv_kappa"], tmp_path / "s.zarr", counts=6, workers=1, processes=False)
    ds = xr.open_zarr(tmp_path / "s.zarr", consolidated=False)
    base = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], design["l1"], design["l2"])
    for k, l1 in enumerate(values):
        home = fivebar_closed_form(np.array([[0.0], [design["home_height"]]]), design["d"], float(l1), design["l2"])
        other = home["type2_sign"][0] != base["type2_sign"][0]
        assert np.isnan(float(ds["inv_kappa"].values[k])) == other
        assert (float(ds["coverage"].values[k]) == 0.0) == other
    assert np.isnan(ds["inv_kappa"].values).sum() == 2


def elbows_in_mean(design: dict, l1: float, grid) -> float:
    """The workspace mean of inv_kappa in the elbows-in mode, closed form."""
    dk = dict(design, l1=float(l1))
    home = fivebar_closed_form(np.array([[0.0], [dk["home_height"]]]), dk["d"], dk["l1"], dk["l2"], (-1, -1))
    cf = fivebar_closed_form(grid.points, dk["d"], dk["l1"], dk["l2"], (-1, -1))
    ok = cf["reach"] & (cf["type2_sign"] == home["type2_sign"][0]) & (cf["inv_kappa"] >= SINGULAR_TOLERANCE)
    return float(np.sum(grid.weights[ok] * cf["inv_kappa"][ok]) / np.sum(grid.weights[ok]))


def test_optimize_in_an_asked_mode_finds_that_modes_closed_form_optimum(fivebar, tmp_path):
    import json

    from scipy.optimize import minimize_scalar

    decl, design = fivebar
    signature = elbows_in_signature(decl, design)
    run = run_main("optimize", "fivebar", "--objective", "inv_kappa", "--vary", "l1=0.30:0.40", "--mode", signature,
                   "--counts", "8", "--starts", "1", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    result = json.loads((tmp_path / "o" / "optimum.json").read_text())["result"]
    grid = pardesign.box_grid(decl, None, 8, design)
    best = minimize_scalar(lambda l1: -elbows_in_mean(design, l1, grid), bounds=(0.30, 0.40), method="bounded",
                           options={"xatol": 1e-9})
    assert 0.31 < best.x < 0.39  # inside the box: the home mode's mean falls over it, this one has a maximum
    assert abs(result["design"]["l1"] - best.x) < 1e-4
    assert abs(result["objective"] - (-best.fun)) < 1e-7
    assert result["feasible"] and result["numeric_check"]["assembly_mode"] == signature
    assert result["numeric_check"]["path_disagreements"] == 0
    refused = run_main("optimize", "fivebar", "--objective", "inv_kappa", "--vary", "l1=0.30:0.40", "--mode", signature,
                       "--path", "closed-form", "--out", str(tmp_path / "p"), cwd=tmp_path)
    assert refused.returncode == 2 and "takes the generic path" in refused.stderr and "Traceback" not in refused.stderr


def test_a_mode_the_design_does_not_have_is_refused_with_the_modes_found(tmp_path):
    run = run_main("map", "fivebar", "--index", "inv_kappa", "--counts", "4", "--mode", "++/+", "--out", str(tmp_path / "m.nc"),
                   cwd=tmp_path)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert "no configuration of fivebar in mode ++/+" in run.stderr and "modes found there:" in run.stderr
    run = run_main("analyze", "fivebar", "--mode", "+-", cwd=tmp_path)
    assert run.returncode == 2 and "must be 2 working signs, a slash and 1 assembly sign," in run.stderr
    assert not (tmp_path / "m.nc").exists()


def test_an_exported_five_bar_reaches_a_box_away_from_its_home(fivebar, tmp_path):
    decl, design = fivebar
    xml = tmp_path / "fivebar.xml"
    assert run_main("export", "fivebar", "--out", str(xml), cwd=tmp_path).returncode == 0
    box = BOXES["home outside"]
    out = tmp_path / "w.nc"
    run = run_main("map", str(xml), "--task", "point", "--index", "inv_kappa", "--workspace", f"x={box[0][0]}:{box[0][1]}",
                   "--workspace", f"y={box[1][0]}:{box[1][1]}", "--counts", "8", "--out", str(out), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    import xarray as xr

    with xr.open_dataset(out) as ds:
        X, Y = np.meshgrid(ds["x"].values, ds["y"].values, indexing="ij")
        found = ds["reason"].values.ravel() == Reason.FEASIBLE
        values = ds["inv_kappa"].values.ravel()
    expected = home_mode_feasible(np.vstack([X.ravel(), Y.ravel()]), design)
    assert expected.any() and (found == expected).all()
    cf = fivebar_closed_form(np.vstack([X.ravel(), Y.ravel()]), design["d"], design["l1"], design["l2"])
    assert np.allclose(values[found], cf["inv_kappa"][found], rtol=0, atol=1e-9)


def test_the_closed_form_path_leaves_out_the_same_other_mode_poses_as_pinocchio():
    """The 3-UPS/S section of the singularity study crosses its type-II surface: the closed
    form (det(dqa/dx) against its sign at home) and the Pinocchio path (the signature) name
    the same poses ``other assembly mode``, and agree on every other reason."""
    from pardesign.app.reproduce.singularities import SINGULARITY_SECTIONS

    box, counts = SINGULARITY_SECTIONS["ups3s"]
    ds = workspace_map(pardesign.load("ups3s"), ["inv_kappa"], None, box, [c // 4 for c in counts[:2]] + [1], numeric=True)
    assert ds.attrs["index_path"] == "closed-form"
    fast, numeric = ds["reason"].values, ds["reason_numeric"].values
    assert (fast == Reason.OTHER_ASSEMBLY_MODE).any()
    assert (fast == numeric).all()
    assert ds.attrs["path_disagreements"] == 0


def test_the_optimizers_numeric_check_counts_path_disagreements(tmp_path):
    import json

    from pardesign.synthesis.problem import Problem
    from pardesign.synthesis.verification import path_disagreements

    out = tmp_path / "opt"
    run = run_main("optimize", "fivebar", "--objective", "gci", "--vary", "l1=0.22:0.28", "--counts", "4", "--starts", "1",
                   "--strict", "--out", str(out), cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    doc = json.loads((out / "optimum.json").read_text())
    check = doc["result"]["numeric_check"]
    assert check["path_disagreements"] == 0 and check["path_disagreement_kinds"] == "none"
    design = doc["result"]["design"]
    assert check["assembly_mode"] == modes.reference_mode(pardesign.Mechanism(pardesign.load("fivebar"), design)).text
    # the count itself: Pinocchio's reasons with three poses changed are three disagreements
    problem = Problem(pardesign.load("fivebar"), "gci", [("l1", 0.22, 0.28)], counts=4)
    grid = pardesign.box_grid(problem.declaration, counts=5, design=design)
    ds = workspace_map(problem.declaration, ["inv_kappa"], design, grid.bounds, 5, path=problem.path)
    numeric = ds["reason"].values.ravel().copy()
    numeric[[0, 7, 11]] = Reason.NOT_CONVERGED
    count, kinds = path_disagreements(problem, design, grid, numeric)
    assert count == 3 and kinds.endswith("feasible, Pinocchio not converged: 3")


def test_list_modes_gives_each_shipped_mechanism_its_home_signature(tmp_path):
    import json

    run = run_main("list", "--modes", "--json", cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    docs = {d["name"]: d for d in json.loads(run.stdout)}
    assert set(docs) == set(pardesign.mechanisms.names())
    for name, d in docs.items():
        decl = pardesign.load(name)
        ref = modes.reference_mode(pardesign.Mechanism(decl, decl.resolve_design()))
        assert d["home_assembly_mode"]["signature"] == ref.text
        assert len(d["home_assembly_mode"]["signs"]) == ref.structure.size
    assert "home_assembly_mode" not in json.loads(run_main("list", "--json", cwd=tmp_path).stdout)[0]

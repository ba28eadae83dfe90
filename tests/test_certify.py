"""``certify`` (``pardesign.analysis.certify``) against what does not go through intervals:
sampled values of the same functions (the enclosure), exact rational arithmetic (outward
rounding), a type-II singularity placed between the grid points of a map, the Pinocchio
path at the poses of a fine grid inside the proved and violated boxes, and the
closed-form index over a grid (the proved bounds are lower bounds)."""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import sys
from fractions import Fraction

import casadi as ca
import numpy as np
import pytest

import pardesign
from pardesign.analysis.certify import PROVED, VIOLATED, BoxTest, certify
from pardesign.analysis.indices import IndexSettings, index_model
from pardesign.analysis.intervals import IntervalFunction
from pardesign.analysis.maps import workspace_map
from pardesign.errors import IndexSetupError
from pardesign.model.kernel import Reason
from pardesign.testing import reduced, run_main

try:  # through the project's import, which puts back the rounding mode codac's import changes
    from pardesign.analysis.intervals import require_codac

    codac = require_codac()
except IndexSetupError:
    pytest.skip("codac (the [certify] extra) is not installed", allow_module_level=True)
LIBM = ctypes.CDLL(ctypes.util.find_library("m") or "libm.so.6")


def ankle_crossing() -> float:
    """theta_y [rad] where the ankle's det(dqa/dx) changes sign at theta_x = 0, by
    bisection on the numeric closed form."""
    decl = pardesign.load("ankle_uprs")
    test = BoxTest(decl, decl.resolve_design(), 0.0, IndexSettings().with_length(decl))

    def det(ty: float) -> float:
        return float(test.numeric([0.0, ty], test.p)[2])

    lo, hi = -1.5, -1.0
    assert np.sign(det(lo)) != np.sign(det(hi))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.sign(det(mid)) == np.sign(det(lo)) else (lo, mid)
    return 0.5 * (lo + hi)


CELLS = 10


@pytest.fixture(scope="module")
def hidden_singularity():
    """An ankle box whose type-II curve crosses a quarter of its first cell: every cell
    centre of a 10 x 10 map lies on the home's side."""
    t = ankle_crossing()
    h = 0.05
    box = [(-0.2, 0.2), (t - h / 4, t - h / 4 + CELLS * h)]
    return pardesign.load("ankle_uprs"), box, t


@pytest.mark.parametrize("name", ["ankle_uprs", "agile_eye", "puu3", "ups3s"])
def test_interval_values_enclose_the_closed_forms_sampled_values(name, rng):
    decl = pardesign.load(name)
    design = decl.resolve_design()
    model = index_model(decl, design, path="closed-form")
    f = ca.Function("f", [model.x, model.p], [model.qa, ca.vertcat(*model.roots) if model.roots else ca.SX(0, 1),
                                              model.branch_determinant, model.local("inv_kappa")])
    F = IntervalFunction(f)
    p = np.asarray(model.parameter_vector(design)).ravel()
    for _ in range(3):
        centre = [rng.uniform(lo, hi) for lo, hi in decl.prescribed_workspace]
        half = [rng.uniform(0.001, 0.05) * (hi - lo) for lo, hi in decl.prescribed_workspace]
        box = [codac.Interval(c - r, c + r) for c, r in zip(centre, half)]  # exact: endpoints are doubles
        out = F(box, list(p))
        for _ in range(100):
            x = [rng.uniform(b.lb(), b.ub()) for b in box]
            for intervals, values in zip(out, f(x, p)):
                for iv, v in zip(intervals, np.asarray(values).ravel()):
                    assert iv.lb() <= float(v) <= iv.ub()


def test_bounds_are_outward_and_the_callers_rounding_is_put_back():
    x = ca.SX.sym("x")
    F = IntervalFunction(ca.Function("third", [x], [x / 3, x * 0.1]))
    before = LIBM.fegetround()
    third, tenth = F([1.0])
    assert LIBM.fegetround() == before and np.float64(1.0) / np.float64(3.0) == 0.3333333333333333
    assert Fraction(third[0].lb()) < Fraction(1, 3) < Fraction(third[0].ub())  # 1/3 is no double: a width of one ulp
    assert Fraction(tenth[0].lb()) <= Fraction(0.1) <= Fraction(tenth[0].ub())


def test_a_type2_singularity_between_grid_points_is_found(hidden_singularity):
    decl, box, t = hidden_singularity
    grid = workspace_map(decl, ["inv_kappa"], None, box, CELLS)
    assert (grid["reason"].values == Reason.FEASIBLE).all()  # the map sees nothing
    paving = certify(decl, None, box, precision=0.01)
    summary = paving.summary()
    assert summary["violated_by"].get("other assembly mode", 0) > 0
    assert 0 < summary["volume_shares"][VIOLATED] < 0.05
    for lo, hi, status in zip(paving.lows, paving.highs, paving.status):  # no proved box meets the curve
        if lo[0] <= 0.0 <= hi[0] and lo[1] <= t <= hi[1]:
            assert status != PROVED


def _inside(paving, points: np.ndarray, status: str) -> np.ndarray:
    keep = [k for k, s in enumerate(paving.status) if s == status]
    lows, highs = paving.lows[keep], paving.highs[keep]
    return np.array([bool(np.any(np.all((lows <= x) & (x <= highs), axis=1))) for x in points.T])


def _judges(decl):
    """What the soundness tests check a pose with: the Pinocchio mechanism, its home's mode,
    the actuated joints' names, and the generic path's kappa at a configuration with its
    parameter vector."""
    from pardesign.kinematics import modes

    mech = pardesign.Mechanism(decl)
    generic = index_model(decl, mech.design, path="generic")
    return (mech, modes.reference_mode(mech), {j.name for j in mech.model.record.joints if j.actuated},
            generic.local_function(["kappa"]), generic.parameter_vector(mech.design))


def test_the_certificate_is_sound_against_the_pinocchio_path(hidden_singularity, rng):
    """At random poses of the proved boxes, Pinocchio's closure (continued from home) is
    reached with every actuated coordinate inside its stroke, in the home's signature,
    with inv_kappa (the generic path at that configuration) at least the tolerance; at
    random poses of the violated boxes it is in another mode. (Passive joint limits are
    not certified: the closed form does not see them.)"""
    from pardesign.errors import ClosureError
    from pardesign.kinematics import closure, modes

    decl, box, _ = hidden_singularity
    paving = certify(decl, None, box, precision=0.01)
    mech, reference, actuated, kappa, p = _judges(decl)

    def sample(status: str, count: int) -> list[np.ndarray]:
        keep = [k for k, s in enumerate(paving.status) if s == status]
        volume = np.prod(paving.highs[keep] - paving.lows[keep], axis=1)
        picks = rng.choice(keep, size=count, p=volume / volume.sum())
        return [rng.uniform(paving.lows[k], paving.highs[k]) for k in picks]

    for x in sample(PROVED, 60 if reduced() else 400):
        q = closure.inverse_kinematics(mech, x, check_limits=False).q
        assert not [v for v in closure.limit_violations(mech, q) if v.split("=")[0] in actuated]
        assert modes.agrees(modes.signature(mech, reference.structure, q)[None, :], reference.signs)[0]
        values, _ = kappa(x, p, q)
        assert 1.0 / float(np.asarray(values).ravel()[0]) >= IndexSettings().singular_tolerance
    for x in sample(VIOLATED, 20 if reduced() else 100):  # beyond the type-II curve: another mode, or not reached from home
        try:
            q = closure.inverse_kinematics(mech, x, check_limits=False).q
        except ClosureError:
            continue
        assert not modes.agrees(modes.signature(mech, reference.structure, q)[None, :], reference.signs)[0]


def test_at_a_hundred_thousand_poses_of_the_proved_boxes_the_generic_closure_confirms_them(hidden_singularity, rng):
    """At the 317 x 317 poses of a grid of the box (100 x 100 in the reduced run) that lie
    in proved boxes, the generic path's compiled closure (continued from home, its own mode
    checks) reaches every one in the home's mode, non-singular, with inv_kappa at least the
    bound proved; the only other verdict is a joint limit, and those are passive joints,
    which the closed form does not certify (checked on Pinocchio at some of them)."""
    from pardesign.kinematics import closure

    decl, box, _ = hidden_singularity
    paving = certify(decl, None, box, precision=0.01)
    bound = paving.summary()["bounds_proved"]["min_inv_kappa"]
    cells = 100 if reduced() else 317
    ds = workspace_map(decl, ["inv_kappa"], None, box, cells, path="generic")
    X, Y = np.meshgrid(ds["theta_x"].values, ds["theta_y"].values, indexing="ij")
    points = np.vstack([X.ravel(), Y.ravel()])
    inside = _inside(paving, points, PROVED)
    assert inside.sum() > 0.9 * cells * cells
    reason = ds["reason"].values.ravel()[inside]
    assert set(np.unique(reason)) <= {int(Reason.FEASIBLE), int(Reason.JOINT_LIMIT)}
    assert float(np.nanmin(ds["inv_kappa"].values.ravel()[inside][reason == Reason.FEASIBLE])) >= bound
    mech = pardesign.Mechanism(decl)
    actuated = {j.name for j in mech.model.record.joints if j.actuated}
    limited = points[:, inside][:, reason == Reason.JOINT_LIMIT]
    for k in rng.choice(limited.shape[1], size=min(10, limited.shape[1]), replace=False):
        q = closure.inverse_kinematics(mech, limited[:, k], check_limits=False).q
        violations = closure.limit_violations(mech, q)
        assert violations and not [v for v in violations if v.split("=")[0] in actuated]


def test_the_agile_eyes_workspace_is_proved_and_its_bounds_hold_on_a_grid():
    decl = pardesign.load("agile_eye")
    # the reduced run certifies the central third of each side
    box = [((2 * lo + hi) / 3, (lo + 2 * hi) / 3) if reduced() else (lo, hi) for lo, hi in decl.prescribed_workspace]
    paving = certify(decl, None, box, precision=0.02)
    summary = paving.summary()
    assert summary["volume_shares"][PROVED] == pytest.approx(1.0, abs=1e-12)
    ds = workspace_map(decl, ["inv_kappa"], None, box, 6 if reduced() else 12)
    assert float(ds["inv_kappa"].min()) >= summary["bounds_proved"]["min_inv_kappa"]
    assert summary["bounds_proved"]["min_inv_kappa"] >= IndexSettings().singular_tolerance


def test_the_inv_kappa_bound_holds_where_the_task_metric_is_not_the_identity(rng):
    """Away from zero angles the Agile Eye's Euler-angle task has a metric M = E^T E far
    from the identity; the bound a proved box states is below inv_kappa (the closed form's
    numeric value) at random poses of it."""
    decl = pardesign.load("agile_eye")
    design = decl.resolve_design()
    test = BoxTest(decl, design, 0.0, IndexSettings().with_length(decl))
    model = index_model(decl, design, path="closed-form")
    f = ca.Function("f", [model.x, model.p], [model.local("inv_kappa"), ca.det(model.M)])
    p = np.asarray(model.parameter_vector(design)).ravel()
    checked, det_M = 0, []
    for _ in range(30):
        centre = np.array([rng.uniform(lo, hi) for lo, hi in decl.prescribed_workspace])
        lo, hi = centre - 0.01, centre + 0.01
        verdict = test(lo, hi)
        if verdict.status != PROVED:
            continue
        checked += 1
        for _ in range(30):
            ik, dM = f(rng.uniform(lo, hi), p)
            det_M.append(float(dM))
            assert float(ik) >= verdict.bounds["min_inv_kappa"]
    assert checked >= 10 and min(det_M) < 0.9  # and the metric is not the identity there


def test_certify_command_writes_its_certificate_and_refuses_what_it_cannot_do(tmp_path, monkeypatch):
    done = run_main("certify", "ankle_uprs", "--precision", "0.05", "--out", str(tmp_path / "c"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    doc = json.loads((tmp_path / "c" / "certificate.json").read_text())
    assert doc["volume_shares"]["proved"] == pytest.approx(1.0) and (tmp_path / "c" / "paving.png").stat().st_size > 1000
    assert "proved 100.00%" in done.stdout
    for args, message in [(["fivebar", "--path", "closed-form"], "'closed-form' is not available for fivebar"),
                          (["delta4"], "up to three coordinates"),
                          (["ankle_uprs", "--precision", "0"], "--precision 0.0 must be"),
                          (["ankle_uprs", "--margin", "-1"], "--margin -1.0 must be"),
                          (["ankle_uprs", "--max-boxes", "0"], "--max-boxes 0 must be")]:
        refused = run_main("certify", *args, "--out", str(tmp_path / "r"), cwd=tmp_path)
        assert refused.returncode == 2 and message in refused.stderr and "Traceback" not in refused.stderr, refused.stderr
    assert not (tmp_path / "r").exists()
    monkeypatch.setitem(sys.modules, "codac", None)  # as if the extra were not installed
    refused = run_main("certify", "ankle_uprs", "--out", str(tmp_path / "r"), cwd=tmp_path)
    assert refused.returncode == 2 and "pip install 'pardesign[certify]'" in refused.stderr
    with pytest.raises(IndexSetupError, match="certify"):
        from pardesign.analysis.intervals import require_codac

        require_codac()


def _det_sign_changes(decl, design, box, cells: int = 60) -> bool:
    """Whether det(dqa/dx) of the closed form takes both signs on a fine grid of ``box``
    (numeric values, no intervals)."""
    test = BoxTest(decl, decl.resolve_design(design), 0.0, IndexSettings().with_length(decl))
    values = [float(test.numeric([a, b], test.p)[2]) for a in np.linspace(*box[0], cells) for b in np.linspace(*box[1], cells)]
    return min(values) < 0 < max(values)


def test_optimize_certify_moves_to_the_nearest_certified_design_toward_the_base():
    """An ankle workspace that the type-II curve enters as r grows (near theta_y = -1.31 at
    r = 0.035, -1.05 at r = 0.1): the design r = 0.1 is not certified, the base design is,
    and the design found in between has no sign change of det(dqa/dx) on a fine grid of the
    box while the optimum has one."""
    import dataclasses
    import types

    from pardesign.synthesis.certified import BISECTIONS, certify_optimum
    from pardesign.synthesis.problem import Problem

    box = ((-0.2, 0.2), (-1.25, -0.9))
    decl = dataclasses.replace(pardesign.load("ankle_uprs"), prescribed_workspace=box)
    problem = Problem(decl, "inv_kappa", [("r", 0.035, 0.1)], counts=5)
    optimum = {**problem.base_design, "r": 0.1}
    assert _det_sign_changes(decl, optimum, box) and not _det_sign_changes(decl, problem.base_design, box)
    doc = certify_optimum(problem, types.SimpleNamespace(design=optimum), 0.02)
    assert not doc["optimum_certified"] and doc["optimum"]["violated_by"].get("other assembly mode", 0) > 0
    found = doc["design"]
    assert 0.035 < found["r"] < 0.1 and 0 < doc["fraction_of_segment"] < 1
    assert not _det_sign_changes(decl, found, box)
    # one bisection step nearer the optimum the design is not certified
    nearer = {**found, "r": found["r"] + (0.1 - 0.035) / 2 ** BISECTIONS}
    assert not certify(decl, nearer, None, precision=0.02).summary()["volume_shares"][PROVED] == pytest.approx(1.0)
    assert doc["meets_constraints"] and 0 < doc["objective"] < 1


def test_optimize_certify_command_and_its_refusals(tmp_path):
    args = ["optimize", "ankle_uprs", "--objective", "inv_kappa", "--vary", "r=0.04:0.08", "--counts", "4", "--starts", "1"]
    done = run_main(*args, "--certify", "--out", str(tmp_path / "o"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    doc = json.loads((tmp_path / "o" / "optimum.json").read_text())
    assert doc["certificate"]["optimum_certified"] and "certified: every box of the workspace proved" in done.stdout
    for extra, message in [(["--certify-precision", "0"], "--certify-precision 0.0 must be"),
                           (["--mode", "+/+"], "cannot be combined with --mode")]:
        refused = run_main(*args, "--certify", *extra, "--out", str(tmp_path / "r"), cwd=tmp_path)
        assert refused.returncode == 2 and message in refused.stderr and "Traceback" not in refused.stderr, refused.stderr
    refused = run_main("optimize", "delta4", "--objective", "inv_kappa", "--vary", "arm=0.15:0.25", "--certify",
                       "--out", str(tmp_path / "r"), cwd=tmp_path)
    assert refused.returncode == 2 and "up to three coordinates" in refused.stderr and "start 1" not in refused.stderr
    assert not (tmp_path / "r").exists()


def test_the_coaxial_spms_singular_horizontal_platform_lies_in_a_box_that_is_not_proved():
    """The source paper's case 1 (the platform horizontal, R = I: every w_i x v_i vertical,
    J1 of rank 1; results/VALIDATION.md) is type-II singular, which is why spm_coaxial's
    home is turned 45 deg about x. Over a box reaching from it towards the home, the boxes
    that contain it stay undecided (det(dqa/dx) may vanish there) while boxes away from it
    are proved."""
    decl = pardesign.load("spm_coaxial")
    design = decl.resolve_design()
    test = BoxTest(decl, design, 0.0, IndexSettings().with_length(decl))
    assert abs(float(test.numeric([0.0, 0.0, 0.0], test.p)[2])) < 1e-12  # singular at R = I
    assert abs(float(test.numeric(decl.home_pose(design), test.p)[2])) > 0.5  # not at the home
    box = [(0.0, 0.5), (-0.05, 0.05), (-0.05, 0.05)]
    paving = certify(decl, None, box, precision=0.2 if reduced() else 0.1)
    assert not paving.summary()["work_bound_reached"]
    holding = [k for k in range(len(paving.status)) if np.all(paving.lows[k] <= 0.0) and np.all(paving.highs[k] >= 0.0)]
    assert holding and all(paving.status[k] != PROVED and "det(dqa/dx) may vanish" in paving.reasons[k] for k in holding)
    proved = [k for k, s in enumerate(paving.status) if s == PROVED]
    assert proved and min(paving.lows[k][0] for k in proved) > 0.05


def test_a_six_coordinate_box_of_the_stewart_platform_is_proved_and_sound(rng):
    """Beyond three coordinates the determinants come from preconditioned interval matrices
    and inv_kappa from |K|_F |K^-1|_F: a box of 10 % of the Stewart platform's workspace
    sides about the home is proved whole, and at random poses of it Pinocchio's closure
    keeps every leg inside its stroke, in the home's signature, with inv_kappa (the generic
    path at that configuration) at least the bound stated. (Its U- and S-joint cones are
    passive limits, which the closed form does not see.)"""
    from pardesign.kinematics import closure, modes

    decl = pardesign.load("stewart")
    design = decl.resolve_design()
    home = np.asarray(decl.home_pose(design))
    box = [(h - 0.05 * (hi - lo), h + 0.05 * (hi - lo)) for h, (lo, hi) in zip(home, decl.prescribed_workspace)]
    paving = certify(decl, None, box, precision=0.5)
    summary = paving.summary()
    assert summary["volume_shares"][PROVED] == pytest.approx(1.0, abs=1e-12)
    bound = summary["bounds_proved"]["min_inv_kappa"]
    assert bound >= IndexSettings().singular_tolerance
    mech, reference, actuated, kappa, p = _judges(decl)
    for _ in range(20 if reduced() else 100):
        x = np.array([rng.uniform(lo, hi) for lo, hi in box])
        q = closure.inverse_kinematics(mech, x, check_limits=False).q
        assert not [v for v in closure.limit_violations(mech, q) if v.split("=")[0] in actuated]
        assert modes.agrees(modes.signature(mech, reference.structure, q)[None, :], reference.signs)[0]
        values, _ = kappa(x, p, q)
        assert 1.0 / float(np.asarray(values).ravel()[0]) >= bound

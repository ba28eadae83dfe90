"""Local performance indices: against Pinocchio, finite differences, closed forms and
invariances."""

from __future__ import annotations

import dataclasses

import math

import casadi as ca
import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.kinematics import velocity as kinematics
from pardesign.model import symbolic as sm
from pardesign.model.declaration import MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.errors import ClosureError, IndexSetupError
from pardesign.analysis.maps import workspace_map
from pardesign.analysis.indices import available_paths
from pardesign.analysis.indices import (
    LOCAL_INDICES,
    IndexModel,
    IndexSettings,
    index_model,
    resolve_index,
)
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.workspace import box_grid, numeric_feasibility
from pardesign.mechanisms.spm import AgileEye
from pardesign.testing import pose_scale, random_closed, random_mechanism


class SkewCartesian(MechanismDeclaration):
    """Two prismatic joints in series along non-orthogonal axes: J is constant."""

    name = "skew_cartesian"
    summary = "test: constant Jacobian"
    source = "test"
    parameters = (Parameter("skew", 0.6, 0.0, 1.2, "rad", "angle of the second axis from y"),)
    task = TaskSpace(("x", "y"), ("m", "m"), "translation", "tip position")
    expected_mobility = 2
    prescribed_workspace = ((-0.1, 0.1), (-0.1, 0.1))

    def build(self, b, p):
        b.joint("P1", "universe", "prismatic", placement(), [(1, 0, 0)], actuated=True, lower=-1, upper=1)
        b.body("P1", 1.0, sm.vec3(0, 0, 0), np.eye(3) * 1e-3)
        axis = sm.vec3(sm.sin(p["skew"]), sm.cos(p["skew"]), 0.0)
        b.joint("P2", "P1", "prismatic", placement(sm.frame_from_z(axis, sm.vec3(0.0, 0.0, 1.0))), [(0, 0, 1)], actuated=True, lower=-1, upper=1)
        b.body("P2", 1.0, sm.vec3(0, 0, 0), np.eye(3) * 1e-3)
        b.frame("tip", "P2", placement())
        b.platform("tip")

    def home_pose(self, p):
        return np.zeros(2)

    def explicit_actuated_ik(self, x, p):
        s, c = sm.sin(p["skew"]), sm.cos(p["skew"])
        q2 = x[1] / c
        return [x[0] - s * q2, q2]

    def task_position(self, x, p):
        return sm.vec3(x[0], x[1], 0.0)

    def task_from_position(self, t, p):
        return np.asarray(t[:2], dtype=float)


VELOCITY = ("inv_kappa", "kappa", "kappa_frobenius", "manipulability", "sigma_min")


def _pose_args(model: IndexModel, x, design) -> list:
    """The per-pose inputs of ``model`` at pose ``x``: ``(x, p)``, and on the generic path
    the closed configuration from the numeric (Pinocchio) closure."""
    args = [np.asarray(x, dtype=float), model.parameter_vector(design)]
    if model.path == "generic":
        args.append(closure.inverse_kinematics(Mechanism(model.declaration, design), x).q)
    return args


def _local(model: IndexModel, names, x, design):
    vals, reason = model.local_function(list(names))(*_pose_args(model, x, design))
    return np.asarray(vals).ravel(), int(reason)


def _numeric_singular_values(mech: Mechanism, x: np.ndarray) -> np.ndarray:
    """sigma of E J D^-1 from Pinocchio (split formula) and an SVD."""
    res = closure.inverse_kinematics(mech, x)
    va = kinematics.velocity_analysis(mech, res.q)
    Lc = mech.declaration.characteristic_length
    D_inv = np.diag([Lc if j.kind == "prismatic" else 1.0 for j in mech.model.record.joints if j.actuated])
    return np.linalg.svd(mech.task_rate_map(x, Lc) @ va.J @ D_inv, compute_uv=False)[: mech.task.dim]


def test_velocity_indices_equal_pinocchio_svd(name, rng):
    decl = mechanisms.get(name)
    for _ in range(2):
        mech = random_mechanism(decl, rng, 0.2)
        model = index_model(decl, mech.design)
        x = mech.home_pose() + rng.uniform(-1, 1, decl.task.dim) * pose_scale(mech, 0.2, 0.05)
        s = _numeric_singular_values(mech, x)
        vals, reason = _local(model, VELOCITY, x, mech.design)
        assert reason == 0
        n = s.size
        kf = math.sqrt(np.sum(s**2) * np.sum(1 / s**2)) / n
        expected = [s[-1] / s[0], s[0] / s[-1], kf, np.prod(s), s[-1]]
        np.testing.assert_allclose(vals, expected, rtol=1e-8)


def test_second_order_influence_coefficients_are_derivatives_of_pinocchio_J(name, rng):
    """H_k = dJ/d theta_k: central difference of Pinocchio's J along the motion that
    actuator k alone produces (x +- h J e_k)."""
    decl = mechanisms.get(name)
    mech = random_mechanism(decl, rng, 0.2)
    model = index_model(decl, mech.design)
    x0 = mech.home_pose() + rng.uniform(-1, 1, decl.task.dim) * pose_scale(mech, 0.15, 0.04)
    f = ca.Function("JH", model.pose_inputs, [model.J] + model.H)
    out = f(*_pose_args(model, x0, mech.design))
    J = np.asarray(out[0])
    Lc = decl.characteristic_length
    D_inv = np.diag([Lc if j.kind == "prismatic" else 1.0 for j in mech.model.record.joints if j.actuated])

    def J_pin(x):
        res = closure.inverse_kinematics(mech, x)
        return kinematics.velocity_analysis(mech, res.q).J @ D_inv

    np.testing.assert_allclose(J, J_pin(x0), rtol=1e-8, atol=1e-10 * np.abs(J).max())
    h = 1e-5
    for k in range(model.na):
        step = h * J[:, k]
        fd = (J_pin(x0 + step) - J_pin(x0 - step)) / (2 * h)
        Hk = np.asarray(out[1 + k])
        assert np.abs(Hk - fd).max() <= 1e-5 * max(np.abs(Hk).max(), np.abs(J).max()), (k, Hk, fd)


def test_constant_jacobian_reduces_H_indices_to_J_indices():
    decl = SkewCartesian()
    model = IndexModel(decl)
    names = ("kappa", "kappa_acceleration", "kappa_inertial")
    f = ca.Function("H", [model.x, model.p], model.H)
    for x in ([0.0, 0.0], [0.05, -0.07]):
        assert all(np.abs(np.asarray(Hk)).max() < 1e-14 for Hk in f(x, [0.6]))
        (k, ka, ki), _ = _local(model, names, x, decl.resolve_design())
        assert k > 1.5  # skewed axes: not isotropic
        assert ka == pytest.approx(k, rel=1e-12)
        assert ki == pytest.approx(k * k, rel=1e-12)
    # The closed form: J = [[1, sin s], [0, cos s]], singular values from its Gram.
    s = 0.6
    sv = np.linalg.svd(np.array([[1, math.sin(s)], [0, math.cos(s)]]), compute_uv=False)
    (k,), _ = _local(model, ["kappa"], [0.01, 0.02], decl.resolve_design())
    assert k == pytest.approx(sv[0] / sv[1], rel=1e-12)


class AgileEyeXYZ(AgileEye):
    """The Agile Eye with its orientation read as Rot(x) Rot(y) Rot(z) instead of
    Rot(z) Rot(y) Rot(x): the same mechanism, another task parameterisation."""

    name = "agile_eye_xyz"

    def task_rotation(self, x, p):
        return sm.matmul(sm.matmul(sm.rot_x(x[0]), sm.rot_y(x[1])), sm.rot_z(x[2]))

    def task_from_rotation(self, R, p):
        return np.array([math.atan2(-R[1, 2], R[2, 2]), math.asin(R[0, 2]), math.atan2(-R[0, 1], R[0, 0])])


@pytest.mark.parametrize("index", ["inv_kappa", "kappa_frobenius", "manipulability", "stiffness_isotropy", "stiffness_min"])
def test_indices_do_not_depend_on_the_task_parameterisation(index, rng):
    a, b = AgileEye(), AgileEyeXYZ()
    ma, mb = IndexModel(a), IndexModel(b)
    design = a.resolve_design()
    for _ in range(3):
        R = np.asarray(sm.rotvec_to_rot(rng.uniform(-0.4, 0.4, 3)))
        xa, xb = a.task_from_rotation(R, design), b.task_from_rotation(R, design)
        (va,), _ = _local(ma, [index], xa, design)
        (vb,), _ = _local(mb, [index], xb, design)
        assert va == pytest.approx(vb, rel=1e-9)


@pytest.mark.parametrize("name", ["ankle_uprs", "puu3", "ups3s"])
def test_dimensionless_indices_are_invariant_to_the_unit_of_length(name, rng):
    """Every length (design parameters in m, the task if it is a position, the
    characteristic length) times s: the condition numbers do not change."""
    decl = mechanisms.get(name)
    s = 3.7
    design = decl.resolve_design()
    scaled = {k: (v * s if decl.parameter(k).unit == "m" else v) for k, v in design.items()}
    names = ["kappa", "kappa_frobenius", "kappa_acceleration", "kappa_inertial"]
    m1 = IndexModel(decl, settings=IndexSettings(characteristic_length=0.02))
    m2 = IndexModel(decl, settings=IndexSettings(characteristic_length=0.02 * s))
    x = decl.home_pose(design) + (0.1 if decl.task.kind == "orientation" else 0.03)
    xs = x * (s if decl.task.kind == "translation" else 1.0)
    v1, r1 = m1.local_function(names)(x, m1.parameter_vector(design))
    p2 = np.array([scaled[prm.name] for prm in m2.parameters])
    v2, r2 = m2.local_function(names)(xs, p2)
    assert int(r1) == 0
    np.testing.assert_allclose(np.asarray(v2).ravel(), np.asarray(v1).ravel(), rtol=1e-9)


def test_puu3_stiffness_isotropy_is_the_condition_number_without_struts():
    """Cn of eq. (14) is kappa(J) for equal actuator springs; struts in series (EA/L)
    make the platform softer, never stiffer."""
    decl = mechanisms.get("puu3")
    design = decl.resolve_design()
    x = decl.home_pose(design) + np.array([0.05, -0.03, -0.05])
    model = index_model(decl, design)
    (cn, k, kmin), _ = _local(model, ["stiffness_isotropy", "kappa", "stiffness_min"], x, design)
    stiff = dataclasses.replace(decl, strut_modulus=1e30)
    (cn_rigid, kmin_rigid), _ = _local(IndexModel(stiff), ["stiffness_isotropy", "stiffness_min"], x, design)
    assert cn_rigid == pytest.approx(k, rel=1e-9)
    assert abs(cn - k) / k < 0.05 and kmin < kmin_rigid


def test_min_force_is_threshold_times_smallest_principal_stiffness():
    decl = mechanisms.get("puu3")
    design = decl.resolve_design()
    x = decl.home_pose(design)
    m = IndexModel(decl, settings=IndexSettings(threshold_deflection=2e-4))
    (f,), _ = _local(m, ["min_force"], x, design)
    # the paper's Lagrange problem: min |K dP| over |dP| = delta, by brute force on a sphere
    K = np.asarray(ca.Function("K", [m.x, m.p], [m.K_task])(x, m.parameter_vector(design)))
    u = np.random.default_rng(0).normal(size=(3, 20000))
    u /= np.linalg.norm(u, axis=0)
    brute = 2e-4 * np.linalg.norm(K @ u, axis=0).min()
    assert brute >= f * (1 - 1e-9) and brute <= f * 1.01


def test_fast_path_feasibility_matches_numeric_closure(name):
    """Reason codes and inv_kappa on a coarse grid of a box larger than the prescribed
    workspace: each index path (the closed form where there is one, and the generic
    closure) and Pinocchio with numeric closure agree."""
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    grow = 1.6
    lows = [(lo + hi) / 2 - grow * (hi - lo) / 2 for lo, hi in decl.prescribed_workspace]
    highs = [(lo + hi) / 2 + grow * (hi - lo) / 2 for lo, hi in decl.prescribed_workspace]
    bounds = list(zip(lows, highs))
    counts = 5 if decl.task.dim <= 3 else 3  # six coordinates: 3^6 poses
    grid = box_grid(decl, bounds, counts)
    mech = Mechanism(decl, design)
    numeric, ik = numeric_feasibility(mech, grid)

    def from_home(i: int) -> int:
        """The numeric reason of pose i by continuation from home (the numeric grid path
        warm-starts from a neighbour, which can switch an SPM leg's working mode)."""
        try:
            closure.inverse_kinematics(mech, grid.points[:, i])
        except ClosureError as exc:
            return {"unreachable": 1, "joint limit": 2}.get(exc.reason, 4)
        return int(numeric[i]) if numeric[i] == 3 else 0

    for path in available_paths(decl):
        ds = workspace_map(decl, ["inv_kappa"], design, bounds, counts, path=path)
        reason = ds["reason"].values.ravel().astype(int)
        vals = ds["inv_kappa"].values.ravel()
        # The closed form does not see passive joint limits: numeric may be stricter there.
        agree = (reason == numeric) | ((numeric == 2) & (reason == 0) & (path == "closed-form"))
        agree |= np.array([not a and reason[i] == from_home(i) for i, a in enumerate(agree)])
        assert agree.all(), (path, reason[~agree], numeric[~agree])
        both = (reason == 0) & (numeric == 0)
        assert both.sum() >= grid.size // 3
        np.testing.assert_allclose(vals[both], ik[both], rtol=1e-7)


def test_unknown_index_and_bad_settings_are_reported():
    with pytest.raises(IndexSetupError, match="unknown index 'speed'.*allowed: inv_kappa"):
        resolve_index("speed")
    with pytest.raises(IndexSetupError, match="characteristic length"):
        IndexModel(mechanisms.get("ankle_uprs"), settings=IndexSettings(characteristic_length=-1.0))
    assert resolve_index("gci") == "inv_kappa" and set(LOCAL_INDICES) >= {"kappa", "min_force"}


@pytest.mark.parametrize("name", ["ankle_upr", "rpr3", "stewart"])
def test_kinematic_sensitivities_are_the_largest_singular_values_of_the_physical_jacobian(name, rng):
    """``translation_sensitivity`` and ``rotation_sensitivity`` against numpy on the Pinocchio
    path's Jacobian: sigma_max of the linear or angular rows of ``E (J^-1)^+`` (the two-angle
    ankle: all three angular rows of E, the legs turn it about the third axis too)."""
    decl = mechanisms.get(name)
    mech = Mechanism(decl)
    model = index_model(decl, mech.design, path="generic")
    f = model.local_function(["translation_sensitivity", "rotation_sensitivity"] if name != "ankle_upr" else ["rotation_sensitivity"])
    for _ in range(2):
        res = random_closed(mech, rng)
        J = mech.task_rate_map(res.pose) @ np.linalg.pinv(np.asarray(kinematics.velocity_analysis(mech, res.q).Jinv))
        linear = decl.task.linear_rows()
        angular = [r for r in range(J.shape[0]) if r not in linear]
        ref = ([np.linalg.svd(J[linear], compute_uv=False)[0]] if linear else []) + [np.linalg.svd(J[angular], compute_uv=False)[0]]
        got = np.asarray(f(res.pose, model.parameter_vector(mech.design), res.q)[0]).ravel()
        np.testing.assert_allclose(got, ref, rtol=1e-9)

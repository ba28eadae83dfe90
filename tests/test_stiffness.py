"""Stiffness: VJM against MSA, against the actuator-spring indices, the papers' models,
redundancy, and the convex design problems."""

from __future__ import annotations

import dataclasses

import casadi as ca
import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.analysis import stiffness
from pardesign.errors import SingularPoseError
from pardesign.analysis.indices import index_model
from pardesign.model.mechanism import Mechanism
from pardesign.synthesis.stiffness_allocation import (
    ConvexProblemError,
    max_min_stiffness,
    min_condition,
    physical_rows,
    torque_distribution,
)
from pardesign.analysis.workspace import box_grid
from pardesign.testing import random_closed, random_mechanism, require_stiffness


@pytest.mark.parametrize("rigid", [True, False])
def test_vjm_and_msa_agree_on_the_same_model(name, rigid, rng):
    decl = mechanisms.get(name)
    require_stiffness(decl)
    for _ in range(2):
        mech = random_mechanism(decl, rng, 0.2)
        q = random_closed(mech, rng).q
        Cv = stiffness.vjm_compliance(mech, q, rigid)
        Cm = stiffness.msa_compliance(mech, q, rigid)
        assert np.abs(Cv - Cm).max() <= 1e-8 * np.abs(Cv).max()
        assert np.all(np.linalg.eigvalsh(Cv) >= -1e-12 * np.abs(Cv).max())


def test_rigid_link_vjm_is_the_actuator_spring_model_of_the_indices(name, rng):
    """With rigid links the free-motion block of the compliance is E (J^-T K_a J^-1)^-1 E^T
    (pardesign.analysis.indices), and the constrained block is zero."""
    decl = mechanisms.get(name)
    require_stiffness(decl)
    mech = random_mechanism(decl, rng, 0.2)
    res = random_closed(mech, rng)
    C = stiffness.vjm_compliance(mech, res.q, rigid_links=True)
    model = index_model(decl, mech.design)
    args = [res.pose, model.parameter_vector(mech.design)] + ([res.q] if model.path == "generic" else [])
    Jinv = np.asarray(ca.Function("J", model.pose_inputs, [model.Jinv])(*args))
    k = np.array(decl.actuator_stiffness * (Jinv.shape[0] if len(decl.actuator_stiffness) == 1 else 1))
    E = mech.task_rate_map(res.pose)
    ref = E @ np.linalg.inv(Jinv.T @ np.diag(k) @ Jinv) @ E.T
    mech.model.update(res.q)
    S = decl.task.motion_jacobian(np.eye(6), mech.model.data.oMf[mech.model.platform_frame_id].rotation)  # task rows
    assert np.abs(S @ C @ S.T - ref).max() <= 1e-8 * np.abs(ref).max()
    if decl.task.kind == "3T2R":  # the mechanism holds one couple: the compliance has rank 5
        s = np.linalg.svd(C, compute_uv=False)
        assert s[4] > 1e-6 * s[0] and s[5] <= 1e-12 * s[0]
        return
    free = decl.task.motion_rows()
    fixed = [i for i in range(6) if i not in free]
    if decl.task.kind == "point":  # the end frame turns freely: its rotations carry no load
        fixed = [i for i in fixed if i < 3]
    if fixed:  # a pose task describes all six rows: nothing is held by the legs
        assert np.abs(C[fixed, :]).max() <= 1e-12 * np.abs(ref).max()


def test_puu3_vjm_with_axial_struts_is_the_papers_series_model():
    decl = mechanisms.get("puu3")
    mech = Mechanism(decl)
    x = mech.home_pose() + np.array([0.05, -0.04, -0.08])
    q = closure.inverse_kinematics(mech, x).q
    axial = dataclasses.replace(decl, strut_bending=False)
    C = stiffness.vjm_compliance(Mechanism(axial, mech.design), q)[:3, :3]
    model = index_model(decl, mech.design)
    K = np.asarray(ca.Function("K", [model.x, model.p], [model.K_task])(x, model.parameter_vector(mech.design)))
    assert np.linalg.norm(np.linalg.inv(C) - K) <= 1e-6 * np.linalg.norm(K)
    # with bending-flexible struts the platform is softer in every direction
    C_beam = stiffness.vjm_compliance(mech, q)[:3, :3]
    assert np.all(np.linalg.eigvalsh(C_beam - C) > -1e-15)


def test_redundant_legs_reduce_the_spm_deflection_and_four_legs_have_no_equilibrium():
    decl = mechanisms.get("spm_coaxial")
    W = np.array([30.0, 30.0, 30.0, 0.0, 0.0, 0.0])
    grid = box_grid(decl, counts=2)
    worst = {}
    for legs in (3, 5):
        mech = Mechanism(decl, {"legs": legs})
        d = [stiffness.vjm_compliance(mech, closure.inverse_kinematics(mech, x).q) @ W for x in grid.points.T]
        worst[legs] = np.abs(d).max(axis=0)
    assert np.all(worst[5] < worst[3])
    four = Mechanism(decl, {"legs": 4})
    q = closure.inverse_kinematics(four, four.home_pose()).q
    with pytest.raises(SingularPoseError, match="zero-stiffness mode"):
        stiffness.vjm_compliance(four, q)
    with pytest.raises(SingularPoseError, match="zero-stiffness mode"):
        stiffness.msa_compliance(four, q)


def test_principal_stiffnesses_of_the_ankle():
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    q = closure.inverse_kinematics(mech, [0.26, 0.26]).q
    rep = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, q))
    rigid = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, q, rigid_links=True))
    assert np.all(np.isinf(rep.translational))  # the central spherical joint holds O
    assert np.isfinite(rep.rotational[:2]).all() and np.isinf(rep.rotational[2])  # 2 free rotations
    # flexible links add compliance in series (C_flex >= C_rigid), so by Weyl's inequality
    # every principal stiffness of the free rotations drops; strictly, as the links bend
    assert np.all(rep.rotational[:2] < rigid.rotational[:2] * (1 - 1e-6))


def test_convex_allocation_is_at_least_as_good_as_equal_shares():
    mech = Mechanism(mechanisms.get("ups3s"))
    poses = box_grid(mech.declaration, counts=2).points.T
    a = max_min_stiffness(mech, poses, 6e7)
    assert a.k.sum() <= 6e7 * (1 + 1e-6) and a.gain >= 1 - 1e-6
    b = min_condition(mech, poses, 6e7)
    assert b.objective <= b.equal_allocation_objective * (1 + 1e-6)
    with pytest.raises(ConvexProblemError, match="budget"):
        max_min_stiffness(mech, poses, -1.0)


def test_torque_distribution_of_the_five_leg_spm():
    mech = Mechanism(mechanisms.get("spm_coaxial"), {"legs": 5})
    rows = physical_rows(mech, [mech.home_pose()])[0]
    w = np.array([1.0, 2.0, 0.5])
    d = torque_distribution(rows, w, 10.0)
    assert np.abs(rows.T @ d.tau - w).max() < 1e-6 and np.abs(d.tau).max() <= 10 + 1e-6
    unbounded = np.linalg.pinv(rows.T) @ w
    assert d.norm == pytest.approx(np.linalg.norm(unbounded), rel=1e-5)  # bounds inactive: minimum norm
    tight = torque_distribution(rows, w, 0.95 * np.abs(unbounded).max())
    assert np.abs(tight.tau).max() <= 0.95 * np.abs(unbounded).max() + 1e-6 and tight.norm > d.norm
    with pytest.raises(ConvexProblemError, match="no actuator forces within"):
        torque_distribution(rows, 100 * w, 10.0)


def test_stiffness_command(tmp_path):
    import json

    from pardesign.testing import run_main as run

    res = run("stiffness", "spm_coaxial", "--wrench", "30,30,30,0,0,0", "--method", "msa", "--json")
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert len(doc["compliance"]) == 6 and doc["deflection"]["translation_norm_m"] > 0
    for args, message in ((["--wrench", "1,2"], "six finite numbers"), (["--set", "legs=4"], "zero-stiffness mode"),
                          (["--method", "fem"], "invalid choice")):
        res = run("stiffness", "spm_coaxial", *args)
        assert res.returncode == 2 and message in res.stderr and "Traceback" not in res.stderr

"""The CasADi twin equals Pinocchio, and the symbolic closure is right and differentiable."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pinocchio as pin

from pardesign import mechanisms
from pardesign.kinematics import symbolic_closure as cc
from pardesign.kinematics import closure
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_closed, random_mechanism, reduced


N_SAMPLES = 50


def _placements_pin(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    pm = mech.model
    pm.update(q)
    out = []
    for j in pm.record.joints:
        M = pm.data.oMi[pm.joints[j.name].pin_id]
        out += [M.rotation.flatten(order="F"), M.translation]
    for f in pm.record.frames:
        M = pm.data.oMf[pm.frame_ids[f.name]]
        out += [M.rotation.flatten(order="F"), M.translation]
    return np.concatenate(out)


def test_twin_equals_pinocchio_at_random_configurations_and_designs(name, rng):
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    for _ in range(N_SAMPLES):
        mech = random_mechanism(decl, rng)
        p = twin.parameter_vector(mech.design)
        q = mech.model.random_configuration(rng)
        assert np.abs(np.asarray(twin.placements(q, p)).ravel() - _placements_pin(mech, q)).max() < 1e-10
        pm = mech.model
        pm.update(q)
        assert np.abs(np.asarray(twin.residual(q, p)).ravel() - pm.closure_residual()).max() < 1e-10
        assert np.abs(np.asarray(twin.constraint_jacobian(q, p)) - pm.constraint_jacobian()).max() < 1e-10
        Jp = pm.platform_jacobian(pin.LOCAL_WORLD_ALIGNED)
        assert np.abs(np.asarray(twin.platform_jacobian(q, p)) - Jp).max() < 1e-10


def test_residual_derivative_is_the_constraint_jacobian_on_the_closed_set(name, rng):
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    mech = Mechanism(decl)
    p = twin.parameter_vector(mech.design)
    for _ in range(5):
        q = random_closed(mech, rng).q
        ad = np.asarray(twin.residual_jacobian(q, p))
        assert np.abs(ad - mech.model.constraint_jacobian(q)).max() < 1e-9
        # and the numeric residual has the same derivative (central differences on the group)
        eps = 1e-6
        fd = np.column_stack([
            (mech.model.closure_residual(mech.model.integrate(q, eps * e)) - mech.model.closure_residual(mech.model.integrate(q, -eps * e))) / (2 * eps)
            for e in np.eye(mech.model.nv)
        ])
        assert np.abs(fd - ad).max() < 1e-7


def test_task_jacobian_from_screws_is_the_task_residuals_derivative(name, rng):
    """The task rows of the closure-and-task Jacobian come from the platform's screw
    Jacobian and a closed-form rotation-error derivative; they equal central differences
    of the task residual on the configuration group at random (not closed)
    configurations, designs and task coordinates."""
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    x = ca.SX.sym("x", decl.task.dim)
    residual = ca.Function("task", [twin.q, x, twin.p], [cc.task_residual(twin, twin.q, x)])
    jacobian = ca.Function("task_jacobian", [twin.q, x, twin.p], [cc.task_jacobian(twin, x)])
    eps = 1e-6
    for _ in range(5):
        mech = random_mechanism(decl, rng)
        p = twin.parameter_vector(mech.design)
        q = mech.model.random_configuration(rng)
        xv = rng.uniform(-0.5, 0.5, decl.task.dim)
        fd = np.column_stack([
            (np.asarray(residual(mech.model.integrate(q, eps * e), xv, p)) - np.asarray(residual(mech.model.integrate(q, -eps * e), xv, p))).ravel() / (2 * eps)
            for e in np.eye(mech.model.nv)
        ])
        assert np.abs(np.asarray(jacobian(q, xv, p)) - fd).max() < 1e-7 * max(1.0, np.abs(fd).max())


def test_twin_retraction_matches_pinocchio_integrate_to_first_order(name, rng):
    decl = mechanisms.get(name)
    twin, mech = CasadiTwin(decl), Mechanism(decl)
    q = mech.model.random_configuration(rng)
    dv = rng.normal(size=mech.model.nv)
    for h in (1e-3, 1e-4):
        err = np.abs(np.asarray(twin.integrate(q, h * dv)).ravel() - mech.model.integrate(q, h * dv)).max()
        assert err < 10 * h * h * (1 + np.abs(dv).max() ** 2)


def test_rootfinder_inverse_kinematics_equals_the_numeric_one(name, rng):
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    ik = cc.inverse_kinematics_function(twin)
    mech = Mechanism(decl)
    p = twin.parameter_vector(mech.design)
    for _ in range(3 if reduced() else 10):
        ref = random_closed(mech, rng)
        # fast_newton is plain Newton: it is meant for warm starts along sweeps
        q_guess = mech.model.integrate(ref.q, 0.005 * rng.normal(size=mech.model.nv))
        q, res = ik(ref.pose, p, q_guess)
        assert float(res) < 1e-10
        assert np.abs(mech.model.difference(ref.q, cc.as_array(q))).max() < 1e-8


def test_rootfinder_forward_kinematics_equals_the_numeric_one(name, rng):
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    mech = Mechanism(decl)
    fk = cc.forward_kinematics_function(twin, mech.model)
    p = twin.parameter_vector(mech.design)
    ref = random_closed(mech, rng)
    q, res = fk(ref.q[mech.model.actuated_q], p, mech.model.integrate(ref.q, 0.01 * rng.normal(size=mech.model.nv)))
    assert float(res) < 1e-10
    assert np.abs(mech.model.difference(ref.q, cc.as_array(q))).max() < 1e-8


def test_design_gradient_of_the_closure_matches_central_differences(name, rng):
    """d(actuated coordinates at a fixed pose)/d(design) from the implicit function theorem
    against central differences of the numeric (Pinocchio) inverse kinematics."""
    decl = mechanisms.get(name)
    twin = CasadiTwin(decl)
    mech = Mechanism(decl)
    aik = cc.actuated_ik_function(twin, mech.model)
    x = random_closed(mech, rng).pose
    p0 = twin.parameter_vector(mech.design)
    psym = ca.MX.sym("p", p0.size)
    grad = ca.Function("g", [psym], [ca.jacobian(aik(ca.MX(x), psym, ca.MX(mech.model.q_home)), psym)])
    G = np.asarray(grad(p0))
    def qa_at(name: str, value: float) -> np.ndarray:
        d = dict(mech.design)
        d[name] = value
        m2 = Mechanism(decl, d)
        return closure.inverse_kinematics(m2, x, tol=1e-13).q[m2.model.actuated_q]

    for k, prm in enumerate(twin.parameters):
        h = 1e-6 * max(1.0, abs(p0[k]))
        if p0[k] - h < prm.lower:  # second-order one-sided difference at a bound
            fd = (-3 * qa_at(prm.name, p0[k]) + 4 * qa_at(prm.name, p0[k] + h) - qa_at(prm.name, p0[k] + 2 * h)) / (2 * h)
        elif p0[k] + h > prm.upper:
            fd = (3 * qa_at(prm.name, p0[k]) - 4 * qa_at(prm.name, p0[k] - h) + qa_at(prm.name, p0[k] - 2 * h)) / (2 * h)
        else:
            fd = (qa_at(prm.name, p0[k] + h) - qa_at(prm.name, p0[k] - h)) / (2 * h)
        scale = max(1.0, np.abs(G[:, k]).max())
        assert np.abs(fd - G[:, k]).max() < 1e-6 * scale, prm.name

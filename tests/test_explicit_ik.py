"""The declarations' closed-form actuated inverse kinematics (the fast path) against the
generic closure: values, inverse Jacobians and design gradients."""

from __future__ import annotations

import casadi as ca
import numpy as np

from pardesign import mechanisms
from pardesign.kinematics import symbolic_closure as cc
from pardesign.kinematics import velocity as kinematics
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.testing import random_closed, random_mechanism


def test_explicit_actuated_ik_equals_the_generic_closure(closed_form_name, rng):
    decl = mechanisms.get(closed_form_name)
    twin = CasadiTwin(decl)
    f = twin.explicit_actuated_ik
    for _ in range(10):
        mech = random_mechanism(decl, rng)
        res = random_closed(mech, rng)
        qa = cc.as_array(f(res.pose, twin.parameter_vector(mech.design)))
        assert np.abs(qa - res.q[mech.model.actuated_q]).max() < 1e-9


def test_explicit_inverse_jacobian_and_design_gradient(closed_form_name, rng):
    decl = mechanisms.get(closed_form_name)
    twin = CasadiTwin(decl)
    mech = random_mechanism(decl, rng)
    res = random_closed(mech, rng)
    p = twin.parameter_vector(mech.design)
    x, ps = ca.SX.sym("x", mech.task.dim), ca.SX.sym("p", p.size)
    qa = twin.explicit_actuated_ik(x, ps)
    jac = ca.Function("j", [x, ps], [ca.jacobian(qa, x), ca.jacobian(qa, ps)])
    Jx, Jp = (np.asarray(m) for m in jac(res.pose, p))
    va = kinematics.velocity_analysis(mech, res.q)
    assert np.abs(Jx - va.Jinv).max() < 1e-9 * max(1, np.abs(va.Jinv).max())
    # the design gradient equals the implicit-function-theorem gradient of the rootfinder
    aik = cc.actuated_ik_function(twin, mech.model)
    pm = ca.MX.sym("p", p.size)
    G = np.asarray(ca.Function("g", [pm], [ca.jacobian(aik(ca.MX(res.pose), pm, ca.MX(res.q)), pm)])(p))
    assert np.abs(G - Jp).max() < 1e-8 * max(1, np.abs(Jp).max())

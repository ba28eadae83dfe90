"""Task kinds as objects (``pardesign.model.tasks``): each kind's residuals, rows and units.

Every shipped mechanism together covers the kinds (orientation: the SPMs, the ankles and
the 3-UPS/S; translation: the 3-PUU and the Delta; planar: the 3-RPR; point: the five-bar;
pose: the Stewart platform and the 6-RUS; 3T2R: the 5-UPS/UPU; 3T1R: the four-axis Delta). The numeric (Pinocchio) closure writes the rotation error as ``log3`` and the
symbolic one as ``vee(Rs^T R)``: two formulations that must vanish together and have the
same derivative at a solution.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.analysis.indices import index_unit
from pardesign.errors import DeclarationError
from pardesign.kinematics import closure
from pardesign.kinematics import symbolic_closure as cc
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.declaration import Builder, TaskSpace, placement
from pardesign.model.tasks import KINDS
from pardesign.testing import random_closed

NAMES = mechanisms.names()


def test_the_shipped_mechanisms_cover_every_task_kind():
    assert {mechanisms.get(n).task.kind for n in NAMES} == set(KINDS)


@pytest.mark.parametrize("name", NAMES)
def test_the_numeric_task_residuals_jacobian_is_its_derivative(name, rng):
    """Central differences of the Pinocchio path's task residual on the configuration group,
    at random (not closed) configurations and targets near home."""
    mech = pardesign.Mechanism(mechanisms.get(name))
    pm = mech.model
    eps = 1e-6
    for _ in range(3):
        q = pm.random_configuration(rng)
        x = mech.home_pose() + rng.uniform(-0.1, 0.1, mech.task.dim)

        def residual(qq: np.ndarray) -> np.ndarray:
            pm.update(qq)
            return closure._task_residual(mech, x, jacobian=False)[0]

        fd = np.column_stack([(residual(pm.integrate(q, eps * e)) - residual(pm.integrate(q, -eps * e))) / (2 * eps)
                              for e in np.eye(pm.nv)])
        pm.update(q)
        _, J = closure._task_residual(mech, x)
        assert J is not None
        assert np.abs(J - fd).max() < 1e-6 * max(1.0, np.abs(fd).max())


@pytest.mark.parametrize("name", NAMES)
def test_numeric_and_symbolic_task_residuals_vanish_together_with_one_jacobian(name, rng):
    decl = mechanisms.get(name)
    mech = pardesign.Mechanism(decl)
    twin = CasadiTwin(decl)
    x = ca.SX.sym("x", decl.task.dim)
    residual = ca.Function("r", [twin.q, x, twin.p], [cc.task_residual(twin, twin.q, x)])
    jacobian = ca.Function("J", [twin.q, x, twin.p], [cc.task_jacobian(twin, x)])
    p = twin.parameter_vector(mech.design)
    closed = random_closed(mech, rng)
    mech.model.update(closed.q)
    r_numeric, J_numeric = closure._task_residual(mech, closed.pose)
    assert np.abs(r_numeric).max() < 1e-9
    assert np.abs(np.asarray(residual(closed.q, closed.pose, p))).max() < 1e-9
    assert np.abs(np.asarray(jacobian(closed.q, closed.pose, p)) - J_numeric).max() < 1e-9
    # away from the target both see the error
    off = closed.pose + 0.05
    mech.model.update(closed.q)
    assert np.abs(closure._task_residual(mech, off, jacobian=False)[0]).max() > 1e-3
    assert np.abs(np.asarray(residual(closed.q, off, p))).max() > 1e-3


@pytest.mark.parametrize("name, stiffness, force", [
    ("fivebar", "N/m", "N"),  # a point task: forces on the point (was reported in N m/rad)
    ("delta", "N/m", "N"),
    ("agile_eye", "N m/rad", "N m"),
    ("rpr3", "homogenised", "homogenised"),  # x, y and phi weighed by the characteristic length
])
def test_units_of_indices_given_per_translation_or_rotation_follow_the_task(name, stiffness, force):
    task = mechanisms.get(name).task
    assert index_unit("stiffness_min", task) == stiffness
    assert index_unit("min_force", task) == force
    assert index_unit("gci", task) == "-"


def test_an_unknown_task_kind_is_refused_where_it_is_declared():
    with pytest.raises(DeclarationError, match=r"task kind 'rotation' unknown; allowed: orientation, translation, point, planar"):
        TaskSpace(("a", "b", "c"), ("rad", "rad", "rad"), "rotation", "")
    with pytest.raises(DeclarationError, match="differ in number"):
        TaskSpace(("x", "y"), ("m",), "point", "")


def test_joints_know_their_limited_coordinates():
    b = Builder()
    b.joint("r_full", "universe", "revolute", placement())
    b.joint("r_half", "r_full", "revolute", placement(), lower=-1.0, upper=1.0)
    b.joint("u", "r_half", "universal", placement(), lower=-0.5, upper=0.5)
    b.joint("u_full", "u", "universal", placement())
    b.joint("s", "u_full", "spherical", placement(), lower=-0.5, upper=0.5)
    b.joint("p", "s", "prismatic", placement(), lower=0.0, upper=2 * np.pi + 1)  # a long slide is still limited
    assert {j.name: j.limited_coordinates for j in b.joints} == {"r_full": 0, "r_half": 1, "u": 2, "u_full": 0, "s": 0, "p": 1}

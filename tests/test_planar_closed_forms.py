"""The generic loop-closure solver on the planar 3-RPR (``rpr3``) and five-bar (``fivebar``)
against closed-form inverse kinematics and analytic inverse Jacobians derived here from the
stated geometry alone, apart from the declarations (which carry no closed form)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pardesign

RPR3_DESIGNS = [None, {"base_radius": 0.35, "platform_radius": 0.12},
                {"base_radius": 0.65, "platform_radius": 0.25}, {"base_radius": 0.8, "platform_radius": 0.3}]
FIVEBAR_DESIGNS = [None, {"d": 0.12, "l1": 0.22, "l2": 0.27},
                   {"d": 0.28, "l1": 0.28, "l2": 0.33}, {"d": 0.15, "l1": 0.3, "l2": 0.26}]
RPR3_DEFAULT = {"base_radius": 0.5, "platform_radius": 0.2}
FIVEBAR_DEFAULT = {"d": 0.2, "l1": 0.25, "l2": 0.3}
N_POSES = 10
PLATFORM_OFFSET = math.pi / 3  # platform joints turned by 60 deg from the base joints (no singular home)


def _mechanism(name: str, design: dict | None) -> pardesign.Mechanism:
    """The registered mechanism (an unregistered one fails the test: both are shipped)."""
    return pardesign.Mechanism(pardesign.load(name), design)


def _rot(phi: float) -> np.ndarray:
    return np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])


def _rpr3(p: dict, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths rho_i = |B_i - A_i| and their analytic derivative d rho / d(x, y, phi):
    with e_i = B_i - A_i and b'_i = Rot(phi) b_i, d rho_i = (e_i . dp + (b'_i x e_i)_z dphi) / rho_i."""
    rho, J = np.empty(3), np.empty((3, 3))
    for i in range(3):
        a = math.pi / 2 + 2 * math.pi * i / 3
        u = np.array([math.cos(a), math.sin(a)])
        up = np.array([math.cos(a + PLATFORM_OFFSET), math.sin(a + PLATFORM_OFFSET)])
        bw = _rot(X[2]) @ (p["platform_radius"] * up)
        e = X[:2] + bw - p["base_radius"] * u
        rho[i] = math.hypot(*e)
        J[i] = [e[0] / rho[i], e[1] / rho[i], (bw[0] * e[1] - bw[1] * e[0]) / rho[i]]
    return rho, J


def _fivebar(p: dict, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Elbows-out angles theta_i = beta_i +/- gamma_i and their analytic derivative d theta / dP:
    with u = P - A_i, s = |u|, c = cos(gamma_i) = (l1^2 + s^2 - l2^2) / (2 l1 s),
    d beta = (-u_y, u_x) / s^2 and d gamma = -(s^2 - l1^2 + l2^2) / (2 l1 s^2 sin(gamma)) * u / s."""
    l1, l2 = p["l1"], p["l2"]
    th, J = np.empty(2), np.empty((2, 2))
    for i, (ax, sign) in enumerate(((-p["d"] / 2, 1.0), (p["d"] / 2, -1.0))):
        u = P - np.array([ax, 0.0])
        s = math.hypot(*u)
        gamma = math.acos((l1 * l1 + s * s - l2 * l2) / (2 * l1 * s))
        th[i] = math.atan2(u[1], u[0]) + sign * gamma
        dbeta = np.array([-u[1], u[0]]) / s**2
        dgamma = -(s * s - l1 * l1 + l2 * l2) / (2 * l1 * s * s * math.sin(gamma)) * u / s
        J[i] = dbeta + sign * dgamma
    return th, J


def _rpr3_poses(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform([-0.1, -0.1, -0.3], [0.1, 0.1, 0.3], (N_POSES, 3))


def _fivebar_poses(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform([-0.08, 0.3], [0.08, 0.4], (N_POSES, 2))


def _wrapped(a: np.ndarray) -> np.ndarray:
    """Angles reduced to (-pi, pi], so a solver's 2 pi offset does not count."""
    return (a + math.pi) % (2 * math.pi) - math.pi


def _compare(name, design, poses, closed_form, is_angle):
    mech = _mechanism(name, design)
    p = mech.design
    for X in poses:
        res = pardesign.close(mech, X)
        assert res.residual < 1e-10
        qa = np.asarray(res.q)[mech.model.actuated_q]
        ref, Jref = closed_form(p, X)
        err = _wrapped(qa - ref) if is_angle else qa - ref
        assert np.abs(err).max() < 1e-9, (X, qa, ref)
        Jinv = np.asarray(pardesign.velocity_analysis(mech, res.q).Jinv)
        assert Jinv.shape == Jref.shape
        assert np.abs(Jinv - Jref).max() <= 1e-8 * np.abs(Jref).max(), (X, Jinv, Jref)


@pytest.mark.parametrize("design", RPR3_DESIGNS)
def test_rpr3_leg_lengths_and_inverse_jacobian(design, rng):
    """Leg lengths and d rho / d(x, y, phi) of the solver match the closed form."""
    _compare("rpr3", design, _rpr3_poses(rng), _rpr3, is_angle=False)


@pytest.mark.parametrize("design", FIVEBAR_DESIGNS)
def test_fivebar_elbows_out_angles_and_inverse_jacobian(design, rng):
    """Actuated angles (elbows out) and d theta / d(x, y) of the solver match the closed form."""
    _compare("fivebar", design, _fivebar_poses(rng), _fivebar, is_angle=True)


def _central_differences(f, p, X, h=1e-6):
    cols = []
    for k in range(len(X)):
        dX = np.zeros(len(X))
        dX[k] = h
        cols.append((f(p, X + dX)[0] - f(p, X - dX)[0]) / (2 * h))
    return np.column_stack(cols)


@pytest.mark.parametrize(
    "closed_form, designs, default, poses",
    [(_rpr3, RPR3_DESIGNS, RPR3_DEFAULT, _rpr3_poses), (_fivebar, FIVEBAR_DESIGNS, FIVEBAR_DEFAULT, _fivebar_poses)],
    ids=["rpr3", "fivebar"],
)
def test_analytic_derivatives_match_central_differences(closed_form, designs, default, poses, rng):
    """The reference's own derivative formulas agree with central differences of its closed form."""
    for design in designs:
        p = design or default
        for X in poses(rng):
            J = closed_form(p, X)[1]
            fd = _central_differences(closed_form, p, X)
            assert np.abs(J - fd).max() <= 1e-6 * np.abs(J).max(), (p, X, J, fd)


@pytest.mark.parametrize("name, closed_form, poses", [("rpr3", _rpr3, _rpr3_poses), ("fivebar", _fivebar, _fivebar_poses)])
def test_task_stiffness_with_rigid_links_is_the_actuator_springs_through_the_closed_form(name, closed_form, poses, rng):
    """The VJM's principal stiffnesses of a planar and a point task (rigid links: the
    actuator springs only) against ``J^T k J`` from the closed-form inverse Jacobian; only
    the task's directions are reported (in-plane x, y and the rotation about z for the
    3-RPR; the point's x, y for the five-bar)."""
    from pardesign.analysis import stiffness

    mech = _mechanism(name, None)
    k = float(mech.declaration.actuator_stiffness[0])
    for X in poses(rng)[:4]:
        q = pardesign.close(mech, X).q
        rep = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, q, rigid_links=True), mech.task)
        J = closed_form(mech.design, X)[1]
        C = np.linalg.inv(k * J.T @ J)  # task compliance: (x, y[, phi]) under (f_x, f_y[, m_z])
        expected_translational = np.sort(1 / np.linalg.eigvalsh(C[:2, :2]))
        np.testing.assert_allclose(rep.translational, expected_translational, rtol=1e-8)
        assert np.all(rep.translational_directions[2] == 0)  # in the plane
        if name == "rpr3":
            np.testing.assert_allclose(rep.rotational, [1 / C[2, 2]], rtol=1e-8)
            assert np.allclose(np.abs(rep.rotational_directions[:, 0]), [0, 0, 1])
        else:
            assert rep.rotational.size == 0  # a point task has no rotation to be stiff in

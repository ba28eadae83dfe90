"""The generic loop-closure solver on Clavel's Delta robot (``delta``) against a closed-form
inverse kinematics and an analytic inverse Jacobian derived here from the stated geometry
alone, apart from the declaration (which carries no closed form)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pardesign

DEFAULT = {"base_radius": 0.2, "platform_radius": 0.05, "arm": 0.2, "forearm": 0.45}
DESIGNS = [None, {"base_radius": 0.15, "platform_radius": 0.03, "arm": 0.17, "forearm": 0.42},
           {"base_radius": 0.25, "platform_radius": 0.06, "arm": 0.22, "forearm": 0.5},
           {"base_radius": 0.3, "platform_radius": 0.08, "arm": 0.25, "forearm": 0.55}]
N_POSES = 8
Z = np.array([0.0, 0.0, 1.0])


def _mechanism(design: dict | None) -> pardesign.Mechanism:
    """The registered ``delta`` (an unregistered one fails the test: it is shipped)."""
    return pardesign.Mechanism(pardesign.load("delta"), design)


def _e(i: int) -> np.ndarray:
    eta = 2 * math.pi * i / 3
    return np.array([math.cos(eta), math.sin(eta), 0.0])


def _home_height(p: dict) -> float:
    """h = a sin(30 deg) + sqrt(b^2 - (R + a cos(30 deg) - r)^2): all arms at 30 deg."""
    a, b = p["arm"], p["forearm"]
    return a * 0.5 + math.sqrt(b * b - (p["base_radius"] + a * math.cos(math.pi / 6) - p["platform_radius"]) ** 2)


def _delta(p: dict, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Arm angles and d theta / dP. With d = P + (r - R) e_i, u = d . e_i, w = d_z, the leg
    equation |d - a (cos t e_i - sin t z)|^2 = b^2 reads 2a u cos t - 2a w sin t = |d|^2 + a^2 - b^2,
    i.e. rho cos(t + phi) = k with rho = 2a sqrt(u^2 + w^2), phi = atan2(w, u), so
    t = atan2(-w, u) -/+ arccos(k / rho); the minus root is the home mode. Implicit differentiation of
    F = |v|^2 - b^2, v = C_i - B_i: dt/dP = -v / (a v . (sin t e_i + cos t z))."""
    a, b = p["arm"], p["forearm"]
    th, J = np.empty(3), np.empty((3, 3))
    for i in range(3):
        e = _e(i)
        d = P + (p["platform_radius"] - p["base_radius"]) * e
        u, w = d @ e, d[2]
        k = d @ d + a * a - b * b
        th[i] = math.atan2(-w, u) - math.acos(k / (2 * a * math.hypot(u, w)))
        v = d - a * (math.cos(th[i]) * e - math.sin(th[i]) * Z)
        J[i] = -v / (a * (v @ (math.sin(th[i]) * e + math.cos(th[i]) * Z)))
    return th, J


def _poses(p: dict, rng: np.random.Generator) -> np.ndarray:
    h = _home_height(p)
    return rng.uniform([-0.06, -0.06, -h - 0.05], [0.06, 0.06, -h + 0.05], (N_POSES, 3))


def _wrapped(x: np.ndarray) -> np.ndarray:
    """Angles reduced to (-pi, pi], so a solver's 2 pi offset does not count."""
    return (x + math.pi) % (2 * math.pi) - math.pi


def test_closed_form_home_mode_has_every_arm_at_30_degrees():
    """At the default home pose the chosen branch gives theta_i = pi/6 for all legs."""
    th, _ = _delta(DEFAULT, np.array([0.0, 0.0, -_home_height(DEFAULT)]))
    assert np.abs(th - math.pi / 6).max() < 1e-12


@pytest.mark.parametrize("design", DESIGNS)
def test_closed_form_satisfies_the_leg_equations_and_its_derivative(design, rng):
    """Self-check: the angles close every leg, and the analytic d theta / dP matches
    central finite differences of the closed form."""
    p = {**DEFAULT, **(design or {})}
    for P in _poses(p, rng):
        th, J = _delta(p, P)
        for i in range(3):
            e = _e(i)
            B = p["base_radius"] * e + p["arm"] * (math.cos(th[i]) * e - math.sin(th[i]) * Z)
            assert abs(np.linalg.norm(P + p["platform_radius"] * e - B) - p["forearm"]) < 1e-12
        step = 1e-6
        fd = np.column_stack([(_delta(p, P + step * c)[0] - _delta(p, P - step * c)[0]) / (2 * step)
                              for c in np.eye(3)])
        assert np.abs(fd - J).max() <= 1e-6 * np.abs(J).max(), (P, fd, J)


@pytest.mark.parametrize("design", DESIGNS)
def test_delta_arm_angles_inverse_jacobian_and_pure_translation(design, rng):
    """Actuated angles and d theta / d(x, y, z) of the solver match the closed form, and
    the platform keeps the identity orientation at the solver's configuration."""
    mech = _mechanism(design)
    p = mech.design
    for P in _poses(p, rng):
        res = pardesign.close(mech, P)
        assert res.residual < 1e-10
        qa = np.asarray(res.q)[mech.model.actuated_q]
        ref, Jref = _delta(p, P)
        assert np.abs(_wrapped(qa - ref)).max() < 1e-9, (P, qa, ref)
        Jinv = np.asarray(pardesign.velocity_analysis(mech, res.q).Jinv)
        assert Jinv.shape == (3, 3)
        assert np.abs(Jinv - Jref).max() <= 1e-8 * np.abs(Jref).max(), (P, Jinv, Jref)
        R = np.asarray(mech.model.platform_placement(res.q).rotation)
        assert np.abs(R - np.eye(3)).max() < 1e-9

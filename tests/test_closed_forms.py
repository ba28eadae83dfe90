"""The generic engine's inverse kinematics against closed forms written here, apart from
the declarations (derived from the papers' geometry; see results/VALIDATION.md)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.kinematics import velocity as kinematics
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_mechanism


def _c(a):
    return math.cos(a)


def _s(a):
    return math.sin(a)


def test_ankle_motor_angle_slider_height_and_rod_angles(rng):
    decl = mechanisms.get("ankle_uprs")
    for _ in range(10):
        mech = random_mechanism(decl, rng)
        p = mech.design
        r, L, r2 = p["r"], p["L"], p["r"] + p["guide_offset"]
        tx, ty = rng.uniform(-math.pi / 4, math.pi / 4, 2)
        q = closure.inverse_kinematics(mech, [tx, ty]).q
        pm = mech.model
        # alpha = theta_x (paper eq. of section 1.2)
        assert abs(q[pm.joints["R_motor"].idx_q] - tx) < 1e-9
        # slider height: the rod of length L joins (r2, 0, l_s) to C = R (r, 0, 0)
        C = np.array([r * _c(ty), r * _s(tx) * _s(ty), -r * _c(tx) * _s(ty)])
        ls = C[2] + math.sqrt(L * L - (C[0] - r2) ** 2 - C[1] ** 2)
        assert abs(q[pm.joints["P_slider"].idx_q] - ls) < 1e-9
    # with the guide straight above C (r2 = r), the paper's rod angles of section 1.3:
    # u2 = asin((r - r cos(theta_y)) / L), u1 = atan(r sx sy / (r cx sy + l_s))
    mech = Mechanism(decl)
    r, L = mech.design["r"], mech.design["L"]
    pm = mech.model
    for tx, ty in rng.uniform(-math.pi / 4, math.pi / 4, (10, 2)):
        q = closure.inverse_kinematics(mech, [tx, ty]).q
        ls = q[pm.joints["P_slider"].idx_q]
        u1, u2 = q[pm.joints["U_top"].idx_q : pm.joints["U_top"].idx_q + 2]
        assert abs(u2 - math.asin((r - r * _c(ty)) / L)) < 1e-9
        assert abs(u1 - math.atan(r * _s(tx) * _s(ty) / (r * _c(tx) * _s(ty) + ls))) < 1e-9


def test_ankle_small_angle_slider_law_is_close_to_the_exact_one():
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    r, L = mech.design["r"], mech.design["L"]
    worst = 0.0
    for tx in np.linspace(-math.pi / 4, math.pi / 4, 5):
        for ty in np.linspace(-math.pi / 4, math.pi / 4, 5):
            q = closure.inverse_kinematics(mech, [tx, ty]).q
            exact = q[mech.model.joints["P_slider"].idx_q]
            worst = max(worst, abs(exact - (L - r * _c(tx) * _s(ty))) / L)
    # l_s ~ L - r cos(tx) sin(ty) neglects the rod tilt: a few per cent of L at 45 deg
    assert 1e-4 < worst < 0.05


def _puu3_q(p, P):
    """Slider travels from A1 along the guides: |P + r e - A1 - q d| = L, smaller root."""
    out = []
    for eta in (0.0, 2 * math.pi / 3, 4 * math.pi / 3):
        e = np.array([_c(eta), _s(eta), 0.0])
        d = -_c(p["phi"]) * e - _s(p["phi"]) * np.array([0.0, 0.0, 1.0])
        w = P + p["r"] * e - p["R"] * e
        b = w @ d
        out.append(b - math.sqrt(b * b - w @ w + p["L"] ** 2))
    return np.array(out)


@pytest.mark.parametrize("phi", [0.0, math.pi / 6, math.pi / 3, 72 * math.pi / 180, math.pi / 2])
def test_puu3_inverse_position_including_vertical_and_horizontal_guides(phi, rng):
    mech = Mechanism(mechanisms.get("puu3"), {"phi": phi, "q_home": 0.1})
    x0 = mech.home_pose()
    for _ in range(5):
        P = x0 + rng.uniform(-1, 1, 3) * [0.05, 0.05, 0.02]
        q = closure.inverse_kinematics(mech, P).q
        assert np.abs(q[mech.model.actuated_q] - _puu3_q(mech.design, P)).max() < 1e-9


def test_puu3_quasi_vertical_guides_converge_to_the_vertical_case():
    P = np.array([0.02, -0.03, -0.95])
    vertical = closure.inverse_kinematics(Mechanism(mechanisms.get("puu3"), {"phi": math.pi / 2, "q_home": 0.3}), P)
    near = closure.inverse_kinematics(Mechanism(mechanisms.get("puu3"), {"phi": math.pi / 2 - 1e-7, "q_home": 0.3}), P)
    assert np.abs(vertical.q[:1] - near.q[:1]).max() < 1e-6


def test_ups3s_leg_lengths_are_the_distances_between_the_joints(rng):
    decl = mechanisms.get("ups3s")
    for _ in range(10):
        mech = random_mechanism(decl, rng)
        p = mech.design
        l0 = p["l"] / math.sqrt(3)
        h = (p["l1"] + p["l3"]) * math.sin(math.acos(l0 / (p["l1"] + p["l3"])))
        a = rng.uniform(-0.25, 0.25, 3)
        R = _rx(a[0]) @ _ry(a[1]) @ _rz(a[2])
        q = closure.inverse_kinematics(mech, a).q
        for leg, eta in zip("ABC", (0.0, 2 * math.pi / 3, -2 * math.pi / 3)):
            A1 = l0 * np.array([_c(eta), _s(eta), 0.0])
            A4 = np.array([0, 0, h / 2]) + R @ np.array([l0 * _c(eta + math.pi / 3), l0 * _s(eta + math.pi / 3), h / 2])
            lam = np.linalg.norm(A4 - A1) - (p["l1"] + p["l3"])
            assert abs(q[mech.model.joints[f"P_{leg}"].idx_q] - lam) < 1e-9


def test_staicu_rotation_is_rx_ry_rz(rng):
    decl = mechanisms.get("ups3s")
    for a in rng.uniform(-1, 1, (5, 3)):
        R = np.asarray(decl.task_rotation(list(a), decl.defaults()))
        assert np.abs(R - _rx(a[0]) @ _ry(a[1]) @ _rz(a[2])).max() < 1e-14


def _rx(a):
    return np.array([[1, 0, 0], [0, _c(a), -_s(a)], [0, _s(a), _c(a)]])


def _ry(a):
    return np.array([[_c(a), 0, _s(a)], [0, 1, 0], [-_s(a), 0, _c(a)]])


def _rz(a):
    return np.array([[_c(a), -_s(a), 0], [_s(a), _c(a), 0], [0, 0, 1]])


def _rot(axis, angle):
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + _s(angle) * k + (1 - _c(angle)) * k @ k


@pytest.mark.parametrize("name, overrides", [("spm_coaxial", {}), ("spm_coaxial", {"legs": 5}), ("spm_coaxial", {"gamma": 0.3, "beta": 1.3}), ("agile_eye", {})])
def test_spm_actuated_angles_solve_the_tan_half_angle_quadratic(name, overrides, rng):
    """Each proximal angle solves A t^2 + 2 B t + C = 0, t = tan(theta/2), from
    w_i(theta) . v_i = cos(alpha2) with w_i(theta) the home w_i turned about u_i."""
    mech = Mechanism(mechanisms.get(name), overrides)
    pm = mech.model
    q_home = pm.q_home
    pm.update(q_home)
    for _ in range(5):
        x = mech.home_pose() + rng.uniform(-0.3, 0.3, 3)
        q = closure.inverse_kinematics(mech, x).q
        R = mech.target_rotation(x)
        Rh = mech.target_rotation(mech.home_pose())
        for i in range(1, pm.record.joints.__len__() // 3 + 1):
            pm.update(q_home)
            u = pm.data.oMi[pm.joints[f"R{i}_base"].pin_id].rotation[:, 2]
            w0 = pm.data.oMi[pm.joints[f"R{i}_mid"].pin_id].rotation[:, 2]
            v0 = pm.data.oMi[pm.joints[f"R{i}_top"].pin_id].rotation[:, 2]
            v = R @ Rh.T @ v0
            ca2 = math.cos(mech.design["alpha2"])
            Ac = w0 @ v - (u @ w0) * (u @ v)
            Bc = np.cross(u, w0) @ v
            Cc = (u @ w0) * (u @ v) - ca2
            # A cos + B sin + C = 0  ->  (C - A) t^2 + 2 B t + (A + C) = 0
            roots = np.roots([Cc - Ac, 2 * Bc, Ac + Cc])
            thetas = 2 * np.arctan(roots[np.abs(roots.imag) < 1e-9].real)
            theta = q[pm.joints[f"R{i}_base"].idx_q]
            assert np.min(np.abs(np.angle(np.exp(1j * (thetas - theta))))) < 1e-8


def test_agile_eye_is_isotropic_at_home():
    mech = Mechanism(mechanisms.get("agile_eye"))
    va = kinematics.velocity_analysis(mech, mech.model.q_home)
    assert abs(va.condition_number - 1.0) < 1e-12
    assert np.abs(np.abs(va.J) @ np.ones(3) - 1).max() < 1e-12  # a signed permutation


def test_coaxial_case1_is_type2_singular_with_a_horizontal_platform():
    """u_i = -z, alpha1 = alpha2 = 90 deg, beta = 90 deg: at R = I all w_i and v_i are
    horizontal, every w_i x v_i is vertical, so J1 has rank 1 (why home is tilted)."""
    mech = Mechanism(mechanisms.get("spm_coaxial"))
    res = closure.inverse_kinematics(mech, [0.0, 0.0, 0.0])
    va = kinematics.velocity_analysis(mech, res.q)
    assert va.type2.singular and va.J is None and not va.type1.singular


def test_coaxial_four_equal_legs_move_with_the_actuators_locked(rng):
    """With 4 legs 90 deg apart, opposite legs have coplanar (w_i, v_i): a platform
    rotation in the intersection of the planes needs no actuator motion."""
    mech = Mechanism(mechanisms.get("spm_coaxial"), {"legs": 4})
    q = closure.inverse_kinematics(mech, mech.home_pose() + rng.uniform(-0.2, 0.2, 3)).q
    va = kinematics.velocity_analysis(mech, q)
    assert va.type2.singular and va.J is None
    Jc = mech.model.constraint_jacobian(q)
    u = mech.model.passive_v
    _, s, vt = np.linalg.svd(Jc[:, u])
    null = vt[-1]
    v = np.zeros(mech.model.nv)
    v[u] = null
    omega = kinematics.task_jacobian(mech, q) @ v
    assert np.abs(Jc @ v).max() < 1e-10 and np.linalg.norm(omega) > 0.1


def test_ups3s_symmetries_of_the_paper_hold_for_the_leg_displacements():
    """Staicu's observations, at the level of kinematics: a rotation about the vertical
    axis moves the three pistons equally, one about x moves pistons A and B equally."""
    mech = Mechanism(mechanisms.get("ups3s"))
    for a in (0.05, 0.15, 0.25):
        lz = closure.inverse_kinematics(mech, [0.0, 0.0, a]).q[mech.model.actuated_q]
        assert np.ptp(lz) < 1e-10 and abs(lz[0]) > 1e-4
        lx = closure.inverse_kinematics(mech, [a, 0.0, 0.0]).q[mech.model.actuated_q]
        assert abs(lx[0] - lx[1]) < 1e-10 and abs(lx[0] - lx[2]) > 1e-3

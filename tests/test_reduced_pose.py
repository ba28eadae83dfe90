"""Reduced pose tasks: 3T2R on the 5-UPS/UPU platform (``pentapod_upu``) and 3T1R on a
Schoenflies platform declared here, against models written here from the stated geometry
alone (not from the declarations or their twins): the spine's joint angles from the
direction of the platform centre and of the tool axis, the legs' screw rows
``rho_k_dot = u_k . v + ((R p_k) x u_k) . omega``, the spine's joint screws, and
Archimedes' hat-box theorem for the area of a region of tool directions."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import pardesign
from pardesign.analysis.indices import index_model
from pardesign.analysis.stiffness import msa_compliance, vjm_compliance
from pardesign.model import symbolic as sm
from pardesign.model.declaration import MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.model import inertia
from pardesign.testing import random_design, run_main

EZ = np.array([0.0, 0.0, 1.0])


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _tool_axis(phi: float, theta: float) -> np.ndarray:
    """a = Rot(y, theta) Rot(x, phi) e_z, written out."""
    return np.array([math.cos(phi) * math.sin(theta), -math.sin(phi), math.cos(phi) * math.cos(theta)])


def _hexapod_joints(p: dict) -> list[tuple[np.ndarray, np.ndarray]]:
    """The Stewart arrangement's legs (pairs at 0/120/240 deg on the base, 60/180/300 deg on
    the platform), of which the pentapod has the first five."""
    out = []
    for k in range(3):
        c = 2 * math.pi * k / 3
        for a, b in ((c - p["alpha_b"], c - math.pi / 3 + p["alpha_p"]), (c + p["alpha_b"], c + math.pi / 3 - p["alpha_p"])):
            out.append((p["rb"] * np.array([math.cos(a), math.sin(a), 0.0]), p["rp"] * np.array([math.cos(b), math.sin(b), 0.0])))
    return out[:5]


def _spine(x: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """The UPU spine at task pose ``x``: its angles (a1, b1, a2, b2) [rad], the platform
    rotation ``Rx(a1) Ry(b1) Rx(a2) Ry(b2)`` and its length [m]. ``Rx(u) Ry(v) e_z =
    (sin v, -sin u cos v, cos u cos v)`` gives (a1, b1) from the direction of the centre,
    then (a2, b2) from the tool axis seen in the frame ``Rx(a1) Ry(b1)``."""
    t = x[:3]
    d = t / np.linalg.norm(t)
    a1, b1 = math.atan2(-d[1], d[2]), math.asin(d[0])
    c = (_rx(a1) @ _ry(b1)).T @ _tool_axis(x[3], x[4])
    a2, b2 = math.atan2(-c[1], c[2]), math.asin(c[0])
    return np.array([a1, b1, a2, b2]), _rx(a1) @ _ry(b1) @ _rx(a2) @ _ry(b2), float(np.linalg.norm(t))


def _legs(p: dict, t: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths [m] and the screw rows ``[u_k, (R p_k) x u_k]`` at the platform centre."""
    lengths, rows = [], []
    for B, P in _hexapod_joints(p):
        leg = t + R @ P - B
        u = leg / np.linalg.norm(leg)
        lengths.append(np.linalg.norm(leg))
        rows.append(np.concatenate([u, np.cross(R @ P, u)]))
    return np.array(lengths), np.array(rows)


def _pentapod_lengths(p: dict, x: np.ndarray) -> np.ndarray:
    return _legs(p, x[:3], _spine(x)[1])[0]


@pytest.fixture(scope="module")
def pentapod():
    return pardesign.load("pentapod_upu")


def _poses(decl, rng: np.random.Generator, n: int) -> np.ndarray:
    lo, hi = np.array(decl.prescribed_workspace).T
    return rng.uniform(lo, hi, (n, len(lo)))


def test_pentapod_closure_is_the_spine_and_the_legs_of_the_geometry(pentapod, rng):
    """The Pinocchio closure at random designs and poses: the spine's four joint angles and
    length, the platform rotation (the torsion the spine gives, which the task leaves out)
    and the leg lengths, against ``_spine`` and ``_legs`` (1e-9)."""
    torsions = []
    for design in [None, random_design(pentapod, rng), random_design(pentapod, rng)]:
        mech = pardesign.Mechanism(pentapod, design)
        pm = mech.model.model
        for x in _poses(pentapod, rng, 3):
            res = pardesign.close(mech, x)
            assert res.residual < 1e-10
            q = np.asarray(res.q)
            angles, R, s = _spine(x)
            ub, sp, up = (pm.idx_qs[pm.getJointId(n)] for n in ("Ub", "spine", "Up"))
            assert np.abs(np.concatenate([q[ub:ub + 2], q[up:up + 2]]) - angles).max() < 1e-9
            assert abs(q[sp] - s) < 1e-9
            mech.model.update(q)
            M = mech.model.data.oMf[mech.model.platform_frame_id]
            assert np.abs(M.rotation - R).max() < 1e-9 and np.abs(M.translation - x[:3]).max() < 1e-9
            assert np.abs(q[mech.model.actuated_q] - _legs(mech.design, x[:3], R)[0]).max() < 1e-9
            T = _ry(x[4]) @ _rx(x[3])  # the task's rotation: same tool axis, no torsion
            torsions.append(math.atan2(*(T.T @ R)[[1, 0], 0]))
    assert max(abs(a) for a in torsions) > 1e-4  # the spine does turn the platform about its axis


def test_pentapod_inverse_jacobian_and_conditioning_are_those_of_the_geometry(pentapod, rng):
    """``J^-1`` (leg rates per task rate) of the closure against central differences of the
    leg lengths of the geometry (Richardson, 1e-8 relative); the compiled ``kappa`` on both
    paths against the SVD of ``J^-1 E_h^-1 / L`` with ``E_h = diag(1/L, 1/L, 1/L, 1,
    cos(phi))``: the tool-axis rates (phi_dot, cos(phi) theta_dot) on two orthonormal axes."""
    design = random_design(pentapod, rng)
    mech = pardesign.Mechanism(pentapod, design)
    L = pentapod.characteristic_length
    models = {path: index_model(pentapod, design, path=path) for path in ("closed-form", "generic")}
    for x in _poses(pentapod, rng, 3):
        q = pardesign.close(mech, x).q
        Jinv = np.asarray(pardesign.velocity_analysis(mech, q).Jinv)
        fd = np.zeros((5, 5))
        for j in range(5):
            def central(h: float) -> np.ndarray:
                e = np.zeros(5)
                e[j] = h
                return (_pentapod_lengths(mech.design, x + e) - _pentapod_lengths(mech.design, x - e)) / (2 * h)
            fd[:, j] = (4 * central(5e-5) - central(1e-4)) / 3
        assert np.abs(Jinv - fd).max() < 1e-8 * np.abs(fd).max(), Jinv - fd
        s = np.linalg.svd(fd / L @ np.linalg.inv(np.diag([1 / L, 1 / L, 1 / L, 1.0, math.cos(x[3])])), compute_uv=False)
        for path, model in models.items():
            args = [x, model.parameter_vector(mech.design)] + ([q] if path == "generic" else [])
            kappa = float(np.asarray(model.local_function(["kappa"])(*args)[0]).ravel()[0])
            assert abs(kappa - s[0] / s[-1]) < 1e-7 * s[0] / s[-1], path


def test_pentapod_stiffness_of_the_leg_springs_with_a_rigid_spine(pentapod, rng):
    """Both stiffness methods with rigid links against the compliance of leg springs on the
    spine's motions: ``C = B (B^T A^T k A B)^-1 B^T``, ``B`` the spine's five joint screws
    at the platform centre (rotations about the base U axes through the origin, the slide,
    rotations about the platform U axes through the centre). The platform is rigid about
    the axis the spine holds (C kills the spine's constraint couple)."""
    mech = pardesign.Mechanism(pentapod, random_design(pentapod, rng))
    k = pentapod.actuator_stiffness[0]
    for x in _poses(pentapod, rng, 2):
        q = pardesign.close(mech, x).q
        (a1, b1, a2, _), R, _ = _spine(x)
        t = x[:3]
        axes_base = [np.array([1.0, 0.0, 0.0]), _rx(a1) @ np.array([0.0, 1.0, 0.0])]
        R1 = _rx(a1) @ _ry(b1)
        axes_platform = [R1 @ np.array([1.0, 0.0, 0.0]), R1 @ _rx(a2) @ np.array([0.0, 1.0, 0.0])]
        B = np.column_stack([np.concatenate([np.cross(w, t), w]) for w in axes_base]
                            + [np.concatenate([t / np.linalg.norm(t), np.zeros(3)])]
                            + [np.concatenate([np.zeros(3), w]) for w in axes_platform])
        _, A = _legs(mech.design, t, R)
        C_ref = B @ np.linalg.inv(B.T @ A.T @ (k * A) @ B) @ B.T
        for compliance in (vjm_compliance, msa_compliance):
            C = compliance(mech, q, rigid_links=True)
            assert np.abs(C - C_ref).max() < 1e-8 * np.abs(C_ref).max(), compliance.__name__


def test_tool_axis_weights_integrate_to_the_area_of_the_region_of_directions(pentapod):
    """The weights of a 3T2R box are Lebesgue in position times the area on the unit sphere
    of tool directions: a = Rot(y, theta) Rot(x, phi) e_z has latitude -phi about the y
    axis and longitude theta, so by Archimedes' hat-box theorem a box of directions has area
    ``dtheta (sin phi_1 - sin phi_0)`` and the sphere 4 pi; the midpoint rule over n cells
    of phi gives that times ``(h/2) / sin(h/2)`` exactly."""
    for box, counts in (([(0.0, 0.1), (0.0, 0.2), (0.5, 0.8), (-0.3, 0.5), (0.1, 1.2)], [1, 2, 1, 5, 3]),
                        ([(0.0, 0.1), (0.0, 0.2), (0.5, 0.8), (-math.pi / 2, math.pi / 2), (-math.pi, math.pi)], [1, 1, 1, 40, 1])):
        grid = pardesign.box_grid(pentapod, box, counts=counts)
        (x0, x1), (y0, y1), (z0, z1), (p0, p1), (t0, t1) = box
        area = (t1 - t0) * (math.sin(p1) - math.sin(p0))
        h = (p1 - p0) / counts[3]
        volume = (x1 - x0) * (y1 - y0) * (z1 - z0) * area
        assert abs(grid.weights.sum() - volume * (h / 2) / math.sin(h / 2)) < 1e-12 * volume
    assert abs(area - 4 * math.pi) < 1e-12


def test_rotation_vector_sets_the_tool_axis_and_ignores_the_turn_about_it(pentapod):
    """``--rotvec`` on a 3T2R task: the tool axis of the rotation, the centre at home; a
    rotation about the tool axis alone is the home pose."""
    mech = pardesign.Mechanism(pentapod)
    w = np.array([0.1, -0.05, 0.3])
    x = mech.pose_from_rotvec(w)
    angle = np.linalg.norm(w)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) / angle
    R = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K  # Rodrigues
    assert np.abs(_tool_axis(x[3], x[4]) - R[:, 2]).max() < 1e-12
    assert np.abs(x[:3] - mech.home_pose()[:3]).max() < 1e-12
    assert np.abs(mech.pose_from_rotvec([0.0, 0.0, 0.4]) - mech.home_pose()).max() < 1e-12


def test_list_states_what_a_reduced_task_leaves_out():
    res = run_main("list", "--json")
    assert res.returncode == 0, res.stderr
    docs = {d["name"]: d for d in json.loads(res.stdout)}
    assert "tool axis" in docs["pentapod_upu"]["task"]["unprescribed"]
    assert docs["stewart"]["task"]["unprescribed"] is None


class Schoenflies4(MechanismDeclaration):
    """A 3T1R platform for the tests: a passive gantry (prismatic x, y, z and a revolute
    about z) carries the platform, four actuated UPS legs move it. The joints are placed
    without a rotational symmetry (four legs mapped onto each other by a quarter turn span
    only three wrench dimensions besides the gantry's)."""

    name = "schoenflies4"
    summary = "test: 4-UPS on a PPPR gantry, 3T1R"
    source = "test"
    parameters = (Parameter("h", 0.6, 0.4, 0.9, "m", "home height"),)
    task = TaskSpace(("x", "y", "z", "psi"), ("m", "m", "m", "rad"), "3T1R", "platform centre; R = Rot(z, psi)")
    expected_mobility = 4
    characteristic_length = 0.3
    actuator_stiffness = (1.0e6,)
    prescribed_workspace = ((-0.1, 0.1), (-0.1, 0.1), (0.5, 0.7), (-0.4, 0.4))
    BASE = (0.0, 1.7, 3.3, 4.6)  # polar angles [rad] of the base joints (radius 0.5 m)
    PLATFORM = (0.6, 2.2, 3.8, 5.5)  # ... of the platform joints (radius 0.25 m)

    @classmethod
    def joints(cls) -> list[tuple[np.ndarray, np.ndarray]]:
        return [(0.5 * np.array([math.cos(a), math.sin(a), 0.0]), 0.25 * np.array([math.cos(c), math.sin(c), 0.0]))
                for a, c in zip(cls.BASE, cls.PLATFORM)]

    def build(self, b, p):
        parent = "universe"
        for name, axis in (("Px", (1, 0, 0)), ("Py", (0, 1, 0)), ("Pz", (0, 0, 1))):
            b.joint(name, parent, "prismatic", placement(), [axis], home=p["h"] if name == "Pz" else 0.0, lower=-2, upper=2)
            b.body(name, 1.0, sm.vec3(0.0, 0.0, 0.0), np.eye(3) * 1e-2)
            parent = name
        b.joint("Rz", "Pz", "revolute", placement(), lower=-math.pi, upper=math.pi)
        b.body("Rz", 2.0, sm.vec3(0.0, 0.0, 0.0), inertia.disc_z(2.0, 0.25, 0.02))
        b.frame("platform", "Rz", placement())
        centre = sm.vec3(0.0, 0.0, p["h"])
        ez = sm.vec3(0.0, 0.0, 1.0)
        for k, (B, P) in enumerate(self.joints()):
            Bv, Pv = sm.vec3(*B), sm.vec3(*P)
            along = sm.normalize(centre + Pv - Bv)
            b.joint(f"U{k}", "universe", "universal", placement(sm.frame_from_z(along, sm.cross(ez, along)), Bv))
            b.body(f"U{k}", 1.0, sm.vec3(0.0, 0.0, 0.2), inertia.rod_z(1.0, 0.4, 0.03))
            b.joint(f"L{k}", f"U{k}", "prismatic", placement(), [(0, 0, 1)], actuated=True, home=sm.norm(centre + Pv - Bv),
                    lower=0.2, upper=1.5)
            b.body(f"L{k}", 0.5, sm.vec3(0.0, 0.0, -0.2), inertia.rod_z(0.5, 0.4, 0.02))
            b.frame(f"tip{k}", f"L{k}", placement())
            b.frame(f"S{k}_on_platform", "Rz", placement(translation=Pv))
            b.closure(f"S{k}", "point", f"tip{k}", f"S{k}_on_platform")
        b.platform("platform")

    def home_pose(self, p):
        return np.array([0.0, 0.0, float(p["h"]), 0.0])

    def explicit_actuated_ik(self, x, p):
        t, R = sm.vec3(x[0], x[1], x[2]), sm.rot_z(x[3])
        return [sm.norm(t + sm.matmul(R, sm.vec3(*P)) - sm.vec3(*B)) for B, P in self.joints()]


def test_schoenflies_closure_holds_the_tilts_and_its_jacobians_are_the_screw_models(rng):
    """3T1R: the closure's platform has no tilt (1e-12) and legs ``|t + Rz(psi) p_k - b_k|``
    (1e-9); ``J^-1`` is the screw rows' linear part and the z component of their angular
    part (1e-9); the compiled ``kappa`` on both paths is that of ``[u_k / L... ]`` homogenised
    (1e-9)."""
    decl = Schoenflies4()
    mech = pardesign.Mechanism(decl)
    L = decl.characteristic_length
    models = {path: index_model(decl, None, path=path) for path in ("closed-form", "generic")}
    for x in _poses(decl, rng, 4):
        res = pardesign.close(mech, x)
        assert res.residual < 1e-10
        mech.model.update(res.q)
        M = mech.model.data.oMf[mech.model.platform_frame_id]
        assert np.abs(M.rotation - _rz(x[3])).max() < 1e-12
        rows, lengths = [], []
        for B, P in decl.joints():
            leg = x[:3] + _rz(x[3]) @ P - B
            u = leg / np.linalg.norm(leg)
            lengths.append(np.linalg.norm(leg))
            rows.append(np.concatenate([u, [np.cross(_rz(x[3]) @ P, u)[2]]]))
        A = np.array(rows)
        assert np.abs(np.asarray(res.q)[mech.model.actuated_q] - lengths).max() < 1e-9
        Jinv = np.asarray(pardesign.velocity_analysis(mech, res.q).Jinv)
        assert np.abs(Jinv - A).max() < 1e-9 * np.abs(A).max()
        s = np.linalg.svd(A @ np.diag([L, L, L, 1.0]) / L, compute_uv=False)
        for path, model in models.items():
            args = [x, model.parameter_vector(mech.design)] + ([res.q] if path == "generic" else [])
            kappa = float(np.asarray(model.local_function(["kappa"])(*args)[0]).ravel()[0])
            assert abs(kappa - s[0] / s[-1]) < 1e-9 * s[0] / s[-1], path


def test_delta4_turns_its_tool_by_the_fourth_motors_angle(rng):
    """``delta4`` (3T1R): base and platform stay parallel, so the telescopic double-Cardan
    shaft makes equal angles at both ends and transmits the motor's angle exactly: the
    closure gives R4 = psi and a tool turned by Rot(z, psi) alone (1e-9), and the fourth
    row of ``J^-1`` is (0, 0, 0, 1). The arms are the plain Delta's at the same centre:
    their angles and ``J^-1`` rows (with a zero psi column) equal ``delta``'s (1e-9)."""
    decl = pardesign.load("delta4")
    mech, plain = pardesign.Mechanism(decl), pardesign.Mechanism(pardesign.load("delta"))
    for x in _poses(decl, rng, 4):
        res = pardesign.close(mech, x)
        q = np.asarray(res.q)
        arms = [mech.model.joints[f"R{i}"].idx_q for i in (1, 2, 3, 4)]
        assert abs(q[arms[3]] - x[3]) < 1e-9
        mech.model.update(q)
        assert np.abs(mech.model.data.oMf[mech.model.platform_frame_id].rotation - _rz(x[3])).max() < 1e-9
        ref = pardesign.close(plain, x[:3])
        assert np.abs(q[arms[:3]] - np.asarray(ref.q)[[plain.model.joints[f"R{i}"].idx_q for i in (1, 2, 3)]]).max() < 1e-9
        Jinv = np.asarray(pardesign.velocity_analysis(mech, q).Jinv)
        Jref = np.asarray(pardesign.velocity_analysis(plain, ref.q).Jinv)
        assert np.abs(Jinv[:3, :3] - Jref).max() < 1e-9 * np.abs(Jref).max()
        assert np.abs(Jinv[:3, 3]).max() < 1e-9 and np.abs(Jinv[3] - [0.0, 0.0, 0.0, 1.0]).max() < 1e-9

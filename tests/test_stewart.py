"""The Gough-Stewart platform (``stewart``), the 6-RUS hexapod (``hexapod_rus``) and the
six-coordinate pose task against models written here from the stated geometry alone (the
screw model of the legs, ``rho_i_dot = u_i . v + ((R p_i) x u_i) . omega``; the crank angle
from a sphere-circle intersection), not from the declarations or their twins; and facts of
the literature: Fichter's singularity, the Haar volume of SO(3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import pardesign
from pardesign.analysis.indices import index_model
from pardesign.analysis.stiffness import msa_compliance, vjm_compliance
from pardesign.testing import random_design

N_POSES = 4


def _joints(p: dict) -> list[tuple[np.ndarray, np.ndarray]]:
    """Base joint (world) and platform joint (platform frame) of each leg: pairs centred at
    0, 120, 240 deg on the base and 60, 180, 300 deg on the platform, each leg joining a
    base joint to the nearer joint of the neighbouring platform pair."""
    out = []
    for k in range(3):
        c = 2 * math.pi * k / 3
        for a, b in ((c - p["alpha_b"], c - math.pi / 3 + p["alpha_p"]), (c + p["alpha_b"], c + math.pi / 3 - p["alpha_p"])):
            out.append((p["rb"] * np.array([math.cos(a), math.sin(a), 0.0]), p["rp"] * np.array([math.cos(b), math.sin(b), 0.0])))
    return out


def _rotation(phi: float, theta: float, psi: float) -> np.ndarray:
    """Roll-pitch-yaw about fixed world axes: Rot(z, psi) Rot(y, theta) Rot(x, phi)."""
    cx, sx, cy, sy, cz, sz = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def _angular_rates(phi: float, theta: float, psi: float) -> np.ndarray:
    """omega = W (phi_dot, theta_dot, psi_dot) [world axes]: x turned by Rz Ry, y turned by Rz, z."""
    cz, sz, cy, sy = math.cos(psi), math.sin(psi), math.cos(theta), math.sin(theta)
    return np.column_stack([[cz * cy, sz * cy, -sy], [-sz, cz, 0.0], [0.0, 0.0, 1.0]])


def _screw(p: dict, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths [m] and the rows ``[u_i, (R p_i) x u_i]`` (actuator rates per platform
    twist (v, omega), world axes, at the platform centre)."""
    R = _rotation(*x[3:])
    lengths, rows = [], []
    for B, P in _joints(p):
        leg = x[:3] + R @ P - B
        u = leg / np.linalg.norm(leg)
        lengths.append(np.linalg.norm(leg))
        rows.append(np.concatenate([u, np.cross(R @ P, u)]))
    return np.array(lengths), np.array(rows)


def _task_rates(x: np.ndarray) -> np.ndarray:
    """Platform twist per task rate (6x6)."""
    E = np.zeros((6, 6))
    E[:3, :3] = np.eye(3)
    E[3:, 3:] = _angular_rates(*x[3:])
    return E


@pytest.fixture(scope="module")
def decl():
    return pardesign.load("stewart")


def _poses(decl, rng: np.random.Generator, n: int = N_POSES) -> np.ndarray:
    lo, hi = np.array(decl.prescribed_workspace).T
    return rng.uniform(lo, hi, (n, 6))


def test_leg_lengths_and_inverse_jacobian_of_the_closure_match_the_screw_model(decl, rng):
    """The generic (Pinocchio) closure at random designs and poses: actuated leg lengths
    and ``J^-1`` in task coordinates against the screw model times the rate map (1e-9)."""
    for design in [None] + [random_design(decl, rng) for _ in range(2)]:
        mech = pardesign.Mechanism(decl, design)
        for x in _poses(decl, rng):
            res = pardesign.close(mech, x)
            assert res.residual < 1e-10
            lengths, A = _screw(mech.design, x)
            assert np.abs(np.asarray(res.q)[mech.model.actuated_q] - lengths).max() < 1e-9
            Jinv = np.asarray(pardesign.velocity_analysis(mech, res.q).Jinv)
            ref = A @ _task_rates(x)
            assert np.abs(Jinv - ref).max() < 1e-9 * np.abs(ref).max(), (x, Jinv - ref)


@pytest.mark.parametrize("path", ["closed-form", "generic"])
def test_compiled_condition_number_and_stiffness_are_those_of_the_homogenised_screw_model(decl, rng, path):
    """``kappa`` (the 2-norm condition number of ``[L u_i, (R p_i) x u_i]``, the linear
    columns times the characteristic length L) and ``stiffness_min`` (the smallest
    eigenvalue of ``W A^T k A W``, ``W = diag(L, L, L, 1, 1, 1)``) from the compiled index
    model on both paths: six-coordinate eigenvalues by Jacobi sweeps, against numpy's SVD
    and symmetric eigensolver."""
    design = random_design(decl, rng)
    model = index_model(decl, design, path=path)
    f = model.local_function(["kappa", "stiffness_min", "manipulability"])
    mech = pardesign.Mechanism(decl, design)
    L = decl.characteristic_length
    W = np.diag([L, L, L, 1.0, 1.0, 1.0])
    k = decl.actuator_stiffness[0]
    for x in _poses(decl, rng, 3):
        _, A = _screw(mech.design, x)
        args = [x, model.parameter_vector(mech.design)]
        if path == "generic":
            args.append(pardesign.close(mech, x).q)
        values = np.asarray(f(*args)[0]).ravel()
        s = np.linalg.svd(A @ W, compute_uv=False)
        assert abs(values[0] - s[0] / s[-1]) < 1e-9 * s[0] / s[-1]
        stiffness = np.linalg.eigvalsh(W @ A.T @ (k * A) @ W)
        assert abs(values[1] - stiffness[0]) < 1e-9 * stiffness[0]
        # the product of the singular values of J (homogenised task rates per leg rate in
        # characteristic lengths per second) is L^6 / |det(A W)|: every eigenvalue of the
        # Jacobi sweeps, not only the extreme ones
        assert abs(values[2] - L ** 6 / np.prod(s)) < 1e-9 * L ** 6 / np.prod(s)


def test_a_platform_turned_by_a_quarter_turn_about_the_vertical_is_singular(decl, rng):
    """Fichter (1986): with the joints of this arrangement, the platform centred above the
    base and turned by +-90 deg about the vertical axis is singular at every height. The
    screw model loses rank there, and the compiled index (closed form) sees it; 60 deg is
    not singular."""
    for design in [None] + [random_design(decl, rng, shrink=0.8) for _ in range(3)]:
        mech = pardesign.Mechanism(decl, design)
        model = index_model(decl, design, path="closed-form")
        f = model.local_function(["inv_kappa"])
        for h in rng.uniform(0.4, 1.0, 2):
            for psi, singular in ((math.pi / 2, True), (-math.pi / 2, True), (math.pi / 3, False), (0.0, False)):
                x = np.array([0.0, 0.0, h, 0.0, 0.0, psi])
                s = np.linalg.svd(_screw(mech.design, x)[1], compute_uv=False)
                inv_kappa = float(np.asarray(f(x, model.parameter_vector(mech.design))[0]).ravel()[0])
                if singular:
                    assert s[-1] / s[0] < 1e-12 and inv_kappa < 1e-7, (design, h, psi, inv_kappa)
                else:
                    assert s[-1] / s[0] > 1e-3 and inv_kappa > 1e-3, (design, h, psi, inv_kappa)


def test_six_by_six_stiffness_of_the_leg_springs_is_the_screw_models(decl, rng):
    """Both stiffness methods (virtual joints, matrix structural analysis) with rigid links:
    ``K = A^T diag(k) A`` (world axes, at the platform centre), nothing held by the legs."""
    mech = pardesign.Mechanism(decl, random_design(decl, rng))
    k = decl.actuator_stiffness[0]
    for x in _poses(decl, rng, 2):
        q = pardesign.close(mech, x).q
        _, A = _screw(mech.design, x)
        K = A.T @ (k * A)
        for compliance in (vjm_compliance, msa_compliance):
            C = compliance(mech, q, rigid_links=True)
            assert np.abs(C @ K - np.eye(6)).max() < 1e-8, compliance.__name__


def test_pose_box_weights_integrate_to_the_haar_volume(decl):
    """The weights of a pose box are Lebesgue in position times Haar on SO(3): for these
    angles ``cos(theta) dphi dtheta dpsi``, so a box has ``dx dy dz dphi dpsi (sin theta_1 -
    sin theta_0)`` and the whole of SO(3) 8 pi^2. The midpoint rule over n cells of theta
    sums to that times ``(h/2) / sin(h/2)`` exactly (``2 sin(h/2) cos c = sin(c + h/2) -
    sin(c - h/2)`` telescopes)."""
    for box, counts in (
            ([(0.0, 0.1), (0.0, 0.2), (0.5, 0.8), (-math.pi, math.pi), (-math.pi / 2, math.pi / 2), (-math.pi, math.pi)],
             [1, 1, 1, 1, 40, 1]),
            ([(-0.1, 0.1), (-0.1, 0.1), (0.5, 0.7), (-0.3, 0.2), (0.1, 1.2), (0.4, 0.9)], [2, 1, 1, 3, 7, 2])):
        grid = pardesign.box_grid(decl, box, counts=counts)
        (x0, x1), (y0, y1), (z0, z1), (a0, a1), (b0, b1), (c0, c1) = box
        haar = (x1 - x0) * (y1 - y0) * (z1 - z0) * (a1 - a0) * (c1 - c0) * (math.sin(b1) - math.sin(b0))
        h = (b1 - b0) / counts[4]
        assert abs(grid.weights.sum() - haar * (h / 2) / math.sin(h / 2)) < 1e-12 * haar
    so3 = [(-math.pi, math.pi), (-math.pi / 2, math.pi / 2), (-math.pi, math.pi)]
    fine = pardesign.box_grid(decl, [(0.0, 0.1), (0.0, 0.2), (0.5, 0.8)] + so3, counts=[1, 1, 1, 1, 400, 1])
    assert abs(fine.weights.sum() - 0.1 * 0.2 * 0.3 * 8 * math.pi ** 2) < 1e-5 * 0.1 * 0.2 * 0.3 * 8 * math.pi ** 2


def test_rotation_vector_turns_the_platform_and_keeps_the_home_centre(decl):
    """``--rotvec`` of a pose task: the orientation from the rotation vector, the centre at home."""
    mech = pardesign.Mechanism(decl)
    w = np.array([0.1, -0.2, 0.15])
    x = mech.pose_from_rotvec(w)
    angle = np.linalg.norm(w)
    axis = w / angle
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rodrigues = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    assert np.abs(_rotation(*x[3:]) - rodrigues).max() < 1e-12
    assert np.abs(x[:3] - mech.home_pose()[:3]).max() == 0.0


def _crank_angles(p: dict, x: np.ndarray) -> np.ndarray:
    """The 6-RUS's crank angles by hand: the crank tip ``A + a (cos t r - sin t e_z)`` on the
    circle of the revolute meets the sphere of radius b about the platform joint P:
    ``(d . r) cos t - d_z sin t = (|d|^2 + a^2 - b^2) / (2a)``, d = P - A, i.e.
    ``rho cos(t + phi) = k`` with ``rho = |(d . r, d_z)|``, ``phi = atan2(d_z, d . r)``;
    the larger root ``t = -phi + arccos(k / rho)`` (the tip outward of the base joint)."""
    R = _rotation(*x[3:])
    out = []
    for k, (A, P) in enumerate(_joints(p)):
        pair, sign = divmod(k, 2)
        beta = 2 * math.pi * pair / 3 + (1 if sign else -1) * p["alpha_b"]
        r = np.array([math.cos(beta), math.sin(beta), 0.0])
        d = x[:3] + R @ P - A
        u, w = d @ r, d[2]
        kk = (d @ d + p["a"] ** 2 - p["b"] ** 2) / (2 * p["a"])
        out.append(-math.atan2(w, u) + math.acos(kk / math.hypot(u, w)))
    return np.array(out)


def test_hexapod_crank_angles_and_inverse_jacobian_match_the_sphere_circle_intersection(rng):
    """``hexapod_rus`` (no closed form): the generic closure's crank angles against the
    sphere-circle intersection at random designs and poses (1e-9), and its ``J^-1``
    against central differences of that intersection (1e-6)."""
    decl = pardesign.load("hexapod_rus")
    for design in [None, random_design(decl, rng)]:
        mech = pardesign.Mechanism(decl, design)
        for x in _poses(decl, rng, 3):
            res = pardesign.close(mech, x)
            assert res.residual < 1e-10
            ref = _crank_angles(mech.design, x)
            qa = np.asarray(res.q)[mech.model.actuated_q]
            assert np.abs((qa - ref + math.pi) % (2 * math.pi) - math.pi).max() < 1e-9, (x, qa, ref)
            step = 1e-6
            fd = np.column_stack([(_crank_angles(mech.design, x + step * e) - _crank_angles(mech.design, x - step * e))
                                  / (2 * step) for e in np.eye(6)])
            Jinv = np.asarray(pardesign.velocity_analysis(mech, res.q).Jinv)
            assert np.abs(Jinv - fd).max() < 1e-6 * np.abs(fd).max()


class _StewartXYZ(pardesign.load("stewart").__class__):
    """The same platform with its angles in another convention: Rot(x, a) Rot(y, b) Rot(z, c)."""

    name: str = "stewart_xyz"

    def task_rotation(self, x, p):
        from pardesign.model import symbolic as sm

        return sm.matmul(sm.rot_x(x[3]), sm.matmul(sm.rot_y(x[4]), sm.rot_z(x[5])))


_TURN = _rotation(0.3, -0.5, 1.1)  # world from the turned frame W'


class _StewartTurnedWorld(pardesign.load("stewart").__class__):
    """The same platform with its pose written in a world frame W' turned by ``_TURN``."""

    name: str = "stewart_turned_world"

    def task_position(self, x, p):
        from pardesign.model import symbolic as sm

        return sm.matmul(sm.matrix3(_TURN.tolist()), sm.vec3(x[0], x[1], x[2]))

    def task_rotation(self, x, p):
        from pardesign.model import symbolic as sm

        R = sm.matmul(sm.rot_z(x[5]), sm.matmul(sm.rot_y(x[4]), sm.rot_x(x[3])))
        return sm.matmul(sm.matrix3(_TURN.tolist()), R)


def _xyz_angles(R: np.ndarray) -> np.ndarray:
    """(a, b, c) of R = Rot(x, a) Rot(y, b) Rot(z, c)."""
    return np.array([math.atan2(-R[1, 2], R[2, 2]), math.asin(R[0, 2]), math.atan2(-R[0, 1], R[0, 0])])


def _rpy(R: np.ndarray) -> np.ndarray:
    return np.array([math.atan2(R[2, 1], R[2, 2]), math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2])), math.atan2(R[1, 0], R[0, 0])])


def test_kinematic_sensitivities_are_the_screw_models_and_free_of_length_frame_and_convention(decl, rng):
    """``translation_sensitivity`` and ``rotation_sensitivity`` are the largest singular values
    of the rows of ``A^-1`` (the screw model's forward Jacobian: platform twist per leg rate),
    the same for another characteristic length, for the angles in another Euler convention
    and for the pose written in a turned world frame, while the homogenised ``kappa``
    changes with the length."""
    from pardesign.analysis.indices import IndexSettings

    names = ["translation_sensitivity", "rotation_sensitivity", "kappa"]
    design = random_design(decl, rng)
    models = {"default": index_model(decl, design), "short": index_model(decl, design, IndexSettings(characteristic_length=0.05)),
              "xyz": index_model(_StewartXYZ(), design), "turned": index_model(_StewartTurnedWorld(), design)}
    functions = {k: m.local_function(names) for k, m in models.items()}
    p = models["default"].parameter_vector(pardesign.Mechanism(decl, design).design)
    for x in _poses(decl, rng, 3):
        R, t = _rotation(*x[3:]), x[:3]
        Ainv = np.linalg.inv(_screw(pardesign.Mechanism(decl, design).design, x)[1])
        ref = [np.linalg.svd(Ainv[:3], compute_uv=False)[0], np.linalg.svd(Ainv[3:], compute_uv=False)[0]]
        poses = {"default": x, "short": x, "xyz": np.concatenate([t, _xyz_angles(R)]),
                 "turned": np.concatenate([_TURN.T @ t, _rpy(_TURN.T @ R)])}
        values = {k: np.asarray(functions[k](poses[k], p)[0]).ravel() for k in functions}
        for k, v in values.items():
            assert np.abs(v[:2] - ref).max() < 1e-9 * max(ref), (k, v[:2], ref)
        assert abs(values["short"][2] - values["default"][2]) > 0.1 * values["default"][2]


def _pinocchio_gci(decl, design: dict, grid) -> float:
    """The GCI by the Pinocchio path alone: numeric closure and ``J^-1`` pose by pose, the
    homogenised condition number of ``D J^-1 E_h^-1`` (leg rates in characteristic lengths,
    linear task rows divided by it), the grid's Haar weights."""
    mech = pardesign.Mechanism(decl, design)
    L = decl.characteristic_length
    total = 0.0
    for x, w in zip(grid.points.T, grid.weights):
        q = pardesign.close(mech, x).q
        K = np.asarray(pardesign.velocity_analysis(mech, q).Jinv) / L
        s = np.linalg.svd(K @ np.linalg.inv(mech.task_rate_map(x, L)), compute_uv=False)
        total += w * s[-1] / s[0]
    return total / grid.weights.sum()


def test_global_index_and_its_design_gradient_against_central_differences_of_the_pinocchio_path(decl):
    """The compiled GCI (closed form where it agrees with the closure) and its exact
    gradient in rb and rp, against the Pinocchio path's GCI and its central differences on
    the same 2^6 grid."""
    z = np.array([0.55, 0.32])
    gci = pardesign.WorkspaceMean(decl, "gci", wrt=["rb", "rp"], counts=2)
    value, gradient = gci(z)
    grid = pardesign.box_grid(decl, counts=2)
    base = decl.defaults()
    assert abs(value - _pinocchio_gci(decl, {**base, "rb": z[0], "rp": z[1]}, grid)) < 1e-9
    h = 1e-4
    for k, name in enumerate(("rb", "rp")):
        up = _pinocchio_gci(decl, {**base, "rb": z[0], "rp": z[1], name: z[k] + h}, grid)
        down = _pinocchio_gci(decl, {**base, "rb": z[0], "rp": z[1], name: z[k] - h}, grid)
        fd = (up - down) / (2 * h)
        assert abs(gradient[k] - fd) < 1e-6 * max(abs(fd), 1e-3), (name, gradient[k], fd)


def test_spherical_joint_cones_are_the_angles_of_the_legs_to_their_home_directions(decl, rng):
    """``s_limit``: each S joint's stud (the leg) keeps within a cone about its home direction
    fixed in the platform. By hand: the angle between ``u_i`` and ``R n_i``, ``n_i`` the unit
    leg at home. With a 0.3 rad cone, the numeric path names exactly the legs beyond it (the
    angles it prints to 4 digits), and the generic path's workspace map marks exactly the
    poses with a leg beyond it as out of a joint limit (the U boxes hold over this box)."""
    import dataclasses

    from pardesign.analysis.maps import workspace_map
    from pardesign.kinematics.closure import limit_violations
    from pardesign.model.kernel import Reason

    narrow = dataclasses.replace(decl, s_limit=0.3)
    mech, free = pardesign.Mechanism(narrow), pardesign.Mechanism(decl)
    p = mech.design
    homes = [(np.array([0.0, 0.0, p["h"]]) + P - B) / np.linalg.norm(np.array([0.0, 0.0, p["h"]]) + P - B) for B, P in _joints(p)]

    def angles(x):
        R = _rotation(*x[3:])
        out = []
        for (B, P), n in zip(_joints(p), homes):
            leg = x[:3] + R @ P - B
            out.append(math.acos(np.clip(leg @ (R @ n) / np.linalg.norm(leg), -1, 1)))
        return np.array(out)

    beyond_seen = within_seen = 0
    u_narrow = pardesign.Mechanism(dataclasses.replace(decl, u_cone=0.15))
    u_seen: set[bool] = set()
    for x in _poses(decl, rng, 8):
        q = pardesign.close(free, x).q  # the defaults hold over the box
        a = angles(x)
        bad = limit_violations(mech, q)
        assert [s.split(" ")[0] for s in bad] == [f"S{i}" for i in range(6) if a[i] > 0.3]
        for s, i in zip(bad, [i for i in range(6) if a[i] > 0.3]):
            assert f"at {a[i]:.4g} rad" in s
        beyond_seen += bool(bad)
        within_seen += not bad
        # the U cone: the leg against its home direction in the base
        tilt = [math.acos(np.clip((x[:3] + _rotation(*x[3:]) @ P - B) @ n / np.linalg.norm(x[:3] + _rotation(*x[3:]) @ P - B), -1, 1))
                for (B, P), n in zip(_joints(p), homes)]
        bad = limit_violations(u_narrow, q)
        u_seen.add(bool(bad))
        assert [s.split(" ")[0] for s in bad] == [f"U{i}" for i in range(6) if tilt[i] > 0.15]
        for s, i in zip(bad, [i for i in range(6) if tilt[i] > 0.15]):
            assert f"at {tilt[i]:.4g} rad" in s
    assert beyond_seen and within_seen and u_seen == {True, False}  # both cases met, for both cones
    box = [(-0.1, 0.1), (-0.1, 0.1), (0.55, 0.65), (-0.15, 0.15), (-0.15, 0.15), (-0.15, 0.15)]
    grid = pardesign.box_grid(decl, box, counts=2)
    largest = np.sort([angles(x).max() for x in grid.points.T])
    k = int(np.argmax(np.diff(largest[16:48]))) + 16  # a cone half-way across a gap near the median
    limit = float(largest[k] + largest[k + 1]) / 2
    ws = workspace_map(dataclasses.replace(decl, s_limit=limit), ["inv_kappa"], bounds=box, counts=2, path="generic")
    expected = np.array([Reason.JOINT_LIMIT if angles(x).max() > limit else Reason.FEASIBLE for x in grid.points.T])
    assert np.array_equal(ws["reason"].values.reshape(-1), expected)


def test_the_mjcf_export_says_it_does_not_carry_the_cones(decl, tmp_path):
    """MuJoCo has no cone on the tilt of one axis: the export lists the cones it leaves out,
    and the import of that file says so in its notes."""
    from pardesign.io.mjcf import write_mjcf
    from pardesign.io.mjcf_import import from_mjcf

    mech = pardesign.Mechanism(decl)
    path = tmp_path / "stewart.xml"
    write_mjcf(mech, mech.model.q_home, path)
    assert 'name="pardesign.unexported" data="cone limits U0 cone, S0 cone, U1 cone' in path.read_text()
    notes = from_mjcf(path).import_notes
    assert any("did not carry its cone limits U0 cone, S0 cone" in n for n in notes), notes


def test_passive_limits_of_an_optimization_include_the_cones(decl):
    """``--constraint passive_limits`` on the generic path: per pose, each S joint's margin is
    ``cos(angle) - cos(s_limit)`` of the hand angle between the leg and its home direction
    in the platform (1e-9), at a design away from the base."""
    import dataclasses

    from pardesign.synthesis import optimization as opt

    narrow = dataclasses.replace(decl, s_limit=0.3)
    problem = opt.Problem(narrow, "inv_kappa", [("rb", 0.45, 0.55)], [opt.Constraint.parse("passive_limits")], counts=2)
    fn = opt.grid_functions(problem)
    zv = np.array([0.7])
    g = fn.margins(zv)
    p = {**decl.defaults(), "rb": 0.45 + 0.7 * 0.1}
    homes = [(np.array([0.0, 0.0, p["h"]]) + P - B) / np.linalg.norm(np.array([0.0, 0.0, p["h"]]) + P - B) for B, P in _joints(p)]
    rows = [k for k, label in enumerate(fn.labels) if label.endswith(" cone") and label.startswith("passive S")]
    assert [fn.labels[k] for k in rows] == [f"passive S{i} cone" for i in range(6)]
    for j, x in enumerate(fn.grid.points.T):
        R = _rotation(*x[3:])
        for k, ((B, P), n) in zip(rows, zip(_joints(p), homes)):
            leg = x[:3] + R @ P - B
            assert abs(g[k, j] - (leg @ (R @ n) / np.linalg.norm(leg) - math.cos(0.3))) < 1e-9

"""Closed-chain inverse dynamics with Pinocchio: tree RNEA plus loop-closure multipliers.

Along a task trajectory ``x(t)``:

1. motion: the closed configuration ``q`` (numeric closure, warm-started along the path),
   the joint velocities from ``[Jc; P] v = [0; E(x) x_dot]`` and the accelerations from
   ``[Jc; P] a = [-Jc_dot v; E x_ddot + E_dot x_dot - P_dot v]``, ``P`` the platform's
   angular (orientation tasks) or linear (translation) velocity rows of its
   ``LOCAL_WORLD_ALIGNED`` Jacobian, ``E`` the task-rate map. The drift terms
   ``Jc_dot v`` and ``P_dot v`` are central differences of Pinocchio's Jacobians along
   ``v`` (step ``DRIFT_STEP``); the systems are consistent and solved by least squares
   (over-constrained ``Jc`` are rank-deficient by design).
2. dynamics: ``tau_tree = rnea(q, v, a)`` (gravity included, no external load), then
   ``S tau_a + Jc^T lambda = tau_tree``: ``tau_a`` from the projection on the admissible
   motions ``N = null(Jc)`` (``N^T S tau_a = N^T tau_tree``; the minimum-norm solution
   for redundant actuation) and the closure multipliers ``lambda`` (the reaction wrenches
   at the cut joints, in Pinocchio's constraint frames: force then moment for welds) as
   the minimum-norm least-squares solution of the rest.
3. powers ``tau_a * v_a`` [W], kinetic and potential energies [J].

Actuator forces are [N] for prismatic and [N m] for revolute actuators.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pardesign.errors import NonFiniteResultError
import pinocchio as pin

from pardesign.kinematics import closure
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.trajectories import Trajectory
from pardesign.model.kernel import null_space, rank

DRIFT_STEP = 1e-6  # [s]: central-difference step of the Jacobians along the motion


@dataclass
class Motion:
    """Joint positions, velocities and accelerations along a trajectory (one row per sample)."""
    t: np.ndarray
    q: np.ndarray  # N x nq
    v: np.ndarray  # N x nv
    a: np.ndarray  # N x nv


@dataclass
class InverseDynamics:
    """Actuator forces, powers, energies and closure multipliers along a trajectory."""
    motion: Motion
    actuators: list[str]
    units: list[str]
    tau: np.ndarray  # N x n_a
    power: np.ndarray  # N x n_a [W]
    multipliers: np.ndarray  # N x m
    kinetic: np.ndarray  # N [J]
    potential: np.ndarray  # N [J]
    closures: list[tuple[str, str]]  # (name, kind) of every closure, in multiplier order
    actuation_condition: np.ndarray | None = None  # N: inverse condition number of N^T S (0 at a type-II singularity)
    equilibrium_residual: np.ndarray | None = None  # N: |N^T (S tau - tau_tree)|, what the actuators cannot balance [N, N m]

    def singular_samples(self) -> np.ndarray:
        """Samples at or near a type-II singularity (``SINGULAR_ACTUATION``): forces there are not reliable."""
        assert self.actuation_condition is not None
        return np.flatnonzero(~(self.actuation_condition >= SINGULAR_ACTUATION))


SINGULAR_ACTUATION = 1e-3
"""Inverse condition number of the actuation map in the motion space (``N^T S``) below
which a sample counts as at a type-II singularity: the actuator forces grow as its
inverse, and the ones computed there are not to be trusted."""


def reaction_labels(closures: list[tuple[str, str]]) -> list[str]:
    """Column names of the closure multipliers: the reaction at each cut joint (points:
    force [N], world axes; welds: force [N] and moment [N m] in the first frame's axes)."""
    out = []
    for name, kind in closures:
        comps = ("fx", "fy", "fz") if kind == "point" else ("fx", "fy", "fz", "mx", "my", "mz")
        out += [f"reaction {name} {c} [{'N' if c[0] == 'f' else 'N m'}]" for c in comps]
    return out


def _platform_rows(mech: Mechanism) -> np.ndarray:
    pm = mech.model
    return mech.task.motion_jacobian(pm.platform_jacobian(pin.LOCAL_WORLD_ALIGNED), pm.data.oMf[pm.platform_frame_id].rotation)


def _jacobians(mech: Mechanism, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    pm = mech.model
    pm.update(q)
    return pm.constraint_jacobian(), _platform_rows(mech)


def task_rate_derivative(mech: Mechanism, x: np.ndarray, xd: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """``E_dot x_dot`` = d/dt (E(x)) x_dot by a central difference along x_dot."""
    return (mech.task_rate_map(x + h * xd) - mech.task_rate_map(x - h * xd)) @ xd / (2 * h)


def motion_along(mech: Mechanism, traj: Trajectory) -> Motion:
    """Closed configurations, velocities and accelerations along a task trajectory."""
    pm = mech.model
    results = closure.inverse_kinematics_path(mech, traj.x)
    q = np.array([r.q for r in results])
    v, a = np.zeros((traj.size, pm.nv)), np.zeros((traj.size, pm.nv))
    for k in range(traj.size):
        x, xd, xdd = traj.x[k], traj.xd[k], traj.xdd[k]
        Jc, P = _jacobians(mech, q[k])
        A = np.vstack([Jc, P])
        E = mech.task_rate_map(x)
        v[k] = np.linalg.lstsq(A, np.concatenate([np.zeros(Jc.shape[0]), E @ xd]), rcond=None)[0]
        h = DRIFT_STEP
        Jc_p, P_p = _jacobians(mech, pm.integrate(q[k], h * v[k]))
        Jc_m, P_m = _jacobians(mech, pm.integrate(q[k], -h * v[k]))
        drift_c = (Jc_p - Jc_m) @ v[k] / (2 * h)
        drift_p = (P_p - P_m) @ v[k] / (2 * h)
        rhs = np.concatenate([-drift_c, E @ xdd + task_rate_derivative(mech, x, xd) - drift_p])
        a[k] = np.linalg.lstsq(A, rhs, rcond=None)[0]
    return Motion(traj.t.copy(), q, v, a)


def inverse_dynamics(mech: Mechanism, traj: Trajectory, motion: Motion | None = None) -> InverseDynamics:
    """Actuator forces, closure multipliers, powers and energies along ``traj``."""
    pm = mech.model
    motion = motion or motion_along(mech, traj)
    act = pm.actuated_v
    S = np.zeros((pm.nv, act.size))
    S[act, np.arange(act.size)] = 1.0
    N = traj.size
    tau, lam = np.zeros((N, act.size)), np.zeros((N, pm.constraint_dim))
    T, V = np.zeros(N), np.zeros(N)
    conditioning, residual = np.zeros(N), np.zeros(N)
    for k in range(N):
        q, v, a = motion.q[k], motion.v[k], motion.a[k]
        tau_tree = pin.rnea(pm.model, pm.data, q, v, a).copy()
        if not np.all(np.isfinite(tau_tree)):  # an overflow (masses, inertias or rates beyond floating point) is no force
            raise NonFiniteResultError(
                f"{mech.name}: the joint forces at t = {traj.t[k]:g} s are not finite (the model's masses, inertias or "
                f"the motion's rates overflow: largest body mass {max(float(i.mass) for i in pm.model.inertias):.3g} kg)")
        Jc = pm.constraint_jacobian(q)
        Nul = null_space(Jc)
        A = Nul.T @ S
        tau[k] = np.linalg.lstsq(A, Nul.T @ tau_tree, rcond=None)[0]
        sv = np.linalg.svd(A, compute_uv=False)
        conditioning[k] = sv[-1] / sv[0] if sv.size and sv[0] > 0 else 0.0  # of its min(dof, n_a) singular values
        residual[k] = float(np.linalg.norm(A @ tau[k] - Nul.T @ tau_tree))
        lam[k] = np.linalg.lstsq(Jc.T, tau_tree - S @ tau[k], rcond=None)[0]
        T[k] = pin.computeKineticEnergy(pm.model, pm.data, q, v)
        V[k] = pin.computePotentialEnergy(pm.model, pm.data, q)
    kinds = [j.kind for j in pm.record.joints if j.actuated]
    units = ["N" if k == "prismatic" else "N m" for k in kinds]
    closures = [(c.name, c.kind) for c in pm.record.closures]
    return InverseDynamics(motion, list(pm.actuated_joints), units, tau, tau * motion.v[:, act], lam, T, V, closures,
                           conditioning, residual)


def forward_accelerations(mech: Mechanism, q: np.ndarray, v: np.ndarray, tau_a: np.ndarray) -> np.ndarray:
    """Joint accelerations under the actuator forces ``tau_a`` (no stabilisation), by
    Pinocchio: ``pin.constraintDynamics`` (proximal), and where the constraint Jacobian
    has full row rank its KKT solve ``pin.forwardDynamics`` with the constraint drift of
    the first. Why both: on some loop topologies Pinocchio 4.1's ``constraintDynamics``
    meets the constraints (``Jc a + gamma = 0`` with the exact drift) but not the balance of
    forces (the four-axis Delta, a weld between two closed branches: 0.18 rad/s^2 off at
    rest, whatever its proximal settings), while the KKT solve agrees with a dense solve of
    ``[M Jc^T; Jc 0]`` to 1e-10. Redundant constraints (a singular KKT matrix) keep the
    proximal solution."""
    pm = mech.model
    tau = np.zeros(pm.nv)
    tau[pm.actuated_v] = tau_a
    pin.initConstraintDynamics(pm.model, pm.data, pm.constraint_models, pm.constraint_datas)
    settings = pin.ProximalSettings(1e-13, 1e-10, 200)
    a = pin.constraintDynamics(pm.model, pm.data, q, v, tau, pm.constraint_models, pm.constraint_datas, settings).copy()
    if not pm.constraint_dim:
        return a
    pm.update(q)
    Jc = pm.constraint_jacobian()
    if rank(Jc) < Jc.shape[0]:
        return a
    return pin.forwardDynamics(pm.model, pm.data, q, v, tau, Jc, -Jc @ a, 0.0).copy()


def body_velocities(mech: Mechanism, motion: Motion) -> dict[str, np.ndarray]:
    """World velocity [m/s] of every body's centre of mass along a motion (N x 3 each),
    keyed by the declared body names."""
    pm = mech.model
    out: dict[str, list] = {b.name or b.joint: [] for b in pm.record.bodies}
    for q, v in zip(motion.q, motion.v):
        pin.forwardKinematics(pm.model, pm.data, q, v)
        for b in pm.record.bodies:
            jid = pm.joints[b.joint].pin_id
            M, nu = pm.data.oMi[jid], pm.data.v[jid]
            com = np.asarray(b.com, dtype=float)
            out[b.name or b.joint].append(M.rotation @ (nu.linear + np.cross(nu.angular, com)))
    return {k: np.array(v) for k, v in out.items()}


def task_space_inertia(mech: Mechanism, q: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The generalised inertia of the closed chain in task coordinates,
    ``Lambda = N_x^T M N_x`` (kinetic energy = 1/2 x_dot^T Lambda x_dot), with ``M`` from
    Pinocchio's CRBA and ``N_x`` the joint velocities per task rate (``[Jc; P] N_x = [0; E]``)."""
    pm = mech.model
    M = pin.crba(pm.model, pm.data, q)
    M = np.triu(M) + np.triu(M, 1).T
    Jc, P = _jacobians(mech, q)
    A = np.vstack([Jc, P])
    E = mech.task_rate_map(x)
    Nx = np.linalg.lstsq(A, np.vstack([np.zeros((Jc.shape[0], mech.task.dim)), E]), rcond=None)[0]
    return Nx.T @ M @ Nx


def inertia_condition(mech: Mechanism, q: np.ndarray, x: np.ndarray) -> float:
    """Condition number of the task-space inertia in physical coordinates (eigenvalues of
    ``(E^T E)^-1 Lambda``): the spread of the generalised inertia ellipsoid."""
    E = mech.task_rate_map(x)
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(E.T @ E, task_space_inertia(mech, q, x))).real)
    return float(lam[-1] / lam[0])

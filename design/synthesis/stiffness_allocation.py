"""Convex stiffness design and actuator force distribution with cvxpy.

With actuator springs only, the task-space stiffness at a pose is linear in the actuator
stiffnesses ``k``: ``K(x; k) = sum_i k_i r_i r_i^T`` in the physical (angular or linear)
platform coordinates, ``r_i`` the rows of ``J^-1 E^+`` (``pardesign.analysis.indices``). So:

- ``max_min_stiffness``: maximise t subject to ``K(x_j; k) >= t I`` at every pose x_j,
  ``k >= 0``, ``sum k <= B`` (a linear matrix inequality, SDP);
- ``min_condition``: minimise gamma subject to ``I <= K(x_j; k) <= gamma I`` at every pose
  (homogeneous in k, so the optimal shape is then scaled to the budget); gamma is the
  ratio of the largest principal stiffness over all poses to the smallest;
- ``torque_distribution``: for redundant actuation, the minimum-norm actuator forces
  ``tau`` with ``J^-T tau = w`` (the task-space generalised force) and
  ``|tau_i| <= tau_max``, a quadratic program; infeasibility is reported, not hidden.

The gains are reported against the equal allocation ``k_i = B / n_a``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import cvxpy as cp
import numpy as np

from pardesign.errors import ConvexProblemError, MechanismError
from pardesign.analysis.indices import index_model
from pardesign.model.mechanism import Mechanism


def physical_rows(mech: Mechanism, poses: Sequence[Sequence[float] | np.ndarray] | np.ndarray) -> list[np.ndarray]:
    """``J^-1 E^+`` (n_a x 3 physical coordinates; rank n) at every pose."""
    model = index_model(mech.declaration, mech.design)
    f = ca.Function("Jinv", [model.x, model.p], [model.Jinv])
    p = model.parameter_vector(mech.design)
    out = []
    for x in poses:
        Jinv = np.asarray(f(np.asarray(x, dtype=float), p))
        E = mech.task_rate_map(np.asarray(x, dtype=float))
        out.append(Jinv @ np.linalg.pinv(E))
    return out


def _stiffness(rows: np.ndarray, k) -> cp.Expression:
    total: cp.Expression = sum(k[i] * np.outer(rows[i], rows[i]) for i in range(rows.shape[0]))  # type: ignore[assignment]
    return total


def _basis(rows: np.ndarray) -> np.ndarray:
    """Orthonormal basis of the free platform directions (the row space)."""
    u, s, _ = np.linalg.svd(rows.T)
    return u[:, : int(np.sum(s > 1e-9 * s[0]))]


@dataclass
class StiffnessAllocation:
    """Actuator stiffnesses found by a convex allocation, with the objective and the equal-shares baseline."""
    k: np.ndarray
    objective: float  # smallest eigenvalue [N/m or N m/rad] or condition number
    equal_allocation_objective: float
    status: str

    @property
    def gain(self) -> float:
        return self.objective / self.equal_allocation_objective


def _min_eig(rows_list: list[np.ndarray], k: np.ndarray) -> float:
    out = []
    for rows in rows_list:
        U = _basis(rows)
        out.append(np.linalg.eigvalsh(U.T @ (rows.T @ np.diag(k) @ rows) @ U)[0])
    return float(min(out))


def _cond(rows_list: list[np.ndarray], k: np.ndarray) -> float:
    """Largest principal stiffness over all poses divided by the smallest: the quantity
    the LMI ``I <= K <= gamma I`` bounds (at least the worst per-pose condition number)."""
    lo, hi = np.inf, 0.0
    for rows in rows_list:
        U = _basis(rows)
        lam = np.linalg.eigvalsh(U.T @ (rows.T @ np.diag(k) @ rows) @ U)
        lo, hi = min(lo, lam[0]), max(hi, lam[-1])
    return float(hi / lo)


def max_min_stiffness(mech: Mechanism, poses: Sequence[Sequence[float] | np.ndarray] | np.ndarray, budget: float) -> StiffnessAllocation:
    """Actuator stiffnesses within ``budget`` (their sum) maximising the smallest principal stiffness over the poses (an LMI)."""
    if not budget > 0:
        raise ConvexProblemError(f"budget {budget!r} must be positive [N/m or N m/rad]")
    rows_list = physical_rows(mech, poses)
    n = rows_list[0].shape[0]
    # solve for the budget shares k / budget, rows scaled to order one
    scale = np.sqrt(np.mean([np.sum(r * r) / r.shape[0] for r in rows_list]))
    share, t = cp.Variable(n, nonneg=True), cp.Variable()
    cons = [cp.sum(share) <= 1]
    for rows in rows_list:
        rows = rows / scale
        U = _basis(rows)
        K = U.T @ _stiffness(rows, share) @ U
        cons.append((K + K.T) / 2 >> t * np.eye(U.shape[1]))
    prob = cp.Problem(cp.Maximize(t), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise ConvexProblemError(f"stiffness allocation is {prob.status}")
    kv = budget * np.maximum(np.asarray(share.value).ravel(), 0)
    equal = np.full(n, budget / n)
    return StiffnessAllocation(kv, _min_eig(rows_list, kv), _min_eig(rows_list, equal), prob.status)


def min_condition(mech: Mechanism, poses: Sequence[Sequence[float] | np.ndarray] | np.ndarray, budget: float) -> StiffnessAllocation:
    """Actuator stiffnesses within ``budget`` minimising the spread of the principal stiffnesses over the poses."""
    rows_list = physical_rows(mech, poses)
    n = rows_list[0].shape[0]
    # homogeneous in k: scale the rows so that unit stiffnesses give K of order one
    scale = np.sqrt(np.mean([np.sum(r * r) / r.shape[0] for r in rows_list]))
    scaled = [r / scale for r in rows_list]
    k, g = cp.Variable(n, nonneg=True), cp.Variable()
    cons = []
    for rows in scaled:
        U = _basis(rows)
        K = U.T @ _stiffness(rows, k) @ U
        K = (K + K.T) / 2
        d = U.shape[1]
        cons += [K >> np.eye(d), K << g * np.eye(d)]
    prob = cp.Problem(cp.Minimize(g), cons)
    prob.solve(solver=cp.CLARABEL)
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise ConvexProblemError(f"condition-number allocation is {prob.status}")
    kv = np.maximum(np.asarray(k.value).ravel(), 0)
    kv *= budget / kv.sum()
    return StiffnessAllocation(kv, _cond(rows_list, kv), _cond(rows_list, np.full(n, budget / n)), prob.status)


@dataclass
class TorqueDistribution:
    """Actuator forces balancing a wrench with the smallest peak, or the reason none exists."""
    tau: np.ndarray
    norm: float
    status: str


def torque_distribution(Jinv: np.ndarray, wrench: np.ndarray, tau_max: float) -> TorqueDistribution:
    """Minimum-norm actuator forces with ``Jinv^T tau = wrench`` and ``|tau| <= tau_max``."""
    n = Jinv.shape[0]
    tau = cp.Variable(n)
    prob = cp.Problem(cp.Minimize(cp.sum_squares(tau)), [Jinv.T @ tau == wrench, cp.abs(tau) <= tau_max])
    prob.solve(solver=cp.CLARABEL)
    if prob.status in ("infeasible", "infeasible_inaccurate"):
        need = np.abs(np.linalg.pinv(Jinv.T) @ wrench).max()
        raise ConvexProblemError(
            f"no actuator forces within +-{tau_max:g} produce the wrench {np.round(wrench, 6).tolist()} "
            f"(the unbounded minimum-norm solution needs {need:.4g})"
        )
    if prob.status not in ("optimal", "optimal_inaccurate"):
        raise ConvexProblemError(f"torque distribution is {prob.status}")
    t = np.asarray(tau.value).ravel()
    return TorqueDistribution(t, float(np.linalg.norm(t)), prob.status)

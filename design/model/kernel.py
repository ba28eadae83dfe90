"""Small kernels shared by the numeric (Pinocchio, numpy) and symbolic (CasADi) paths.

Each quantity that both paths need is defined here once, so the two cannot drift apart:
the vee map, angular velocity from a rotation's derivative (the rules of each task kind
are in ``pardesign.model.tasks``), the design-value dict of a twin, the homogenising scale of actuator rates, the
actuator spring constants, the rank tolerance and null space, the feasibility reason
codes, and the symbolic Cholesky solve of small SPD systems.
"""

from __future__ import annotations

import enum
import math
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.errors import DeclarationError


RANK_TOL = 1e-9
"""Relative tolerance of every rank decision (mobility, null spaces): a singular value
below ``RANK_TOL * sigma_max`` counts as zero."""


class Reason(enum.IntEnum):
    """Feasibility of a pose, as stored in maps (CF ``flag_values``)."""

    FEASIBLE = 0
    UNREACHABLE = 1  # no real solution (a negative square root / closure has no solution)
    JOINT_LIMIT = 2  # an actuated (or, on the numeric path, passive) coordinate out of range
    SINGULAR = 3  # inv_kappa below the singular tolerance
    NOT_CONVERGED = 4  # numeric path: Newton did not converge
    OTHER_ASSEMBLY_MODE = 5  # closed, but in another assembly or working mode than home (pardesign.kinematics.modes)

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", " ")


REASONS = tuple(r.label for r in Reason)
"""Reason labels in code order: ``REASONS[code]``."""


def vee(W: Any) -> Any:
    """The vector of the skew-symmetric part of a 3x3 matrix (numpy or CasADi):
    ``vee(skew(w)) = w``."""
    v = [(W[2, 1] - W[1, 2]) / 2, (W[0, 2] - W[2, 0]) / 2, (W[1, 0] - W[0, 1]) / 2]
    if isinstance(W, (ca.SX, ca.MX, ca.DM)):
        return ca.vertcat(*v)
    return np.array(v, dtype=float)


def angular_jacobian(R: ca.SX, wrt: ca.SX, tangent: ca.SX | None = None) -> ca.SX:
    """3 x n matrix of the angular velocity (world axes) of a rotation ``R(wrt)`` per unit
    rate of each coordinate: column k is ``vee(dR/dwrt_k R^T)``. ``tangent`` (n_wrt x n)
    maps velocities to coordinate rates when they differ (quaternions)."""
    dR = ca.jacobian(ca.vec(R), wrt)
    if tangent is not None:
        dR = ca.mtimes(dR, tangent)
    return ca.horzcat(*[vee(ca.mtimes(ca.reshape(dR[:, k], 3, 3), R.T)) for k in range(dR.shape[1])])


def symbolic_design(parameters: Sequence[Any], p: ca.SX, structural: Mapping[str, float] | None = None) -> dict[str, Any]:
    """Design values for a symbolic build: each continuous parameter is an entry of the
    vector ``p`` (in declaration order), structural ones are fixed numbers."""
    values: dict[str, Any] = {prm.name: p[i] for i, prm in enumerate(parameters)}
    values.update(structural or {})
    return values


def actuator_rate_scale(kinds: Sequence[str], characteristic_length: float) -> list[float]:
    """Homogenising factors of actuator rates: ``1/L_c`` for prismatic actuators (rates in
    characteristic lengths per second), 1 for revolute ones."""
    return [1.0 / characteristic_length if k == "prismatic" else 1.0 for k in kinds]


def actuator_stiffnesses(declaration: Any, n_actuators: int) -> tuple[float, ...]:
    """The declaration's ``actuator_stiffness`` as one positive value per actuator [N/m
    or N m/rad] (``inf``: rigid); a single value applies to every actuator."""
    k = tuple(float(v) for v in declaration.actuator_stiffness)
    if not k:
        raise DeclarationError(
            f"{declaration.name} declares no actuator stiffness, so its stiffness is not defined: give the springs "
            f"[N/m or N m/rad], one per actuator ({n_actuators}) or one for all (the stiffness command's "
            "--actuator-stiffness K[,K...], or actuator_stiffness in the declaration)")
    if len(k) == 1:
        k = k * n_actuators
    if len(k) != n_actuators or not all(v > 0 and not math.isnan(v) for v in k):
        raise DeclarationError(
            f"{declaration.name}: actuator_stiffness {tuple(declaration.actuator_stiffness)} must give one positive "
            f"value per actuator ({n_actuators}) or one for all"
        )
    return k


def null_space(A: np.ndarray, tol: float = RANK_TOL) -> np.ndarray:
    """Orthonormal basis (columns) of the null space of ``A`` (relative tolerance ``tol``)."""
    if A.shape[0] == 0:
        return np.eye(A.shape[1])
    _, s, Vt = np.linalg.svd(A)
    rank = int(np.sum(s > tol * max(s[0], 1e-300))) if s.size else 0
    return Vt[rank:].T


def rank(A: np.ndarray, tol: float = RANK_TOL) -> int:
    """Numerical rank of ``A`` (relative tolerance ``tol``)."""
    if A.size == 0:
        return 0
    s = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(s > tol * max(s[0], 1e-300)))


def cholesky(M: ca.SX) -> list[list[Any]]:
    """Lower Cholesky factor (as nested lists of SX) of a symmetric positive definite matrix."""
    n = M.shape[0]
    L: list[list[Any]] = [[ca.SX(0)] * n for _ in range(n)]
    for j in range(n):
        d = M[j, j] - sum((L[j][k] * L[j][k] for k in range(j)), ca.SX(0))
        L[j][j] = ca.sqrt(d)
        for i in range(j + 1, n):
            L[i][j] = (M[i, j] - sum((L[i][k] * L[j][k] for k in range(j)), ca.SX(0))) / L[j][j]
    return L


def cholesky_solve(L: list[list[Any]], B: ca.SX) -> ca.SX:
    """``(L L^T)^-1 B`` by forward and backward substitution."""
    n = len(L)
    cols = []
    for c in range(B.shape[1]):
        y: list[Any] = []
        for i in range(n):
            y.append((B[i, c] - sum((L[i][k] * y[k] for k in range(i)), ca.SX(0))) / L[i][i])
        x: list[Any] = [ca.SX(0)] * n
        for i in reversed(range(n)):
            x[i] = (y[i] - sum((L[k][i] * x[k] for k in range(i + 1, n)), ca.SX(0))) / L[i][i]
        cols.append(ca.vertcat(*x))
    return ca.horzcat(*cols)


class NormalEquations:
    """Least squares ``argmin |G Z - B|`` with a fixed SX matrix ``G`` of full column rank
    (the closure-and-task Jacobian; over-constrained closures have more rows than
    columns), by the Cholesky factor of ``G^T G`` with the columns in a fill-reducing
    order (approximate minimum degree): legs before the platform that couples them, so
    the factor keeps the normal matrix's sparsity (structural zeros cost nothing in SX).
    Shared by the grid closure's steps and the indices' implicit derivatives."""

    def __init__(self, G: ca.SX):
        self.matrix = G  # in the original column order
        self.order = [int(k) for k in ca.mtimes(G.T, G).sparsity().amd()]
        self.back = [int(k) for k in np.argsort(self.order)]
        self.G = G[:, self.order]  # the columns in the fill-reducing order
        self.factor = cholesky(ca.mtimes(self.G.T, self.G))

    def solve(self, B: ca.SX, refine: bool = True) -> ca.SX:
        """``argmin |G Z - B|``; ``refine``: the corrected semi-normal equations (one
        refinement step on the residual), as accurate as QR near constraint singularities,
        where the normal equations alone lose cond(G)."""
        if B.size2() == 0:
            return ca.SX(self.G.size2(), 0)
        Z = cholesky_solve(self.factor, ca.mtimes(self.G.T, B))
        if refine:
            Z = Z + cholesky_solve(self.factor, ca.mtimes(self.G.T, B - ca.mtimes(self.G, Z)))
        return Z[self.back, :]

    def adjoint(self, C: ca.SX) -> ca.SX:
        """``G (G^T G)^-1 C``, the adjoint of ``solve``: ``C^T solve(B) = adjoint(C)^T B``,
        one solve per column of ``C`` instead of one per column of ``B`` (refined the
        same way: unrefined, the 3-PUU's design gradients moved by 5e-9 of their size at
        ordinary poses of its workspace, where cond(G) reaches 4e3)."""
        Cp = C[self.order, :]
        Z = cholesky_solve(self.factor, Cp)
        Z = Z + cholesky_solve(self.factor, Cp - ca.mtimes(self.G.T, ca.mtimes(self.G, Z)))
        return ca.mtimes(self.G, Z)


def spd_solve(M: ca.SX, B: ca.SX) -> ca.SX:
    """``M^-1 B`` for a symmetric positive definite SX matrix by an explicit Cholesky
    factorisation and two triangular substitutions (far fewer operations than CasADi's
    symbolic QR: the factor is shared by every right-hand side)."""
    return cholesky_solve(cholesky(M), B)

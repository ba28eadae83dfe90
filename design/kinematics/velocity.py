"""Mobility, parallel Jacobians and singularity measures of a closed configuration.

Definitions (``v`` the tangent velocity of all joints, split into actuated ``v_a`` and
passive ``v_u``; ``Jc v = 0`` the closure constraints; ``x_dot = Jt v`` the task rates):

- mobility ``nv - rank(Jc)`` and redundancy ``rows(Jc) - rank(Jc)``, the rank from the
  SVD with relative tolerance ``RANK_TOL`` (singular values above ``RANK_TOL * s_max``);
- ``Jt = E(x)^+ J_p``: ``J_p`` the platform's world-frame angular (orientation tasks) or
  linear (translation tasks) velocity Jacobian, ``E(x)`` the map from task rates to it;
- forward (parallel) Jacobian ``J`` with ``x_dot = J v_a``: from the split
  ``v_u = -Jc_u^+ Jc_a v_a`` (valid because ``Jc_u`` has full column rank away from type-II
  singularities), ``J = Jt_a + Jt_u (-Jc_u^+ Jc_a)``; for redundant actuation
  (more actuators than degrees of freedom) ``J = (J^-1)^+``;
- inverse Jacobian ``J^-1`` with ``v_a = J^-1 x_dot``: the actuated rows of
  ``[Jc; Jt]^+ [0; I]``;
- type-I (inverse kinematic, serial) singularity: ``[Jc; Jt]`` loses column rank (a joint
  motion with the platform at rest); measure: its smallest singular value;
- type-II (direct kinematic, parallel) singularity: ``Jc_u`` loses column rank (a motion
  with the actuators locked); measure: its smallest singular value.
The measures are in the units of the Jacobians (not scale-free); the inverse condition
numbers (smallest over largest singular value) are given too. A pose is singular of a type
when its inverse condition number is below ``RANK_TOL``; no pseudo-inverse is used across
a singularity: the Jacobian that does not exist there is ``None``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pardesign.model.declaration import JOINT_KINDS, Builder
from pardesign.errors import ClosureError, SingularPoseError
from pardesign.model.mechanism import Mechanism, require_mechanism
from pardesign.model.kernel import RANK_TOL, rank



@dataclass
class SingularityMeasure:
    """A singularity measure: smallest singular value, inverse condition number and the verdict."""
    sigma_min: float
    inverse_condition: float
    singular: bool

    def as_dict(self) -> dict:
        """The measure as a JSON-ready dict."""
        return {"sigma_min": self.sigma_min, "inverse_condition": self.inverse_condition, "singular": self.singular}


@dataclass
class VelocityAnalysis:
    """Mobility, redundancy, parallel Jacobians and singularity measures at one closed configuration."""
    Jc: np.ndarray
    rank: int
    mobility: int
    redundancy: int
    J: np.ndarray | None  # task rates per actuated rate (n x n_a)
    Jinv: np.ndarray | None  # actuated rates per task rate (n_a x n)
    platform_J: np.ndarray | None  # platform angular or linear velocity per actuated rate (3 x n_a)
    type1: SingularityMeasure
    type2: SingularityMeasure

    @property
    def singular(self) -> bool:
        return self.type1.singular or self.type2.singular

    @property
    def condition_number(self) -> float:
        """2-norm condition number of ``J`` (infinite at a singularity)."""
        if self.J is None or self.Jinv is None:
            return float("inf")
        s = np.linalg.svd(self.J, compute_uv=False)
        return float(s[0] / s[-1]) if s[-1] > 0 else float("inf")


CLOSED_TOLERANCE = 1e-6
"""Largest closure residual [m or rad, max-norm] of a configuration ``velocity_analysis``
takes as closed: the closures themselves stop at 1e-10, an open chain is far above."""


def _measure(A: np.ndarray, ncols: int) -> SingularityMeasure:
    s = np.linalg.svd(A, compute_uv=False)
    smin = float(s[ncols - 1]) if s.size >= ncols else 0.0
    inv = smin / float(s[0]) if s[0] > 0 else 0.0
    return SingularityMeasure(smin, inv, inv < RANK_TOL)


def numeric_rank(A: np.ndarray, tol: float = RANK_TOL) -> int:
    """Numerical rank (``pardesign.model.kernel.rank``; 0 for a zero matrix)."""
    return rank(A, tol) if A.size and np.abs(A).max() > 0 else 0


def task_jacobian(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """``Jt`` (n x nv): task-coordinate rates per joint velocity at ``q`` (model updated)."""
    pm = mech.model
    M = pm.data.oMf[pm.platform_frame_id]
    part = mech.task.motion_jacobian(pm.platform_jacobian(pin.LOCAL_WORLD_ALIGNED), M.rotation)
    x = mech.pose_from_placement(M.rotation, M.translation)
    return np.linalg.pinv(mech.task_rate_map(x)) @ part


def velocity_analysis(mech: Mechanism, q: np.ndarray) -> VelocityAnalysis:
    """Mobility, Jacobians and singularity measures at a closed configuration ``q`` (a
    ``ClosureError`` if ``q`` does not close the loops: the measures of an open chain are
    not the mechanism's)."""
    mech = require_mechanism(mech, "velocity_analysis")
    q = mech.check_configuration(q)
    pm = mech.model
    pm.update(q)
    residual = float(np.abs(pm.closure_residual()).max()) if pm.constraint_dim else 0.0
    if not residual <= CLOSED_TOLERANCE:
        raise ClosureError(f"velocity_analysis of {mech.name}: the configuration does not close the loops (residual "
                           f"{residual:.3g} m or rad, at most {CLOSED_TOLERANCE:g}); close it first (pardesign.close)",
                           residual, 0, "not converged")
    Jc = pm.constraint_jacobian()
    rank = numeric_rank(Jc)
    Jt = task_jacobian(mech, q)
    a, u = pm.actuated_v, pm.passive_v
    n, na = mech.task.dim, len(a)
    K = np.vstack([Jc, Jt])
    type1 = _measure(K, pm.nv)
    type2 = _measure(Jc[:, u], len(u))
    Jinv = None
    if not type1.singular:
        rhs = np.vstack([np.zeros((Jc.shape[0], n)), np.eye(n)])
        Jinv = (np.linalg.pinv(K) @ rhs)[a]
    J = None
    if not type2.singular:
        if na == n:
            J = Jt[:, a] - Jt[:, u] @ np.linalg.pinv(Jc[:, u]) @ Jc[:, a]
        elif Jinv is not None:
            J = np.linalg.pinv(Jinv)
    E = None
    if J is not None:
        M = pm.data.oMf[pm.platform_frame_id]
        E = mech.task_rate_map(mech.pose_from_placement(M.rotation, M.translation)) @ J
    return VelocityAnalysis(Jc, rank, pm.nv - rank, Jc.shape[0] - rank, J, Jinv, E, type1, type2)


def parallel_jacobian(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """``J`` (task rates = J x actuated rates), or ``SingularPoseError`` at a singularity."""
    va = velocity_analysis(mech, q)
    if va.J is None or va.Jinv is None:
        kind = "type-II (direct kinematic)" if va.type2.singular else "type-I (inverse kinematic)"
        raise SingularPoseError(f"{mech.name} is at a {kind} singularity; J is not defined there")
    return va.J


@dataclass
class KutzbachGrubler:
    """The Kutzbach-Grubler count of a declaration: links, joints, freedoms and the mobility."""
    links: int  # including the base
    joints: int
    freedoms: int  # sum of joint freedoms

    @property
    def mobility(self) -> int:
        """Classical count M = 6 (n - g - 1) + sum f (no redundant constraints)."""
        return 6 * (self.links - self.joints - 1) + self.freedoms


def kutzbach_grubler(record: Builder) -> KutzbachGrubler:
    """The Kutzbach-Grubler count of a declaration: every tree joint adds a link, a
    ``weld`` closure identifies a chain end with a link of the tree, a ``point`` closure is
    a spherical joint (3 freedoms) that the tree does not contain."""
    welds = sum(1 for c in record.closures if c.kind == "weld")
    points = sum(1 for c in record.closures if c.kind == "point")
    links = 1 + len(record.joints) - welds
    joints = len(record.joints) + points
    freedoms = sum(JOINT_KINDS[j.kind] for j in record.joints) + 3 * points
    return KutzbachGrubler(links, joints, freedoms)

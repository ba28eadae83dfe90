"""The numeric backend: a ``pin.Model`` with ``RigidConstraintModel`` loop closures.

Built from a declaration evaluated at numeric design values. This is the reference the
CasADi twin is tested against. Residual conventions (shared with the twin):

- ``point`` closure (``CONTACT_3D``, ``LOCAL_WORLD_ALIGNED``): ``r = p1 - p2`` [m] in the
  world frame; its derivative is exactly Pinocchio's constraint Jacobian.
- ``weld`` closure (``CONTACT_6D``, ``LOCAL``): ``r = -(t, vee(skew(R)))`` of
  ``c1Mc2 = oMc1^-1 oMc2`` ([m], [rad], frame 1); its derivative equals Pinocchio's
  constraint Jacobian ``J1 - Ad(c1Mc2) J2`` on the closed set.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any, Mapping

import numpy as np
import pinocchio as pin

from pardesign.model.declaration import JOINT_KINDS, Builder, MechanismDeclaration
from pardesign.errors import DeclarationError, InfeasibleDesignError
from pardesign.model.kernel import vee


def _se3(placement) -> pin.SE3:
    R = np.asarray(placement.rotation, dtype=float)
    t = np.asarray(placement.translation, dtype=float).reshape(3)
    # Re-orthonormalise: declarations compute rotations with floating-point trigonometry.
    u, _, vt = np.linalg.svd(R)
    return pin.SE3(u @ vt, t)


def _joint_model(kind: str, axes) -> pin.JointModel:
    if kind == "revolute":
        return pin.JointModelRevoluteUnaligned(np.asarray(axes[0], dtype=float))
    if kind == "prismatic":
        return pin.JointModelPrismaticUnaligned(np.asarray(axes[0], dtype=float))
    if kind == "universal":
        return pin.JointModelUniversal(np.asarray(axes[0], dtype=float), np.asarray(axes[1], dtype=float))
    if kind == "spherical":
        return pin.JointModelSpherical()
    raise DeclarationError(f"joint kind {kind!r} unknown")


@dataclass
class JointIndex:
    """Where a declared joint lives in ``q`` and ``v``."""

    name: str
    kind: str
    pin_id: int
    idx_q: int
    nq: int
    idx_v: int
    nv: int


class PinocchioModel:
    """A declared mechanism at numeric design values, as a Pinocchio model."""

    def __init__(self, declaration: MechanismDeclaration, design: Mapping[str, float]):
        self.declaration = declaration
        self.design = dict(design)
        self.record = Builder()
        with np.errstate(invalid="ignore"):
            declaration.build(self.record, self.design)
        self.record.validate()
        self._check_finite()
        self.model = pin.Model()
        self.model.name = declaration.name
        self.model.gravity = pin.Motion(np.array(declaration.gravity, dtype=float), np.zeros(3))
        self.joints: dict[str, JointIndex] = {}
        ids = {"universe": 0}
        for j in self.record.joints:
            jid = self.model.addJoint(ids[j.parent], _joint_model(j.kind, j.axes), _se3(j.placement), j.name)
            ids[j.name] = jid
        for jid in range(1, self.model.njoints):
            self.model.addJointFrame(jid, -1)
        for b in self.record.bodies:
            inertia = pin.Inertia(float(b.mass), np.asarray(b.com, float).reshape(3), np.asarray(b.inertia, float))
            self.model.appendBodyToJoint(ids[b.joint], inertia, pin.SE3.Identity())
        for j in self.record.joints:
            jm = self.model.joints[ids[j.name]]
            self.joints[j.name] = JointIndex(j.name, j.kind, ids[j.name], jm.idx_q, jm.nq, jm.idx_v, jm.nv)
        self.frame_ids: dict[str, int] = {}
        self.frame_specs = {f.name: f for f in self.record.frames}
        for f in self.record.frames:
            parent = ids[f.joint]
            fid = self.model.addFrame(pin.Frame(f.name, parent, 0, _se3(f.placement), pin.FrameType.OP_FRAME))
            self.frame_ids[f.name] = fid
        self.constraint_models = pin.StdVec_RigidConstraintModel()
        for c in self.record.closures:
            f1, f2 = self.model.frames[self.frame_ids[c.frame1]], self.model.frames[self.frame_ids[c.frame2]]
            if c.kind == "point":
                cm = pin.RigidConstraintModel(
                    pin.ContactType.CONTACT_3D, self.model, f1.parentJoint, f1.placement,
                    f2.parentJoint, f2.placement, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED,
                )
            else:
                cm = pin.RigidConstraintModel(
                    pin.ContactType.CONTACT_6D, self.model, f1.parentJoint, f1.placement,
                    f2.parentJoint, f2.placement, pin.ReferenceFrame.LOCAL,
                )
            cm.name = c.name
            self.constraint_models.append(cm)
        self.data = self.model.createData()
        self.constraint_datas = pin.StdVec_RigidConstraintData()
        for cm in self.constraint_models:
            self.constraint_datas.append(cm.createData())
        self.platform_frame_id = self.frame_ids[self.record.platform_frame]

    def _check_finite(self) -> None:
        def bad(x) -> bool:
            return not np.all(np.isfinite(np.asarray(x, dtype=float)))

        for j in self.record.joints:
            if bad(j.placement.rotation) or bad(j.placement.translation) or not np.isfinite(j.home):
                raise InfeasibleDesignError(
                    f"{self.declaration.name}: the design {self._design_text()} cannot be assembled "
                    f"(joint {j.name} has no real placement at home)"
                )
        for f in self.record.frames:
            if bad(f.placement.rotation) or bad(f.placement.translation):
                raise InfeasibleDesignError(
                    f"{self.declaration.name}: the design {self._design_text()} cannot be assembled (frame {f.name})"
                )

    def _design_text(self) -> str:
        return ", ".join(f"{k}={v:g}" for k, v in self.design.items())

    # ---- sizes and index sets ----------------------------------------------------
    @property
    def nq(self) -> int:
        return self.model.nq

    @property
    def nv(self) -> int:
        return self.model.nv

    @cached_property
    def actuated_joints(self) -> list[str]:
        return [j.name for j in self.record.joints if j.actuated]

    @cached_property
    def actuated_v(self) -> np.ndarray:
        return np.array([self.joints[n].idx_v for n in self.actuated_joints], dtype=int)

    @cached_property
    def actuated_q(self) -> np.ndarray:
        return np.array([self.joints[n].idx_q for n in self.actuated_joints], dtype=int)

    @cached_property
    def passive_v(self) -> np.ndarray:
        return np.setdiff1d(np.arange(self.nv), self.actuated_v)

    @cached_property
    def passive_joints(self) -> list[str]:
        return [j.name for j in self.record.joints if not j.actuated]

    @cached_property
    def constraint_dim(self) -> int:
        return int(sum(cm.residualSize() for cm in self.constraint_models))

    @cached_property
    def q_home(self) -> np.ndarray:
        """The declared home configuration (1-DoF joints at ``home``, others neutral, or
        the declaration's ``home_configuration``)."""
        given = self.declaration.home_configuration(self.design)
        if given is not None:
            q_given = np.asarray(given, dtype=float).reshape(-1)
            if q_given.size != self.nq:
                raise DeclarationError(f"{self.declaration.name}: home configuration has {q_given.size} values; the model has nq = {self.nq}")
            return q_given.copy()
        q = pin.neutral(self.model)
        for j in self.record.joints:
            if JOINT_KINDS[j.kind] == 1:
                q[self.joints[j.name].idx_q] = j.home
        return q

    @cached_property
    def joint_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on q for 1-DoF and universal joints; quaternions in [-1, 1]."""
        lo, hi = -np.ones(self.nq), np.ones(self.nq)
        for j in self.record.joints:
            ji = self.joints[j.name]
            if j.kind != "spherical":
                lo[ji.idx_q : ji.idx_q + ji.nq] = j.lower
                hi[ji.idx_q : ji.idx_q + ji.nq] = j.upper
        return lo, hi

    def random_configuration(self, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
        """A random configuration: 1-DoF and universal joints uniform within ``spread``
        times their bounds around home (not closed), spherical joints uniform on SO(3)."""
        q = self.q_home.copy()
        lo, hi = self.joint_bounds
        for j in self.record.joints:
            ji = self.joints[j.name]
            s = slice(ji.idx_q, ji.idx_q + ji.nq)
            if j.kind == "spherical":
                quat = rng.normal(size=4)
                q[s] = quat / np.linalg.norm(quat)
            else:
                mid = q[s]
                q[s] = mid + spread * rng.uniform(lo[s] - mid, hi[s] - mid)
        return q

    # ---- kinematics --------------------------------------------------------------
    def update(self, q: np.ndarray, jacobians: bool = True) -> None:
        """Forward kinematics (and joint Jacobians) of ``q``; constraint placements."""
        if jacobians:
            pin.computeJointJacobians(self.model, self.data, q)
        else:
            pin.forwardKinematics(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        for cm, cd in zip(self.constraint_models, self.constraint_datas):
            cm.calc(self.model, self.data, cd)

    def closure_residual(self, q: np.ndarray | None = None) -> np.ndarray:
        """Stacked closure residuals (see the module docstring) at ``q`` (or the last update)."""
        if q is not None:
            self.update(q, jacobians=False)
        return self._closure_parts(lambda M: -np.concatenate([M.translation, vee(M.rotation)]))

    def closure_residual_without_false_roots(self, q: np.ndarray) -> np.ndarray:
        """The closure residuals at ``q`` with each weld's rotation part written as
        ``R - I`` (9 entries, zero only where the frames are aligned): ``vee(R)`` of
        ``closure_residual`` also vanishes at a half turn, where a least squares started
        far from assembly can land."""
        self.update(q, jacobians=False)
        return self._closure_parts(lambda M: np.concatenate([M.translation, (M.rotation - np.eye(3)).ravel()]))

    def _closure_parts(self, weld: Any) -> np.ndarray:
        """The 3-D closures' point gaps and ``weld(c1Mc2)`` of the 6-D ones, stacked."""
        parts = []
        for cm, cd in zip(self.constraint_models, self.constraint_datas):
            if cm.type == pin.ContactType.CONTACT_3D:
                parts.append(cd.oMc1.translation - cd.oMc2.translation)
            else:
                parts.append(weld(cd.c1Mc2))
        return np.concatenate(parts) if parts else np.zeros(0)

    def constraint_jacobian(self, q: np.ndarray | None = None) -> np.ndarray:
        """Pinocchio's stacked constraint Jacobian ``Jc`` (rows x nv)."""
        if q is not None:
            self.update(q)
        if not self.constraint_models:  # a tree without closures: no rows (Pinocchio gives a 0 x 0 matrix)
            return np.zeros((0, self.nv))
        return pin.getConstraintsJacobian(self.model, self.data, self.constraint_models, self.constraint_datas).copy()

    def frame_placement(self, name: str) -> pin.SE3:
        """World placement of a declared frame at the last update."""
        return self.data.oMf[self.frame_ids[name]]

    def platform_placement(self, q: np.ndarray | None = None) -> pin.SE3:
        """World placement of the platform frame at ``q`` (or the last update)."""
        if q is not None:
            self.update(q, jacobians=False)
        return self.data.oMf[self.platform_frame_id]

    def platform_jacobian(self, reference: pin.ReferenceFrame = pin.LOCAL_WORLD_ALIGNED) -> np.ndarray:
        """Platform frame Jacobian (6 x nv, linear then angular) at the last update."""
        return pin.getFrameJacobian(self.model, self.data, self.platform_frame_id, reference).copy()

    def integrate(self, q: np.ndarray, dv: np.ndarray) -> np.ndarray:
        """``q (+) v``: Pinocchio's integration on the configuration manifold."""
        return pin.integrate(self.model, q, dv)

    def difference(self, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
        """``q1 (-) q0``: the tangent vector from ``q0`` to ``q1``."""
        return pin.difference(self.model, q0, q1)

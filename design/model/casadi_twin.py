"""The CasADi symbolic twin: the declared kinematic tree with CasADi ``SX``, symbolic in
the configuration ``q`` and in the continuous design parameters ``p``.

Generated from the same ``build`` as the Pinocchio model (the PyPI ``pin`` wheel has no
``pinocchio.casadi``). It provides, as CasADi functions of ``(q, p)``: the placement of
every joint and frame, the closure residual and constraint Jacobian with the conventions of
``pardesign.model.pinocchio_model``, and frame Jacobians (``LOCAL_WORLD_ALIGNED``: linear velocity
of the frame origin and angular velocity, world axes). Structural (integer) parameters are
fixed when the twin is generated. ``integrate`` is the retraction used by the symbolic
closure: ``q + dv`` for 1-DoF and universal joints, ``q (x) normalize(dv/2, 1)`` for the
unit quaternion of a spherical joint (first-order equal to Pinocchio's exponential map).
"""

from __future__ import annotations

from functools import cached_property
from typing import Mapping

import casadi as ca
import numpy as np

from pardesign.model import symbolic as sm
from pardesign.model.declaration import JOINT_KINDS, Builder, MechanismDeclaration
from pardesign.caching import ValueCache
from pardesign.model.kernel import symbolic_design, vee


def _quat_mul(a: ca.SX, b: ca.SX) -> ca.SX:
    """Product of quaternions stored (x, y, z, w)."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return ca.vertcat(aw * bv + bw * av + ca.cross(av, bv), aw * bw - ca.dot(av, bv))


class CasadiTwin:
    """Symbolic kinematics of a declaration. ``structural`` fixes integer parameters."""

    def __init__(self, declaration: MechanismDeclaration, structural: Mapping[str, float] | None = None):
        self.declaration = declaration
        self.parameters = declaration.continuous_parameters()
        self.p = ca.SX.sym("p", len(self.parameters))
        defaults = declaration.defaults()
        self.structural = {prm.name: float((structural or {}).get(prm.name, defaults[prm.name]))
                           for prm in declaration.parameters if prm.integer}
        values = self.design_values
        self.record = Builder()
        declaration.build(self.record, values)
        self.record.validate()
        self._layout()
        self.q = ca.SX.sym("q", self.nq)
        self._forward_kinematics()

    @property
    def design_values(self) -> dict[str, object]:
        """Design values of a symbolic build: entries of ``p`` and the structural numbers."""
        return symbolic_design(self.parameters, self.p, self.structural)

    # ---- structure -------------------------------------------------------------
    def _layout(self) -> None:
        self.idx_q: dict[str, int] = {}
        self.idx_v: dict[str, int] = {}
        iq = iv = 0
        for j in self.record.joints:
            self.idx_q[j.name], self.idx_v[j.name] = iq, iv
            iq += 4 if j.kind == "spherical" else JOINT_KINDS[j.kind]
            iv += JOINT_KINDS[j.kind]
        self.nq, self.nv = iq, iv

    def parameter_vector(self, design: Mapping[str, float]) -> np.ndarray:
        """The twin's ``p`` argument from a (resolved) design dictionary."""
        return np.array([float(design[prm.name]) for prm in self.parameters])

    @staticmethod
    def _R(x) -> ca.SX:
        return x if isinstance(x, ca.SX) else ca.SX(np.asarray(x, dtype=float))

    def _joint_motion(self, j) -> tuple[ca.SX, ca.SX]:
        """Rotation and translation of a joint's motion at the symbolic q."""
        i = self.idx_q[j.name]
        if j.kind == "revolute":
            return self._R(sm.rot_axis(sm.as_vector(j.axes[0]) * 1.0, self.q[i])), ca.SX.zeros(3)
        if j.kind == "prismatic":
            return ca.SX.eye(3), ca.SX(sm.as_vector(j.axes[0])) * self.q[i]
        if j.kind == "universal":
            R = ca.mtimes(self._R(sm.rot_axis(j.axes[0], self.q[i])), self._R(sm.rot_axis(j.axes[1], self.q[i + 1])))
            return R, ca.SX.zeros(3)
        qq = self.q[i : i + 4]
        return self._R(sm.quat_to_rot(qq[0], qq[1], qq[2], qq[3])), ca.SX.zeros(3)

    def _forward_kinematics(self) -> None:
        self.oMi: dict[str, tuple[ca.SX, ca.SX]] = {"universe": (ca.SX.eye(3), ca.SX.zeros(3))}
        # per joint, the world screw of each velocity coordinate: (angular, linear at the
        # joint origin, origin); a point p then moves at linear + angular x (p - origin)
        self.screws: dict[str, list[tuple[ca.SX, ca.SX, ca.SX]]] = {}
        for j in self.record.joints:
            Rp, tp = self.oMi[j.parent]
            Rj, tj = self._R(j.placement.rotation), self._R(j.placement.translation)
            Rm, tm = self._joint_motion(j)
            R0, t0 = ca.mtimes(Rp, Rj), tp + ca.mtimes(Rp, tj)
            self.oMi[j.name] = (ca.mtimes(R0, Rm), t0 + ca.mtimes(R0, tm))
            zero = ca.SX.zeros(3)
            if j.kind == "revolute":
                self.screws[j.name] = [(ca.mtimes(R0, self._R(sm.as_vector(j.axes[0]))), zero, t0)]
            elif j.kind == "prismatic":
                self.screws[j.name] = [(zero, ca.mtimes(R0, self._R(sm.as_vector(j.axes[0]))), t0)]
            elif j.kind == "universal":  # the first axis turns with the parent, the second with the child
                R1 = ca.mtimes(R0, self._R(sm.rot_axis(j.axes[0], self.q[self.idx_q[j.name]])))
                self.screws[j.name] = [(ca.mtimes(R0, self._R(j.axes[0])), zero, t0), (ca.mtimes(R1, self._R(j.axes[1])), zero, t0)]
            else:  # spherical: v is the angular velocity in the joint frame (the retraction q (x) dv)
                R = self.oMi[j.name][0]
                self.screws[j.name] = [(R[:, k], zero, t0) for k in range(3)]
        self.oMf: dict[str, tuple[ca.SX, ca.SX]] = {}
        for f in self.record.frames:
            R, t = self.oMi[f.joint]
            self.oMf[f.name] = (ca.mtimes(R, self._R(f.placement.rotation)), t + ca.mtimes(R, self._R(f.placement.translation)))

    # ---- tangent space ---------------------------------------------------------
    @cached_property
    def tangent_map(self) -> ca.SX:
        """``dq/dv`` (nq x nv) at the symbolic q."""
        T = ca.SX(self.nq, self.nv)  # structurally sparse (block diagonal), so Jacobians through it stay sparse
        for j in self.record.joints:
            iq, iv = self.idx_q[j.name], self.idx_v[j.name]
            if j.kind == "spherical":
                qq = self.q[iq : iq + 4]
                for k in range(3):
                    e = ca.SX.zeros(4)
                    e[k] = 0.5
                    T[iq : iq + 4, iv + k] = _quat_mul(qq, e)
            else:
                for k in range(JOINT_KINDS[j.kind]):
                    T[iq + k, iv + k] = 1
        return T

    def integrate_expr(self, q: ca.SX, dv: ca.SX) -> ca.SX:
        """The retraction ``q (+) dv`` (see the module docstring), for any q and dv."""
        parts = []
        for j in self.record.joints:
            iq, iv = self.idx_q[j.name], self.idx_v[j.name]
            if j.kind == "spherical":
                d = ca.vertcat(dv[iv : iv + 3] / 2, 1)
                parts.append(_quat_mul(q[iq : iq + 4], d / ca.norm_2(d)))
            else:
                k = JOINT_KINDS[j.kind]
                parts.append(q[iq : iq + k] + dv[iv : iv + k])
        return ca.vertcat(*parts)

    def frame_jacobian_expr(self, frame: str) -> ca.SX:
        """``LOCAL_WORLD_ALIGNED`` Jacobian (6 x nv) of a frame at the symbolic q, from
        the joint screws of its chain (a few operations per column; differentiating the
        placement would cost a pass over the whole forward kinematics per coordinate)."""
        t = self.oMf[frame][1]
        J = ca.SX(6, self.nv)
        parents = {j.name: j.parent for j in self.record.joints}
        joint = self.frame_specs[frame].joint
        while joint != "universe":
            for k, (w, v, o) in enumerate(self.screws[joint]):
                J[:, self.idx_v[joint] + k] = ca.vertcat(v + ca.cross(w, t - o), w)
            joint = parents[joint]
        return J

    @cached_property
    def frame_specs(self) -> dict:
        return {f.name: f for f in self.record.frames}

    # ---- closures --------------------------------------------------------------
    @cached_property
    def residual_expr(self) -> ca.SX:
        """Stacked closure residuals as an expression of ``(q, p)`` (Pinocchio's conventions)."""
        parts = []
        for c in self.record.closures:
            R1, t1 = self.oMf[c.frame1]
            R2, t2 = self.oMf[c.frame2]
            if c.kind == "point":
                parts.append(t1 - t2)
            else:
                R = ca.mtimes(R1.T, R2)
                parts.append(-ca.vertcat(ca.mtimes(R1.T, t2 - t1), vee(R)))
        return ca.vertcat(*parts) if parts else ca.SX.zeros(0)

    @cached_property
    def constraint_jacobian_expr(self) -> ca.SX:
        """Pinocchio's constraint Jacobian: ``J1 - J2`` (linear, world) for points and
        ``J1 - Ad(c1Mc2) J2`` (``LOCAL``) for welds."""
        rows = []
        for c in self.record.closures:
            J1, J2 = self.frame_jacobian_expr(c.frame1), self.frame_jacobian_expr(c.frame2)
            if c.kind == "point":
                rows.append(J1[:3, :] - J2[:3, :])
                continue
            R1, t1 = self.oMf[c.frame1]
            R2, t2 = self.oMf[c.frame2]

            def local(J: ca.SX, R: ca.SX) -> ca.SX:
                return ca.vertcat(ca.mtimes(R.T, J[:3, :]), ca.mtimes(R.T, J[3:, :]))

            L1, L2 = local(J1, R1), local(J2, R2)
            R12, t12 = ca.mtimes(R1.T, R2), ca.mtimes(R1.T, t2 - t1)
            lin = ca.mtimes(R12, L2[:3, :]) + ca.mtimes(ca.skew(t12), ca.mtimes(R12, L2[3:, :]))
            ang = ca.mtimes(R12, L2[3:, :])
            rows.append(L1 - ca.vertcat(lin, ang))
        return ca.vertcat(*rows)

    # ---- functions -------------------------------------------------------------
    @cached_property
    def placements(self) -> ca.Function:
        """(q, p) -> for every joint then frame, rotation (column-major) and translation."""
        outs = []
        for R, t in list(self.oMi.values())[1:] + list(self.oMf.values()):
            outs.append(ca.vertcat(ca.vec(R), t))
        return ca.Function("placements", [self.q, self.p], [ca.vertcat(*outs)])

    @cached_property
    def residual(self) -> ca.Function:
        """``(q, p) -> residual`` of the loop closures."""
        return ca.Function("closure_residual", [self.q, self.p], [self.residual_expr])

    @cached_property
    def constraint_jacobian(self) -> ca.Function:
        """``(q, p) -> Jc``, Pinocchio's stacked constraint Jacobian."""
        return ca.Function("constraint_jacobian", [self.q, self.p], [self.constraint_jacobian_expr])

    @cached_property
    def residual_jacobian(self) -> ca.Function:
        """Exact derivative of the residual along the tangent space (AD), (q, p) -> (m x nv)."""
        return ca.Function("residual_jacobian", [self.q, self.p], [ca.mtimes(ca.jacobian(self.residual_expr, self.q), self.tangent_map)])

    @cached_property
    def platform_jacobian(self) -> ca.Function:
        """``(q, p) -> J`` (6 x nv) of the platform frame, ``LOCAL_WORLD_ALIGNED``."""
        return ca.Function("platform_jacobian", [self.q, self.p], [self.frame_jacobian_expr(self.record.platform_frame)])

    @cached_property
    def platform_placement(self) -> ca.Function:
        """``(q, p) -> (R, t)`` of the platform frame in the world."""
        R, t = self.oMf[self.record.platform_frame]
        return ca.Function("platform_placement", [self.q, self.p], [R, t])

    @cached_property
    def explicit_actuated_ik(self) -> ca.Function | None:
        """``(x, p) -> qa`` from the declaration's closed-form actuated inverse kinematics
        (the fast path for indices over workspace grids), or None if it has none."""
        x = ca.SX.sym("x", self.declaration.task.dim)
        qa = self.declaration.explicit_actuated_ik([x[i] for i in range(x.shape[0])], self.design_values)
        if qa is None:
            return None
        return ca.Function("explicit_actuated_ik", [x, self.p], [ca.vertcat(*qa)], ["x", "p"], ["qa"])

    @cached_property
    def home_configuration(self) -> ca.Function | None:
        """``p -> q_home``: the declared home configuration (1-DoF joints at their ``home``
        values, the others neutral: Pinocchio's ``q_home``), or None when the declaration
        gives its own ``home_configuration`` (an import)."""
        if type(self.declaration).home_configuration is not MechanismDeclaration.home_configuration:
            return None
        q: list = []
        for j in self.record.joints:
            if j.kind == "spherical":
                q += [0.0, 0.0, 0.0, 1.0]  # the identity quaternion (x, y, z, w)
            elif JOINT_KINDS[j.kind] == 1:
                q.append(j.home)
            else:
                q += [0.0] * JOINT_KINDS[j.kind]
        return ca.Function("home_configuration", [self.p], [ca.vertcat(*q)])

    @cached_property
    def integrate(self) -> ca.Function:
        """``(q, dv) -> q'``: the retraction used by the symbolic closure."""
        dv = ca.SX.sym("dv", self.nv)
        return ca.Function("integrate", [self.q, dv], [self.integrate_expr(self.q, dv)])


_TWINS: ValueCache[CasadiTwin] = ValueCache()


def twin_of(declaration: MechanismDeclaration, structural: Mapping[str, float] | None = None) -> CasadiTwin:
    """The twin of ``declaration`` at the structural parameters ``structural``, shared by
    every declaration object of equal value (``pardesign.caching``)."""
    structural = dict(structural or {})
    return _TWINS.get(declaration.cache_key(structural), lambda: CasadiTwin(declaration, structural))

"""The virtual joint method with link compliance on the CasADi twin: the platform's 6x6
Cartesian compliance as an expression of the closed configuration ``q`` and the design
``p``, for the link-compliant stiffness indices of every index path that has ``q`` (the
generic path).

The elastic model is ``pardesign.analysis.stiffness``'s (the numpy VJM and MSA, which
this equals): rigid bodies except the declared flexible links (``elastic_links``), a 6-D
virtual spring at the tip of each (its beam compliance from ``pardesign.model.beams``,
straight or circular), actuator springs on the actuated coordinates, free passive
joints, rigid closures; a wrench ``w = (f, m)`` [N, N m] at the platform origin (world
axes) moves the platform by ``d = C w`` [m, rad].

Coordinates: ``e`` the elastic ones (actuated joints, then 6 per link: the tip twist,
world axes at the tip), ``u`` the passive joints. The closure rows ``A_e e + A_u u = 0``
and the platform twist ``d = J_e e + J_u u`` are linear in them (joint screws and the
tips' twists carried to each frame). Minimising the elastic energy ``1/2 e^T C_e^-1 e``
under the closure gives the saddle-point system in the multipliers ``lam`` and ``u``:

    [[-P, A_u], [A_u^T, 0]] [lam; u] = [-A_e C_e J_e^T w; J_u^T w],   P = A_e C_e A_e^T,

``e = C_e (J_e^T w - A_e^T lam)``, ``d = J_e e + J_u u``. ``P`` is singular where a
closure row is relieved by no elastic coordinate (the ankle's rigid sub-loops), so the
system is solved in its augmented form, exactly (not a penalty): with ``g = J_u^T w``,
``M = P + gamma A_u A_u^T`` (positive definite exactly when the saddle point is
nonsingular) and ``S = A_u^T M^-1 A_u``, ``u + gamma g = S^-1 (g + A_u^T M^-1 f)`` and
``lam = M^-1 (A_u (u + gamma g) - f)``; ``gamma = tr P / tr(A_u A_u^T)`` balances the
two terms. Closure rows that are redundant even with the links (over-constrained
mechanisms) are dropped first: the independent rows are chosen once, by a pivoted QR of
the rows at the home configuration (the redundancy is structural).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

import casadi as ca
import numpy as np
import scipy.linalg

from pardesign.errors import IndexSetupError
from pardesign.model import beams
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.elastic import tip_carries
from pardesign.model.kernel import actuator_stiffnesses, cholesky, cholesky_solve


def _vec(v: Any) -> ca.SX:
    return v if isinstance(v, ca.SX) else ca.SX(np.asarray(v, dtype=float).reshape(-1, 1) if np.ndim(v) else v)


def _mat(v: Any) -> ca.SX:
    return v if isinstance(v, ca.SX) else ca.SX(np.asarray(v, dtype=float))


def _transport(arm: ca.SX) -> ca.SX:
    """Twist at point b from the world-aligned twist at point a, ``arm = p_b - p_a``."""
    return ca.vertcat(ca.horzcat(ca.SX.eye(3), -ca.skew(arm)), ca.horzcat(ca.SX.zeros(3, 3), ca.SX.eye(3)))


def _normalize(v: ca.SX) -> ca.SX:
    return v / ca.norm_2(v)


@dataclass
class _Beam:
    tip: ca.SX  # world tip point [m]
    frame: ca.SX  # tip frame (columns, world)
    compliance: ca.SX  # 6x6 in the tip frame


class LinkCompliance:
    """The platform compliance ``C(q, p)`` (6x6) of a declaration's elastic model on the twin."""

    def __init__(self, twin: CasadiTwin, home_q: np.ndarray, design: Mapping[str, float]):
        self.twin = twin
        decl = twin.declaration
        record = twin.record
        try:
            self.links = list(decl.elastic_links(twin.design_values))  # type: ignore[arg-type]  # symbols, by design
        except (TypeError, ValueError, RuntimeError, NotImplementedError) as e:
            raise IndexSetupError(f"{decl.name}: elastic_links(p) must be written with pardesign.model.symbolic (it runs on "
                                  f"CasADi symbols for the link-compliant indices): {e}") from None
        if not self.links:
            raise IndexSetupError(f"{decl.name} declares no elastic links: the link-compliant stiffness is the actuator-spring "
                                  "model (use stiffness_min, stiffness_isotropy)")
        self.joints = {j.name: j for j in record.joints}
        self.frames = {f.name: f for f in record.frames}
        for link in self.links:
            kind, _, name = link.tip.partition(":")
            if link.joint not in self.joints or kind not in ("joint", "frame") or \
                    name not in (self.joints if kind == "joint" else self.frames):
                raise IndexSetupError(f"{decl.name}: elastic link {link.joint} -> {link.tip!r} names no joint or frame")
            if link.kind not in ("straight", "arc", "matrix"):
                raise IndexSetupError(f"{decl.name}: elastic link kind {link.kind!r} must be straight, arc or matrix")
            numbers = [link.radius, *link.center, link.section.area, link.section.Iy, link.section.Iz, link.section.J]
            if any(not isinstance(v, ca.SX) and not np.isfinite(float(v)) for v in numbers):
                # float() of a CasADi symbol is NaN, silently: the declaration cast a design parameter
                raise IndexSetupError(f"{decl.name}: elastic link {link.joint} -> {link.tip} has a NaN dimension: its "
                                      "elastic_links(p) turned a design parameter into a float (keep it symbolic)")
        self.actuated = [j.name for j in record.joints if j.actuated]
        self.k_act = actuator_stiffnesses(decl, len(self.actuated))
        self._anchors()
        self.beams = [self._beam(link) for link in self.links]
        A, J = self._rows()
        self.rows = self._independent_rows(A, home_q, design)
        self.A, self.J = A[self.rows, :], J

    # ---- geometry ----------------------------------------------------------------
    def _axis(self, joint: str) -> ca.SX:
        R = self.twin.oMi[joint][0]
        return _normalize(ca.mtimes(R, _vec(self.joints[joint].axes[0])))

    def _anchors(self) -> None:
        """Where each beam starts and ends: joint origins, or for an arc the points of
        its joints' axes at the arc radius from its centre (the unit sphere of the SPM)."""
        self.anchor = {n: self.twin.oMi[n][1] for n in self.joints}
        for link in self.links:
            if link.kind == "arc":
                c = _vec(link.center)
                self.anchor[link.joint] = c + link.radius * self._axis(link.joint)
                kind, _, name = link.tip.partition(":")
                if kind == "joint":
                    self.anchor[name] = c + link.radius * self._axis(name)

    def _tip_point(self, link) -> ca.SX:
        kind, _, name = link.tip.partition(":")
        return self.anchor[name] if kind == "joint" else self.twin.oMf[name][1]

    def _beam(self, link) -> _Beam:
        root, tip = self.anchor[link.joint], self._tip_point(link)
        if link.kind == "matrix":
            return _Beam(tip, self.twin.oMi[link.joint][0], _mat(link.compliance))
        if link.kind == "straight":
            x = _normalize(tip - root)
            # the numpy model's section axes: helper z unless the beam is near it (then x);
            # only a non-circular section feels the choice
            helper = ca.if_else(ca.fabs(x[2]) < 0.9, ca.DM([0.0, 0.0, 1.0]), ca.DM([1.0, 0.0, 0.0]))
            y = _normalize(ca.cross(helper, x))
            C = beams.straight_compliance_expr(ca.norm_2(tip - root), link.section, link.material)
            return _Beam(tip, ca.horzcat(x, y, ca.cross(x, y)), _mat(C))
        c = _vec(link.center)
        r_hat, t_hat = _normalize(root - c), _normalize(tip - c)
        cos_angle = ca.dot(r_hat, t_hat)
        angle = ca.acos(cos_angle)
        y = _normalize(t_hat - cos_angle * r_hat)
        local = ca.horzcat(r_hat, y, ca.cross(r_hat, y))  # arc frame: the root on x
        _, F = beams.arc_tip_frame_expr(link.radius, angle)
        C = beams.arc_compliance_expr(link.radius, angle, link.section, link.material)
        return _Beam(tip, ca.mtimes(local, _mat(F)), _mat(C))

    def _downstream(self, link, frame: str) -> bool:
        """Does the link's tip carry ``frame`` in the kinematic tree? (as the numpy VJM)"""
        return tip_carries(link, frame, self.frames, self.joints)

    def _frame_columns(self, frame: str) -> ca.SX:
        """World-aligned twist (6 x (nv + 6 links)) of a frame per joint velocity and tip twist."""
        twin = self.twin
        p_f = twin.oMf[frame][1]
        blocks = [twin.frame_jacobian_expr(frame)]
        for link, beam in zip(self.links, self.beams):
            if self._downstream(link, frame):
                R = beam.frame
                blocks.append(ca.vertcat(ca.horzcat(R, -ca.mtimes(ca.skew(p_f - beam.tip), R)), ca.horzcat(ca.SX.zeros(3, 3), R)))
            else:
                blocks.append(ca.SX(6, 6))
        return ca.horzcat(*blocks)

    def _rows(self) -> tuple[ca.SX, ca.SX]:
        rows = []
        for c in self.twin.record.closures:
            J1, J2 = self._frame_columns(c.frame1), self._frame_columns(c.frame2)
            if c.kind == "point":
                rows.append(J1[:3, :] - J2[:3, :])
            else:
                arm = self.twin.oMf[c.frame1][1] - self.twin.oMf[c.frame2][1]
                rows.append(J1 - ca.mtimes(_transport(arm), J2))
        ncols = self.twin.nv + 6 * len(self.links)
        A = ca.vertcat(*rows) if rows else ca.SX(0, ncols)
        return A, self._frame_columns(self.twin.record.platform_frame)

    def _independent_rows(self, A: ca.SX, home_q: np.ndarray, design: Mapping[str, float]) -> list[int]:
        """Closure rows independent at home (pivoted QR of A^T): redundant ones are
        dropped, so that the multipliers are unique."""
        if A.shape[0] == 0:
            return []
        p = self.twin.parameter_vector(design)
        A_home = np.asarray(ca.Function("A", [self.twin.q, self.twin.p], [A])(home_q, p))
        _, R, piv = scipy.linalg.qr(A_home.T, pivoting=True, mode="economic")
        d = np.abs(np.diag(R))
        rank = int(np.sum(d > 1e-9 * d.max())) if d.size and d.max() > 0 else 0
        return sorted(int(i) for i in piv[:rank])

    # ---- the compliance ------------------------------------------------------------
    def compliance_expr(self) -> ca.SX:
        """``C`` (6x6, (translation; rotation) per (force; moment), world axes at the
        platform origin) as an expression of ``twin.q`` and ``twin.p``."""
        twin = self.twin
        nv = twin.nv
        act = [twin.idx_v[n] for n in self.actuated]
        elastic = act + list(range(nv, nv + 6 * len(self.links)))
        passive = [i for i in range(nv) if i not in act]
        compliances = [1.0 / k if k < np.inf else 0.0 for k in self.k_act]
        Ce = ca.diagcat(ca.diag(ca.DM(compliances)), *[b.compliance for b in self.beams])
        A_e, A_u = self.A[:, elastic], self.A[:, passive]
        J_e, J_u = self.J[:, elastic], self.J[:, passive]
        CeJ = ca.mtimes(Ce, J_e.T)  # n_e x 6
        f = -ca.mtimes(A_e, CeJ)  # r x 6: the first right-hand side per unit wrench
        g = J_u.T  # n_u x 6
        P = ca.mtimes([A_e, Ce, A_e.T])
        if A_u.shape[1]:
            gamma = ca.trace(P) / ca.trace(ca.mtimes(A_u, A_u.T))
            M = cholesky(P + gamma * ca.mtimes(A_u, A_u.T))
            Y = cholesky_solve(M, A_u)
            Xf = cholesky_solve(M, f)
            S = cholesky(ca.mtimes(A_u.T, Y))
            V = cholesky_solve(S, g + ca.mtimes(A_u.T, Xf))  # u + gamma g
            U = V - gamma * g
            lam = ca.mtimes(Y, V) - Xf
        else:
            U = ca.SX(0, 6)
            lam = cholesky_solve(cholesky(P), -f) if P.shape[0] else ca.SX(0, 6)
        E = CeJ - ca.mtimes([Ce, A_e.T, lam])  # elastic deflections per unit wrench
        C = ca.mtimes(J_e, E) + ca.mtimes(J_u, U)
        return (C + C.T) / 2

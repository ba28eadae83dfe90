"""Closed-chain inverse dynamics in the CasADi twin, symbolic in the design parameters.

A second formulation, independent of Pinocchio's RNEA and multipliers: Kane's equations
(the principle of virtual work with the inertia forces of every body, as Staicu's
paper does) on the twin's kinematics.

- For each body b (mass m, centre of mass c, inertia I_c about it, all expressions of p):
  the world centre ``c_w(q)``, its Jacobian ``Jv_b`` and the angular Jacobian ``Jw_b``;
  accelerations ``Jv_b a + (d/dt Jv_b) v`` and ``Jw_b a + (d/dt Jw_b) v``, the time
  derivatives by automatic differentiation along the retraction ``q (+) eps v``.
- Generalised inertia and gravity force ``h = sum_b Jv_b^T m (a_c - g) +
  Jw_b^T (I_w alpha + omega x I_w omega)`` (= M a + C v + G).
- Admissible motions: ``v = N_x x_dot`` with ``N_x`` the least-squares solution of
  ``[Jc; P] N_x = [0; E]`` (full column rank away from type-I singularities, also for
  over-constrained ``Jc``); the inverse Jacobian is the actuated rows of ``N_x``.
- Virtual work: ``J^-T tau_a = N_x^T h``, solved for the minimum-norm ``tau_a``
  (unique unless the actuation is redundant).

``motion(q, x, xd, xdd, p)`` gives ``v`` and ``a`` from a task trajectory sample the same
way as ``pardesign.analysis.dynamics`` but with exact (AD) drift terms. ``inverse_dynamics_function``
chains closure (``fast_newton`` from a guess), motion and forces into one function of a
sample, ready to be mapped over a trajectory and compiled.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any

import casadi as ca

from pardesign.kinematics.symbolic_closure import gauss_newton_step_function, inverse_kinematics_function, task_residual
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.mechanism import task_rate_map_expr
from pardesign.model.kernel import angular_jacobian, cholesky, cholesky_solve, spd_solve

CLOSURE_TOLERANCE = 1e-11  # [m or rad]: stop Newton once the residual is below this
GAUSS_NEWTON_STEPS = 4  # closure steps of over-constrained mechanisms (quadratic: zero residual)


class DynamicsTwin:
    """Closed-chain inverse dynamics on the CasADi twin (Kane's equations), symbolic in the design."""
    def __init__(self, twin: CasadiTwin):
        self.twin = twin
        self.decl = twin.declaration
        nv = twin.nv
        self.v = ca.SX.sym("v", nv)
        self.a = ca.SX.sym("a", nv)
        self.x = ca.SX.sym("x", self.decl.task.dim)
        self._eps = ca.SX.sym("eps")
        self._q_eps = twin.integrate_expr(twin.q, self._eps * self.v)
        self.actuated = [twin.idx_v[j.name] for j in twin.record.joints if j.actuated]

    def _rate(self, expr: ca.SX) -> ca.SX:
        """d/dt of an expression of q along the velocity v (AD along the retraction)."""
        moved = ca.substitute(expr, self.twin.q, self._q_eps)
        return ca.substitute(ca.jacobian(moved, self._eps), self._eps, 0)

    def _angular_jacobian(self, R: ca.SX) -> ca.SX:
        return angular_jacobian(R, self.twin.q, self.twin.tangent_map)

    @cached_property
    def _bodies(self) -> list[tuple]:
        twin = self.twin
        out = []
        for b in twin.record.bodies:
            R, t = twin.oMi[b.joint]
            com = twin._R(b.com)
            c_w = t + ca.mtimes(R, com)
            Jv = ca.mtimes(ca.jacobian(c_w, twin.q), twin.tangent_map)
            Jw = self._angular_jacobian(R)
            I_w = ca.mtimes([R, twin._R(b.inertia), R.T])
            out.append((b.mass, c_w, Jv, Jw, I_w))
        return out

    @cached_property
    def generalized_force_expr(self) -> ca.SX:
        """``M a + C v + G`` by Kane's equations (nv)."""
        g = ca.DM(self.decl.gravity)
        h = ca.SX.zeros(self.twin.nv)
        for m, _, Jv, Jw, I_w in self._bodies:
            acc = ca.mtimes(Jv, self.a) + self._rate(ca.mtimes(Jv, self.v))
            w = ca.mtimes(Jw, self.v)
            alpha = ca.mtimes(Jw, self.a) + self._rate(w)
            h += ca.mtimes(Jv.T, m * (acc - g)) + ca.mtimes(Jw.T, ca.mtimes(I_w, alpha) + ca.cross(w, ca.mtimes(I_w, w)))
        return h

    @cached_property
    def energy_expr(self) -> tuple[ca.SX, ca.SX]:
        """Kinetic and potential energies [J]."""
        T, V = ca.SX(0), ca.SX(0)
        for m, c_w, Jv, Jw, I_w in self._bodies:
            vel, w = ca.mtimes(Jv, self.v), ca.mtimes(Jw, self.v)
            T += 0.5 * m * ca.dot(vel, vel) + 0.5 * ca.dot(w, ca.mtimes(I_w, w))
            V += -m * ca.dot(ca.DM(self.decl.gravity), c_w)
        return T, V

    @cached_property
    def _platform_rows(self) -> ca.SX:
        frame = self.twin.record.platform_frame
        return self.decl.task.motion_jacobian(self.twin.frame_jacobian_expr(frame), self.twin.oMf[frame][0])

    def _E(self) -> ca.SX:
        values = self.twin.design_values
        values.update(self.twin.structural)
        return task_rate_map_expr(self.decl, self.x, values)

    @cached_property
    def _least_squares(self) -> tuple[ca.SX, list, int]:
        """``A = [Jc; P]``, the Cholesky factor of ``A^T A`` and the number of closure rows:
        least-squares solutions of ``A y = b`` are ``(A^T A)^-1 A^T b`` with one factorisation."""
        A = ca.vertcat(self.twin.constraint_jacobian_expr, self._platform_rows)
        return A, cholesky(ca.mtimes(A.T, A)), self.twin.constraint_jacobian_expr.shape[0]

    @cached_property
    def task_velocity_map(self) -> ca.SX:
        """``N_x`` (nv x n): joint velocities per task rate, at (q, x)."""
        A, L, m = self._least_squares
        return cholesky_solve(L, ca.mtimes(A[m:, :].T, self._E()))

    def _forces(self, v: ca.SX, a: ca.SX) -> ca.SX:
        Nx = self.task_velocity_map
        Jinv = ca.vertcat(*[Nx[i, :] for i in self.actuated])
        h = ca.substitute(self.generalized_force_expr, ca.vertcat(self.v, self.a), ca.vertcat(v, a))
        return ca.mtimes(Jinv, spd_solve(ca.mtimes(Jinv.T, Jinv), ca.mtimes(Nx.T, h)))

    @cached_property
    def sample_function(self) -> ca.Function:
        """``(q, x, xd, xdd, p) -> (v, a, tau_a)`` at a closed configuration."""
        xd, xdd = ca.SX.sym("xd", self.decl.task.dim), ca.SX.sym("xdd", self.decl.task.dim)
        Jc, P = self.twin.constraint_jacobian_expr, self._platform_rows
        A, L, m = self._least_squares
        E = self._E()
        v = ca.mtimes(self.task_velocity_map, xd)
        drift_c = ca.substitute(self._rate(ca.mtimes(Jc, self.v)), self.v, v)
        drift_p = ca.substitute(self._rate(ca.mtimes(P, self.v)), self.v, v)
        E_dot_xd = ca.mtimes(ca.jacobian(ca.mtimes(E, xd), self.x), xd)
        a = cholesky_solve(L, ca.mtimes(A.T, ca.vertcat(-drift_c, ca.mtimes(E, xdd) + E_dot_xd - drift_p)))
        return ca.Function("sample_dynamics", [self.twin.q, self.x, xd, xdd, self.twin.p], [v, a, self._forces(v, a)],
                           ["q", "x", "xd", "xdd", "p"], ["v", "a", "tau"], {"cse": True})

    @cached_property
    def motion_function(self) -> ca.Function:
        """``(q, x, xd, xdd, p) -> (v, a)``."""
        f = self.sample_function
        inputs = f.mx_in()
        return ca.Function("motion", inputs, f.call(inputs)[:2], ["q", "x", "xd", "xdd", "p"], ["v", "a"])

    @cached_property
    def actuator_force_function(self) -> ca.Function:
        """``(q, x, v, a, p) -> tau_a`` by virtual work (minimum norm if redundant)."""
        return ca.Function("actuator_forces", [self.twin.q, self.x, self.v, self.a, self.twin.p], [self._forces(self.v, self.a)],
                           ["q", "x", "v", "a", "p"], ["tau"])

    @cached_property
    def energy_function(self) -> ca.Function:
        """``(q, v, p) -> (T, V)``: kinetic and potential energies [J]."""
        T, V = self.energy_expr
        return ca.Function("energy", [self.twin.q, self.v, self.twin.p], [T, V], ["q", "v", "p"], ["T", "V"])

    @cached_property
    def _gauss_newton_step(self) -> ca.Function:
        return gauss_newton_step_function(self.twin)

    @cached_property
    def inverse_dynamics_function(self) -> ca.Function:
        """``(x, xd, xdd, q0, p) -> (tau_a, q, residual)`` for one trajectory sample:
        closure from the guess ``q0``, motion, virtual work. Square closures (as many
        equations as joint coordinates) use the ``fast_newton`` rootfinder; over-constrained
        ones ``GAUSS_NEWTON_STEPS`` Gauss-Newton steps, cheaper than Newton on the
        stationarity ``G^T g = 0`` (which needs second derivatives). The residual after the
        closure is returned so that callers can reject a sample that did not converge."""
        n, nq = self.decl.task.dim, self.twin.nq
        x, xd, xdd = ca.MX.sym("x", n), ca.MX.sym("xd", n), ca.MX.sym("xdd", n)
        q0, p = ca.MX.sym("q0", nq), ca.MX.sym("p", self.twin.p.shape[0])
        rows = self.twin.residual_expr.shape[0] + 3
        if rows == self.twin.nv:
            q, res = inverse_kinematics_function(self.twin, CLOSURE_TOLERANCE)(x, p, q0)
        else:
            q = q0
            for _ in range(GAUSS_NEWTON_STEPS):
                q, _ = self._gauss_newton_step(q, x, p)
            _, res = self._gauss_newton_step(q, x, p)
        _, _, tau = self.sample_function(q, x, xd, xdd, p)
        return ca.Function("closed_chain_id", [x, xd, xdd, q0, p], [tau, q, res], ["x", "xd", "xdd", "q0", "p"], ["tau", "q", "residual"])

"""Loop closure in the CasADi twin, differentiable in the design parameters.

``casadi.rootfinder`` with the ``fast_newton`` plugin (code-generable; its derivatives
come from the implicit function theorem). The unknown is a tangent increment ``dv`` from a
guess ``q0``, ``q = integrate(q0, dv)``. The stacked residual ``g(dv)`` (closure residual
and task residual) has more rows than unknowns for over-constrained mechanisms, so the
square system solved is the Gauss-Newton stationarity ``G^T g = 0`` with ``G = dg/dv``
(when ``g`` has as many rows as unknowns, ``g = 0`` itself);
at a closed, non-singular solution ``G`` has full column rank (no type-I singularity), so
the root is regular. Every function also returns the max-norm of ``g`` at the root so that
callers can reject a stationary point that is not a solution.

Task residual: ``vee(skew(R*^T R))`` [rad] for orientation tasks (zero iff the rotation
error is zero, for errors below pi), ``p - p*`` [m] for translation tasks.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from pardesign.codegen import BufferedCall
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.pinocchio_model import PinocchioModel
from pardesign.model.kernel import NormalEquations, cholesky, cholesky_solve, spd_solve


MAX_STEP = 0.25
"""Longest step [rad or m, max-norm over the joints] of one chord closure step."""


def task_residual(twin: CasadiTwin, q: ca.SX, x: ca.SX) -> ca.SX:
    """Task residual of the twin at ``q`` for task coordinates ``x``: rotation error [rad] or position error [m]."""
    R, t = twin.platform_placement(q, twin.p)
    Rs, ts = _targets(twin, x)
    return twin.declaration.task.spec.symbolic_residual(R, t, Rs, ts, twin.declaration.task.dim)


def _targets(twin: CasadiTwin, x: ca.SX) -> tuple[ca.SX | None, ca.SX | None]:
    """The target rotation and position of task coordinates ``x`` (``None`` where the task kind uses none)."""
    decl, spec = twin.declaration, twin.declaration.task.spec
    xs = [x[i] for i in range(x.shape[0])]
    Rs = ca.SX(decl.task_rotation(xs, twin.design_values)) if spec.uses_rotation else None
    ts = ca.SX(decl.task_position(xs, twin.design_values)) if spec.uses_position else None
    return Rs, ts


def _solver(name: str, unknown: ca.SX, g: ca.SX, params: list[ca.SX], abstol: float = 1e-13) -> ca.Function:
    if g.shape[0] == unknown.shape[0]:  # square (not over-constrained): Newton on g itself
        F = ca.Function(f"{name}_residual", [unknown, ca.vertcat(*params)], [g])
        return ca.rootfinder(name, "fast_newton", F, {"abstol": abstol, "max_iter": 60, "error_on_fail": False})
    G = ca.jacobian(g, unknown)
    F = ca.Function(f"{name}_stationarity", [unknown, ca.vertcat(*params)], [ca.mtimes(G.T, g)])
    return ca.rootfinder(name, "fast_newton", F, {"abstol": abstol, "max_iter": 60, "error_on_fail": False})


def inverse_kinematics_function(twin: CasadiTwin, abstol: float = 1e-13) -> ca.Function:
    """``(x, p, q0) -> (q, residual)``: the closed configuration with the platform at
    task coordinates ``x``, found by Newton from ``q0``; differentiable in ``x`` and ``p``."""
    n = twin.declaration.task.dim
    x = ca.SX.sym("x", n)
    q0 = ca.SX.sym("q0", twin.nq)
    dv = ca.SX.sym("dv", twin.nv)
    q = twin.integrate_expr(q0, dv)
    g = ca.vertcat(twin.residual(q, twin.p), task_residual(twin, q, x))
    rf = _solver("ik_rootfinder", dv, g, [x, twin.p, q0], abstol)
    xm, pm_, q0m = ca.MX.sym("x", n), ca.MX.sym("p", twin.p.shape[0]), ca.MX.sym("q0", twin.nq)
    dv_star = rf(ca.MX.zeros(twin.nv), ca.vertcat(xm, pm_, q0m))
    q_star = twin.integrate(q0m, dv_star)
    g_fun = ca.Function("g", [dv, x, twin.p, q0], [g])
    res = ca.mmax(ca.fabs(g_fun(dv_star, xm, pm_, q0m)))
    return ca.Function("inverse_kinematics", [xm, pm_, q0m], [q_star, res], ["x", "p", "q0"], ["q", "residual"])


def forward_kinematics_function(twin: CasadiTwin, model: PinocchioModel) -> ca.Function:
    """``(qa, p, q0) -> (q, residual)``: the closed configuration with the actuated joints
    at ``qa``, passive joints found by Newton from ``q0``; differentiable in ``qa`` and ``p``.
    ``model`` gives the actuated index sets (they do not depend on the design)."""
    act_q, pas_v = model.actuated_q, model.passive_v
    qa = ca.SX.sym("qa", len(act_q))
    q0 = ca.SX.sym("q0", twin.nq)
    du = ca.SX.sym("du", len(pas_v))
    dv = ca.SX.zeros(twin.nv)
    for k, i in enumerate(pas_v):
        dv[int(i)] = du[k]
    q_base = ca.SX(q0)
    for k, i in enumerate(act_q):
        q_base[int(i)] = qa[k]
    q = twin.integrate_expr(q_base, dv)
    g = twin.residual(q, twin.p)
    rf = _solver("fk_rootfinder", du, g, [qa, twin.p, q0])
    qam, pm_, q0m = ca.MX.sym("qa", len(act_q)), ca.MX.sym("p", twin.p.shape[0]), ca.MX.sym("q0", twin.nq)
    du_star = rf(ca.MX.zeros(len(pas_v)), ca.vertcat(qam, pm_, q0m))
    q_fun = ca.Function("q_of", [du, qa, q0], [q])
    g_fun = ca.Function("g", [du, qa, twin.p, q0], [g])
    q_star = q_fun(du_star, qam, q0m)
    res = ca.mmax(ca.fabs(g_fun(du_star, qam, pm_, q0m)))
    return ca.Function("forward_kinematics", [qam, pm_, q0m], [q_star, res], ["qa", "p", "q0"], ["q", "residual"])


def actuated_ik_function(twin: CasadiTwin, model: PinocchioModel) -> ca.Function:
    """``(x, p, q0) -> qa``: actuated coordinates of pose ``x``; with ``casadi.jacobian``
    its derivative in ``x`` is the inverse Jacobian and in ``p`` the design sensitivity."""
    ik = inverse_kinematics_function(twin)
    x, p, q0 = ca.MX.sym("x", twin.declaration.task.dim), ca.MX.sym("p", twin.p.shape[0]), ca.MX.sym("q0", twin.nq)
    q = ik(x, p, q0)[0]
    return ca.Function("actuated_ik", [x, p, q0], [ca.vertcat(*[q[int(i)] for i in model.actuated_q])], ["x", "p", "q0"], ["qa"])


def _home_and_residual(twin: CasadiTwin, home: ca.Function) -> BufferedCall:
    """``p -> (q_home, residual(q_home, p))`` in one buffered call (once per twin), ``home``
    its ``home_configuration``."""
    call = twin.__dict__.get("_home_and_residual")
    if call is None:
        q = home(twin.p)
        call = BufferedCall(ca.Function("home_and_residual", [twin.p], [q, twin.residual(q, twin.p)]))
        twin.__dict__["_home_and_residual"] = call
    return call


CLOSED_HOME_MEMO = 64
"""Design vectors whose closed home a twin remembers (the latest ones)."""

_NOT_SEEN = np.empty(0)  # marks a design vector the memo does not hold (None means: does not close)


def closed_home(twin: CasadiTwin, p: np.ndarray) -> np.ndarray | None:
    """The declared home configuration at design vector ``p`` on the twin, if it is finite
    and closes (residual at most ``closure.HOME_TOL``); None where it does not, or where
    the declaration gives its own home configuration (an import): the callers then build
    the numeric model, which assembles it or says why not. No model is built here, so a
    map can look at every design's home this way."""
    from pardesign.kinematics.closure import HOME_TOL

    home = twin.home_configuration
    if home is None:
        return None
    p = np.asarray(p, dtype=float).ravel()
    # a map's path check and mode check both look at each design's home: computed once
    memo: dict[bytes, np.ndarray | None] = twin.__dict__.setdefault("_closed_homes", {})
    key = p.tobytes()
    found = memo.get(key, _NOT_SEEN)  # one lookup: another thread may clear the memo meanwhile
    if found is _NOT_SEEN:
        with np.errstate(all="ignore"):
            q, r = (a.ravel(order="F") for a in _home_and_residual(twin, home)(p))
        closes = np.all(np.isfinite(q)) and np.all(np.isfinite(r)) and (r.size == 0 or np.abs(r).max() <= HOME_TOL)
        found = q if closes else None
        if len(memo) >= CLOSED_HOME_MEMO:
            memo.clear()
        memo[key] = found
    return None if found is None else found.copy()


def as_array(x) -> np.ndarray:
    return np.asarray(ca.DM(x)).reshape(-1)


def gauss_newton_step_function(twin: CasadiTwin) -> ca.Function:
    """``(q, x, p) -> (q_next, residual)``: one Gauss-Newton step on the closure and task
    residual ``g`` (``dv = -(G^T G)^-1 G^T g``, ``G = dg/dv`` at ``q``, over-constrained
    closures included), and the max-norm of ``g`` before the step."""
    x = ca.SX.sym("x", twin.declaration.task.dim)
    dv = ca.SX.sym("dv", twin.nv)
    q = twin.integrate_expr(twin.q, dv)
    g = ca.vertcat(twin.residual(q, twin.p), task_residual(twin, q, x))
    G = ca.substitute(ca.jacobian(g, dv), dv, ca.SX.zeros(twin.nv))
    g0 = ca.substitute(g, dv, ca.SX.zeros(twin.nv))
    step = -spd_solve(ca.mtimes(G.T, G), ca.mtimes(G.T, g0))
    return ca.Function("gauss_newton_step", [twin.q, x, twin.p], [twin.integrate_expr(twin.q, step), ca.mmax(ca.fabs(g0))],
                       {"cse": True})


def closure_and_task_jacobian(twin: CasadiTwin, x: ca.SX) -> ca.SX:
    """``d/dv`` of the closure and task residual at ``twin.q``: the closure rows from the
    joint screws (Pinocchio's constraint Jacobian: the residual's derivative on the
    closed set, and the Jacobian Pinocchio's own closure iterates with), the task rows
    from the platform frame's screw Jacobian (``task_jacobian``)."""
    return ca.vertcat(twin.constraint_jacobian_expr, task_jacobian(twin, x))


def task_jacobian(twin: CasadiTwin, x: ca.SX) -> ca.SX:
    """``d/dv`` of ``task_residual`` at ``twin.q``, exact at every ``q``: from the
    platform's ``LOCAL_WORLD_ALIGNED`` Jacobian ``[v; w]``, the position rows are ``v``
    and the rotation error ``vee(Rs^T R)`` moves by ``(tr(A) I - A^T) R^T w / 2`` with
    ``A = Rs^T R`` (from ``dR = [w] R``; a third of the operations of differentiating
    the placement)."""
    J = twin.frame_jacobian_expr(twin.record.platform_frame)
    R, _ = twin.oMf[twin.record.platform_frame]
    Rs, _ = _targets(twin, x)
    return twin.declaration.task.spec.symbolic_jacobian(J, R, Rs, twin.declaration.task.dim)


def chord_closure_function(twin: CasadiTwin, chord_steps: int = 3) -> ca.Function:
    """``(q, x, p) -> (q_next, residual)``: one Gauss-Newton step on the closure and task
    residual, then ``chord_steps`` chord steps that reuse its Jacobian and Cholesky factor
    (each costs a residual and two triangular solves, not a Jacobian: the Newton-Shamanskii
    scheme, linearly convergent at a rate of the size of the first correction), and the
    max-norm of the residual at ``q_next``."""
    x = ca.SX.sym("x", twin.declaration.task.dim)

    def residual(q: ca.SX) -> ca.SX:
        return ca.vertcat(twin.residual(q, twin.p), task_residual(twin, q, x))

    normal = NormalEquations(closure_and_task_jacobian(twin, x))
    q = twin.q
    for _ in range(1 + chord_steps):
        step = -normal.solve(residual(q), refine=False)
        # a step longer than MAX_STEP (near a type-I singularity, where the Jacobian is
        # nearly singular and the step huge) is shortened to it: the closure then walks to
        # the solution on its branch instead of jumping turns away; steps below it (every
        # step of a converging closure) are taken as they are
        q = twin.integrate_expr(q, step * ca.fmin(1, MAX_STEP / ca.fmax(ca.mmax(ca.fabs(step)), 1e-300)))
    return ca.Function("chord_closure", [twin.q, x, twin.p], [q, ca.mmax(ca.fabs(residual(q)))], {"cse": True})

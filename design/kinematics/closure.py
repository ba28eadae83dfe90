"""Numeric loop closure on the Lie group: assembly, inverse and forward kinematics.

Gauss-Newton on ``q = integrate(q, dv)`` with minimum-norm SVD least-squares steps (the
constraint Jacobians of over-constrained mechanisms are rank-deficient by design) and a
backtracking line search. The stacked residual is the closure residual (see
``pardesign.model.pinocchio_model``) and, for inverse kinematics, the task residual: the rotation
error ``log3(R*^T R)`` [rad] for orientation tasks or the position error ``p - p*`` [m]
for translation tasks. Convergence: max-norm of the residual below ``tol`` (1e-10 by
default). A solve that cannot decrease its residual is reported ``unreachable`` (a
least-squares minimum with non-zero residual); one that runs out of iterations, ``not
converged``. Both raise ``ClosureError``; nothing unconverged is returned.

Poses far from the start are reached by continuation: a straight path in task (or
actuator) coordinates from the home pose, in steps of at most ``step`` [rad or m], each
solve warm-started from the last, so that a path stays on the home assembly branch.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, Sequence

import numpy as np
import pinocchio as pin

from pardesign.errors import ClosureError, DeclarationError, PoseError
from pardesign.model.declaration import cone_margin
from pardesign.model.mechanism import Mechanism

TOL = 1e-10
"""Default convergence tolerance on the max-norm of the residual [m or rad]."""


@dataclass
class ClosureResult:
    """A closed configuration and how it was found."""

    q: np.ndarray
    residual: float  # max-norm of the final stacked residual [m or rad]
    iterations: int  # Gauss-Newton iterations, summed over continuation steps
    pose: np.ndarray = field(default_factory=lambda: np.zeros(0))  # task coordinates


class _Target(NamedTuple):
    """The platform's target rotation and position (what the task uses, else None)."""

    rotation: np.ndarray | None
    position: np.ndarray | None


def _target(mech: Mechanism, x_target: np.ndarray) -> _Target:
    """The ``_Target`` of task coordinates ``x_target``: fixed during a solve, so computed
    once for it (not at every iteration)."""
    spec = mech.task.spec
    return _Target(mech.target_rotation(x_target) if spec.uses_rotation else None,
                   mech.target_position(x_target) if spec.uses_position else None)


def _task_residual(mech: Mechanism, x_target: np.ndarray | _Target, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """Task residual and (if asked, after an update with Jacobians) its Jacobian (3 x nv);
    ``x_target`` task coordinates or their ``_target``."""
    pm = mech.model
    M = pm.data.oMf[pm.platform_frame_id]
    spec = mech.task.spec
    Rs, ts = x_target if isinstance(x_target, _Target) else _target(mech, x_target)
    frames = {"local": pin.LOCAL, "world_aligned": pin.LOCAL_WORLD_ALIGNED}
    platform_jacobian = (lambda reference: pm.platform_jacobian(frames[reference])) if jacobian else None
    return spec.numeric_residual(M.rotation, M.translation, Rs, ts, platform_jacobian, mech.task.dim)


def _stack(mech: Mechanism, q: np.ndarray, x_target: np.ndarray | _Target | None) -> tuple[np.ndarray, np.ndarray]:
    pm = mech.model
    pm.update(q)
    r = pm.closure_residual()
    J = pm.constraint_jacobian()
    if x_target is not None:
        rt, Jt = _task_residual(mech, x_target)
        assert Jt is not None
        r, J = np.concatenate([r, rt]), np.vstack([J, Jt])
    return r, J


def _residual_only(mech: Mechanism, q: np.ndarray, x_target: np.ndarray | _Target | None) -> np.ndarray:
    pm = mech.model
    pm.update(q, jacobians=False)
    r = pm.closure_residual()
    if x_target is not None:
        r = np.concatenate([r, _task_residual(mech, x_target, jacobian=False)[0]])
    return r


def solve(
    mech: Mechanism,
    q0: np.ndarray,
    x_target: np.ndarray | None = None,
    locked_v: np.ndarray | None = None,
    tol: float = TOL,
    max_iter: int = 50,
    what: str = "closure",
) -> ClosureResult:
    """Close the loops from ``q0`` (and reach ``x_target`` if given), keeping the
    velocity coordinates ``locked_v`` fixed."""
    pm = mech.model
    free = np.setdiff1d(np.arange(pm.nv), locked_v if locked_v is not None else [])
    q = np.array(q0, dtype=float)
    target = None if x_target is None else _target(mech, np.asarray(x_target, dtype=float))
    r, J = _stack(mech, q, target)
    for it in range(max_iter + 1):
        err = float(np.abs(r).max()) if r.size else 0.0
        if err < tol:
            return ClosureResult(q, err, it)
        if it == max_iter:
            break
        dv = np.zeros(pm.nv)
        dv[free] = -np.linalg.lstsq(J[:, free], r, rcond=1e-12)[0]
        norm0 = float(np.linalg.norm(r))
        alpha, accepted = 1.0, False
        while alpha > 1e-6:
            q_new = pm.integrate(q, alpha * dv)
            r_new = _residual_only(mech, q_new, target)
            if np.linalg.norm(r_new) < norm0:
                accepted = True
                break
            alpha *= 0.5
        if not accepted or np.linalg.norm(alpha * dv) < 1e-15:
            raise ClosureError(
                f"{what} is unreachable: the residual stalls at {err:.3g} after {it} iterations",
                err, it, "unreachable",
            )
        q = q_new
        r, J = _stack(mech, q, target)
    raise ClosureError(
        f"{what} did not converge: residual {err:.3g} after {max_iter} iterations", err, max_iter, "not converged"
    )


def solve_far(mech: Mechanism, q0: np.ndarray, x_target: np.ndarray | None = None, tol: float = TOL,
              what: str = "closure", locked_v: np.ndarray | None = None) -> ClosureResult:
    """``solve`` from a start far from any closed configuration (a file stored
    unassembled): where Gauss-Newton stalls (its least-squares direction turns uphill far
    from a root) or does not converge, a trust-region least squares on the tangent space at ``q0``
    (``scipy.optimize.least_squares``, the residual differentiated by finite differences)
    brings it close, and Gauss-Newton finishes. The least squares takes each weld's
    rotation as ``R - I``, which, unlike the weld equations, has no root at a half turn.
    The velocity coordinates ``locked_v`` keep their values throughout. A minimum that is not
    a root stays ``ClosureError`` (reason ``unreachable``)."""
    try:
        return solve(mech, q0, x_target=x_target, locked_v=locked_v, tol=tol, what=what)
    except ClosureError as first:
        if first.reason not in ("unreachable", "not converged"):
            raise
    from scipy.optimize import least_squares

    pm = mech.model
    q0 = np.asarray(q0, dtype=float)
    free = np.setdiff1d(np.arange(pm.nv), locked_v if locked_v is not None else [])

    def tangent(z: np.ndarray) -> np.ndarray:
        dv = np.zeros(pm.nv)
        dv[free] = z
        return dv

    target = None if x_target is None else _target(mech, np.asarray(x_target, dtype=float))

    def residual(z: np.ndarray) -> np.ndarray:
        q = pm.integrate(q0, tangent(z))
        r = pm.closure_residual_without_false_roots(q)
        if target is not None:
            r = np.concatenate([r, _task_residual(mech, target, jacobian=False)[0]])
        return r

    fit = least_squares(residual, np.zeros(free.size), method="trf", xtol=1e-15, ftol=1e-15, gtol=1e-15,
                        max_nfev=FAR_EVALUATIONS)
    q = pm.integrate(q0, tangent(fit.x))
    err = float(np.abs(fit.fun).max()) if fit.fun.size else 0.0
    if err > FAR_HANDOVER:
        raise ClosureError(f"{what} is unreachable: the residual stalls at {err:.3g} (Gauss-Newton, then a trust-region "
                           "least squares)", err, int(fit.nfev), "unreachable")
    res = solve(mech, q, x_target=x_target, locked_v=locked_v, tol=tol, what=what)
    res.iterations += int(fit.nfev)
    return res


FAR_EVALUATIONS = 20000
"""Residual evaluations of ``solve_far``'s least squares at most (finite differences
included: about 30 iterations of a 30-coordinate leg take 1,000)."""
FAR_HANDOVER = 1e-6
"""``solve_far`` hands over to Gauss-Newton once the least squares has brought the
residual below this [m or rad]."""


HOME_TOL = 1e-8
"""The declared home configuration must close to this [m or rad] (max-norm of the closure
residual): it is where every closure starts, and a home that is off would silently move
the mechanism to some nearby assembly."""


def check_home(mech: Mechanism) -> None:
    """``DeclarationError`` if the declared home configuration does not close."""
    r = np.abs(mech.model.closure_residual(mech.model.q_home))
    if r.size and not r.max() <= HOME_TOL:
        worst = int(np.argmax(r))
        raise DeclarationError(f"the declared home configuration of {mech.name} does not close: closure residual "
                               f"{r.max():.3g} [m or rad] (row {worst}; at most {HOME_TOL:g}); fix its home joint values "
                               f"or frame placements (pardesign check {mech.name} reports more)")


def assemble(mech: Mechanism, q0: np.ndarray | None = None) -> ClosureResult:
    """A closed configuration near ``q0`` (default: the declared home configuration,
    which must itself close: ``check_home``)."""
    if q0 is None:
        check_home(mech)
    res = solve(mech, mech.model.q_home if q0 is None else q0, what=f"{mech.name} assembly")
    res.pose = pose_of(mech, res.q)
    return res


def limit_violations(mech: Mechanism, q: np.ndarray) -> list[str]:
    """Joints outside their declared bounds at ``q`` (their ``limited_coordinates``) and
    spherical joints outside their cones (``ConeLimit``)."""
    pm = mech.model
    out = []
    for j in pm.record.joints:
        if not j.limited_coordinates:
            continue
        ji = pm.joints[j.name]
        vals = q[ji.idx_q : ji.idx_q + j.limited_coordinates]
        if np.any(vals < float(j.lower) - 1e-12) or np.any(vals > float(j.upper) + 1e-12):
            out.append(f"{j.name}={_fmt(vals)} outside [{float(j.lower):.4g}, {float(j.upper):.4g}]")
    if pm.record.cones:
        pm.update(q, jacobians=False)
        def rotation(frame: str) -> np.ndarray:
            return pm.data.oMf[pm.frame_ids[frame]].rotation

        for c in pm.record.cones:
            margin = float(cone_margin(c, rotation))
            if margin < -1e-12:
                angle = math.acos(min(1.0, max(-1.0, margin + math.cos(float(c.half_angle)))))
                out.append(f"{c.name} at {angle:.4g} rad from its axis, beyond its cone of {float(c.half_angle):.4g} rad")
    return out


def _check_limits(mech: Mechanism, res: ClosureResult, label: str) -> None:
    bad = limit_violations(mech, res.q)
    if bad:
        raise ClosureError(f"{label} violates joint limits: {'; '.join(bad)}", res.residual, res.iterations, "joint limit")


def pose_of(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """Task coordinates of configuration ``q``."""
    M = mech.model.platform_placement(q)
    return mech.pose_from_placement(M.rotation, M.translation)


BRANCH_JUMP = 1.0
"""A joint that moves more than this [rad or m] in one continuation step (at most 0.05 of
the task) has left its working mode or assembly branch: the step is refused (reason
``"branch change"``), never taken silently."""

MAX_CONTINUATION_STEPS = 2000
"""A continuation longer than this many steps (100 rad or m at the default step) is
refused as unreachable before it starts: no closed chain reaches that far, and the
work would have no bound."""


def _steps(delta: np.ndarray, step: float, label: str = "the target") -> int:
    if not delta.size:
        return 1
    distance = float(np.abs(delta).max())
    if not distance / step <= MAX_CONTINUATION_STEPS:  # NaN included
        raise ClosureError(f"{label} is {distance:.3g} [rad or m] from home: beyond the {MAX_CONTINUATION_STEPS * step:g} "
                           "that a continuation from home covers; not reachable", math.inf, 0, "unreachable")
    return max(1, int(math.ceil(distance / step)))


def inverse_kinematics(
    mech: Mechanism,
    pose: Sequence[float] | np.ndarray,
    q_start: np.ndarray | None = None,
    step: float = 0.05,
    tol: float = TOL,
    check_limits: bool = True,
    x_start: Sequence[float] | np.ndarray | None = None,
) -> ClosureResult:
    """Closed configuration whose platform is at ``pose`` (native task coordinates).

    From ``q_start`` (a closed configuration) the pose is solved directly, or, with
    ``x_start`` (the pose of ``q_start``), by continuation from there in steps of at most
    ``step`` (a large direct step can land on another working mode); without it, by
    continuation from the home pose along a straight task-space path. With
    ``check_limits`` a solution outside the declared joint bounds raises ``ClosureError``
    (reason ``"joint limit"``).
    """
    x = mech.check_pose(pose)
    label = f"pose {_fmt(x)} of {mech.name}"
    if q_start is not None and x_start is None:
        res = solve(mech, q_start, x_target=x, tol=tol, what=label)
        res.pose = x
        if check_limits:
            _check_limits(mech, res, label)
        return res
    if q_start is not None:  # continuation from a closed neighbour: the same branch
        q, iters, x0 = np.asarray(q_start, dtype=float), 0, mech.check_pose(np.asarray(x_start, dtype=float))
    else:
        home = assemble(mech)
        q, iters, x0 = home.q, home.iterations, mech.home_pose()
    n = _steps(x - x0, step, label)
    for k in range(1, n + 1):
        xk = x0 + (x - x0) * k / n
        try:
            res = solve(mech, q, x_target=xk, tol=tol, what=f"the path from home to {label}")
        except ClosureError as e:
            raise ClosureError(
                f"{label} is not reachable from {'home' if q_start is None else 'its neighbour'} on its assembly branch "
                f"({e.reason} at {_fmt(xk)}, residual {e.residual:.3g})",
                e.residual, iters + e.iterations, e.reason,
            ) from None
        jump = float(np.abs(pin.difference(mech.model.model, q, res.q)).max())
        if jump > BRANCH_JUMP:
            raise ClosureError(f"{label}: the closure jumped by {jump:.3g} [rad or m] in one continuation step at {_fmt(xk)} "
                               "(another working mode or assembly branch); not reached on this branch", res.residual,
                               iters + res.iterations, "branch change")
        q, iters = res.q, iters + res.iterations
    out = ClosureResult(q, res.residual, iters, x)
    if check_limits:
        _check_limits(mech, out, label)
    return out


def inverse_kinematics_path(mech: Mechanism, poses: np.ndarray, q_start: np.ndarray | None = None, tol: float = TOL) -> list[ClosureResult]:
    """Inverse kinematics along a path, each pose continued from the previous one in
    steps of at most 0.05 (a sparse path cannot jump to another working mode; the first
    by continuation from home unless ``q_start`` is given)."""
    out: list[ClosureResult] = []
    q, x_prev = q_start, None
    for pose in np.atleast_2d(poses):
        res = inverse_kinematics(mech, pose, q_start=q, tol=tol, x_start=x_prev)
        out.append(res)
        q, x_prev = res.q, res.pose
    return out


def forward_kinematics(
    mech: Mechanism, actuated: np.ndarray, q_start: np.ndarray | None = None, step: float = 0.05, tol: float = TOL
) -> ClosureResult:
    """Closed configuration with the actuated joints at ``actuated`` [rad or m].

    Solved from ``q_start`` (a closed configuration), or by continuation in actuator
    coordinates from the home configuration.
    """
    pm = mech.model
    qa = np.asarray(actuated, dtype=float).reshape(-1)
    if qa.size != len(pm.actuated_q) or not np.all(np.isfinite(qa)):
        raise PoseError(f"actuated values {list(qa)} must be {len(pm.actuated_q)} finite numbers ({', '.join(pm.actuated_joints)})")
    label = f"actuator values {_fmt(qa)} of {mech.name}"
    if q_start is None:
        q = assemble(mech).q
        qa0 = q[pm.actuated_q].copy()
        n = _steps(qa - qa0, step, label)
        targets = [qa0 + (qa - qa0) * k / n for k in range(1, n + 1)]
    else:
        q, targets = np.array(q_start, dtype=float), [qa]
    iters = 0
    for qak in targets:
        q = q.copy()
        q[pm.actuated_q] = qak
        res = solve(mech, q, locked_v=pm.actuated_v, tol=tol, what=label)
        q, iters = res.q, iters + res.iterations
    res.iterations = iters
    res.pose = pose_of(mech, res.q)
    return res


def _fmt(x: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in x) + "]"

"""Task kinds: what a mechanism's task coordinates describe, and every rule that follows.

A declaration's ``TaskSpace.kind`` names one of ``KINDS``. Each kind is one class that owns
what differs between kinds, for both backends where both need it:

- the rows of the platform's frame Jacobian (linear; angular) the task describes
  (``motion_rows``) and which of the task's velocity rows are lengths (``linear_rows``:
  what the characteristic length homogenises when a task mixes lengths and angles);
- the default task maps of a declaration (``default_rotation``, ``default_position``) and
  the inverse, task coordinates of a numeric placement (``from_placement``);
- the task rate map ``E(x)`` (platform velocity = E x_dot, ``rate_map``);
- the task residual and its Jacobian, symbolic (``symbolic_residual``,
  ``symbolic_jacobian``, the generic closure) and numeric (``numeric_residual``, the
  Pinocchio closure);
- the compliance rows a stiffness report gives (``reported_rows``) and the unit of a
  quantity given per translation or rotation (``unit``);
- the tracking error of a placement (``placement_error``, the MuJoCo judge).

The measure of a task box (``pardesign.analysis.workspace``) follows from ``rate_map``:
``sqrt(det(E^T E))`` per cell, the Haar measure for three angles.

Reduced pose tasks (mechanisms of lower mobility, named as the dimensional-synthesis
literature names them): ``3T2R`` (the position and the direction of the platform's z
axis, the tool axis; the rotation about it is left to the mechanism) and ``3T1R``
(Schoenflies: the position and the rotation about the vertical; the tilts are held by
the legs). ``planar`` is the 2T1R task of the xy-plane, ``translation`` the 3T0R and
``orientation`` the 0T3R task. What a kind leaves out is stated (``unprescribed``).

Adding a kind is one class here, registered in ``KINDS``.
"""

from __future__ import annotations

import abc
import math
from typing import Any, ClassVar, Mapping, Protocol, Sequence

import numpy as np

from pardesign.errors import DeclarationError
from pardesign.model import symbolic as sm


class TaskMaps(Protocol):
    """What a kind reads from a declaration (``MechanismDeclaration``, which imports this module)."""

    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any: ...
    def task_position(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any: ...
    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray: ...
    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray: ...


def _sx(value: Any) -> Any:
    """A CasADi SX of a declaration's value (numeric where it does not depend on ``x``)."""
    import casadi as ca

    return value if isinstance(value, ca.SX) else ca.SX(value)


class TaskKind(abc.ABC):
    """The rules of one task kind (module docstring). Stateless: one instance per kind."""

    name: ClassVar[str]
    doc: ClassVar[str]
    uses_rotation: ClassVar[bool]  # the task maps include the platform's rotation
    uses_position: ClassVar[bool]  # ... and its position
    takes_rotation_vector: ClassVar[bool] = False  # --rotvec gives a pose of it
    in_plane: ClassVar[bool] = False  # the platform moves in the world xy-plane
    error_unit: ClassVar[str] = "task_units"  # of placement_error ("task_units" where it has none)
    # what of the platform's placement the task coordinates leave out, and who fixes it
    # (``list`` and ``analyze`` state it); ``None`` for a task of every coordinate it moves in
    unprescribed: ClassVar[str | None] = None

    @abc.abstractmethod
    def motion_rows(self, dim: int) -> list[int]:
        """Rows of a ``LOCAL_WORLD_ALIGNED`` frame Jacobian (linear; angular) the task describes."""

    @abc.abstractmethod
    def linear_rows(self, dim: int) -> list[int]:
        """Which of the task's physical velocity rows are linear [m/s] (the others angular)."""

    def motion_jacobian(self, J: Any, R: Any, dim: int) -> Any:
        """The platform velocity rows the task describes, from a 6 x n ``LOCAL_WORLD_ALIGNED``
        Jacobian ``J`` (numpy or CasADi) of a platform at rotation ``R``: the rows
        ``motion_rows`` for every kind whose rows are world axes (``E(x)`` maps the task
        rates to these rows)."""
        return J[self.motion_rows(dim), :]

    def orientation_mismatch(self, target_R: np.ndarray, R: np.ndarray) -> float:
        """How far a platform rotation ``R`` is from the rotation of task coordinates
        (largest entry difference; a kind that leaves a rotation out compares what it prescribes)."""
        return float(np.abs(np.asarray(target_R) - np.asarray(R)).max())

    def mixes_units(self, dim: int) -> bool:
        """True when the task has both linear and angular rows (the characteristic length weighs them)."""
        return 0 < len(self.linear_rows(dim)) < dim

    # ---- task maps -----------------------------------------------------------------
    def default_rotation(self, x: Sequence[Any]) -> Any:
        """The platform rotation of task coordinates ``x`` a declaration need not write, or ``None``."""
        return None

    def default_position(self, x: Sequence[Any], dim: int) -> Any:
        """The platform origin [m] of task coordinates ``x`` a declaration need not write, or ``None``."""
        return None

    def default_from_position(self, t: np.ndarray, dim: int) -> np.ndarray | None:
        """Task coordinates of a numeric platform origin a declaration need not write, or ``None``."""
        return None

    def default_from_rotation(self, R: np.ndarray) -> np.ndarray | None:
        """Task coordinates of a numeric platform rotation a declaration need not write, or ``None``."""
        return None

    @abc.abstractmethod
    def from_placement(self, declaration: TaskMaps, R: np.ndarray, t: np.ndarray,
                       p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform placement (rotation, origin [m])."""

    @abc.abstractmethod
    def rate_map(self, declaration: TaskMaps, x: Any, values: Mapping[str, Any]) -> Any:
        """``E(x)`` (CasADi SX, task dim columns) with platform velocity = E x_dot;
        ``values`` may be numeric or symbolic design values."""

    # ---- residuals -------------------------------------------------------------------
    @abc.abstractmethod
    def symbolic_residual(self, R: Any, t: Any, Rs: Any, ts: Any, dim: int) -> Any:
        """The task residual (CasADi) of a platform at ``(R, t)`` against the target
        ``(Rs, ts)`` (either may be ``None`` where the kind does not use it): rotation error
        ``vee(Rs^T R)`` [rad], position error [m]."""

    @abc.abstractmethod
    def symbolic_jacobian(self, J: Any, R: Any, Rs: Any, dim: int) -> Any:
        """``d/dv`` of ``symbolic_residual`` from the platform's ``LOCAL_WORLD_ALIGNED``
        Jacobian ``J = [v; w]``: the position rows are ``v``; the rotation error moves by
        ``(tr(A) I - A^T) R^T w / 2`` with ``A = Rs^T R`` (from ``dR = [w] R``)."""

    @abc.abstractmethod
    def numeric_residual(self, R: np.ndarray, t: np.ndarray, Rs: np.ndarray | None, ts: np.ndarray | None,
                         jacobian: Any, dim: int) -> tuple[np.ndarray, np.ndarray | None]:
        """The Pinocchio closure's task residual and (if ``jacobian`` is given: a callable
        ``reference -> 6 x nv frame Jacobian`` with ``"local"`` or ``"world_aligned"``) its Jacobian."""

    # ---- reports ---------------------------------------------------------------------
    def reported_rows(self, dim: int) -> tuple[list[int], list[int], str | None]:
        """Rows of the 6-D (translation; rotation) compliance a stiffness report gives:
        ``(translational, rotational, held)``, ``held`` naming the block the legs hold
        (the one the task does not describe) or ``None``."""
        rows = self.motion_rows(dim)
        return [r for r in rows if r < 3], [r - 3 for r in rows if r >= 3], None

    def unit(self, translational: str, rotational: str) -> str:
        """The unit of a quantity given per translation or per rotation (a stiffness
        [N/m or N m/rad], a force [N or N m]) for this task's coordinates."""
        linear = self.linear_rows(3)
        if not linear:
            return rotational
        return "homogenised" if self.mixes_units(3) else translational  # mixed: weighed by the characteristic length

    def placement_error(self, target_R: np.ndarray | None, target_t: np.ndarray | None, R: np.ndarray,
                        t: np.ndarray) -> float | None:
        """The tracking error of a placement against its target: the rotation angle [rad]
        (orientation), the distance [m] (translation, point), ``None`` where the kind has
        no single one (the caller then takes the largest task-coordinate error)."""
        return None


class OrientationTask(TaskKind):
    name = "orientation"
    doc = "3 angles; the platform turns about a fixed point (the residual is the rotation error)"
    uses_rotation, uses_position, takes_rotation_vector = True, False, True
    error_unit = "rad"
    unprescribed = "the platform position (held about the centre of rotation) and any rotation beyond the task's angles (held by the legs)"

    def motion_rows(self, dim: int) -> list[int]:
        return [3, 4, 5]

    def linear_rows(self, dim: int) -> list[int]:
        return []

    def from_placement(self, declaration, R, t, p):
        return np.asarray(declaration.task_from_rotation(R, p), dtype=float)

    def rate_map(self, declaration, x, values):
        from pardesign.model.kernel import angular_jacobian

        xs = [x[i] for i in range(x.shape[0])]
        return angular_jacobian(_sx(declaration.task_rotation(xs, values)), x)

    def symbolic_residual(self, R, t, Rs, ts, dim):
        import casadi as ca

        from pardesign.model.kernel import vee

        return vee(ca.mtimes(Rs.T, R))

    def symbolic_jacobian(self, J, R, Rs, dim):
        return _rotation_error_jacobian(J, R, Rs)

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        import pinocchio as pin

        E = Rs.T @ R
        return pin.log3(E), (pin.Jlog3(E) @ jacobian("local")[3:] if jacobian is not None else None)

    def reported_rows(self, dim):
        return [0, 1, 2], [0, 1, 2], "translational"

    def placement_error(self, target_R, target_t, R, t):
        import pinocchio as pin

        return float(np.linalg.norm(pin.log3(target_R.T @ R)))


class PointTask(TaskKind):
    name = "point"
    doc = "the first 1, 2 or 3 coordinates of the platform origin; the platform frame may turn"
    uses_rotation, uses_position = False, True
    error_unit = "m"
    unprescribed = "the platform orientation (and any position coordinate beyond the task's; free)"

    def motion_rows(self, dim):
        return list(range(dim))

    def linear_rows(self, dim):
        return list(range(dim))

    def default_position(self, x, dim):
        return sm.vec3(*(x[i] if i < dim else 0.0 for i in range(3)))

    def default_from_position(self, t, dim):
        return np.array(t, dtype=float)[:dim]  # a copy: t may be a view of Pinocchio data

    def from_placement(self, declaration, R, t, p):
        return np.asarray(declaration.task_from_position(t, p), dtype=float)

    def rate_map(self, declaration, x, values):
        import casadi as ca

        xs = [x[i] for i in range(x.shape[0])]
        return ca.jacobian(_sx(declaration.task_position(xs, values))[: x.shape[0]], x)

    def symbolic_residual(self, R, t, Rs, ts, dim):
        return (t - ts)[:dim]

    def symbolic_jacobian(self, J, R, Rs, dim):
        return J[:dim, :]

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        rows = list(range(dim))
        return (t - ts)[rows], (jacobian("world_aligned")[rows] if jacobian is not None else None)

    def placement_error(self, target_R, target_t, R, t):
        return float(np.linalg.norm(t - target_t))


class TranslationTask(PointTask):
    """A point task of three coordinates whose platform keeps its orientation: the same
    rows and residuals, no default task maps (the declaration writes them), and the
    rotational stiffness reported as the legs' hold."""

    name = "translation"
    doc = "3 coordinates of the platform origin; constant orientation (the residual is the position error)"
    unprescribed = "the platform orientation (held constant by the legs)"

    def default_position(self, x, dim):
        return None

    def default_from_position(self, t, dim):
        return None

    def reported_rows(self, dim):
        return [0, 1, 2], [0, 1, 2], "rotational"


class PlanarTask(TaskKind):
    name = "planar"
    doc = "x, y of the platform origin in the world xy-plane and its rotation phi about z"
    uses_rotation, uses_position, in_plane = True, True, True
    unprescribed = "the height and the tilts (held in the plane by the joints)"

    def motion_rows(self, dim):
        return [0, 1, 5]

    def linear_rows(self, dim):
        return [0, 1]

    def default_rotation(self, x):
        return sm.rot_z(x[2])

    def default_position(self, x, dim):
        return sm.vec3(x[0], x[1], 0.0)

    def from_placement(self, declaration, R, t, p):
        return np.array([t[0], t[1], math.atan2(R[1, 0], R[0, 0])])

    def rate_map(self, declaration, x, values):
        import casadi as ca

        from pardesign.model.kernel import angular_jacobian

        xs = [x[i] for i in range(x.shape[0])]
        t = _sx(declaration.task_position(xs, values))
        w = angular_jacobian(_sx(declaration.task_rotation(xs, values)), x)
        return ca.vertcat(ca.jacobian(t[:2], x), w[2, :])

    def symbolic_residual(self, R, t, Rs, ts, dim):
        import casadi as ca

        from pardesign.model.kernel import vee

        return ca.vertcat((t - ts)[:2], vee(ca.mtimes(Rs.T, R))[2])  # in-plane position and the rotation about z

    def symbolic_jacobian(self, J, R, Rs, dim):
        import casadi as ca

        return ca.vertcat(J[:2, :], _rotation_error_jacobian(J, R, Rs)[2, :])

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        E = Rs.T @ R  # in-plane position error and the angle error about z
        r = np.concatenate([(t - ts)[:2], [math.atan2(E[1, 0], E[0, 0])]])
        return r, (jacobian("world_aligned")[[0, 1, 5]] if jacobian is not None else None)


class SpatialTask(TaskKind):
    """What the kinds of a spatial platform share: x, y, z [m] of the platform origin first,
    then angles; the rate map's position rows and angular velocity per coordinate rate."""

    uses_rotation, uses_position = True, True

    def linear_rows(self, dim):
        return [0, 1, 2]

    def unit(self, translational, rotational):
        return "homogenised"  # lengths and angles: weighed by the characteristic length

    def default_position(self, x, dim):
        return sm.vec3(x[0], x[1], x[2])

    def default_from_position(self, t, dim):
        return np.array(t, dtype=float)[:3]

    def from_placement(self, declaration, R, t, p):
        return np.concatenate([np.asarray(declaration.task_from_position(t, p), dtype=float).reshape(-1)[:3],
                               np.asarray(declaration.task_from_rotation(R, p), dtype=float).reshape(-1)])

    @staticmethod
    def position_and_angular_rates(declaration: TaskMaps, x: Any, values: Mapping[str, Any]) -> tuple[Any, Any, Any]:
        """``(dt/dx, angular Jacobian, R)`` of the declaration's task maps (CasADi)."""
        import casadi as ca

        from pardesign.model.kernel import angular_jacobian

        xs = [x[i] for i in range(x.shape[0])]
        R = _sx(declaration.task_rotation(xs, values))
        return ca.jacobian(_sx(declaration.task_position(xs, values)), x), angular_jacobian(R, x), R


class PoseTask(SpatialTask):
    """Six coordinates: the platform origin (x, y, z) [m] and three angles of its
    orientation. The default angles are roll-pitch-yaw about fixed world axes,
    ``R = Rot(z, psi) Rot(y, theta) Rot(x, phi)`` (a declaration may write its own
    ``task_rotation``/``task_from_rotation`` of ``x[3:]``); the residual is the position
    error and the rotation error ``vee(Rs^T R)``, so nothing is held by the legs."""

    name = "pose"
    doc = "x, y, z [m] of the platform origin and 3 angles of its orientation (roll-pitch-yaw unless declared)"
    takes_rotation_vector = True

    def motion_rows(self, dim):
        return [0, 1, 2, 3, 4, 5]

    def default_rotation(self, x):
        return sm.matmul(sm.rot_z(x[5]), sm.matmul(sm.rot_y(x[4]), sm.rot_x(x[3])))

    def default_from_rotation(self, R):
        return roll_pitch_yaw(R)

    def rate_map(self, declaration, x, values):
        import casadi as ca

        dt, w, _ = self.position_and_angular_rates(declaration, x, values)
        return ca.vertcat(dt, w)

    def symbolic_residual(self, R, t, Rs, ts, dim):
        import casadi as ca

        from pardesign.model.kernel import vee

        return ca.vertcat(t - ts, vee(ca.mtimes(Rs.T, R)))

    def symbolic_jacobian(self, J, R, Rs, dim):
        import casadi as ca

        return ca.vertcat(J[:3, :], _rotation_error_jacobian(J, R, Rs))

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        import pinocchio as pin

        E = Rs.T @ R
        r = np.concatenate([t - ts, pin.log3(E)])
        if jacobian is None:
            return r, None
        return r, np.vstack([jacobian("world_aligned")[:3], pin.Jlog3(E) @ jacobian("local")[3:]])


class ToolAxisTask(SpatialTask):
    """3T2R, five coordinates: the platform origin (x, y, z) [m] and the direction of the
    platform's z axis (the tool axis) ``a = Rot(y, theta) Rot(x, phi) e_z`` [rad]. The
    rotation about the tool axis is not a task coordinate: the mechanism's own constraint
    fixes it (a five-DOF mechanism), and no residual, index or rate sees it.

    The residual is the position error and the first two components of ``Rs^T a``
    (zero exactly when the axes agree; blind to the rotation about ``a``). The task's
    angular velocity rows are the platform's angular velocity on the two axes
    ``u = normalize(e_y x a)`` and ``a x u`` normal to the tool axis (``motion_jacobian``):
    for the default angles they are ``(phi_dot, cos(phi) theta_dot)``, so the rate map is
    square and ``sqrt(det E^T E) = cos(phi)`` is the area measure of the unit sphere of
    directions. The chart is singular where the tool axis lies along the world y axis
    (phi = +-90 deg)."""

    name = "3T2R"
    doc = ("x, y, z [m] of the platform origin and the tilt (phi, theta) [rad] of its z axis, "
           "a = Rot(y, theta) Rot(x, phi) e_z; the rotation about that axis is the mechanism's")
    takes_rotation_vector = True
    unprescribed = "the rotation about the platform's z axis (the tool axis): the mechanism's constraint fixes it"

    def motion_rows(self, dim):
        return [0, 1, 2, 3, 4, 5]  # the rows it reads; motion_jacobian projects the angular ones

    def motion_jacobian(self, J, R, dim):
        a = [R[0, 2], R[1, 2], R[2, 2]]  # the tool axis (world)
        s = (a[0] * a[0] + a[2] * a[2]) ** 0.5
        u = (a[2] / s, 0.0, -a[0] / s)  # normalize(e_y x a)
        v = (a[1] * u[2], a[2] * u[0] - a[0] * u[2], -a[1] * u[0])  # a x u
        along_u = u[0] * J[3, :] + u[2] * J[5, :]
        along_v = v[0] * J[3, :] + v[1] * J[4, :] + v[2] * J[5, :]
        if isinstance(J, np.ndarray):
            return np.vstack([J[:3], along_u, along_v])
        import casadi as ca

        return ca.vertcat(J[:3, :], along_u, along_v)

    def orientation_mismatch(self, target_R, R):
        return float(np.abs(np.asarray(target_R)[:, 2] - np.asarray(R)[:, 2]).max())

    def default_rotation(self, x):
        return sm.matmul(sm.rot_y(x[4]), sm.rot_x(x[3]))

    def default_from_rotation(self, R):
        a = np.asarray(R, dtype=float)[:, 2]
        return np.array([math.atan2(-a[1], math.hypot(a[0], a[2])), math.atan2(a[0], a[2])])

    def rate_map(self, declaration, x, values):
        import casadi as ca

        dt, w, T = self.position_and_angular_rates(declaration, x, values)
        return self.motion_jacobian(ca.vertcat(dt, w), T, int(x.shape[0]))

    def symbolic_residual(self, R, t, Rs, ts, dim):
        import casadi as ca

        return ca.vertcat(t - ts, ca.mtimes(Rs.T, R[:, 2])[:2])

    def symbolic_jacobian(self, J, R, Rs, dim):
        import casadi as ca

        # d a = w x a = -[a]x w
        return ca.vertcat(J[:3, :], -ca.mtimes([Rs.T, ca.skew(R[:, 2]), J[3:, :]])[:2, :])

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        a = R[:, 2]
        r = np.concatenate([t - ts, (Rs.T @ a)[:2]])
        if jacobian is None:
            return r, None
        Jw = jacobian("world_aligned")
        skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
        return r, np.vstack([Jw[:3], (-(Rs.T @ skew) @ Jw[3:])[:2]])


class SchoenfliesTask(SpatialTask):
    """3T1R (Schoenflies motion), four coordinates: the platform origin (x, y, z) [m] and
    its rotation psi [rad] about the vertical, ``R = Rot(z, psi)``. The tilts are held by
    the legs (the mechanism's constraint), as the rotation is by a translational
    mechanism's: the residual is the position error and the rotation error about z."""

    name = "3T1R"
    doc = "x, y, z [m] of the platform origin and its rotation psi [rad] about z; the tilts are held by the legs"
    unprescribed = "the tilts about x and y (held by the legs)"

    def motion_rows(self, dim):
        return [0, 1, 2, 5]

    def default_rotation(self, x):
        return sm.rot_z(x[3])

    def default_from_rotation(self, R):
        return np.array([math.atan2(R[1, 0], R[0, 0])])

    def rate_map(self, declaration, x, values):
        import casadi as ca

        dt, w, _ = self.position_and_angular_rates(declaration, x, values)
        return ca.vertcat(dt, w[2, :])

    def symbolic_residual(self, R, t, Rs, ts, dim):
        import casadi as ca

        from pardesign.model.kernel import vee

        return ca.vertcat(t - ts, vee(ca.mtimes(Rs.T, R))[2])

    def symbolic_jacobian(self, J, R, Rs, dim):
        import casadi as ca

        return ca.vertcat(J[:3, :], _rotation_error_jacobian(J, R, Rs)[2, :])

    def numeric_residual(self, R, t, Rs, ts, jacobian, dim):
        E = Rs.T @ R
        r = np.concatenate([t - ts, [math.atan2(E[1, 0], E[0, 0])]])
        if jacobian is None:
            return r, None
        # d E_i0 = w . (R e_0 x Rs e_i) (dR = [w] R): the exact row, also where the platform
        # tilts (an open configuration; closed, the legs hold the tilts and it is w_z)
        Jw = jacobian("world_aligned")
        d10, d00 = np.cross(R[:, 0], Rs[:, 1]), np.cross(R[:, 0], Rs[:, 0])
        row = (E[0, 0] * d10 - E[1, 0] * d00) / (E[0, 0] ** 2 + E[1, 0] ** 2) @ Jw[3:]
        return r, np.vstack([Jw[:3], row])


def roll_pitch_yaw(R: np.ndarray) -> np.ndarray:
    """``(phi, theta, psi)`` [rad] of ``R = Rot(z, psi) Rot(y, theta) Rot(x, phi)``, with
    ``theta`` in [-pi/2, pi/2] (the pose task's default angles)."""
    R = np.asarray(R, dtype=float)
    theta = math.atan2(-R[2, 0], math.hypot(R[2, 1], R[2, 2]))
    return np.array([math.atan2(R[2, 1], R[2, 2]), theta, math.atan2(R[1, 0], R[0, 0])])


def _rotation_error_jacobian(J: Any, R: Any, Rs: Any) -> Any:
    """``d vee(Rs^T R) / dv`` from the platform's world-aligned Jacobian (``TaskKind.symbolic_jacobian``)."""
    import casadi as ca

    A = ca.mtimes(Rs.T, R)
    return ca.mtimes([(ca.trace(A) * ca.SX.eye(3) - A.T) / 2, R.T, J[3:, :]])


KINDS: dict[str, TaskKind] = {k.name: k for k in (OrientationTask(), TranslationTask(), PointTask(), PlanarTask(), PoseTask(),
                                                    ToolAxisTask(), SchoenfliesTask())}
"""Every task kind by name."""


def task_kind(name: str) -> TaskKind:
    """The task kind ``name``, or a ``DeclarationError`` naming the allowed ones."""
    try:
        return KINDS[name]
    except (KeyError, TypeError):
        raise DeclarationError(f"task kind {name!r} unknown; allowed: {', '.join(KINDS)}") from None

"""A declared mechanism at one design: the Pinocchio model plus its task-space maps.

``Mechanism(declaration, design)`` is what the analyses take. It checks the design
against the parameter bounds, builds the numeric model once, and converts task
coordinates (native or rotation vector) to target platform placements.
"""

from __future__ import annotations

from functools import cached_property
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.model import symbolic as sm
from pardesign.model.declaration import MechanismDeclaration, require_declaration
from pardesign.errors import PoseError
from pardesign.model.pinocchio_model import PinocchioModel


MAX_ROTATION_ANGLE = 1000.0
"""Largest angle of a rotation vector [rad]: beyond it the angle modulo 2 pi keeps fewer
than 13 digits."""


def numbers_text(values: Any) -> str:
    """Numbers for a message, as plain numbers (``[0.1, nan]``, not ``np.float64(...)``)."""
    try:
        return "[" + ", ".join(f"{float(v):g}" for v in np.asarray(values, dtype=float).ravel()) + "]"
    except (TypeError, ValueError):
        return repr(values)


def require_mechanism(mech: Any, where: str) -> "Mechanism":
    """``mech`` if it is a ``Mechanism``; else a ``DeclarationError`` saying how to make one."""
    if isinstance(mech, Mechanism):
        return mech
    from pardesign.errors import DeclarationError

    hint = "pardesign.Mechanism(declaration, design)"
    if isinstance(mech, MechanismDeclaration):
        hint = f"pardesign.Mechanism({type(mech).__name__}(), design) around the declaration"
    elif isinstance(mech, str):
        hint = f"pardesign.Mechanism(pardesign.load({mech!r}), design)"
    shown = repr(mech) if len(repr(mech)) <= 60 else repr(mech)[:57] + "..."
    raise DeclarationError(f"{where} takes a Mechanism (a declaration at a design), not {shown} of type "
                           f"{type(mech).__name__}; use {hint}")


class Mechanism:
    """A mechanism declaration evaluated at numeric design values."""

    def __init__(self, declaration: MechanismDeclaration, design: Mapping[str, Any] | None = None):
        self.declaration = require_declaration(declaration, "Mechanism")
        self.design = declaration.resolve_design(design)
        self.model = PinocchioModel(declaration, self.design)

    @property
    def name(self) -> str:
        return self.declaration.name

    @property
    def task(self):
        return self.declaration.task

    def home_pose(self) -> np.ndarray:
        """Task coordinates of the declared home configuration at this design."""
        return np.asarray(self.declaration.home_pose(self.design), dtype=float)

    # ---- poses -------------------------------------------------------------------
    def check_pose(self, pose: Sequence[float] | np.ndarray) -> np.ndarray:
        """The pose as a float array of the task dimension, or a ``PoseError``."""
        try:
            x = np.asarray(pose, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise PoseError(f"pose {pose!r} is not a list of numbers; expected {self._pose_text()}") from None
        if x.size != self.task.dim:
            raise PoseError(f"pose {numbers_text(x)} has {x.size} values; expected {self.task.dim}: {self._pose_text()}")
        if not np.all(np.isfinite(x)):
            raise PoseError(f"pose {numbers_text(x)} is not finite; expected {self._pose_text()}")
        return x

    def check_configuration(self, q: Any) -> np.ndarray:
        """``q`` as a finite float vector of the model's nq entries, or a ``PoseError``."""
        try:
            v = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise PoseError(f"configuration {q!r:.60} is not a vector of numbers; {self.name} has nq = {self.model.model.nq}") from None
        if v.ndim != 1 or v.size != self.model.model.nq:
            raise PoseError(f"configuration of shape {v.shape} for {self.name}: expected a vector of nq = {self.model.model.nq} "
                            "numbers (Pinocchio's layout, e.g. ClosureResult.q)")
        if not np.all(np.isfinite(v)):
            raise PoseError(f"configuration {numbers_text(v)} of {self.name} is not finite")
        return v

    def _pose_text(self) -> str:
        return ", ".join(f"{n} [{u}]" for n, u in zip(self.task.names, self.task.units))

    def pose_from_rotvec(self, rotvec: Sequence[float]) -> np.ndarray:
        """Native task coordinates of a platform rotation given as a rotation vector [rad]
        (a pose task keeps the platform origin of its home pose)."""
        if not self.task.spec.takes_rotation_vector:
            raise PoseError(f"{self.name} is a {self.task.kind} mechanism: a rotation vector is not a pose of it")
        try:
            w = np.asarray(rotvec, dtype=float).reshape(-1)
        except (TypeError, ValueError):
            raise PoseError(f"rotation vector {rotvec!r} is not three numbers") from None
        if w.size != 3 or not np.all(np.isfinite(w)):
            raise PoseError(f"rotation vector {numbers_text(w)} must be three finite numbers [rad]")
        angle = float(np.sqrt(np.sum(np.square(w / max(np.abs(w).max(), 1e-300))))) * float(np.abs(w).max())
        if angle > MAX_ROTATION_ANGLE:
            raise PoseError(f"rotation vector {numbers_text(w)} turns by {angle:.3g} rad; give one of at most "
                            f"{MAX_ROTATION_ANGLE:g} rad (the rotation by a + 2 pi k is the rotation by a, and a larger "
                            "angle has lost the digits of a)")
        with np.errstate(all="ignore"):
            R = sm.rotvec_to_rot(w)
            if self.task.spec.uses_position:  # a pose task: the platform origin stays at home's
                x = np.asarray(self.pose_from_placement(R, self.target_position(self.home_pose())), dtype=float)
            else:
                x = np.asarray(self.declaration.task_from_rotation(R, self.design), dtype=float)
        if not np.all(np.isfinite(x)):
            raise PoseError(f"rotation vector {numbers_text(w)} gives no finite task coordinates "
                            f"({', '.join(self.task.names)}) of {self.name}")
        if self.task.spec.orientation_mismatch(self.target_rotation(x), R) > 1e-9:
            raise PoseError(
                f"rotation vector {numbers_text(w)} is not an orientation {self.name} can take "
                f"(its orientations are {self.task.convention})"
            )
        return x

    def pose_from_placement(self, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
        """Task coordinates of a numeric platform placement (rotation, translation [m])."""
        return self.declaration.task_from_placement(rotation, translation, self.design)

    def target_rotation(self, x: np.ndarray) -> np.ndarray:
        """Platform rotation (3x3, world from platform) of task coordinates ``x``."""
        return np.asarray(self.declaration.task_rotation(list(x), self.design), dtype=float)

    def target_position(self, x: np.ndarray) -> np.ndarray:
        """Platform origin [m] of task coordinates ``x``."""
        return np.asarray(self.declaration.task_position(list(x), self.design), dtype=float).reshape(3)

    @cached_property
    def _task_rate_map(self) -> ca.Function:
        x = ca.SX.sym("x", self.task.dim)
        return ca.Function("task_rate_map", [x], [task_rate_map_expr(self.declaration, x, self.design)])

    def task_rate_map(self, x: np.ndarray, characteristic_length: float = 1.0) -> np.ndarray:
        """Matrix E(x) with the platform's physical velocity = E(x) x_dot (angular, linear,
        or (v_x, v_y, omega_z) for planar tasks; its linear rows divided by the
        characteristic length [m] when the task mixes units)."""
        E = np.asarray(self._task_rate_map(x)).reshape(-1, self.task.dim)
        return homogenised(E, self.task.linear_rows(), characteristic_length)


def pose_scale(mech: Mechanism, angular: float, linear: float) -> np.ndarray:
    """Per task coordinate: ``angular`` [rad] for angles, ``linear`` [m] for lengths."""
    return np.array([angular if u == "rad" else linear for u in mech.task.units])


def pose_offset(mech: Mechanism, angular: Sequence[float] = (0.2, -0.15, 0.1), linear: Sequence[float] = (0.05, -0.04, -0.06)) -> np.ndarray:
    """A fixed offset from home (the pose the studies and tests use away from home),
    coordinate i taken from ``angular`` [rad] or ``linear`` [m] by its unit (entry i mod 3:
    a pose task's angles take the three angular entries after its three lengths)."""
    return np.array([angular[i % 3] if u == "rad" else linear[i % 3] for i, u in enumerate(mech.task.units)])


def task_rate_map_expr(declaration: MechanismDeclaration, x: ca.SX, values: Mapping[str, Any]) -> ca.SX:
    """``E(x)`` with platform velocity = E x_dot: angular velocity (world axes) for
    orientation tasks, linear velocity for translation and point tasks, (v_x, v_y,
    omega_z) for planar tasks; ``values`` may be numeric or symbolic design values."""
    return declaration.task.spec.rate_map(declaration, x, values)


def homogenised(E: Any, linear: Sequence[int], characteristic_length: float) -> Any:
    """``E`` with its ``linear`` rows divided by the characteristic length [m] where the
    task mixes linear and angular rows (planar tasks); unchanged otherwise."""
    if not linear or len(linear) == E.shape[0] or characteristic_length == 1.0:
        return E
    scale = [1.0 / characteristic_length if i in linear else 1.0 for i in range(E.shape[0])]
    if isinstance(E, (ca.SX, ca.MX, ca.DM)):
        return ca.mtimes(ca.diag(ca.DM(scale)), E)
    return np.diag(scale) @ E

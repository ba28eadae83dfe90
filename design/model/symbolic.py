"""Backend-agnostic scalar and 3-D math for mechanism declarations.

A declaration is written once and evaluated twice: with floats (giving numpy arrays that
build the Pinocchio model) and with CasADi ``SX`` symbols (giving the symbolic twin).
Every function here dispatches on its arguments: if any argument is a CasADi expression
the CasADi operation is used, otherwise numpy. Vectors are 3-vectors (numpy shape (3,)
or CasADi 3x1), rotations 3x3 matrices.
"""

from __future__ import annotations

import importlib
import sys
from contextlib import contextmanager
from contextvars import ContextVar
from typing import TYPE_CHECKING, Any, Iterator

import numpy as np


class _LazyModule:
    """A module imported at its first use: declarations are read (``list``, ``--help``)
    without loading CasADi, which only symbolic builds need."""

    def __init__(self, name: str):
        self._name = name
        self._module: Any = None

    def __getattr__(self, attr: str) -> Any:
        if self._module is None:
            self._module = importlib.import_module(self._name)
            globals()["ca"] = self._module  # this module's calls then go to CasADi directly, not through the proxy
        return getattr(self._module, attr)


if TYPE_CHECKING:
    import casadi as ca
else:
    ca = _LazyModule("casadi")

# A float or a CasADi expression. Typed as Any: CasADi's stubs give no arithmetic between
# its SX/MX/DM types and floats that a type checker could follow through a union.
Scalar = Any
Vector = Any  # np.ndarray of shape (3,) or a CasADi 3x1 expression
Matrix = Any  # np.ndarray of shape (3, 3) or a CasADi 3x3 expression

_TYPES: tuple[type, ...] = ()


def _casadi_types() -> tuple[type, ...]:
    """CasADi's expression types, or none while CasADi is not loaded (nothing is symbolic then)."""
    global _TYPES
    if not _TYPES and "casadi" in sys.modules:
        casadi = sys.modules["casadi"]
        _TYPES = (casadi.SX, casadi.MX, casadi.DM)
    return _TYPES


def is_symbolic(*args: Any) -> bool:
    """True if any argument is (or contains) a CasADi expression."""
    types = _casadi_types()
    for a in args:
        if types and isinstance(a, types):
            return True
        if isinstance(a, (list, tuple)) and is_symbolic(*a):
            return True
        if isinstance(a, np.ndarray) and a.dtype == object:
            return True
    return False


def _pick(*args: Any):
    return ca if is_symbolic(*args) else np


def sin(x: Scalar) -> Scalar:
    return _pick(x).sin(x)


def cos(x: Scalar) -> Scalar:
    return _pick(x).cos(x)


def tan(x: Scalar) -> Scalar:
    return _pick(x).tan(x)


def sign(x: Scalar) -> Scalar:
    return ca.sign(x) if is_symbolic(x) else float(np.sign(x))


# The active square-root recorder of this thread/context: (records, floor) or None. A
# context variable, not a module global, so models built concurrently do not mix roots.
_ROOT_RECORDER: ContextVar[tuple[list, float] | None] = ContextVar("pardesign_root_recorder", default=None)


@contextmanager
def recorded_square_roots(floor: float) -> Iterator[list]:
    """While active, every symbolic ``sqrt(a)`` records ``a`` in the yielded list and
    returns ``sqrt(fmax(a, floor))``.

    The recorded arguments are the reachability conditions of a closed-form inverse
    kinematics (a pose is reachable when all of them are positive); the floor keeps the
    expressions finite, with finite derivatives, at unreachable poses so that a masked
    sum over a grid stays free of NaN. ``arcsin(a)`` and ``arccos(a)`` record
    ``1 - a^2`` the same way (``_domain_recorded``). Numeric (float) calls are not affected.
    """
    records: list = []
    token = _ROOT_RECORDER.set((records, floor))
    try:
        yield records
    finally:
        _ROOT_RECORDER.reset(token)


def sqrt(x: Scalar) -> Scalar:
    recorder = _ROOT_RECORDER.get()
    if recorder is not None and is_symbolic(x):
        records, floor = recorder
        records.append(x)
        return ca.sqrt(ca.fmax(x, floor))
    if is_symbolic(x):
        return ca.sqrt(x)
    with np.errstate(invalid="ignore"):  # a geometry that cannot be built: NaN, reported by the model's check
        return np.sqrt(x)


def _domain_recorded(x: Scalar) -> Scalar:
    """``x`` for ``arcsin``/``arccos``: while square roots are recorded, the condition
    ``1 - x^2 >= 0`` is recorded too (the angle exists) and ``x`` is clamped inside
    [-1, 1] by the floor, so that the expression stays finite where it does not."""
    recorder = _ROOT_RECORDER.get()
    if recorder is None:
        return x
    records, floor = recorder
    records.append(1 - x * x)
    return ca.fmin(ca.fmax(x, -1 + floor), 1 - floor)


def arcsin(x: Scalar) -> Scalar:
    return ca.asin(_domain_recorded(x)) if is_symbolic(x) else np.arcsin(x)


def arccos(x: Scalar) -> Scalar:
    return ca.acos(_domain_recorded(x)) if is_symbolic(x) else np.arccos(x)


def atan2(y: Scalar, x: Scalar) -> Scalar:
    return ca.atan2(y, x) if is_symbolic(y, x) else np.arctan2(y, x)


def vec3(x: Scalar, y: Scalar, z: Scalar) -> Vector:
    """A 3-vector from three scalars (CasADi column if any is symbolic)."""
    if is_symbolic(x, y, z):
        return ca.vertcat(x, y, z)
    return np.array([float(x), float(y), float(z)])


def as_vector(v: Any) -> Vector:
    """Normalise a 3-vector given as list/array/CasADi into the backend's vector type."""
    types = _casadi_types()
    if types and isinstance(v, types):
        return v
    if is_symbolic(v):
        return ca.vertcat(*[v[i] for i in range(3)])
    return np.asarray(v, dtype=float).reshape(3)


def dot(a: Vector, b: Vector) -> Scalar:
    if is_symbolic(a, b):
        return ca.dot(a, b)
    return float(np.dot(a, b))


def cross(a: Vector, b: Vector) -> Vector:
    if is_symbolic(a, b):
        return ca.cross(as_vector(a), as_vector(b))
    return np.cross(a, b)


def norm(a: Vector) -> Scalar:
    if is_symbolic(a):
        return ca.norm_2(a)
    return float(np.linalg.norm(a))


def outer(a: Vector, b: Vector) -> Matrix:
    """The 3x3 outer product ``a b^T``."""
    return matrix3([[a[i] * b[j] for j in range(3)] for i in range(3)])


def normalize(a: Vector) -> Vector:
    return a / norm(a)


def matmul(a: Any, b: Any) -> Any:
    """Matrix product for either backend (CasADi ``mtimes`` or numpy ``@``)."""
    if is_symbolic(a, b):
        return ca.mtimes(a, b)
    return np.asarray(a) @ np.asarray(b)


def transpose(a: Matrix) -> Matrix:
    return a.T


def columns(c0: Vector, c1: Vector, c2: Vector) -> Matrix:
    """The 3x3 matrix whose columns are the three given vectors."""
    if is_symbolic(c0, c1, c2):
        return ca.horzcat(as_vector(c0), as_vector(c1), as_vector(c2))
    return np.column_stack([c0, c1, c2])


def matrix3(rows: Any) -> Matrix:
    """A 3x3 matrix from a nested list of scalars (row-major)."""
    flat = [e for r in rows for e in r]
    if is_symbolic(*flat):
        return ca.vertcat(*[ca.horzcat(*r) for r in rows])
    return np.array(rows, dtype=float)


def identity3(like: Any = None) -> Matrix:
    if like is not None and is_symbolic(like):
        return ca.SX.eye(3)
    return np.eye(3)


def skew(v: Vector) -> Matrix:
    return matrix3([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])


def rot_x(a: Scalar) -> Matrix:
    c, s = cos(a), sin(a)
    return matrix3([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a: Scalar) -> Matrix:
    c, s = cos(a), sin(a)
    return matrix3([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a: Scalar) -> Matrix:
    c, s = cos(a), sin(a)
    return matrix3([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def rot_axis(axis: Vector, angle: Scalar) -> Matrix:
    """Rodrigues' rotation about a unit axis by ``angle`` [rad]."""
    k = skew(axis)
    c, s = cos(angle), sin(angle)
    return identity3(axis if is_symbolic(axis) else angle) + s * k + (1 - c) * matmul(k, k)


def frame_from_z(z_axis: Vector, x_hint: Vector) -> Matrix:
    """Rotation whose z column is ``z_axis`` (unit) and whose x column is the part of
    ``x_hint`` orthogonal to it; used to align joint frames with links."""
    z = normalize(z_axis)
    x = x_hint - dot(x_hint, z) * z
    x = normalize(x)
    y = cross(z, x)
    return columns(x, y, z)


def quat_to_rot(qx: Scalar, qy: Scalar, qz: Scalar, qw: Scalar) -> Matrix:
    """Rotation of a unit quaternion (Pinocchio's (x, y, z, w) storage order)."""
    return matrix3(
        [
            [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
            [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
            [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
        ]
    )


def rotvec_to_rot(w: Vector) -> Matrix:
    """Rotation of a rotation vector [rad] (numeric, used to parse user poses)."""
    w = np.asarray(w, dtype=float)
    th = float(np.linalg.norm(w))
    if th < 1e-14:
        return np.eye(3) + skew(w)
    return rot_axis(w / th, th)


def rot_to_rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vector [rad] of a numeric rotation matrix (angle in [0, pi])."""
    import pinocchio as pin

    return np.asarray(pin.log3(np.asarray(R, dtype=float)))

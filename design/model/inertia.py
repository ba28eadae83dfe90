"""Inertia of simple shapes, for declarations whose sources give masses but no tensors.

All return the 3x3 inertia tensor [kg m^2] about the centre of mass, in the body axes
named in each docstring; entries may be CasADi expressions.
"""

from __future__ import annotations

from typing import Any

from pardesign.model import symbolic as sm


def rod_z(mass: Any, length: Any, radius: Any) -> Any:
    """Solid cylinder of ``length`` [m] and ``radius`` [m] along the body z axis."""
    it = mass * (3 * radius * radius + length * length) / 12
    ia = mass * radius * radius / 2
    return sm.matrix3([[it, 0, 0], [0, it, 0], [0, 0, ia]])


def disc_z(mass: Any, radius: Any, thickness: Any) -> Any:
    """Solid disc of ``radius`` [m] and ``thickness`` [m] with its axis along body z."""
    it = mass * (3 * radius * radius + thickness * thickness) / 12
    ia = mass * radius * radius / 2
    return sm.matrix3([[it, 0, 0], [0, it, 0], [0, 0, ia]])


def sphere(mass: Any, radius: Any) -> Any:
    """Solid sphere of ``radius`` [m]."""
    i = 2 * mass * radius * radius / 5
    return sm.matrix3([[i, 0, 0], [0, i, 0], [0, 0, i]])


def box(mass: Any, a: Any, b: Any, c: Any) -> Any:
    """Solid box with edges ``a``, ``b``, ``c`` [m] along body x, y, z."""
    return sm.matrix3(
        [[mass * (b * b + c * c) / 12, 0, 0], [0, mass * (a * a + c * c) / 12, 0], [0, 0, mass * (a * a + b * b) / 12]]
    )


def rotate(inertia: Any, R: Any) -> Any:
    """Inertia expressed in axes rotated by ``R`` (``R I R^T``)."""
    return sm.matmul(sm.matmul(R, inertia), sm.transpose(R))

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


def curved_bar(density: Any, radius: Any, angle: Any, width: Any, thickness: Any) -> tuple[Any, Any, Any]:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2] of a rectangular bar
    bent into a circular arc: the section ``width`` (radial) x ``thickness`` (along the
    arc's axis) swept through ``angle`` [rad] at centre-line ``radius`` [m].

    Arc axes: x the start direction from the arc's centre, y the in-plane direction the
    arc turns towards, z its axis; the centre of mass is given from the arc's centre.
    Exact for the swept solid: the volume element is (radius + a) da db dtheta at a radial
    offset a, which moves the centroid outward by width^2 / (12 radius) and adds
    width^2 / 4 to the radial second moment.
    """
    mass = density * width * thickness * radius * angle  # Pappus: centre-line length times area
    s, c, s2 = sm.sin(angle), sm.cos(angle), sm.sin(2 * angle)
    # mean of the radial unit vector and of its outer product over the angle
    mean_r = sm.vec3(s / angle, (1 - c) / angle, 0.0)
    mean_rr = sm.matrix3(
        [[0.5 + s2 / (4 * angle), s * s / (2 * angle), 0], [s * s / (2 * angle), 0.5 - s2 / (4 * angle), 0], [0, 0, 0]]
    )
    com = (radius * radius + width * width / 12) / radius * mean_r
    axial = sm.matrix3([[0, 0, 0], [0, 0, 0], [0, 0, thickness * thickness / 12]])
    second_moment = mass * (radius * radius + width * width / 4) * mean_rr + mass * axial  # int p p^T dm about the centre
    about_centre = _trace(second_moment) * sm.identity3(second_moment) - second_moment
    shift = mass * (sm.dot(com, com) * sm.identity3(second_moment) - sm.outer(com, com))
    return mass, com, about_centre - shift


def _trace(m: Any) -> Any:
    return m[0, 0] + m[1, 1] + m[2, 2]

"""Edits of a joint tree read from a file (``FileJoint``/``FileBody``/``FileFrame`` records,
``pardesign.io.mjcf_parse``) before it becomes a declaration: freezing a 1-DoF joint at
a value, replacing a joint by a spherical or a universal one (the Gepetto closures
convention), finding the lock of a weld that two coaxial revolutes make redundant, the
plane of a planar mechanism, and the file's configuration as values per joint.

Shared by the MJCF and the URDF import (``pardesign.io.file_model``)."""

from __future__ import annotations

import dataclasses
import math
from typing import Mapping, Sequence

import numpy as np

from pardesign.errors import MechanismFileError
from pardesign.model import symbolic as sm
from pardesign.io.mjcf_parse import FileBody, FileFrame, FileJoint

COORDINATES = {"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 4}
"""Configuration coordinates of each joint kind (a spherical joint: a quaternion x, y, z, w)."""

LINE_TOLERANCE = 1e-9
"""Two axis lines coincide when their directions and points agree to this [1, m]."""


def split_configuration(joints: Sequence[FileJoint], q: np.ndarray) -> dict[str, np.ndarray]:
    """The file's configuration (the declaration's layout) as values per joint."""
    out, k = {}, 0
    for j in joints:
        n = COORDINATES[j.kind]
        out[j.name] = np.array(q[k : k + n], dtype=float)
        k += n
    return out


def join_configuration(joints: Sequence[FileJoint], values: Mapping[str, np.ndarray]) -> np.ndarray:
    parts = [np.asarray(values[j.name], dtype=float) for j in joints]
    return np.concatenate(parts) if parts else np.zeros(0)


def rotation_about(axis: np.ndarray, angle: float) -> np.ndarray:
    """The rotation by ``angle`` [rad] about ``axis`` (normalised; the model's Rodrigues kernel)."""
    a = np.asarray(axis, dtype=float)
    return np.asarray(sm.rot_axis(a / np.linalg.norm(a), float(angle)), dtype=float)


def rotation_angle(R: np.ndarray) -> float:
    """The angle [rad] of a rotation matrix, in [0, pi]."""
    return float(np.linalg.norm(sm.rot_to_rotvec(R)))


def wrapped_angle(angle: float) -> float:
    """``angle`` [rad] in [-pi, pi)."""
    return (float(angle) + math.pi) % (2 * math.pi) - math.pi


def freeze(joints: list[FileJoint], bodies: list[FileBody], frames: list[FileFrame], values: dict[str, np.ndarray],
           name: str) -> tuple[list[FileJoint], list[FileBody], list[FileFrame], dict[str, np.ndarray]]:
    """The tree with the 1-DoF joint ``name`` made rigid at its value in ``values``: its
    children, bodies and frames move to its parent, their placements composed with the
    joint's placement and motion there (the inertia turned with them)."""
    j = next(x for x in joints if x.name == name)
    if j.kind not in ("revolute", "prismatic"):
        raise MechanismFileError(f"joint {name!r} is {j.kind}; only a revolute or a prismatic joint can be made fixed")
    v = float(values[name][0])
    a = np.asarray(j.axes[0], dtype=float)
    Rm, tm = (rotation_about(a, v), np.zeros(3)) if j.kind == "revolute" else (np.eye(3), a * v)
    R, t = j.rotation @ Rm, j.rotation @ tm + j.translation  # the child frame in the parent's

    def moved(Rc: np.ndarray, tc: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return R @ Rc, R @ tc + t

    out_joints = []
    for c in joints:
        if c.name == name:
            continue
        if c.parent == name:
            Rc, tc = moved(c.rotation, c.translation)
            c = dataclasses.replace(c, parent=j.parent, rotation=Rc, translation=tc)
        out_joints.append(c)
    out_bodies = [dataclasses.replace(b, joint=j.parent, com=R @ b.com + t, inertia=R @ b.inertia @ R.T)
                  if b.joint == name else b for b in bodies]
    out_frames = []
    for f in frames:
        if f.joint == name:
            Rf, tf = moved(f.rotation, f.translation)
            f = dataclasses.replace(f, joint=j.parent, rotation=Rf, translation=tf)
        out_frames.append(f)
    return out_joints, out_bodies, out_frames, {k: x for k, x in values.items() if k != name}


def replace_joint(joints: list[FileJoint], values: dict[str, np.ndarray], name: str, joint_type: str) -> tuple[
        list[FileJoint], dict[str, np.ndarray]]:
    """``joint_type`` of the Gepetto convention for joint ``name``: ``SPHERICAL`` (a ball
    joint at the joint's placement) or ``UJOINT_AB`` (a universal joint: a revolute about
    the joint frame's axis A, then one about B, A and B two of X, Y, Z)."""
    unit = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}
    out = []
    new_values = dict(values)
    for j in joints:
        if j.name == name:
            if joint_type == "SPHERICAL":
                j = dataclasses.replace(j, kind="spherical", axes=(), lower=-math.pi, upper=math.pi)
                new_values[name] = np.array([0.0, 0.0, 0.0, 1.0])
            else:
                a, b = joint_type[-2], joint_type[-1]
                j = dataclasses.replace(j, kind="universal", axes=(unit[a], unit[b]), lower=-math.pi, upper=math.pi)
                new_values[name] = np.zeros(2)
        out.append(j)
    return out, new_values


def joint_line(j: FileJoint, f: FileFrame) -> tuple[np.ndarray, np.ndarray]:
    """The axis line (a point, a unit direction) of the 1-DoF joint ``j`` in the
    coordinates of frame ``f`` fixed to it."""
    d = np.asarray(j.axes[0], dtype=float)
    return f.rotation.T @ (-f.translation), f.rotation.T @ (d / np.linalg.norm(d))


def same_line(p1: np.ndarray, d1: np.ndarray, p2: np.ndarray, d2: np.ndarray, scale: float) -> bool:
    if np.linalg.norm(np.cross(d1, d2)) > LINE_TOLERANCE:
        return False
    gap = (p2 - p1) - d1 * float(d1 @ (p2 - p1))
    return bool(np.linalg.norm(gap) <= LINE_TOLERANCE * max(scale, 1.0))


def coaxial_weld_spins(joints: Sequence[FileJoint], frames: Sequence[FileFrame],
                       closures: Sequence[tuple[str, str, str, str]], platform: str) -> list[tuple[str, str, str]]:
    """The welds whose two frames sit on revolutes about one line once welded: the welded
    pair of bodies then spins freely about that line (an internal mobility the file did
    not mean). For each, the joint to make fixed: a revolute that carries nothing else in
    use (no child joint, no other closure's frame, not the platform), the second frame's
    first, never an actuated one. Returns ``(closure, joint to fix, the other joint)``."""
    by_joint = {j.name: j for j in joints}
    by_frame = {f.name: f for f in frames}
    used: dict[str, set[str]] = {}  # joint -> frames in use on it
    for name, _, f1, f2 in closures:
        for f in (f1, f2):
            used.setdefault(by_frame[f].joint, set()).add(f)
    if platform in by_frame:
        used.setdefault(by_frame[platform].joint, set()).add(platform)
    parents = {j.parent for j in joints}
    scale = max([float(np.linalg.norm(j.translation)) for j in joints] + [1e-3])
    out = []
    for name, kind, f1, f2 in closures:
        if kind != "weld":
            continue
        F1, F2 = by_frame[f1], by_frame[f2]
        j1, j2 = by_joint.get(F1.joint), by_joint.get(F2.joint)
        if j1 is None or j2 is None or j1.kind != "revolute" or j2.kind != "revolute":
            continue
        if not same_line(*joint_line(j1, F1), *joint_line(j2, F2), scale):
            continue
        for fixed, other, frame in ((j2, j1, f2), (j1, j2, f1)):
            if not fixed.actuated and fixed.name not in parents and used.get(fixed.name, set()) == {frame}:
                out.append((name, fixed.name, other.name))
                break
        else:
            raise MechanismFileError(
                f"closure {name}: the weld of {f1} and {f2} joins two revolutes about one line ({j1.name}, {j2.name}), "
                "which leaves the welded bodies a free spin, and neither revolute can be made fixed (each carries "
                "more of the mechanism or is actuated); make the closure a point closure ('3d') or fix one of them")
    return out


def planar_normal(axes_world: Sequence[tuple[str, np.ndarray]]) -> np.ndarray | None:
    """The normal of the plane of a planar mechanism from its joints' world axes
    (``(kind, axis)``): every revolute about one direction and every prismatic
    perpendicular to it; None when the joints do not make the mechanism planar."""
    revolutes = [a / np.linalg.norm(a) for k, a in axes_world if k == "revolute"]
    if not revolutes or any(k in ("spherical", "universal") for k, _ in axes_world):
        return None
    n = revolutes[0]
    if any(np.linalg.norm(np.cross(n, a)) > 1e-9 for a in revolutes):
        return None
    if any(abs(float(n @ a)) > 1e-9 * np.linalg.norm(a) for k, a in axes_world if k == "prismatic"):
        return None
    return n


PLANES = {"xy": (0, 1, 2), "yz": (1, 2, 0), "zx": (2, 0, 1)}
"""A plane of the file's axes: the file's axes that become the task frame's x, y, z."""


def plane_of_normal(n: np.ndarray) -> str | None:
    """The plane (``xy``, ``yz``, ``zx``) perpendicular to the unit ``n``, if it is one of them."""
    for plane, (_, _, k) in PLANES.items():
        if abs(abs(float(n[k])) - 1.0) < 1e-9:
            return plane
    return None


def plane_rotation(plane: str) -> np.ndarray:
    """The task frame of ``plane`` in the file's axes (columns: its x, y, z)."""
    R = np.zeros((3, 3))
    for column, k in enumerate(PLANES[plane]):
        R[k, column] = 1.0
    return R


__all__ = ["COORDINATES", "split_configuration", "join_configuration", "freeze", "replace_joint",
           "coaxial_weld_spins", "planar_normal", "plane_of_normal", "plane_rotation", "PLANES"]

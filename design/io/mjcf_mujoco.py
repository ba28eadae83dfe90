"""Pinocchio's reading of an MJCF file checked against MuJoCo's: the file is compiled by
MuJoCo as well, and at the file's configuration (MuJoCo's ``qpos0``) the world anchor and
axis of every joint, every site, every closure anchor, every body's mass and centre of
mass, and gravity are compared with what the import read through Pinocchio 4.1's parser.

What Pinocchio 4.1 is known to misread is corrected from MuJoCo's values and said
(``FileDeclaration.import_notes``): the pose of the top-level body (ignored by it), a joint
``pos`` given by a ``<default>`` class (dropped: the hinge moves to the body's origin), the
anchor of a ``connect`` on a body without a joint of its own (put at its parent joint).
Any other difference is refused, naming the element and both readings. Elements Pinocchio
drops without a word are refused by name: ``<joint>`` and ``<tendon>`` equalities, and
actuators on tendons. Part of the MJCF import (``pardesign.io.mjcf_import``)."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from pardesign.errors import MechanismFileError
from pardesign.io.file_tree import COORDINATES, rotation_about, rotation_angle
from pardesign.model import symbolic as sm
from pardesign.io.mjcf_parse import FileBody, FileFrame, FileJoint

TOLERANCE = 1e-9
"""Two readings agree when positions [m], directions and masses [kg] differ by at most
this (relative to the mechanism's size or total mass)."""


def refuse_dropped_elements(root: ET.Element, path: Path) -> None:
    """What Pinocchio 4.1's parser drops without a word, refused by name."""
    for eq in root.iter("equality"):
        for e in eq:
            if e.tag in ("joint", "tendon"):
                what = "a coupling of two joints" if e.tag == "joint" else "a tendon length"
                raise MechanismFileError(f"{path}: <equality><{e.tag} name={e.get('name')!r}> ({what}) is not supported: "
                                         "Pinocchio's parser drops it; only connect and weld closures are read")
    for tendon in root.iter("tendon"):
        if len(tendon):
            raise MechanismFileError(f"{path}: <tendon> elements are not supported (Pinocchio's parser drops them)")
    actuators = root.find("actuator")
    for a in list(actuators) if actuators is not None else []:
        if a.get("tendon") is not None or a.get("site") is not None:
            raise MechanismFileError(f"{path}: actuator {a.get('name') or a.tag!r} drives a "
                                     f"{'tendon' if a.get('tendon') is not None else 'site'}; only joint actuators are read")


def forward(joints: Sequence[FileJoint], q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """The world placement (R, t) of every joint frame of the records at ``q`` (after the
    joint's motion), and of the universe."""
    out = {"universe": (np.eye(3), np.zeros(3))}
    k = 0
    for j in joints:
        n = COORDINATES[j.kind]
        v = q[k : k + n]
        k += n
        Rp, tp = out[j.parent]
        R, t = Rp @ j.rotation, Rp @ j.translation + tp
        if j.kind == "revolute":
            R = R @ rotation_about(j.axes[0], float(v[0]))
        elif j.kind == "prismatic":
            t = t + R @ (np.asarray(j.axes[0], dtype=float) * float(v[0]))
        elif j.kind == "universal":
            R = R @ rotation_about(j.axes[0], float(v[0])) @ rotation_about(j.axes[1], float(v[1]))
        else:
            quat = np.asarray(v, dtype=float) / np.linalg.norm(v)  # (x, y, z, w)
            R = R @ np.asarray(sm.quat_to_rot(*quat), dtype=float)
        out[j.name] = (R, t)
    return out


def _joint_world(joints: Sequence[FileJoint], q: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Per MuJoCo joint name: the world anchor and axis of the records' reading (a universal
    joint ``X`` is MuJoCo's hinges ``X_1``, ``X_2``; a ball has no axis)."""
    frames = forward(joints, q)
    k, out = 0, {}
    for j in joints:
        Rp, tp = frames[j.parent]
        R0, anchor = Rp @ j.rotation, Rp @ j.translation + tp  # the frame before the joint's motion
        v = q[k : k + COORDINATES[j.kind]]
        k += COORDINATES[j.kind]
        if j.kind == "universal":
            out[f"{j.name}_1"] = (anchor, R0 @ j.axes[0])
            out[f"{j.name}_2"] = (anchor, R0 @ rotation_about(j.axes[0], float(v[0])) @ j.axes[1])
        elif j.kind == "spherical":
            out[j.name] = (anchor, np.zeros(3))
        else:
            out[j.name] = (anchor, R0 @ j.axes[0])
    return out


def compile_with_mujoco(path: Path) -> Any:
    """MuJoCo's model of the file (massless moving bodies lifted to its bounds, as the judge
    does), or the reason it cannot be compiled."""
    import mujoco

    try:
        spec = mujoco.MjSpec.from_file(str(path))
        if spec.compiler.boundmass <= 0:
            spec.compiler.boundmass = 1e-12
        if spec.compiler.boundinertia <= 0:
            spec.compiler.boundinertia = 1e-14
        return spec.compile()
    except (ValueError, RuntimeError) as e:
        return str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__


def cross_check(path: Path, joints: list[FileJoint], bodies: list[FileBody], frames: list[FileFrame],
                closures: Sequence[tuple[str, str, str, str]], q: np.ndarray, gravity: Sequence[float],
                key: str | None = None) -> tuple[list[FileJoint], list[FileBody], list[FileFrame], list[str]]:
    """The records corrected where Pinocchio 4.1 misreads what MuJoCo compiles (see the
    module docstring), with one note per correction; a ``MechanismFileError`` naming the
    element and both readings for any other difference. Compared at ``q``: the file's
    ``qpos0``, or its keyframe ``key``."""
    import mujoco

    model = compile_with_mujoco(path)
    if isinstance(model, str):
        return joints, bodies, frames, [f"not checked against MuJoCo: it cannot compile the file ({model})"]
    data = mujoco.MjData(model)
    if key is not None:
        data.qpos[:] = model.key_qpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, key)]
    mujoco.mj_kinematics(model, data)
    notes: list[str] = []
    scale = max([float(np.linalg.norm(data.xpos[b])) for b in range(model.nbody)] + [1e-3])
    tol = TOLERANCE * max(scale, 1.0)

    def name(kind: Any, i: int) -> str:
        return mujoco.mj_id2name(model, kind, i) or ""

    # the top-level body's pose, which Pinocchio's parser ignores: a rigid move of the whole tree
    top = [b for b in range(1, model.nbody) if int(model.body_parentid[b]) == 0]
    if top:
        T_R, T_t = np.array(data.xmat[top[0]]).reshape(3, 3), np.array(data.xpos[top[0]])
        if not (np.allclose(T_R, np.eye(3), atol=1e-12) and np.allclose(T_t, 0.0, atol=1e-12)):
            moved_joints = [dataclasses.replace(j, rotation=T_R @ j.rotation, translation=T_R @ j.translation + T_t)
                            if j.parent == "universe" else j for j in joints]
            moved_frames = [dataclasses.replace(f, rotation=T_R @ f.rotation, translation=T_R @ f.translation + T_t)
                            if f.joint == "universe" else f for f in frames]
            if _largest_gap(model, data, moved_joints, moved_frames, q) < _largest_gap(model, data, joints, frames, q):
                joints, frames = moved_joints, moved_frames
                notes.append(f"body {name(mujoco.mjtObj.mjOBJ_BODY, top[0])!r}: its pose (pos {_v(T_t)}, rotation "
                             f"{_v(np.degrees(sm.rot_to_rotvec(T_R)))} deg as a rotation vector) is ignored by Pinocchio's parser; "
                             "taken from MuJoCo")
    # joints: anchors (a dropped default-class pos is corrected) and axes (refused)
    by_name = {j.name: j for j in joints}
    for jid in range(model.njnt):
        jname = name(mujoco.mjtObj.mjOBJ_JOINT, jid)
        ours = _joint_world(joints, q)
        if jname not in ours:
            continue
        anchor, axis = ours[jname]
        mj_anchor, mj_axis = np.array(data.xanchor[jid]), np.array(data.xaxis[jid])
        if np.linalg.norm(axis) > 0 and np.linalg.norm(axis / np.linalg.norm(axis) - mj_axis) > 1e-9:
            raise MechanismFileError(f"{path}: joint {jname!r}: Pinocchio reads its axis as {_v(axis)}, MuJoCo as "
                                     f"{_v(mj_axis)} (world, at the file's configuration)")
        gap = mj_anchor - anchor
        if np.linalg.norm(gap) > tol:
            own = by_name.get(jname)
            if own is None:  # a universal joint's hinge: its pos is the other's too
                raise MechanismFileError(f"{path}: joint {jname!r}: Pinocchio reads its anchor at {_v(anchor)}, MuJoCo "
                                         f"at {_v(mj_anchor)} [m] (world)")
            joints, bodies, frames = _move_joint_origin(joints, bodies, frames, jname, gap, q)
            by_name = {j.name: j for j in joints}
            notes.append(f"joint {jname!r}: Pinocchio reads its anchor at {_v(anchor)}, MuJoCo at {_v(mj_anchor)} [m] "
                         "(a pos given by a default class, which Pinocchio's parser drops); MuJoCo's taken")
    placements = forward(joints, q)
    # sites: one Pinocchio dropped (a site of the top-level body) is taken from MuJoCo
    ours_joints = {j.name for j in joints}
    for sid in range(model.nsite):
        sname = name(mujoco.mjtObj.mjOBJ_SITE, sid)
        f = next((x for x in frames if x.name == sname), None)
        if f is None and sname:
            joint = _joint_of_body(model, int(model.site_bodyid[sid]), ours_joints)
            R, t = placements[joint]
            site_R = np.array(data.site_xmat[sid]).reshape(3, 3)
            frames.append(FileFrame(sname, joint, R.T @ site_R, R.T @ (np.array(data.site_xpos[sid]) - t)))
            notes.append(f"site {sname!r}: dropped by Pinocchio's parser (a site of body "
                         f"{name(mujoco.mjtObj.mjOBJ_BODY, int(model.site_bodyid[sid]))!r}); taken from MuJoCo")
            continue
        if f is None:
            continue
        R, t = placements[f.joint]
        ours_t = R @ f.translation + t
        if np.linalg.norm(ours_t - data.site_xpos[sid]) > tol:
            raise MechanismFileError(f"{path}: site {sname!r}: Pinocchio reads it at {_v(ours_t)}, MuJoCo at "
                                     f"{_v(data.site_xpos[sid])} [m] (world)")
    # closure anchors: a connect on a jointless body gets its anchor at the parent joint in Pinocchio's reading
    connects = [c for c in closures if c[1] == "point"]
    mj_connects = [i for i in range(model.neq) if int(model.eq_type[i]) == int(mujoco.mjtEq.mjEQ_CONNECT)]
    if len(connects) == len(mj_connects):
        for (cname, _, f1, f2), eid in zip(connects, mj_connects):
            b1, b2 = int(model.eq_obj1id[eid]), int(model.eq_obj2id[eid])
            if int(model.eq_objtype[eid]) == int(mujoco.mjtObj.mjOBJ_SITE):  # connect site1/site2
                worlds = [np.array(data.site_xpos[b1]), np.array(data.site_xpos[b2])]
            else:  # the anchor in body 1 and its point in body 2 (MuJoCo computes it at qpos0)
                worlds = [np.array(data.xmat[b]).reshape(3, 3) @ model.eq_data[eid][3 * i : 3 * i + 3] + data.xpos[b]
                          for i, b in enumerate((b1, b2))]
            fixed = []
            for fname, mj_world in zip((f1, f2), worlds):
                k = next(i for i, x in enumerate(frames) if x.name == fname)
                f = frames[k]
                R, t = placements[f.joint]
                ours_t = R @ f.translation + t
                if np.linalg.norm(ours_t - mj_world) > tol:
                    frames[k] = dataclasses.replace(f, translation=R.T @ (mj_world - t))
                    fixed.append(f"{_v(ours_t)} for {_v(mj_world)}")
            if fixed:
                notes.append(f"connect {cname!r}: Pinocchio reads its anchors at {' and '.join(fixed)} [m] in MuJoCo's "
                             "reading (an anchor on a body without a joint of its own, which Pinocchio's parser puts "
                             "at the parent joint); MuJoCo's taken")
    # welds: whether each holds at q, in both readings (their conventions differ; a weld one reads
    # closed and the other open was read differently)
    welds = [c for c in closures if c[1] == "weld"]
    mj_welds = [i for i in range(model.neq) if int(model.eq_type[i]) == int(mujoco.mjtEq.mjEQ_WELD)]
    if len(welds) == len(mj_welds) and welds:
        mujoco.mj_forward(model, data)
        rows = (np.asarray(data.efc_type) == int(mujoco.mjtConstraint.mjCNSTR_EQUALITY))
        by_name_frames = {f.name: f for f in frames}
        for (cname, _, f1, f2), eid in zip(welds, mj_welds):
            mine = rows & (np.asarray(data.efc_id) == eid)
            mj_gap = float(np.abs(np.asarray(data.efc_pos)[mine]).max()) if mine.any() else 0.0
            ends = []
            for fname in (f1, f2):
                f = by_name_frames[fname]
                R, t = placements[f.joint]
                ends.append((R @ f.rotation, R @ f.translation + t))
            (R1, t1), (R2, t2) = ends
            angle = rotation_angle(R1.T @ R2)
            ours_gap = max(float(np.linalg.norm(t2 - t1)), angle)
            if (ours_gap <= tol) != (mj_gap <= tol):
                raise MechanismFileError(f"{path}: weld {cname!r} at the file's configuration: Pinocchio's reading "
                                         f"{'holds' if ours_gap <= tol else f'is open by {ours_gap:.3g} m or rad'}, MuJoCo's "
                                         f"{'holds' if mj_gap <= tol else f'is open by {mj_gap:.3g}'}")
    # masses, centres of mass and inertias, per joint of the records (MuJoCo's bodies gathered on it)
    ours_inertia: dict[str, list[tuple[float, np.ndarray, np.ndarray]]] = {}
    for b in bodies:
        R, t = placements[b.joint]
        ours_inertia.setdefault(b.joint, []).append((b.mass, R @ b.com + t, R @ b.inertia @ R.T))
    mj_inertia: dict[str, list[tuple[float, np.ndarray, np.ndarray]]] = {}
    lifted: dict[str, int] = {}
    for body in range(1, model.nbody):
        joint = _joint_of_body(model, body, ours_joints)
        if joint == "universe":
            continue
        Ri = np.array(data.ximat[body]).reshape(3, 3)
        mj_inertia.setdefault(joint, []).append((float(model.body_mass[body]), np.array(data.xipos[body]),
                                                  Ri @ np.diag(model.body_inertia[body]) @ Ri.T))
        lifted[joint] = lifted.get(joint, 0) + int(model.body_mass[body] <= 2e-12)
    for joint in sorted(set(ours_inertia) | set(mj_inertia)):
        m1, c1, I1 = _gathered(ours_inertia.get(joint, []))
        m2, c2, I2 = _gathered(mj_inertia.get(joint, []))
        n = lifted.get(joint, 0)
        what = f"the bodies on joint {joint!r}"
        if abs(m1 - m2) > 1e-9 * max(m2, 1.0) + 2e-12 * n:
            raise MechanismFileError(f"{path}: {what} weigh {m1:.9g} kg in Pinocchio's reading and {m2:.9g} kg in MuJoCo's")
        if min(m1, m2) > 1e-9 and np.linalg.norm(c1 - c2) > tol:
            raise MechanismFileError(f"{path}: {what} have their centre of mass at {_v(c1)} in Pinocchio's reading and "
                                     f"{_v(c2)} in MuJoCo's [m] (world)")
        if np.abs(I1 - I2).max() > 1e-9 * max(float(np.abs(I2).max()), 1e-9) + 1e-13 * n + 2e-12 * n * scale ** 2:
            raise MechanismFileError(f"{path}: {what} have the inertia {_v(np.diag(I1))} (diagonal, world, about their "
                                     f"centre of mass) in Pinocchio's reading and {_v(np.diag(I2))} in MuJoCo's [kg m^2]")
    mj_g = np.array(model.opt.gravity)
    if np.abs(mj_g - np.asarray(gravity, dtype=float)).max() > 1e-12:
        raise MechanismFileError(f"{path}: gravity reads {_v(gravity)} here and {_v(mj_g)} in MuJoCo [m/s^2]")
    return joints, bodies, frames, notes


def _joint_of_body(model: Any, body: int, ours: set[str]) -> str:
    """The records' joint that carries MuJoCo body ``body`` (its own last joint or the nearest
    ancestor's; a universal joint's hinges ``X_1``, ``X_2`` are ``X``), or the universe."""
    import mujoco

    while body != 0:
        n = int(model.body_jntnum[body])
        if n > 0:
            jname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, int(model.body_jntadr[body]) + n - 1) or ""
            for candidate in (jname, jname.rsplit("_", 1)[0]):
                if candidate in ours:
                    return candidate
            raise MechanismFileError(f"body {mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body)!r}: its joint "
                                     f"{jname!r} is not in Pinocchio's reading")
        body = int(model.body_parentid[body])
    return "universe"


def _gathered(parts: Sequence[tuple[float, np.ndarray, np.ndarray]]) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2] of rigid parts (mass, centre,
    inertia about their centre, one frame)."""
    m = float(sum(p[0] for p in parts))
    if m <= 0:
        return 0.0, np.zeros(3), np.zeros((3, 3)) + sum((p[2] for p in parts), np.zeros((3, 3)))
    c = sum((p[0] * p[1] for p in parts), np.zeros(3)) / m
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        r = ci - c
        I = I + Ii + mi * (float(r @ r) * np.eye(3) - np.outer(r, r))
    return m, c, I


def _largest_gap(model: Any, data: Any, joints: Sequence[FileJoint], frames: Sequence[FileFrame], q: np.ndarray) -> float:
    """The largest distance [m] between the records' and MuJoCo's joint anchors and sites."""
    import mujoco

    gaps = [0.0]
    ours = _joint_world(joints, q)
    for jid in range(model.njnt):
        jname = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, jid)
        if jname in ours:
            gaps.append(float(np.linalg.norm(ours[jname][0] - data.xanchor[jid])))
    placements = forward(joints, q)
    for sid in range(model.nsite):
        f = next((x for x in frames if x.name == mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SITE, sid)), None)
        if f is not None:
            R, t = placements[f.joint]
            gaps.append(float(np.linalg.norm(R @ f.translation + t - data.site_xpos[sid])))
    return max(gaps)


def _move_joint_origin(joints: list[FileJoint], bodies: list[FileBody], frames: list[FileFrame], name: str,
                       gap_world: np.ndarray, q: np.ndarray) -> tuple[list[FileJoint], list[FileBody], list[FileFrame]]:
    """The joint ``name``'s origin moved by ``gap_world`` [m] (world, at ``q``) with every
    body, frame and child joint on it kept where it is: only the axis moves."""
    placements = forward(joints, q)
    j = next(x for x in joints if x.name == name)
    Rp, _ = placements[j.parent]
    R_after, _ = placements[name]
    shift_parent = Rp.T @ gap_world  # in the parent's frame
    shift_own = R_after.T @ gap_world  # in the joint's frame after its motion
    out = []
    for x in joints:
        if x.name == name:
            x = dataclasses.replace(x, translation=x.translation + shift_parent)
        elif x.parent == name:
            x = dataclasses.replace(x, translation=x.translation - shift_own)
        out.append(x)
    bodies = [dataclasses.replace(b, com=b.com - shift_own) if b.joint == name else b for b in bodies]
    frames = [dataclasses.replace(f, translation=f.translation - shift_own) if f.joint == name else f for f in frames]
    return out, bodies, frames


def _v(x: Any) -> str:
    return "(" + ", ".join(f"{float(v):.6g}" for v in x) + ")"


__all__ = ["cross_check", "refuse_dropped_elements", "compile_with_mujoco", "forward"]

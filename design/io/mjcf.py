"""MJCF export of a declared mechanism at a configuration (``export --format mjcf``).

The model is written at the closed configuration ``q``: every body frame is its joint
frame at ``q`` (Pinocchio's ``liMi``), and every hinge and slide joint has ``ref`` = its
value at ``q``, so that the MJCF coordinates are the declaration's. A universal joint is
two hinges in one body (the first axis expressed after the second rotation, as MuJoCo
composes the joints of a body); a spherical joint is a ``ball`` (its quaternion has no
reference: MJCF's identity is the declaration's ``q`` there). Bodies carry their mass,
centre of mass and full inertia; frames are ``site``s; cut spherical joints are
``connect`` equalities (anchor in the first body), welds ``weld`` equalities (the
relative pose at ``q``); actuated joints get a ``motor``. All chains hang from one fixed
``base`` body: Pinocchio 4.1's MJCF parser reads only the first body tree of
``worldbody``.
"""

from __future__ import annotations

import json
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from pardesign.analysis.mujoco_verdict import BOUND_INERTIA, BOUND_MASS
from pardesign.io.atomic import write_text
from pardesign.model.mechanism import Mechanism

METADATA = "pardesign."
"""Prefix of the ``<custom><text>`` entries naming the exported mechanism, its design,
platform site, task kind and actuated joints (read back by ``pardesign.io.mjcf_import``)."""

BASE = "base"
"""The fixed body every chain hangs from."""


def _vec(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.asarray(v, dtype=float).ravel())


def _quat(R: np.ndarray) -> str:
    q = pin.Quaternion(np.asarray(R, dtype=float))
    return _vec([q.w, q.x, q.y, q.z])  # MJCF order: w x y z


def mjcf_document(mech: Mechanism, q: np.ndarray) -> str:
    """The MJCF text of ``mech`` at closed configuration ``q``."""
    pm = mech.model
    pm.update(q, jacobians=False)
    record = pm.record
    root = ET.Element("mujoco", model=mech.name)
    # boundmass/boundinertia: MuJoCo refuses a moving body without mass (a massless link of the
    # model); with these lower bounds it opens the file. Pinocchio's parser applies them too, so
    # the massless links are listed in the metadata and the import reads them massless again
    # (README, "export")
    ET.SubElement(root, "compiler", angle="radian", inertiafromgeom="false", autolimits="true",
                  boundmass=repr(BOUND_MASS), boundinertia=repr(BOUND_INERTIA))
    ET.SubElement(root, "option", gravity=" ".join(repr(float(g)) for g in mech.declaration.gravity))
    custom = ET.SubElement(root, "custom")  # what ``from_mjcf`` needs to read the file back as this mechanism
    decl = mech.declaration
    # an imported mechanism names the registered one whose task coordinates it borrows, if any
    like = getattr(decl, "like", decl)
    design = getattr(decl, "like_design", mech.design) if like is not decl else mech.design
    entries = [("platform", pm.record.platform_frame), ("task", mech.task.kind),
               ("actuated", ",".join(j.name for j in pm.record.joints if j.actuated))]
    if like is not None:
        entries += [("like", like.name), ("design", json.dumps(dict(design), sort_keys=True))]
    if decl.prescribed_workspace:
        entries.append(("workspace", json.dumps([list(b) for b in decl.prescribed_workspace])))
    heavy = {b.joint for b in record.bodies if float(b.mass) > 0 or np.any(np.asarray(b.inertia, float) != 0)}
    massless = [j.name for j in record.joints if j.name not in heavy]
    if massless:
        entries.append(("massless", ",".join(massless)))
    if record.cones:  # MuJoCo's ball-joint range bounds the whole rotation angle, not the tilt of one axis
        entries.append(("unexported", "cone limits " + ", ".join(c.name for c in record.cones)))
    for key, value in entries:
        ET.SubElement(custom, "text", name=f"{METADATA}{key}", data=value)
    world = ET.SubElement(root, "worldbody")
    base = ET.SubElement(world, "body", name=BASE, pos="0 0 0")
    ET.SubElement(base, "inertial", pos="0 0 0", mass="0", diaginertia="0 0 0")
    elements = {"universe": base}
    inertias: dict[str, pin.Inertia] = {}
    for b in record.bodies:  # several bodies on one joint: one inertia
        inertia = pin.Inertia(float(b.mass), np.asarray(b.com, float).reshape(3), np.asarray(b.inertia, float))
        inertias[b.joint] = inertias[b.joint] + inertia if b.joint in inertias else inertia
    for j in record.joints:
        ji = pm.joints[j.name]
        M = pm.data.liMi[ji.pin_id]  # the joint frame at q in its parent's
        body = ET.SubElement(elements[j.parent], "body", name=j.name, pos=_vec(M.translation), quat=_quat(M.rotation))
        qj = q[ji.idx_q : ji.idx_q + ji.nq]
        limits = f"{float(j.lower):.17g} {float(j.upper):.17g}"  # the joint's range [rad or m]
        if j.kind == "revolute":
            ET.SubElement(body, "joint", name=j.name, type="hinge", axis=_vec(j.axes[0]), ref=f"{qj[0]:.17g}", range=limits)
        elif j.kind == "prismatic":
            ET.SubElement(body, "joint", name=j.name, type="slide", axis=_vec(j.axes[0]), ref=f"{qj[0]:.17g}", range=limits)
        elif j.kind == "universal":
            a1, a2 = (np.asarray(a, dtype=float) / np.linalg.norm(np.asarray(a, dtype=float)) for a in j.axes)
            first = pin.AngleAxis(float(qj[1]), a2).matrix().T @ a1  # the first axis seen after the second rotation
            ET.SubElement(body, "joint", name=f"{j.name}_1", type="hinge", axis=_vec(first), ref=f"{qj[0]:.17g}", range=limits)
            ET.SubElement(body, "joint", name=f"{j.name}_2", type="hinge", axis=_vec(a2), ref=f"{qj[1]:.17g}", range=limits)
        else:  # spherical: the ball's identity is the configuration at q
            ET.SubElement(body, "joint", name=j.name, type="ball")
        inertia = inertias.get(j.name, pin.Inertia.Zero())  # a massless link is written with zero inertia, not left out
        I = inertia.inertia
        if np.any(I != 0.0):
            ET.SubElement(body, "inertial", pos=_vec(inertia.lever), mass=f"{inertia.mass:.17g}",
                          fullinertia=_vec([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]]))
        else:  # MuJoCo refuses a zero ``fullinertia`` (not positive definite) but reads a zero ``diaginertia``
            ET.SubElement(body, "inertial", pos=_vec(inertia.lever), mass=f"{inertia.mass:.17g}", diaginertia="0 0 0")
        elements[j.name] = body
    for f in record.frames:
        M = f.placement
        ET.SubElement(elements[f.joint], "site", name=f.name, pos=_vec(M.translation), quat=_quat(np.asarray(M.rotation, dtype=float)))
    if record.closures:
        equality = ET.SubElement(root, "equality")
        specs = {f.name: f for f in record.frames}
        for c in record.closures:
            f1, f2 = specs[c.frame1], specs[c.frame2]
            body1 = BASE if f1.joint == "universe" else f1.joint
            body2 = BASE if f2.joint == "universe" else f2.joint
            if c.kind == "point":
                ET.SubElement(equality, "connect", name=c.name, body1=body1, body2=body2, anchor=_vec(f1.placement.translation))
            else:  # the relative pose of the bodies at q, where the closure holds
                ET.SubElement(equality, "weld", name=c.name, body1=body1, body2=body2)
    actuators = [j for j in record.joints if j.actuated]
    if actuators:
        act = ET.SubElement(root, "actuator")
        for j in actuators:
            ET.SubElement(act, "motor", name=f"motor_{j.name}", joint=j.name if j.kind != "universal" else f"{j.name}_1")
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def write_mjcf(mech: Mechanism, q: np.ndarray, path: str | os.PathLike) -> Path:
    """Write ``mjcf_document`` to ``path`` atomically."""
    return write_text(path, mjcf_document(mech, q))

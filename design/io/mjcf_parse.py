"""Reading an MJCF file through Pinocchio's parser: the joint tree (hinges, slides, balls,
universal joints), bodies, sites and closure equalities as plain records, and the file's
own metadata and actuators (parsed as data). Part of the MJCF import (``pardesign.io.mjcf_import``)."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import pinocchio as pin

from pardesign.errors import MechanismFileError
from pardesign.io.mjcf import METADATA


_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


@dataclass(frozen=True)
class FileJoint:
    name: str
    parent: str
    kind: str
    rotation: np.ndarray
    translation: np.ndarray
    axes: tuple[np.ndarray, ...]
    lower: float
    upper: float
    actuated: bool


@dataclass(frozen=True)
class FileBody:
    joint: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class FileFrame:
    name: str
    joint: str
    rotation: np.ndarray
    translation: np.ndarray


def read_metadata(root: ET.Element) -> dict[str, str]:
    """The ``<custom><text name="pardesign.*" data=...>`` entries, without the prefix."""
    out = {}
    for text in root.iter("text"):
        name = text.get("name", "")
        if name.startswith(METADATA):
            out[name[len(METADATA):]] = text.get("data", "")
    return out


def read_actuators(root: ET.Element) -> list[str]:
    """The joints that the file's actuators drive, in file order (a universal joint's
    first hinge ``X_1`` counts as nothing: only 1-DoF joints are actuated)."""
    names = []
    actuator = root.find("actuator")
    for a in list(actuator) if actuator is not None else []:
        if a.get("joint"):
            names.append(str(a.get("joint")))
    return names


def _axis(jm: Any, name: str) -> np.ndarray:
    short = jm.shortname()
    if short[-1] in _AXES and short[:-1] in ("JointModelR", "JointModelP", "JointModelRUB"):
        return np.array(_AXES[short[-1]])
    try:
        return np.asarray(jm.extract().axis, dtype=float).copy()
    except AttributeError:
        raise MechanismFileError(f"joint {name!r} is a {short}; supported: hinge, slide, ball and two hinges in one body "
                                 "(a universal joint)") from None


def _kind(jm: Any) -> str | None:
    short = jm.shortname()
    if short.startswith(("JointModelRUB", "JointModelRevoluteUnbounded")):
        return "unbounded"
    if short.startswith(("JointModelR", "JointModelRevolute")):
        return "revolute"
    if short.startswith(("JointModelP", "JointModelPrismatic")) and not short.startswith("JointModelPlanar"):
        return "prismatic"
    if short == "JointModelSpherical":
        return "spherical"
    if short == "JointModelComposite":
        return "composite"
    return None


def _limits(model: Any, jm: Any, kind: str, name: str, ref: np.ndarray, unset_range_turns: bool = False) -> tuple[float, float]:
    """The joint's range in its coordinate (MJCF ``range``, as MuJoCo reads it). Pinocchio
    4.1's parser returns ``range - ref`` while its coordinate is MuJoCo's ``qpos``
    (``ref`` at ``qpos0``): the ``ref`` is added back. ``unset_range_turns``: a range of
    zero width at zero is no range (URDF's default when ``lower``/``upper`` are not written)."""
    if kind == "spherical":
        return -math.pi, math.pi
    lo = model.lowerPositionLimit[jm.idx_q : jm.idx_q + jm.nq] + ref
    hi = model.upperPositionLimit[jm.idx_q : jm.idx_q + jm.nq] + ref
    lower, upper = float(np.max(lo)), float(np.min(hi))  # a universal joint: the tighter of its hinges' ranges
    if unset_range_turns and lower == 0.0 and upper == 0.0:
        lower, upper = -math.inf, math.inf
    if not (math.isfinite(lower) and math.isfinite(upper)) or abs(lower) > 1e10 or abs(upper) > 1e10:
        if kind == "prismatic":
            raise MechanismFileError(f"prismatic (slide) joint {name!r} has no range; give it one (MJCF range=\"LO HI\", "
                                     "URDF <limit lower= upper=> [m]) so that "
                                     "its limits can be checked")
        return -math.pi, math.pi
    if not lower < upper:
        raise MechanismFileError(f"joint {name!r} has an empty range [{lower:g}, {upper:g}]; give lower < upper")
    return lower, upper


def _joint_name(model: Any, jid: int, kind: str) -> str:
    """The declaration's name of a parsed joint: a universal joint written by ``export`` as
    hinges ``X_1``, ``X_2`` (parsed as ``Composite_X_1``) is ``X`` again."""
    name = str(model.names[jid])
    if kind == "composite":
        name = re.sub(r"^Composite_", "", name)
        name = re.sub(r"_1$", "", name)
    return name


def parse_file(path: Path) -> tuple[Any, Any, Any]:
    try:
        return pin.buildModelAndConstraintsFromMJCF(str(path))
    except (RuntimeError, ValueError, OSError, IndexError) as e:
        lines = [ln.strip() for ln in str(e).strip().splitlines() if ln.strip() and not ln.strip().startswith("From file")]
        raise MechanismFileError(f"{path}: Pinocchio cannot read this MJCF file: {lines[-1] if lines else type(e).__name__}") from None


def read_tree(model: Any, actuated: Sequence[str], unset_range_turns: bool = False, key: str | None = None) -> tuple[
        list[FileJoint], list[FileBody], dict[int, str], np.ndarray]:
    """Joints, bodies, the declaration's name of each parsed joint id, and the file's
    configuration in the declaration's layout (1-DoF values, universal pairs, quaternions):
    ``qpos0``, or the ``<keyframe>`` ``key`` (Pinocchio's parser keeps both, quaternions
    reordered). ``unset_range_turns``: see ``_limits``."""
    qpos0 = np.asarray(model.referenceConfigurations["qpos0"], dtype=float) if "qpos0" in model.referenceConfigurations \
        else pin.neutral(model)
    keys = [k.key() for k in model.referenceConfigurations if k.key() != "qpos0"]
    if key is not None and key not in keys:
        raise MechanismFileError(f"keyframe {key!r} is not in the file; keyframes: {', '.join(keys) or 'none'}")
    configuration = qpos0 if key is None else np.asarray(model.referenceConfigurations[key], dtype=float)
    if not np.all(np.isfinite(configuration)) or configuration.size != model.nq:
        raise MechanismFileError(f"keyframe {key!r} must give {model.nq} finite joint values")
    joints: list[FileJoint] = []
    bodies: list[FileBody] = []
    names: dict[int, str] = {0: "universe"}
    q_parts: list[np.ndarray] = []
    for jid in range(1, model.njoints):
        jm = model.joints[jid]
        kind = _kind(jm)
        raw = str(model.names[jid])
        if kind is None:
            what = "a floating base" if jm.shortname() == "JointModelFreeFlyer" else jm.shortname()
            raise MechanismFileError(f"joint {raw!r} is {what}; supported: hinge, slide, ball and two hinges in one body "
                                     "(a universal joint), with a fixed base")
        name = _joint_name(model, jid, kind)
        M = model.jointPlacements[jid]
        R, t = np.array(M.rotation), np.array(M.translation)
        if not (np.all(np.isfinite(R)) and np.all(np.isfinite(t))):
            raise MechanismFileError(f"joint {raw!r}: its body's placement is not finite (pos, quat or axis in the file)")
        qj = configuration[jm.idx_q : jm.idx_q + jm.nq]
        if kind == "composite":
            c = jm.extract()
            subs = list(c.joints)
            if len(subs) != 2 or any(_kind(s) != "revolute" for s in subs):
                raise MechanismFileError(f"body of joint {raw!r} has joints {[s.shortname() for s in subs]}; several "
                                         "joints in one body are supported only as two hinges (a universal joint)")
            P1, P2 = c.jointPlacements[0], c.jointPlacements[1]
            if np.abs(P2.translation).max() > 1e-12:
                raise MechanismFileError(f"the two hinges of {raw!r} do not pass through one point (a universal joint "
                                         "needs that)")
            a1 = P2.rotation.T @ _axis(subs[0], raw)  # M = P1 R(a1', q1) P2 R(a2, q2) = P1 P2 R(P2^T a1', q1) R(a2, q2)
            a2 = _axis(subs[1], raw)
            if abs(float(a1 @ a2)) > 1e-9:
                raise MechanismFileError(f"the two hinges of {raw!r} are not orthogonal (a universal joint needs that)")
            M = M * P1 * P2
            R, t = np.array(M.rotation), np.array(M.translation)
            axes: tuple[np.ndarray, ...] = (a1, a2)
            kind = "universal"
        elif kind == "unbounded":  # (cos, sin) in Pinocchio; one angle here
            axes, kind, qj = (_axis(jm, raw),), "revolute", np.array([math.atan2(qj[1], qj[0])])
        elif kind == "spherical":
            axes = ()
        else:
            axes = (_axis(jm, raw),)
        ref = np.asarray(qpos0[jm.idx_q : jm.idx_q + jm.nq], dtype=float) if kind in ("revolute", "prismatic", "universal") \
            else np.zeros(jm.nq)
        # a continuous joint (cos, sin in Pinocchio) turns fully; its limits are on (cos, sin), not an angle
        lower, upper = (-math.pi, math.pi) if _kind(jm) == "unbounded" else _limits(model, jm, kind, raw, ref, unset_range_turns)
        joints.append(FileJoint(name, names[int(model.parents[jid])], kind, R, t, axes, lower, upper, name in actuated))
        names[jid] = name
        q_parts.append(np.asarray(qj, dtype=float))
        inertia = model.inertias[jid]
        if inertia.mass > 0 or np.any(inertia.inertia != 0):
            bodies.append(FileBody(name, float(inertia.mass), np.array(inertia.lever), np.array(inertia.inertia)))
    return joints, bodies, names, np.concatenate(q_parts) if q_parts else np.zeros(0)


def read_frames(model: Any, names: dict[int, str]) -> list[FileFrame]:
    out = []
    for f in model.frames:
        if f.type == pin.FrameType.OP_FRAME:
            out.append(FileFrame(str(f.name), names[int(f.parentJoint)], np.array(f.placement.rotation), np.array(f.placement.translation)))
    return out


def equality_names(root: ET.Element, tag: str) -> list[str]:
    """The names of the file's ``connect`` or ``weld`` equalities, in file order (Pinocchio
    keeps the order but not the names)."""
    return [str(e.get("name", "")) for eq in root.iter("equality") for e in eq if e.tag == tag]


def read_closures(points: Any, welds: Any, names: dict[int, str], root: ET.Element, sites: set[str]) -> tuple[
        list[FileFrame], list[tuple[str, str, str, str]]]:
    frames: list[FileFrame] = []
    closures = []
    taken = set(sites)
    for kind, tag, models in (("point", "connect", points), ("weld", "weld", welds)):
        given = equality_names(root, tag)
        named = len(given) == len(models) and all(given)  # by position only when every one is named
        for k, cm in enumerate(models):
            name = str(cm.name) or (given[k] if named else f"{tag}{k}")
            pair = []
            for side, (jid, M) in enumerate(((cm.joint1_id, cm.joint1_placement), (cm.joint2_id, cm.joint2_placement)), 1):
                fname = f"{name}_anchor{side}"  # the connect/weld anchor in body 1 or 2
                while fname in taken:  # a site of that name (a file exported from an import holds them)
                    fname += "_"
                taken.add(fname)
                frames.append(FileFrame(fname, names[int(jid)], np.array(M.rotation), np.array(M.translation)))
                pair.append(fname)
            closures.append((name, kind, pair[0], pair[1]))
    return frames, closures

"""URDF import: a mechanism declared by a URDF file and a closures file in the Gepetto
convention (``example-parallel-robots``: ``robots/<name>/robot.urdf`` and ``robot.yaml``).

The URDF is read through Pinocchio's URDF parser (``buildModelFromXML``: joints, fixed
joints merged into their parents, inertias, one frame per link and joint); meshes are
neither needed nor loaded. The closures file is YAML, parsed as data (``yaml.safe_load``):

- ``closed_loop``: pairs of frame names (links or joints of the URDF) to close;
- ``type``: per pair, ``3d`` (the two frame origins coincide: a point closure, a cut
  spherical joint) or ``6d`` (the two frames coincide: a weld); default ``6d``;
- ``name_mot``: the actuated joints;
- ``joint_name`` / ``joint_type``: joints to replace, ``SPHERICAL`` (a ball joint at the
  joint's placement), ``UJOINT_AB`` (a universal joint: a revolute about the joint
  frame's axis A, then one about B; A, B two of X, Y, Z) or ``FIXED`` (made rigid at its
  home value), as the convention's loader (``loader_tools.completeRobotLoader``) does.

A ``6d`` closure of two frames on revolutes about one line (the convention's closing
links, e.g. ``5bar_linkage``) leaves the welded bodies a free spin that the file does not
mean: one of the two revolutes is made fixed and the import says so
(``FileDeclaration.import_notes``). The URDF stores the configuration at zero, often
unassembled; ``home_q`` sets joint values before it is closed by least squares. A revolute
without limits (URDF ``lower = upper = 0``, which the convention writes) turns fully.
"""

from __future__ import annotations

import math
import os
import re
import reprlib
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio as pin

from pardesign.errors import MechanismFileError
import pardesign.io.file_tree as file_tree
from pardesign.io.file_model import TASK_KINDS, FileDeclaration, checked_actuated, declare
from pardesign.io.mjcf_checks import PlacementParameter, checked_options, inertia_is_physical, refuse_doctype
from pardesign.io.mjcf_parse import FileFrame, read_tree
from pardesign.io.user_files import read_user_file

MAX_URDF_BYTES = 16 * 1024 * 1024
"""Largest URDF file read [bytes] (meshes are separate files and never read)."""
MAX_CLOSURES_BYTES = 1024 * 1024
"""Largest closures (YAML) file read [bytes]."""

CLOSURE_TYPES = {"3d": "point", "6d": "weld"}
JOINT_TYPES = ("SPHERICAL", "FIXED") + tuple(f"UJOINT_{a}{b}" for a in "XYZ" for b in "XYZ" if a != b)
URDF_VECTORS = {("origin", "xyz"): 3, ("origin", "rpy"): 3, ("axis", "xyz"): 3, ("mass", "value"): 1}
INERTIA_ATTRIBUTES = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def _numbers(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split()]
    except ValueError:
        return [math.nan]


def check_urdf(root: ET.Element, path: Path) -> None:
    """The numbers of the URDF elements the import reads: finite, as many as they take,
    directions not zero, masses not negative, limits finite."""
    if root.tag != "robot":
        raise MechanismFileError(f"{path}: the root element is <{root.tag}>, not <robot>: not a URDF file")
    parents = {child: parent for parent in root.iter() for child in parent}
    for element in root.iter():
        owner = parents.get(element)
        while owner is not None and owner.tag not in ("link", "joint"):
            owner = parents.get(owner)
        where = f"{path}: <{owner.tag} name={owner.get('name')!r}>" if owner is not None else f"{path}:"
        if owner is not None and parents.get(element) is not None and parents[element].tag in ("visual", "collision"):
            continue  # drawing only: never read
        for (tag, attr), count in URDF_VECTORS.items():
            if element.tag == tag and attr in element.attrib:
                values = _numbers(element.attrib[attr])
                if len(values) != count or not all(math.isfinite(v) for v in values):
                    raise MechanismFileError(f"{where} <{tag} {attr}={element.attrib[attr][:40]!r}> must be {count} "
                                             "finite number(s)")
                if tag == "mass" and values[0] < 0:
                    raise MechanismFileError(f"{where} <mass value={values[0]!r}>: a mass is not negative [kg]")
        if element.tag == "inertia":
            entries = []
            for attr in INERTIA_ATTRIBUTES:
                values = _numbers(element.get(attr, "0"))
                if len(values) != 1 or not math.isfinite(values[0]):
                    raise MechanismFileError(f"{where} <inertia {attr}={element.get(attr)!r}> must be a finite number [kg m^2]")
                entries.append(values[0])
            ixx, ixy, ixz, iyy, iyz, izz = entries
            if not inertia_is_physical([ixx, iyy, izz, ixy, ixz, iyz]):
                raise MechanismFileError(f"{where} <inertia> is not an inertia: its matrix must be positive semi-definite "
                                         "and its principal moments obey the triangle inequality")
        if element.tag == "mimic":
            raise MechanismFileError(f"{where} <mimic joint={element.get('joint')!r}> (a coupling of two joints) is not "
                                     "supported: it would be dropped")
        if element.tag == "limit":
            for attr in ("lower", "upper"):
                if attr in element.attrib and not all(math.isfinite(v) for v in _numbers(element.attrib[attr])):
                    raise MechanismFileError(f"{where} <limit {attr}={element.attrib[attr]!r}> must be a finite number")
    for element in list(root.iter("joint")) + list(root.iter("link")):
        label = element.get("name", "")
        if not label or not label.isprintable():
            raise MechanismFileError(f"{path}: a <{element.tag}> has the name {label[:40]!r}; give every link and joint a "
                                     "name of printable characters")
    for joint in root.iter("joint"):
        kind = joint.get("type", "")
        axis = joint.find("axis")
        if kind in ("revolute", "continuous", "prismatic") and axis is not None:
            values = _numbers(axis.get("xyz", "1 0 0"))
            if math.sqrt(sum(v * v for v in values)) < 1e-12:
                raise MechanismFileError(f"{path}: <joint name={joint.get('name')!r}> has axis {axis.get('xyz')!r} of zero "
                                         "length: it gives no direction")
        if kind in ("floating", "planar"):
            raise MechanismFileError(f"{path}: joint {joint.get('name')!r} is {kind}; supported: revolute, continuous, "
                                     "prismatic and fixed joints, with a fixed base")


def _parse_urdf(data: bytes, path: Path) -> Any:
    """Pinocchio's model of the URDF text. Its parser (urdfdom) writes the reason of a failure
    to the process's standard error, not into the exception: that is captured and named."""
    import tempfile

    with tempfile.TemporaryFile() as captured:
        saved = os.dup(2)
        try:
            os.dup2(captured.fileno(), 2)
            try:
                return pin.buildModelFromXML(data.decode("utf-8"))
            except (RuntimeError, ValueError, UnicodeDecodeError) as e:
                error = e
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        captured.seek(0)
        said = [ln.strip() for ln in captured.read().decode("utf-8", "replace").splitlines()
                if ln.strip().startswith("Error:")]
    lines = [ln.strip() for ln in str(error).strip().splitlines() if ln.strip()]
    reason = said[0].removeprefix("Error:").strip() if said else (lines[-1] if lines else type(error).__name__)
    raise MechanismFileError(f"{path}: Pinocchio cannot read this URDF file: {reason[:200]}")


def _strings(value: Any, what: str, path: Path) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
        raise MechanismFileError(f"{path}: {what} must be a list of names, got {reprlib.repr(value)}")
    return list(value)


def _unique_key_loader() -> Any:
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        """``yaml.SafeLoader`` that refuses a key given twice (the last would win silently) and
        aliases (``*name``: a few hundred bytes of them can stand for gigabytes of names)."""

        def compose_node(self, parent: Any, index: Any) -> Any:
            if self.check_event(yaml.events.AliasEvent):
                event = self.peek_event()
                raise yaml.composer.ComposerError(None, None, "aliases (*name) are not read in a closures file; write "
                                                  "the names out", event.start_mark)
            return super().compose_node(parent, index)

        def construct_mapping(self, node: Any, deep: bool = False) -> Any:
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if key in seen:
                    raise yaml.constructor.ConstructorError(None, None, f"key {key!r} is given twice", key_node.start_mark)
                seen.add(key)
            return super().construct_mapping(node, deep=deep)

    return UniqueKeyLoader


def read_closures_file(path: Path) -> dict[str, Any]:
    """The closures file (YAML, parsed as data), its keys checked."""
    import yaml

    _UniqueKeyLoader = _unique_key_loader()
    data = read_user_file(path, "closures file", MechanismFileError, MAX_CLOSURES_BYTES)
    try:
        content = yaml.load(data.decode("utf-8"), Loader=_UniqueKeyLoader)  # a SafeLoader: data only
    except (yaml.YAMLError, UnicodeDecodeError, RecursionError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise MechanismFileError(f"{path}: not a YAML closures file ({first[:200]})") from None
    if not isinstance(content, dict):
        raise MechanismFileError(f"{path}: a closures file is a mapping with closed_loop, type, name_mot (the Gepetto "
                                 "convention)")
    known = {"closed_loop", "type", "name_mot", "joint_name", "joint_type"}
    unknown = sorted(str(k) for k in content if k not in known)
    if unknown:
        raise MechanismFileError(f"{path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(known))}")
    pairs = content.get("closed_loop")
    if not isinstance(pairs, list) or not pairs or not all(
            isinstance(p, list) and len(p) == 2 and all(isinstance(n, str) for n in p) for p in pairs):
        raise MechanismFileError(f"{path}: closed_loop must be a non-empty list of pairs of frame names, got "
                                 f"{reprlib.repr(pairs)}")
    for a, b in pairs:
        if a == b:
            raise MechanismFileError(f"{path}: closed_loop pair [{a}, {b}] names one frame twice; a closure joins two frames")
    types = content.get("type", ["6d"] * len(pairs))
    types = _strings(types, "type", path)
    if len(types) != len(pairs) or any(t not in CLOSURE_TYPES for t in types):
        raise MechanismFileError(f"{path}: type must give one of {', '.join(CLOSURE_TYPES)} per closed_loop pair "
                                 f"({len(pairs)}), got {types!r}")
    names = _strings(content.get("joint_name", []), "joint_name", path)
    joint_types = _strings(content.get("joint_type", []), "joint_type", path)
    if len(names) != len(joint_types):
        raise MechanismFileError(f"{path}: joint_name ({len(names)}) and joint_type ({len(joint_types)}) differ in length")
    for n, t in zip(names, joint_types):
        if t not in JOINT_TYPES:
            raise MechanismFileError(f"{path}: joint_type {t!r} of {n!r} unknown; allowed: SPHERICAL, FIXED, UJOINT_AB "
                                     "(A, B two of X, Y, Z)")
    if len(set(names)) != len(names):
        raise MechanismFileError(f"{path}: joint_name names a joint twice")
    return {"data": data, "pairs": [tuple(p) for p in pairs], "types": types, "actuated": _strings(content.get("name_mot", []), "name_mot", path),
            "joint_types": dict(zip(names, joint_types))}


def _frame(model: Any, name: str, names: dict[int, str], path: Path) -> tuple[str, np.ndarray, np.ndarray]:
    """The joint (declaration name) and placement in it of the URDF frame ``name``."""
    if not model.existFrame(name):
        links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
        raise MechanismFileError(f"frame {name!r} is not a link or joint of {path.name}; links: {', '.join(links)} (or a "
                                 "joint's name)")
    matches = [f for f in model.frames if f.name == name]
    if len(matches) > 1:
        kinds = ", ".join(sorted({str(f.type).rsplit(".", 1)[-1].lower() for f in matches}))
        raise MechanismFileError(f"frame {name!r} of {path.name} names several frames ({kinds}: a link and a joint of one "
                                 "name); rename one of them")
    f = matches[0]
    return names[int(f.parentJoint)], np.array(f.placement.rotation), np.array(f.placement.translation)


def _sanitized(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def _with_link_frames(parameters: Sequence[PlacementParameter], model: Any, frames: Sequence[FileFrame]) -> list[
        PlacementParameter]:
    """Parameters on a fixed joint move its child link's frame too (Pinocchio keeps both, one
    placement: a platform is usually the link), and the other way round."""
    import dataclasses

    kept = {f.name for f in frames}
    twins: dict[str, str] = {}
    for i, f in enumerate(model.frames):
        if f.type == pin.FrameType.FIXED_JOINT and i + 1 < len(model.frames):
            child = model.frames[i + 1]  # the parser adds the fixed joint's frame, then its child link's
            if child.type == pin.FrameType.BODY and child.parentJoint == f.parentJoint and \
                    child.placement.isApprox(f.placement) and f.name in kept and child.name in kept:
                twins[f.name], twins[child.name] = child.name, f.name
    out = []
    for prm in parameters:
        targets = tuple(prm.targets)
        extra = tuple(twins[t] for t in targets if t in twins and twins[t] not in targets)
        out.append(dataclasses.replace(prm, targets=targets + extra) if extra else prm)
    return out


def is_urdf_path(text: str) -> bool:
    """Whether a mechanism argument names a URDF file."""
    return text.lower().endswith(".urdf")


def from_urdf(
    path: str | os.PathLike,
    closures: str | os.PathLike | None = None,
    actuated: Sequence[str] | None = None,
    platform: str | None = None,
    task: str | None = None,
    parameters: Sequence[PlacementParameter] = (),
    characteristic_length: float | None = None,
    actuator_stiffness: Sequence[float] = (),
    name: str | None = None,
    workspace: Sequence[tuple[float, float]] = (),
    plane: str | None = None,
    task_frame: str | None = None,
    home_q: Mapping[str, float] | None = None,
) -> FileDeclaration:
    """The mechanism of the URDF file ``path`` closed by ``closures`` (default
    ``robot.yaml`` beside it) as a declaration (see the module docstring).

    ``actuated``: default the closures file's ``name_mot``; ``platform``: the link or
    frame the task describes (default ``platform``, else ``effector``); ``task``: as for
    an MJCF file (default for a planar mechanism of mobility 2 or 3: ``point`` or
    ``planar`` in its plane). Other options as ``from_mjcf``."""
    if not isinstance(path, (str, os.PathLike)):
        raise MechanismFileError(f"mechanism file {path!r} must be a path (str or os.PathLike)")
    arguments = {"path": str(path), "closures": None if closures is None else str(closures), "actuated": actuated,
                 "platform": platform, "task": task, "parameters": parameters,
                 "characteristic_length": characteristic_length, "actuator_stiffness": actuator_stiffness, "name": name,
                 "workspace": workspace, "plane": plane, "task_frame": task_frame,
                 "home_q": dict(home_q) if home_q else None, "format": "urdf"}
    actuated, parameters, characteristic_length, actuator_stiffness, workspace = checked_options(
        actuated, parameters, characteristic_length, actuator_stiffness, workspace)
    if task is not None and task not in TASK_KINDS:
        raise MechanismFileError(f"task {task!r} unknown; allowed: {', '.join(TASK_KINDS)}")
    path = Path(path)
    data = read_user_file(path, "mechanism file", MechanismFileError, MAX_URDF_BYTES)
    refuse_doctype(data, path)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise MechanismFileError(f"{path}: not well-formed XML ({e})") from None
    check_urdf(root, path)
    closures_path = Path(closures) if closures is not None else path.with_name("robot.yaml")
    if closures is None and not closures_path.exists():
        raise MechanismFileError(f"{path}: name the closures file (--closures FILE.yaml; no robot.yaml beside the URDF)")
    spec = read_closures_file(closures_path)
    model = _parse_urdf(data, path)
    if actuated is None:
        actuated = spec["actuated"]
    joints, bodies, names, q_file = read_tree(model, list(actuated), unset_range_turns=True)
    actuated = checked_actuated(actuated, joints, path, f"name_mot of {closures_path.name} is empty")
    values = file_tree.split_configuration(joints, q_file)
    notes = []
    joint_names = [j.name for j in joints]
    for jname, jtype in spec["joint_types"].items():
        if jname not in joint_names:
            raise MechanismFileError(f"{closures_path}: joint_name {jname!r} is not a joint of {path.name}; joints: "
                                     f"{', '.join(joint_names)}")
        if jname in actuated:
            raise MechanismFileError(f"{closures_path}: joint {jname!r} is actuated; joint_type {jtype} cannot replace it")
        if next(j for j in joints if j.name == jname).kind not in ("revolute", "prismatic"):
            raise MechanismFileError(f"{closures_path}: joint_type {jtype} replaces a 1-DoF joint; {jname!r} is not one")
    # frames: every link and fixed joint (a platform to choose), then the closure anchors
    frames: list[FileFrame] = []
    taken = set(joint_names)
    for f in model.frames:
        if f.type in (pin.FrameType.BODY, pin.FrameType.FIXED_JOINT, pin.FrameType.OP_FRAME) and f.name != "universe" \
                and f.name not in taken:
            taken.add(f.name)
            frames.append(FileFrame(str(f.name), names[int(f.parentJoint)], np.array(f.placement.rotation),
                                    np.array(f.placement.translation)))
    closure_records = []
    for k, ((a, b), t) in enumerate(zip(spec["pairs"], spec["types"]), 1):
        cname = f"closure{k}"
        pair = []
        for side, fname in enumerate((a, b), 1):
            joint, R, tr = _frame(model, fname, names, path)
            anchor = f"{cname}_{_sanitized(fname)}"
            while anchor in taken:
                anchor += "_"
            taken.add(anchor)
            frames.append(FileFrame(anchor, joint, R, tr))
            pair.append(anchor)
        closure_records.append((cname, CLOSURE_TYPES[t], pair[0], pair[1]))
    # joints the closures file replaces (after the anchors: a frame on a replaced joint stays on it)
    for jname, jtype in spec["joint_types"].items():
        if jtype == "FIXED":
            joints, bodies, frames, values = file_tree.freeze(joints, bodies, frames, values, jname)
            notes.append(f"joint {jname}: made fixed at 0 (joint_type FIXED)")
        else:
            joints, values = file_tree.replace_joint(joints, values, jname, jtype)
    q_file = file_tree.join_configuration(joints, values)
    frame_names = {f.name for f in frames}
    platform = platform or next((p for p in ("platform", "effector") if p in frame_names), None)
    if platform is None:
        raise MechanismFileError(f"{path}: name the platform frame (--platform: a link or frame whose placement the task "
                                 f"describes); links: {', '.join(f.name for f in frames if not f.name.startswith('closure'))}")
    if platform not in frame_names and model.existFrame(platform):  # a joint's frame
        joint, R, tr = _frame(model, platform, names, path)
        frames.append(FileFrame(f"{_sanitized(platform)}_frame", joint, R, tr))
        platform = f"{_sanitized(platform)}_frame"
    parameters = _with_link_frames(parameters, model, frames)
    if name is None and path.stem == "robot":  # the convention's robots/<name>/robot.urdf: named after the folder
        name = f"{path.parent.name}_{path.name}"
    return declare(reader=from_urdf, path=path, data=data + spec["data"], fmt="urdf", arguments=arguments, joints=joints,
                   bodies=bodies, frames=frames, closures=closure_records, q_file=q_file, actuated=actuated,
                   platform=platform, kind=task, like=None, like_decl=None, like_design={}, parameters=parameters,
                   characteristic_length=characteristic_length, actuator_stiffness=actuator_stiffness,
                   workspace=workspace, stored_box=(), name=name, gravity=(0.0, 0.0, -9.81), plane=plane,
                   task_frame=task_frame, home_q=home_q, notes=notes,
                   summary=f"imported from URDF ({path.name}) with the closures of {closures_path.name}")


__all__ = ["from_urdf", "is_urdf_path", "read_closures_file", "check_urdf"]

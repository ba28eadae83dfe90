"""MJCF import: a mechanism declared by an MJCF file with loop-closure equalities.

``from_mjcf(path, ...)`` reads the file through Pinocchio's MJCF parser
(``buildModelAndConstraintsFromMJCF``: bodies, joints with their ``ref``, limits,
inertias, sites, ``connect``/``weld`` equalities) and turns the parsed model into a
declaration (``MjcfDeclaration``), so that the twin, the generic closure path and every
command work on it as on a declared mechanism. The file's own text is read only for
what Pinocchio does not keep: the joints driven by ``<actuator>`` elements and the
``<custom><text name="pardesign.*">`` metadata that ``export`` writes. Both are parsed as
data.

What the user names (arguments, or the file's metadata):

- ``actuated``: the actuated joints (default: those of the file's actuators);
- ``platform``: the site whose placement the task coordinates describe (default
  ``platform``);
- ``task``: ``orientation`` (roll, pitch, yaw [rad]: the platform's rotation from its home
  orientation, ``Rz(yaw) Ry(pitch) Rx(roll) R_home``), ``translation`` or ``point``
  (x, y, z [m] of the site, world), ``planar`` (x, y [m], phi [rad] about z); or ``like``:
  a registered mechanism whose task coordinates, workspace, characteristic length and
  actuator stiffnesses are used (an exported mechanism read back);
- ``parameters``: design parameters that move joint or site placements
  (``PlacementParameter``: the ``length`` of a placement's translation, or an ``offset``
  along a direction of the parent frame).

The home configuration is the file's (``qpos0``: hinges and slides at ``ref``, balls at
identity) closed by least squares; at any other design it is continued from there in
design steps (``MjcfDeclaration.home_configuration``).

Supported joints: hinge, slide, ball, and two hinges through one point in one body (a
universal joint). A floating base, a free or a planar joint, or a body with another
joint combination is refused with the joint's name.
"""


from __future__ import annotations

import json
import math
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Mapping, Sequence

from pardesign.analysis.mujoco_verdict import BOUND_MASS
from pardesign.io.user_files import read_user_file
from pardesign.errors import MechanismError, MechanismFileError
from pardesign.io.file_model import TASK_KINDS, FileDeclaration, checked_actuated, declare
from pardesign.io.mjcf_checks import MAX_MJCF_BYTES, PlacementParameter, check_equalities, check_structure, checked_options, \
    refuse_doctype, stored_workspace
from pardesign.io.mjcf_mujoco import cross_check, refuse_dropped_elements
from pardesign.io.mjcf_parse import parse_file, read_actuators, read_closures, read_frames, read_metadata, read_tree


def read_gravity(root: ET.Element, path: Path) -> tuple[float, float, float]:
    """``<option gravity>`` [m/s^2] (MuJoCo's default 0 0 -9.81; Pinocchio 4.1's parser ignores it)."""
    option = root.find("option")
    text = option.get("gravity") if option is not None else None
    if text is None:
        return (0.0, 0.0, -9.81)
    try:
        g = [float(v) for v in text.split()]
    except ValueError:
        g = []
    if len(g) != 3 or not all(math.isfinite(v) and abs(v) < 1e6 for v in g):
        raise MechanismFileError(f"{path}: <option gravity={text[:40]!r}> must be three finite numbers [m/s^2]")
    return (g[0], g[1], g[2])


def from_mjcf(
    path: str | os.PathLike,
    actuated: Sequence[str] | None = None,
    platform: str | None = None,
    task: str | None = None,
    like: str | None = None,
    parameters: Sequence[PlacementParameter] = (),
    characteristic_length: float | None = None,
    actuator_stiffness: Sequence[float] = (),
    name: str | None = None,
    workspace: Sequence[tuple[float, float]] = (),
    plane: str | None = None,
    task_frame: str | None = None,
    home_q: Mapping[str, float] | None = None,
    home_key: str | None = None,
) -> FileDeclaration:
    """The mechanism of the MJCF file ``path`` as a declaration (see the module docstring).

    Options not given come from the file's ``pardesign.*`` metadata (written by
    ``export``), then from the file's actuators and a site named ``platform``.
    ``workspace``: the prescribed task box, ``(low, high)`` per task coordinate (for maps,
    sweeps and optimization; default the borrowed mechanism's or the file's metadata).
    ``plane`` (``xy``, ``yz``, ``zx``) or ``task_frame`` (a site fixed to the base): the
    frame of the task coordinates (a planar mechanism's plane is found from its joint
    axes when the task is a point or planar one); ``home_q``: joint values [rad or m] that
    replace the file's before its configuration is closed (a file stored unassembled);
    ``home_key``: a ``<keyframe>`` of the file to close from instead of ``qpos0``.
    ``MechanismFileError`` names what is wrong."""
    from pardesign import mechanisms

    if not isinstance(path, (str, os.PathLike)):
        raise MechanismFileError(f"mechanism file {path!r} must be a path (str or os.PathLike)")
    arguments = {"path": str(path), "actuated": actuated, "platform": platform, "task": task, "like": like,
                 "parameters": parameters, "characteristic_length": characteristic_length,
                 "actuator_stiffness": actuator_stiffness, "name": name, "workspace": workspace, "plane": plane,
                 "task_frame": task_frame, "home_q": dict(home_q) if home_q else None, "home_key": home_key,
                 "format": "mjcf"}
    actuated, parameters, characteristic_length, actuator_stiffness, workspace = checked_options(
        actuated, parameters, characteristic_length, actuator_stiffness, workspace)
    path = Path(path)
    data = read_user_file(path, "mechanism file", MechanismFileError, MAX_MJCF_BYTES)
    refuse_doctype(data, path)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise MechanismFileError(f"{path}: not well-formed XML ({e})") from None
    if root.tag != "mujoco":
        raise MechanismFileError(f"{path}: the root element is <{root.tag}>, not <mujoco>: not an MJCF file")
    check_structure(root, path)
    refuse_dropped_elements(root, path)
    meta = read_metadata(root)
    if like is None and task is None:  # a task named by the user replaces the file's borrowed one
        like = meta.get("like") or None
    try:
        like_decl = mechanisms.get(like) if like is not None else None
    except MechanismError as e:
        if like != meta.get("like"):
            raise
        raise MechanismFileError(f"{path}: the file was exported from {like!r}, which is not a registered mechanism "
                                 f"here ({e}); name the task (--task, one of {', '.join(TASK_KINDS)})") from None
    like_design: dict[str, float] = {}
    if like_decl is not None:
        try:
            stored = json.loads(meta["design"]) if "design" in meta and like == meta.get("like") else {}
        except json.JSONDecodeError:
            raise MechanismFileError(f"{path}: metadata pardesign.design is not JSON") from None
        like_design = like_decl.resolve_design(stored)
    if actuated is None:
        actuated = [a for a in meta.get("actuated", "").split(",") if a] or read_actuators(root)
    platform = platform or meta.get("platform") or "platform"
    kind = task or meta.get("task") or (like_decl.task.kind if like_decl is not None else None)
    if like_decl is None:
        if kind is None:
            raise MechanismFileError(f"{path}: name the task: one of {', '.join(TASK_KINDS)} (or a registered mechanism "
                                     "whose task coordinates to use, 'like')")
        if kind not in TASK_KINDS:
            raise MechanismFileError(f"task {kind!r} unknown; allowed: {', '.join(TASK_KINDS)}")
    elif task is not None and task != like_decl.task.kind:
        raise MechanismFileError(f"task {task!r} differs from {like}'s ({like_decl.task.kind}); give one of them")

    model, points, welds = parse_file(path)
    joints, bodies, names, q_file = read_tree(model, list(actuated), key=home_key)
    # the links an export wrote massless, read back massless (Pinocchio's parser lifts them to boundmass)
    massless = {j for j in meta.get("massless", "").split(",") if j}
    bodies = [b for b in bodies if not (b.joint in massless and b.mass <= 2 * BOUND_MASS)]
    actuated = checked_actuated(actuated, joints, path, "the file has no actuators")
    frames = read_frames(model, names)
    closure_frames, closures = read_closures(points, welds, names, root, {f.name for f in frames})
    gravity = read_gravity(root, path)
    joints, bodies, all_frames, mujoco_notes = cross_check(path, joints, bodies, frames + closure_frames, closures, q_file, gravity,
                                                          key=home_key)
    frames, closure_frames = all_frames[: len(frames)], all_frames[len(frames):]
    if platform not in {f.name for f in frames}:
        raise MechanismFileError(f"platform site {platform!r} is not in {path.name}; sites: "
                                 f"{', '.join(f.name for f in frames) or 'none'}")
    check_equalities(root, path, points, welds)
    stored = stored_workspace(meta, path) if meta.get("workspace") and (like_decl is None or like == meta.get("like")) else ()
    return declare(reader=from_mjcf, path=path, data=data, fmt="mjcf", arguments=arguments, joints=joints, bodies=bodies,
                   frames=frames + closure_frames, closures=closures, q_file=q_file, actuated=actuated, platform=platform,
                   kind=kind, like=like, like_decl=like_decl, like_design=like_design, parameters=parameters,
                   characteristic_length=characteristic_length, actuator_stiffness=actuator_stiffness,
                   workspace=workspace, stored_box=stored, name=name, gravity=gravity, plane=plane,
                   task_frame=task_frame, home_q=home_q,
                   notes=mujoco_notes + ([f"the export this file came from did not carry its {meta['unexported']}"]
                                         if meta.get("unexported") else []))


def is_mjcf_path(text: str) -> bool:
    """Whether a mechanism argument names an MJCF file rather than a registered mechanism."""
    return text.lower().endswith(".xml")


MjcfDeclaration = FileDeclaration  # the name of earlier releases


__all__ = ["MjcfDeclaration", "FileDeclaration", "PlacementParameter", "from_mjcf", "is_mjcf_path", "MechanismError"]

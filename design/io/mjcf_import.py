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

import hashlib
import json
import math
import os
import re
import xml.etree.ElementTree as ET
import dataclasses
from dataclasses import field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.caching import ValueCache
from pardesign.io.user_files import read_user_file
from pardesign.errors import ClosureError, MechanismError, MechanismFileError
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.model.kernel import rank
from pardesign.model.tasks import KINDS
from pardesign.io.mjcf_checks import MAX_MJCF_BYTES, PlacementParameter, check_equalities, check_structure, checked_options, stored_workspace
from pardesign.io.mjcf_parse import FileBody, FileFrame, FileJoint, parse_file, read_actuators, read_closures, read_frames, read_metadata, read_tree



TASK_KINDS = tuple(KINDS)
"""Task kinds an import can name without borrowing a registered mechanism's (``like``)."""


DESIGN_STEP = 0.05
"""Largest share of a parameter's range per step of the home continuation."""


class MjcfDeclaration(MechanismDeclaration):
    """A declaration replaying a parsed MJCF model: an ordinary declaration value whose
    fields hold what ``from_mjcf`` read (joints, bodies, sites, closures, the file's
    configuration). Equal, hashed and cached by the file's digest and the import's options."""

    name: str = "imported"
    summary: str = "a mechanism imported from MJCF"
    task: TaskSpace = TaskSpace(("x", "y", "z"), ("m", "m", "m"), "point", "")
    expected_mobility: int = 0
    path: str = ""
    digest: str = ""  # SHA-256 of the file and the import options: the cache identity
    joints_: tuple[FileJoint, ...] = field(default=(), compare=False, repr=False)
    bodies_: tuple[FileBody, ...] = field(default=(), compare=False, repr=False)
    frames_: tuple[FileFrame, ...] = field(default=(), compare=False, repr=False)
    closures_: tuple[tuple[str, str, str, str], ...] = ()  # (name, kind, frame1, frame2)
    platform_: str = "platform"
    placement_parameters: tuple[PlacementParameter, ...] = ()
    # the file's configuration, closed, at the default design
    file_q: np.ndarray = field(default_factory=lambda: np.zeros(0), compare=False, repr=False)
    file_closure_residual: float = 0.0  # [m or rad] of the file's own configuration
    # the platform's rotation at home (orientation tasks)
    home_rotation: np.ndarray = field(default_factory=lambda: np.eye(3), compare=False, repr=False)
    like: MechanismDeclaration | None = None
    like_design: Mapping[str, float] = field(default_factory=dict, compare=False)
    # what ``from_mjcf`` was called with: a copy (a worker process's) is imported again
    import_arguments: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    _homes: ValueCache[np.ndarray] = field(init=False, default_factory=lambda: ValueCache(64), compare=False, repr=False)

    def __reduce__(self) -> tuple:
        """Pickled (for a sweep's worker processes) as the import to repeat, checked by the
        digest to read the same file."""
        return (_import_again, (dict(self.import_arguments), self.digest))

    # ---- the declaration -------------------------------------------------------------
    def _translation(self, target: str, t0: np.ndarray, p: Mapping[str, Any]) -> Any:
        """The translation of ``target``'s placement at design ``p``: the file's, scaled to a
        ``length`` parameter, plus every ``offset`` parameter's displacement."""
        scale: Any = 1.0
        shift = [0.0, 0.0, 0.0]
        for prm in self.placement_parameters:
            if target not in prm.targets:
                continue
            if prm.kind == "length":
                scale = p[prm.name] / float(np.linalg.norm(t0))
            else:
                assert prm.axis is not None
                shift = [shift[k] + prm.axis[k] * p[prm.name] for k in range(3)]
        return sm.vec3(*(float(t0[k]) * scale + shift[k] for k in range(3)))

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        for j in self.joints_:
            b.joint(j.name, j.parent, j.kind, placement(j.rotation, self._translation(j.name, j.translation, p)),
                    list(j.axes), actuated=j.actuated, lower=j.lower, upper=j.upper)
        for body in self.bodies_:
            b.body(body.joint, body.mass, body.com, body.inertia)
        for f in self.frames_:
            b.frame(f.name, f.joint, placement(f.rotation, self._translation(f.name, f.translation, p)))
        for name, kind, f1, f2 in self.closures_:
            b.closure(name, kind, f1, f2)
        b.platform(self.platform_)

    def home_configuration(self, design: Mapping[str, float]) -> np.ndarray:
        """The file's closed configuration, continued to ``design`` in steps of at most
        ``DESIGN_STEP`` of each parameter's range (each a least-squares closure from the
        last, so the home stays on the file's assembly branch)."""
        start = self.defaults()
        key = tuple(float(design[k]) for k in start)
        return self._homes.get(key, lambda: self._continue_home(start, dict(design)))

    def _continue_home(self, start: dict[str, float], design: dict[str, float]) -> np.ndarray:
        from pardesign.kinematics.closure import solve
        from pardesign.model.mechanism import Mechanism
        from pardesign.errors import InfeasibleDesignError

        spans = [abs(design[k] - start[k]) / (self.parameter(k).upper - self.parameter(k).lower) for k in start]
        steps = max([1] + [math.ceil(s / DESIGN_STEP) for s in spans])
        q = self.file_q.copy()
        for i in range(1, steps + 1) if any(spans) else ():
            d = {k: start[k] + (design[k] - start[k]) * i / steps for k in start}
            try:
                q = solve(Mechanism(self, d), q, what=f"{self.name} home assembly").q
            except ClosureError as e:
                text = ", ".join(f"{k}={v:g}" for k, v in design.items())
                raise InfeasibleDesignError(f"{self.name}: the design {text} cannot be assembled from the file's "
                                            f"configuration ({e})") from None
        return q

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        from pardesign.model.mechanism import Mechanism

        def pose() -> np.ndarray:
            mech = Mechanism(self, p)
            M = mech.model.platform_placement(mech.model.q_home)
            return np.asarray(self.task_from_placement(M.rotation, M.translation, mech.design), dtype=float)

        # asked at every design an optimizer visits: built once per design, not a model each time
        key = ("pose",) + tuple(float(p[k]) for k in self.defaults())
        return self._homes.get(key, pose).copy()

    def trajectory_owner(self) -> str:
        return self.like.name if self.like is not None else self.name

    # ---- task coordinates ----------------------------------------------------------
    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        if self.like is not None:
            return self.like.task_rotation(x, self.like_design)
        if self.task.kind == "orientation":
            R = sm.matmul(sm.matmul(sm.rot_z(x[2]), sm.rot_y(x[1])), sm.rot_x(x[0]))
            return sm.matmul(R, sm.matrix3(self.home_rotation.tolist()))
        return super().task_rotation(x, p)

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        if self.like is not None:
            return self.like.task_from_rotation(R, self.like_design)
        E = np.asarray(R, dtype=float) @ self.home_rotation.T
        pitch = math.asin(max(-1.0, min(1.0, -E[2, 0])))
        return np.array([math.atan2(E[2, 1], E[2, 2]), pitch, math.atan2(E[1, 0], E[0, 0])])

    def task_position(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        if self.like is not None:
            return self.like.task_position(x, self.like_design)
        if self.task.kind == "translation":
            return sm.vec3(x[0], x[1], x[2])
        return super().task_position(x, p)

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        if self.like is not None:
            return self.like.task_from_position(t, self.like_design)
        return np.array(t, dtype=float)[: self.task.dim]

    def task_from_placement(self, R: np.ndarray, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        if self.like is not None:
            return self.like.task_from_placement(R, t, self.like_design)
        return super().task_from_placement(R, t, p)


def _task_space(kind: str, platform: str, dim: int = 3) -> TaskSpace:
    if kind == "orientation":
        return TaskSpace(("roll", "pitch", "yaw"), ("rad", "rad", "rad"), "orientation",
                         f"Rz(yaw) Ry(pitch) Rx(roll) times the home rotation of site {platform} (world axes)")
    if kind == "planar":
        return TaskSpace(("x", "y", "phi"), ("m", "m", "rad"), "planar", f"site {platform} at (x, y), turned by phi about z")
    return TaskSpace(("x", "y", "z")[:dim], ("m", "m", "m")[:dim], kind, f"origin of site {platform} (world) [m]")


def _placement_parameters(items: Sequence[PlacementParameter], joints: list[FileJoint], frames: list[FileFrame]) -> tuple[
        tuple[PlacementParameter, ...], tuple[Parameter, ...]]:
    """Checked placement parameters and their declaration parameters (defaults from the file)."""
    translations = {j.name: j.translation for j in joints} | {f.name: f.translation for f in frames}
    out, params = [], []
    seen: set[str] = set()
    for prm in items:
        if prm.name in seen:
            raise MechanismFileError(f"design parameter {prm.name!r} is given twice")
        seen.add(prm.name)
        targets = (prm.targets,) if isinstance(prm.targets, str) else tuple(prm.targets)
        if not targets:
            raise MechanismFileError(f"design parameter {prm.name}: name at least one joint or site to move")
        for target in targets:
            if target not in translations:
                raise MechanismFileError(f"design parameter {prm.name}: {target!r} is neither a joint nor a site of the "
                                         f"file; allowed: {', '.join(translations)}")
        if prm.kind == "length":
            lengths = [float(np.linalg.norm(translations[t])) for t in targets]
            for t in targets:
                if sum(q.kind == "length" and t in q.targets for q in items) > 1:
                    raise MechanismFileError(f"placement of {t!r} has more than one length parameter")
            default = lengths[0]
            if default < 1e-9:
                raise MechanismFileError(f"design parameter {prm.name}: the placement of {targets[0]!r} has no length "
                                         "to scale; use an offset along an axis")
            if max(lengths) - min(lengths) > 1e-9 * default:
                raise MechanismFileError(f"design parameter {prm.name}: the placements of {', '.join(targets)} have "
                                         f"different lengths ({', '.join(f'{v:.6g}' for v in lengths)} m); one length "
                                         "parameter moves placements of one length")
            axis = None
        elif prm.kind == "offset":
            try:
                a = np.asarray(prm.axis, dtype=float).reshape(3)
            except (TypeError, ValueError):
                raise MechanismFileError(f"design parameter {prm.name}: an offset needs an axis of 3 numbers, got {prm.axis!r}") from None
            if not np.all(np.isfinite(a)) or np.linalg.norm(a) < 1e-12:
                raise MechanismFileError(f"design parameter {prm.name}: axis {prm.axis!r} is not a direction")
            axis = tuple(float(v) for v in a / np.linalg.norm(a))
            default = 0.0
        else:
            raise MechanismFileError(f"design parameter {prm.name}: kind {prm.kind!r} unknown; allowed: length, offset")
        lower, upper = float(prm.lower), float(prm.upper)
        if prm.kind == "length" and not lower > 0:
            raise MechanismFileError(f"design parameter {prm.name}: a length's lower bound {prm.lower!r} must be > 0 [m]")
        if not (math.isfinite(lower) and math.isfinite(upper) and lower <= default <= upper and lower < upper):
            raise MechanismFileError(f"design parameter {prm.name}: bounds [{prm.lower!r}, {prm.upper!r}] must be finite and "
                                     f"hold the file's value {default:g} [m]")
        out.append(PlacementParameter(prm.name, targets, prm.kind, lower, upper, axis, prm.doc))  # type: ignore[arg-type]
        what = f"length of the placements of {', '.join(targets)}" if prm.kind == "length" else \
            f"offset of {', '.join(targets)} along {_vec_text(axis)} (parent frame)"
        params.append(Parameter(prm.name, default, lower, upper, "m", prm.doc or what))
    return tuple(out), tuple(params)


def _vec_text(v: Any) -> str:
    return "(" + ", ".join(f"{float(x):g}" for x in v) + ")"


def _import_again(arguments: dict[str, Any], digest: str) -> MjcfDeclaration:
    """Unpickling an imported declaration: the same import, checked to read the same file."""
    decl = from_mjcf(**arguments)
    if decl.digest != digest:
        raise MechanismFileError(f"{arguments['path']} changed since it was imported; import it again")
    return decl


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
) -> MjcfDeclaration:
    """The mechanism of the MJCF file ``path`` as a declaration (see the module docstring).

    Options not given come from the file's ``pardesign.*`` metadata (written by
    ``export``), then from the file's actuators and a site named ``platform``.
    ``workspace``: the prescribed task box, ``(low, high)`` per task coordinate (for maps,
    sweeps and optimization; default the borrowed mechanism's or the file's metadata).
    ``MechanismFileError`` names what is wrong."""
    from pardesign import mechanisms
    from pardesign.kinematics.closure import solve
    from pardesign.model.mechanism import Mechanism

    if not isinstance(path, (str, os.PathLike)):
        raise MechanismFileError(f"mechanism file {path!r} must be a path (str or os.PathLike)")
    arguments = {"path": str(path), "actuated": actuated, "platform": platform, "task": task, "like": like,
                 "parameters": parameters, "characteristic_length": characteristic_length,
                 "actuator_stiffness": actuator_stiffness, "name": name, "workspace": workspace}
    actuated, parameters, characteristic_length, actuator_stiffness, workspace = checked_options(
        actuated, parameters, characteristic_length, actuator_stiffness, workspace)
    path = Path(path)
    data = read_user_file(path, "mechanism file", MechanismFileError, MAX_MJCF_BYTES)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise MechanismFileError(f"{path}: not well-formed XML ({e})") from None
    if root.tag != "mujoco":
        raise MechanismFileError(f"{path}: the root element is <{root.tag}>, not <mujoco>: not an MJCF file")
    check_structure(root, path)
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
    joints, bodies, names, q_file = read_tree(model, list(actuated))
    joint_names = [j.name for j in joints]
    for a in actuated:
        if a not in joint_names:
            raise MechanismFileError(f"actuated joint {a!r} is not a joint of {path.name}; joints: {', '.join(joint_names)}")
        if next(j for j in joints if j.name == a).kind not in ("revolute", "prismatic"):
            raise MechanismFileError(f"actuated joint {a!r} is not a hinge or a slide")
    if not actuated:
        raise MechanismFileError(f"{path}: name the actuated joints (the file has no actuators); joints: {', '.join(joint_names)}")
    if len(set(actuated)) != len(actuated):
        raise MechanismFileError(f"actuated joints {', '.join(actuated)}: a joint is named twice")
    frames = read_frames(model, names)
    closure_frames, closures = read_closures(points, welds, names, root, {f.name for f in frames})
    if platform not in {f.name for f in frames}:
        raise MechanismFileError(f"platform site {platform!r} is not in {path.name}; sites: "
                                 f"{', '.join(f.name for f in frames) or 'none'}")
    check_equalities(root, path, points, welds)
    placements, params = _placement_parameters(parameters, joints, frames + closure_frames)
    options = {"actuated": list(actuated), "platform": platform, "task": kind, "like": like,
               "parameters": [vars(p) for p in placements], "characteristic_length": characteristic_length,
               "actuator_stiffness": list(actuator_stiffness)}
    digest = hashlib.sha256(data + json.dumps(options, sort_keys=True, default=str).encode()).hexdigest()
    # FILE.xml -> FILE_xml: never a registered mechanism's name, and valid in CasADi function names
    stem = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", name or path.name)).strip("_")
    stem = stem if stem[:1].isalpha() else f"m_{stem}"
    attrs: dict[str, Any] = {
        "name": stem,
        "summary": (f"imported from MJCF ({path.name})" + (f", task coordinates of {like}" if like else "")),
        "source": str(path),
        "parameters": params,
        "task": like_decl.task if like_decl is not None else _task_space(str(kind), platform),
        "path": str(path),
        "digest": digest,
        "joints_": tuple(joints),
        "bodies_": tuple(bodies),
        "frames_": tuple(frames + closure_frames),
        "closures_": tuple(closures),
        "platform_": platform,
        "placement_parameters": placements,
        "file_q": q_file,
        "like": like_decl,
        "like_design": like_design,
        "characteristic_length": characteristic_length if characteristic_length is not None else (
            like_decl.characteristic_length if like_decl is not None else 1.0),
        "actuator_stiffness": tuple(actuator_stiffness) or (like_decl.actuator_stiffness if like_decl is not None else ()),
        # the box the file carries (export --box) before the borrowed mechanism's
        "prescribed_workspace": tuple(workspace) if workspace else (
            stored_workspace(meta, path) if meta.get("workspace") and (like_decl is None or like == meta.get("like"))
            else like_decl.prescribed_workspace if like_decl is not None else ()),
        "import_arguments": arguments,
    }
    decl = MjcfDeclaration(**attrs)
    mech = Mechanism(decl)
    pm = mech.model
    if pm.nq != q_file.size:
        raise MechanismFileError(f"{path}: internal layout mismatch (nq {pm.nq} against {q_file.size})")
    residual = pm.closure_residual(q_file)
    try:
        closed = solve(mech, q_file, what=f"{path.name} assembly from the file's configuration").q
    except ClosureError as e:
        raise MechanismFileError(f"{path}: the file's configuration cannot be closed ({e})") from None
    pm.update(closed)
    Jc = pm.constraint_jacobian()
    mobility = pm.nv - (rank(Jc) if Jc.size else 0)
    decl = dataclasses.replace(
        decl, file_q=closed, file_closure_residual=float(np.abs(residual).max()) if residual.size else 0.0,
        home_rotation=np.array(pm.data.oMf[pm.platform_frame_id].rotation), expected_mobility=mobility,
        # a point task: the point's first `mobility` coordinates
        task=_task_space("point", platform, mobility) if like_decl is None and kind == "point" and mobility in (2, 3) else decl.task)
    if len(actuated) < mobility:
        raise MechanismFileError(f"{path.name} has mobility {mobility} but {len(actuated)} actuated joint(s) "
                                 f"({', '.join(actuated)}); name at least {mobility}")
    if decl.task.dim != mobility:
        raise MechanismFileError(f"{path.name} has mobility {mobility}: task {decl.task.kind!r} with {decl.task.dim} coordinates "
                                 f"({', '.join(decl.task.names)}) cannot describe it" +
                                 ("; for 2 or 3 DoF of a point use --task point" if mobility in (2, 3) else ""))
    if decl.prescribed_workspace and len(decl.prescribed_workspace) != decl.task.dim:
        raise MechanismFileError(f"workspace box has {len(decl.prescribed_workspace)} ranges; the task has {decl.task.dim} "
                                 f"coordinates ({', '.join(decl.task.names)})")
    return decl


def is_mjcf_path(text: str) -> bool:
    """Whether a mechanism argument names an MJCF file rather than a registered mechanism."""
    return text.lower().endswith(".xml")


__all__ = ["MjcfDeclaration", "PlacementParameter", "from_mjcf", "is_mjcf_path", "MechanismError"]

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
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pinocchio as pin

from pardesign.caching import ValueCache
from pardesign.io.user_files import read_user_file
from pardesign.errors import ClosureError, MechanismError, MechanismFileError
from pardesign.io.mjcf import METADATA
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.model.kernel import rank
from pardesign.model.tasks import KINDS

TASK_KINDS = tuple(KINDS)
"""Task kinds an import can name without borrowing a registered mechanism's (``like``)."""


DESIGN_STEP = 0.05
"""Largest share of a parameter's range per step of the home continuation."""

_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}

NUMERIC_ATTRIBUTES = {"pos", "quat", "axis", "euler", "axisangle", "xyaxes", "zaxis", "range", "ref", "mass",
                      "diaginertia", "fullinertia", "anchor", "relpose", "size", "fromto"}
"""MJCF attributes that hold numbers: checked finite before Pinocchio's parser reads them."""
VALUE_COUNTS = {"pos": 3, "quat": 4, "axis": 3, "euler": 3, "axisangle": 4, "xyaxes": 6, "zaxis": 3, "range": 2, "ref": 1,
                "mass": 1, "diaginertia": 3, "fullinertia": 6, "anchor": 3, "relpose": 7, "fromto": 6}
"""How many numbers each attribute holds: Pinocchio 4.1 reads a short one past its end
(``pos="-0.1 0"`` gave z = 2e243) and drops the extra ones of a long one."""
NON_ZERO_VECTORS = ("axis", "quat", "zaxis")
"""Directions that mean nothing at zero length (MuJoCo refuses them; Pinocchio reads them)."""


@dataclass(frozen=True)
class PlacementParameter:
    """A design parameter of an imported mechanism that moves one placement.

    ``targets``: joints (their placements in their parents at q = 0) or sites (their
    placements in their bodies), moved together (the same length of three legs). ``kind``: ``length`` (the translation's length [m]; default its length in
    the file) or ``offset`` (a displacement [m] along ``axis``, in the parent frame, from
    the file's placement; default 0)."""

    name: str
    targets: tuple[str, ...]
    kind: str
    lower: float
    upper: float
    axis: tuple[float, float, float] | None = None
    doc: str = ""


@dataclass(frozen=True)
class _Joint:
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
class _Body:
    joint: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class _Frame:
    name: str
    joint: str
    rotation: np.ndarray
    translation: np.ndarray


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
    joints_: tuple[_Joint, ...] = field(default=(), compare=False, repr=False)
    bodies_: tuple[_Body, ...] = field(default=(), compare=False, repr=False)
    frames_: tuple[_Frame, ...] = field(default=(), compare=False, repr=False)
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


# ---- reading the file ------------------------------------------------------------------
def _metadata(root: ET.Element) -> dict[str, str]:
    """The ``<custom><text name="pardesign.*" data=...>`` entries, without the prefix."""
    out = {}
    for text in root.iter("text"):
        name = text.get("name", "")
        if name.startswith(METADATA):
            out[name[len(METADATA):]] = text.get("data", "")
    return out


def _file_actuators(root: ET.Element) -> list[str]:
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


def _limits(model: Any, jm: Any, kind: str, name: str, ref: np.ndarray) -> tuple[float, float]:
    """The joint's range in its coordinate (MJCF ``range``, as MuJoCo reads it). Pinocchio
    4.1's parser returns ``range - ref`` while its coordinate is MuJoCo's ``qpos``
    (``ref`` at ``qpos0``): the ``ref`` is added back."""
    if kind == "spherical":
        return -math.pi, math.pi
    lo = model.lowerPositionLimit[jm.idx_q : jm.idx_q + jm.nq] + ref
    hi = model.upperPositionLimit[jm.idx_q : jm.idx_q + jm.nq] + ref
    lower, upper = float(np.max(lo)), float(np.min(hi))  # a universal joint: the tighter of its hinges' ranges
    if not (math.isfinite(lower) and math.isfinite(upper)) or abs(lower) > 1e10 or abs(upper) > 1e10:
        if kind == "prismatic":
            raise MechanismFileError(f"slide joint {name!r} has no range; give it one (range=\"LO HI\" [m]) so that "
                                     "its limits can be checked")
        return -math.pi, math.pi
    if not lower < upper:
        raise MechanismFileError(f"joint {name!r} has an empty range [{lower:g}, {upper:g}]")
    return lower, upper


def _joint_name(model: Any, jid: int, kind: str) -> str:
    """The declaration's name of a parsed joint: a universal joint written by ``export`` as
    hinges ``X_1``, ``X_2`` (parsed as ``Composite_X_1``) is ``X`` again."""
    name = str(model.names[jid])
    if kind == "composite":
        name = re.sub(r"^Composite_", "", name)
        name = re.sub(r"_1$", "", name)
    return name


def _parse(path: Path) -> tuple[Any, Any, Any]:
    try:
        return pin.buildModelAndConstraintsFromMJCF(str(path))
    except (RuntimeError, ValueError, OSError, IndexError) as e:
        lines = [ln.strip() for ln in str(e).strip().splitlines() if ln.strip() and not ln.strip().startswith("From file")]
        raise MechanismFileError(f"{path}: Pinocchio cannot read this MJCF file: {lines[-1] if lines else type(e).__name__}") from None


def _tree(model: Any, actuated: Sequence[str]) -> tuple[list[_Joint], list[_Body], dict[int, str], np.ndarray]:
    """Joints, bodies, the declaration's name of each parsed joint id, and the file's
    configuration in the declaration's layout (1-DoF values, universal pairs, quaternions)."""
    qpos0 = np.asarray(model.referenceConfigurations["qpos0"], dtype=float) if "qpos0" in model.referenceConfigurations \
        else pin.neutral(model)
    joints: list[_Joint] = []
    bodies: list[_Body] = []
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
        qj = qpos0[jm.idx_q : jm.idx_q + jm.nq]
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
        lower, upper = _limits(model, jm, kind, raw, ref)
        joints.append(_Joint(name, names[int(model.parents[jid])], kind, R, t, axes, lower, upper, name in actuated))
        names[jid] = name
        q_parts.append(np.asarray(qj, dtype=float))
        inertia = model.inertias[jid]
        if inertia.mass > 0 or np.any(inertia.inertia != 0):
            bodies.append(_Body(name, float(inertia.mass), np.array(inertia.lever), np.array(inertia.inertia)))
    return joints, bodies, names, np.concatenate(q_parts) if q_parts else np.zeros(0)


def _frames(model: Any, names: dict[int, str]) -> list[_Frame]:
    out = []
    for f in model.frames:
        if f.type == pin.FrameType.OP_FRAME:
            out.append(_Frame(str(f.name), names[int(f.parentJoint)], np.array(f.placement.rotation), np.array(f.placement.translation)))
    return out


def _equality_names(root: ET.Element, tag: str) -> list[str]:
    """The names of the file's ``connect`` or ``weld`` equalities, in file order (Pinocchio
    keeps the order but not the names)."""
    return [str(e.get("name", "")) for eq in root.iter("equality") for e in eq if e.tag == tag]


def _closures(points: Any, welds: Any, names: dict[int, str], root: ET.Element, sites: set[str]) -> tuple[
        list[_Frame], list[tuple[str, str, str, str]]]:
    frames: list[_Frame] = []
    closures = []
    taken = set(sites)
    for kind, tag, models in (("point", "connect", points), ("weld", "weld", welds)):
        given = _equality_names(root, tag)
        named = len(given) == len(models) and all(given)  # by position only when every one is named
        for k, cm in enumerate(models):
            name = str(cm.name) or (given[k] if named else f"{tag}{k}")
            pair = []
            for side, (jid, M) in enumerate(((cm.joint1_id, cm.joint1_placement), (cm.joint2_id, cm.joint2_placement)), 1):
                fname = f"{name}_anchor{side}"  # the connect/weld anchor in body 1 or 2
                while fname in taken:  # a site of that name (a file exported from an import holds them)
                    fname += "_"
                taken.add(fname)
                frames.append(_Frame(fname, names[int(jid)], np.array(M.rotation), np.array(M.translation)))
                pair.append(fname)
            closures.append((name, kind, pair[0], pair[1]))
    return frames, closures


def _task_space(kind: str, platform: str, dim: int = 3) -> TaskSpace:
    if kind == "orientation":
        return TaskSpace(("roll", "pitch", "yaw"), ("rad", "rad", "rad"), "orientation",
                         f"Rz(yaw) Ry(pitch) Rx(roll) times the home rotation of site {platform} (world axes)")
    if kind == "planar":
        return TaskSpace(("x", "y", "phi"), ("m", "m", "rad"), "planar", f"site {platform} at (x, y), turned by phi about z")
    return TaskSpace(("x", "y", "z")[:dim], ("m", "m", "m")[:dim], kind, f"origin of site {platform} (world) [m]")


def _placement_parameters(items: Sequence[PlacementParameter], joints: list[_Joint], frames: list[_Frame]) -> tuple[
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


def _checked_options(actuated: Any, parameters: Any, characteristic_length: Any, actuator_stiffness: Any,
                     workspace: Any) -> tuple[list[str] | None, list[PlacementParameter], float | None, tuple[float, ...],
                                          tuple[tuple[float, float], ...]]:
    """The import options as the types they must be, or a ``MechanismFileError`` naming the bad one."""
    if actuated is not None:
        if isinstance(actuated, str) or not all(isinstance(a, str) for a in actuated):
            raise MechanismFileError(f"actuated joints {actuated!r} must be a list of joint names")
        actuated = list(actuated)
    if isinstance(parameters, (str, bytes)) or not hasattr(parameters, "__iter__"):
        raise MechanismFileError(f"design parameters {parameters!r} must be a list of PlacementParameter")
    parameters = list(parameters)
    for prm in parameters:
        if not isinstance(prm, PlacementParameter):
            raise MechanismFileError(f"design parameter {prm!r} must be a PlacementParameter")
        if not isinstance(prm.name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prm.name):
            raise MechanismFileError(f"design parameter name {prm.name!r} must be an identifier (letters, digits, _)")
        if isinstance(prm.targets, str) or not hasattr(prm.targets, "__iter__") or \
                not all(isinstance(t, str) for t in prm.targets):
            raise MechanismFileError(f"design parameter {prm.name}: targets {prm.targets!r} must be a list of joint or site names")
        for bound in (prm.lower, prm.upper):
            if isinstance(bound, bool) or not isinstance(bound, (int, float)) or not math.isfinite(bound):
                raise MechanismFileError(f"design parameter {prm.name}: bound {bound!r} must be a finite number [m]")
        if prm.kind == "length" and prm.axis is not None:
            raise MechanismFileError(f"design parameter {prm.name}: a length parameter takes no axis")
    if characteristic_length is not None:
        if isinstance(characteristic_length, bool) or not isinstance(characteristic_length, (int, float)) or \
                not (math.isfinite(characteristic_length) and characteristic_length > 0):
            raise MechanismFileError(f"characteristic length {characteristic_length!r} must be a positive number [m]")
    if isinstance(actuator_stiffness, (str, bytes)) or not all(
            isinstance(k, (int, float)) and not isinstance(k, bool) and k > 0 for k in actuator_stiffness):
        raise MechanismFileError(f"actuator stiffness {actuator_stiffness!r} must be positive numbers [N/m or N m/rad]")
    boxes = []
    for item in workspace:
        try:
            lo, hi = (float(v) for v in item)
        except (TypeError, ValueError):
            raise MechanismFileError(f"workspace range {item!r} must be (low, high)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise MechanismFileError(f"workspace range {item!r} must be finite with low < high")
        boxes.append((lo, hi))
    return actuated, parameters, characteristic_length, tuple(float(k) for k in actuator_stiffness), tuple(boxes)


def _check_structure(root: ET.Element, path: Path) -> None:
    """What Pinocchio 4.1's parser would drop without a word: every body tree but the
    first under ``<worldbody>``, and included files (parsed relative to an unknown place)."""
    if root.find(".//include") is not None:
        raise MechanismFileError(f"{path}: <include> is not supported; write the included file's elements into this one")
    for element in root.iter():
        for attr in NUMERIC_ATTRIBUTES & set(element.attrib):
            try:
                values = [float(v) for v in element.attrib[attr].split()]
            except ValueError:
                values = [math.nan]
            name = element.get("name")
            where = f"{path}: <{element.tag}{f' name={name!r}' if name else ''}> {attr}={element.attrib[attr][:40]!r}"
            if not values or not all(math.isfinite(v) for v in values):
                # Pinocchio 4.1 reads such a token as uninitialised memory (e.g. pos="nan 0 0" -> 2e243)
                raise MechanismFileError(f"{where} must be finite numbers")
            expected = VALUE_COUNTS.get(attr)
            if expected is not None and len(values) != expected:
                raise MechanismFileError(f"{where} holds {len(values)} numbers; it takes {expected}")
            if attr in NON_ZERO_VECTORS and math.sqrt(sum(v * v for v in values)) < 1e-12:
                raise MechanismFileError(f"{where} has zero length: it gives no direction")
            if attr == "mass" and values[0] < 0:
                raise MechanismFileError(f"{where}: a mass is not negative [kg]")
            if attr in ("mass", "diaginertia", "fullinertia") and max(abs(v) for v in values) > MAX_MASS_OR_INERTIA:
                raise MechanismFileError(f"{where}: at most {MAX_MASS_OR_INERTIA:g} [kg or kg m^2] (beyond, the dynamics overflow)")
            if attr in ("diaginertia", "fullinertia") and not _inertia_is_physical(values):
                raise MechanismFileError(f"{where} is not an inertia: its matrix must be positive semi-definite and "
                                         "its principal moments obey the triangle inequality")
    world = root.find("worldbody")
    trees = [b.get("name", "?") for b in (world.findall("body") if world is not None else [])]
    if len(trees) > 1:
        raise MechanismFileError(f"{path}: <worldbody> holds {len(trees)} body trees ({', '.join(trees)}); hang every body from "
                                 "one top-level body (Pinocchio 4.1's parser reads only the first tree)")


MAX_MASS_OR_INERTIA = 1e9
"""Largest mass [kg] or inertia entry [kg m^2] read from a file."""


def _inertia_is_physical(values: Sequence[float]) -> bool:
    """``diaginertia`` (3) or ``fullinertia`` (6: ixx iyy izz ixy ixz iyz) of a rigid body:
    positive semi-definite with principal moments obeying the triangle inequality (to
    rounding), as MuJoCo checks."""
    if len(values) == 3:
        d = np.array(values, dtype=float)
    else:
        ixx, iyy, izz, ixy, ixz, iyz = values
        d = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float))
    tol = 1e-9 * max(float(np.abs(d).max()), 1e-300)
    return bool(np.all(d >= -tol) and all(d[i] + d[(i + 1) % 3] >= d[(i + 2) % 3] - tol for i in range(3)))


def _check_equalities(root: ET.Element, path: Path, points: Any, welds: Any) -> None:
    """Every ``connect`` and ``weld`` of the file became a constraint, and there is one."""
    for tag, models in (("connect", points), ("weld", welds)):
        written = len(_equality_names(root, tag))
        if written != len(models):
            raise MechanismFileError(f"{path}: the file has {written} <{tag}> equalities but Pinocchio's parser kept "
                                     f"{len(models)}; give every equality its own name")
    if not len(points) + len(welds):
        raise MechanismFileError(f"{path}: the file has no loop closure (<connect> or <weld> equality): not a closed chain")


def _stored_workspace(meta: dict[str, str], path: Path) -> tuple[tuple[float, float], ...]:
    """The prescribed workspace written by ``export`` (JSON list of (low, high)), if any."""
    if not meta.get("workspace"):
        return ()
    try:
        box = json.loads(meta["workspace"])
        pairs = tuple((float(lo), float(hi)) for lo, hi in box)
    except (json.JSONDecodeError, TypeError, ValueError):
        raise MechanismFileError(f"{path}: metadata pardesign.workspace is not a list of (low, high) pairs") from None
    for lo, hi in pairs:
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo and math.isfinite(hi - lo)):
            raise MechanismFileError(f"{path}: metadata pardesign.workspace range [{lo:g}, {hi:g}] must be finite with high > low")
    return pairs


MAX_MJCF_BYTES = 16 * 1024 * 1024
"""Largest MJCF file read [bytes] (meshes are separate files and never read)."""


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
    actuated, parameters, characteristic_length, actuator_stiffness, workspace = _checked_options(
        actuated, parameters, characteristic_length, actuator_stiffness, workspace)
    path = Path(path)
    data = read_user_file(path, "mechanism file", MechanismFileError, MAX_MJCF_BYTES)
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise MechanismFileError(f"{path}: not well-formed XML ({e})") from None
    if root.tag != "mujoco":
        raise MechanismFileError(f"{path}: the root element is <{root.tag}>, not <mujoco>: not an MJCF file")
    _check_structure(root, path)
    meta = _metadata(root)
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
        actuated = [a for a in meta.get("actuated", "").split(",") if a] or _file_actuators(root)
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

    model, points, welds = _parse(path)
    joints, bodies, names, q_file = _tree(model, list(actuated))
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
    frames = _frames(model, names)
    closure_frames, closures = _closures(points, welds, names, root, {f.name for f in frames})
    if platform not in {f.name for f in frames}:
        raise MechanismFileError(f"platform site {platform!r} is not in {path.name}; sites: "
                                 f"{', '.join(f.name for f in frames) or 'none'}")
    _check_equalities(root, path, points, welds)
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
            _stored_workspace(meta, path) if meta.get("workspace") and (like_decl is None or like == meta.get("like"))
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

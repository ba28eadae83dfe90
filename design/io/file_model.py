"""The declaration of a mechanism read from a file (``FileDeclaration``) and the steps every
file import shares (``declare``): the design parameters that move placements, the task
space, the closure of the file's configuration, the mobility, the plane of a planar
mechanism and the task frame.

The MJCF import (``pardesign.io.mjcf_import``) and the URDF import
(``pardesign.io.urdf_import``) read their files into joint, body, frame and closure
records (``pardesign.io.mjcf_parse``), edit them where the file means something the
records cannot hold (``pardesign.io.file_tree``), and hand them to ``declare``."""


from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from dataclasses import field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.caching import ValueCache
from pardesign.errors import ClosureError, MechanismFileError
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.model.kernel import rank
from pardesign.model.tasks import KINDS
from pardesign.io.mjcf_checks import PlacementParameter
from pardesign.io.mjcf_parse import FileBody, FileFrame, FileJoint
import pardesign.io.file_tree as file_tree


TASK_KINDS = tuple(k for k in KINDS if k not in ("3T2R", "3T1R"))
"""Task kinds an import can name without borrowing a registered mechanism's (``like``):
the reduced pose tasks are not among them yet (which platform axis is the tool axis, or
the Schoenflies axis, is not in the file)."""


DESIGN_STEP = 0.05
"""Largest share of a parameter's range per step of the home continuation."""


class FileDeclaration(MechanismDeclaration):
    """A declaration replaying a model read from a file (MJCF, or URDF with closures): an
    ordinary declaration value whose fields hold what the import read (joints, bodies, sites, closures, the file's
    configuration). Equal, hashed and cached by the file's digest and the import's options."""

    name: str = "imported"
    summary: str = "a mechanism imported from a file"
    task: TaskSpace = TaskSpace(("x", "y", "z"), ("m", "m", "m"), "point", "")
    expected_mobility: int = 0
    path: str = ""
    digest: str = ""  # SHA-256 of the file and the import options: the cache identity
    joints_: tuple[FileJoint, ...] = field(default=(), compare=False, repr=False)
    bodies_: tuple[FileBody, ...] = field(default=(), compare=False, repr=False)
    frames_: tuple[FileFrame, ...] = field(default=(), compare=False, repr=False)
    closures_: tuple[tuple[str, str, str, str], ...] = ()  # (name, kind, frame1, frame2)
    platform_: str = "platform"
    # the task frame in the file's world (rotation, origin): the declaration's world
    world_rotation: tuple[tuple[float, ...], ...] = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    world_origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    # what the import changed in the file's tree, one sentence each (printed by analyze and check)
    import_notes: tuple[str, ...] = ()
    placement_parameters: tuple[PlacementParameter, ...] = ()
    # the file's configuration, closed, at the default design
    file_q: np.ndarray = field(default_factory=lambda: np.zeros(0), compare=False, repr=False)
    file_closure_residual: float = 0.0  # [m or rad] of the file's own configuration
    # the platform's rotation at home (orientation tasks)
    home_rotation: np.ndarray = field(default_factory=lambda: np.eye(3), compare=False, repr=False)
    like: MechanismDeclaration | None = None
    like_design: Mapping[str, float] = field(default_factory=dict, compare=False)
    # the import function and what it was called with (and ``format``): a copy (a worker
    # process's) is imported again
    reader: Any = field(default=None, compare=False, repr=False)
    import_arguments: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)
    _homes: ValueCache[np.ndarray] = field(init=False, default_factory=lambda: ValueCache(64), compare=False, repr=False)

    def __reduce__(self) -> tuple:
        """Pickled (for a sweep's worker processes) as the import to repeat, checked by the
        digest to read the same file."""
        return (_import_again, (self.reader, dict(self.import_arguments), self.digest))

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

    def _placed(self, parent: str, where: Any) -> Any:
        """A placement in the file's coordinates, in the declaration's: the world is the
        task frame, so a placement in the universe is seen from it."""
        if parent != "universe" or self.world_is_file():
            return where
        R = np.array(self.world_rotation, dtype=float)
        return placement(R.T, -R.T @ np.array(self.world_origin, dtype=float)).compose(where)

    def world_is_file(self) -> bool:
        """Whether the task frame is the file's world."""
        return np.array_equal(np.array(self.world_rotation), np.eye(3)) and not any(self.world_origin)

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        for j in self.joints_:
            where = placement(j.rotation, self._translation(j.name, j.translation, p))
            b.joint(j.name, j.parent, j.kind, self._placed(j.parent, where), list(j.axes), actuated=j.actuated,
                    lower=j.lower, upper=j.upper)
        for body in self.bodies_:
            b.body(body.joint, body.mass, body.com, body.inertia)
        for f in self.frames_:
            where = placement(f.rotation, self._translation(f.name, f.translation, p))
            b.frame(f.name, f.joint, self._placed(f.joint, where))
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
        if self.task.kind in ("orientation", "pose"):  # three angles (after the position of a pose) about the home rotation
            a = 3 if self.task.kind == "pose" else 0
            R = sm.matmul(sm.matmul(sm.rot_z(x[a + 2]), sm.rot_y(x[a + 1])), sm.rot_x(x[a]))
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


def task_space(kind: str, platform: str, dim: int = 3) -> TaskSpace:
    if kind == "orientation":
        return TaskSpace(("roll", "pitch", "yaw"), ("rad", "rad", "rad"), "orientation",
                         f"Rz(yaw) Ry(pitch) Rx(roll) times the home rotation of site {platform} (world axes)")
    if kind == "pose":
        return TaskSpace(("x", "y", "z", "roll", "pitch", "yaw"), ("m", "m", "m", "rad", "rad", "rad"), "pose",
                         f"origin of site {platform} (world) [m]; Rz(yaw) Ry(pitch) Rx(roll) times its home rotation")
    if kind == "planar":
        return TaskSpace(("x", "y", "phi"), ("m", "m", "rad"), "planar", f"site {platform} at (x, y), turned by phi about z")
    return TaskSpace(("x", "y", "z")[:dim], ("m", "m", "m")[:dim], kind, f"origin of site {platform} (world) [m]")


def placement_parameters(items: Sequence[PlacementParameter], joints: list[FileJoint], frames: list[FileFrame]) -> tuple[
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
            f"offset of {', '.join(targets)} along {vec_text(axis)} (parent frame)"
        params.append(Parameter(prm.name, default, lower, upper, "m", prm.doc or what))
    return tuple(out), tuple(params)


def vec_text(v: Any) -> str:
    return "(" + ", ".join(f"{float(x):g}" for x in v) + ")"


def _import_again(reader: Any, arguments: dict[str, Any], digest: str) -> FileDeclaration:
    """Unpickling an imported declaration: the same import (``reader``: ``from_mjcf`` or
    ``from_urdf``), checked to read the same file."""
    arguments = dict(arguments)
    arguments.pop("format", None)
    decl = reader(**arguments)
    if decl.digest != digest:
        raise MechanismFileError(f"{arguments['path']} changed since it was imported; import it again")
    return decl


def checked_actuated(actuated: Sequence[str], joints: Sequence[FileJoint], path: Path, source: str) -> list[str]:
    """The actuated joints, checked: joints of the file, hinges or slides, each once."""
    joint_names = [j.name for j in joints]
    if not actuated:
        raise MechanismFileError(f"{path}: name the actuated joints ({source}); joints: {', '.join(joint_names)}")
    for a in actuated:
        if a not in joint_names:
            raise MechanismFileError(f"actuated joint {a!r} is not a joint of {path.name}; joints: {', '.join(joint_names)}")
        if next(j for j in joints if j.name == a).kind not in ("revolute", "prismatic"):
            raise MechanismFileError(f"actuated joint {a!r} is not a revolute (hinge) or a prismatic (slide) joint")
    if len(set(actuated)) != len(actuated):
        raise MechanismFileError(f"actuated joints {', '.join(actuated)}: a joint is named twice")
    return list(actuated)


def home_values(joints: Sequence[FileJoint], values: dict[str, np.ndarray], home_q: Mapping[str, float]) -> dict[str, np.ndarray]:
    """The file's configuration with the values of ``home_q`` (1-DoF joints [rad or m]),
    checked against the joints and their limits."""
    by_name = {j.name: j for j in joints}
    out = dict(values)
    for name, value in home_q.items():
        j = by_name.get(name)
        if j is None or j.kind not in ("revolute", "prismatic"):
            allowed = [x.name for x in joints if x.kind in ("revolute", "prismatic")]
            raise MechanismFileError(f"home value of {name!r}: not a revolute or prismatic joint of the file; allowed: "
                                     f"{', '.join(allowed)}")
        v = float(value)
        if not (math.isfinite(v) and j.lower <= v <= j.upper):
            raise MechanismFileError(f"home value {name}={value!r} must be a finite number inside the joint's range "
                                     f"[{j.lower:g}, {j.upper:g}] [{'rad' if j.kind == 'revolute' else 'm'}]")
        out[name] = np.array([v])
    return out


def _weld_angles(mech: Any, q: np.ndarray) -> dict[str, float]:
    """The rotation angle [rad] between the two frames of every weld at ``q``."""
    pm = mech.model
    pm.update(q, jacobians=False)
    out = {}
    for c in pm.record.closures:
        if c.kind == "weld":
            R = np.array(pm.frame_placement(c.frame1).rotation).T @ np.array(pm.frame_placement(c.frame2).rotation)
            out[c.name] = file_tree.rotation_angle(R)
    return out


def _true_welds(mech: Any, q: np.ndarray, path: Path) -> np.ndarray:
    """``q`` with every weld's frames aligned. The weld equations (the skew part of the
    relative rotation) also vanish with the frames turned by half a turn; a closure from a
    file stored unassembled can land there. Where a revolute carrying one of the frames
    turns about that half-turn's axis, half a turn of it aligns them (nothing else moves);
    otherwise the file's configuration is refused."""
    from pardesign.kinematics.closure import solve

    pm = mech.model
    for name, angle in _weld_angles(mech, q).items():
        if angle < math.pi / 2:
            continue
        c = next(x for x in pm.record.closures if x.name == name)
        for frame in (c.frame1, c.frame2):
            joint = pm.frame_specs[frame].joint
            if joint in pm.joints and pm.joints[joint].kind == "revolute":
                trial = q.copy()
                k = pm.joints[joint].idx_q
                trial[k] = file_tree.wrapped_angle(trial[k] + math.pi)  # half a turn
                if np.abs(pm.closure_residual(trial)).max() < 1e-9 and _weld_angles(mech, trial)[name] < 1e-6:
                    q = solve(mech, trial, what=f"{path.name} assembly").q
                    break
        else:
            raise MechanismFileError(f"{path}: the file's configuration closes weld {name} with its frames turned by "
                                     f"{math.degrees(angle):.0f} deg (a false root of the weld equations); give joint "
                                     "values nearer the assembly (--home-q)")
    return q


MAX_IDLE_SPINS = 12
"""Idle spins made fixed in one import at most (two per rod with ball joints at both ends
of six legs)."""


def _idle_spin(mech: Any, q: np.ndarray, actuated: Sequence[str]) -> tuple[str, float] | None:
    """``(joint, value)``: the passive revolute that carries most of the closed chain's
    idle motions at ``q`` (velocities in the null space of the constraints that move no
    actuator and not the platform), or None where there are none."""
    from pardesign.model.kernel import null_space

    pm = mech.model
    pm.update(q)
    Jc = pm.constraint_jacobian()
    N = null_space(Jc) if Jc.size else np.eye(pm.nv)
    S = np.zeros((len(actuated), pm.nv))
    for k, a in enumerate(actuated):
        S[k, pm.joints[a].idx_v] = 1.0
    moving = np.vstack([S, pm.platform_jacobian()]) @ N
    idle = N @ null_space(moving)
    if idle.shape[1] == 0:
        return None
    weights = {j.name: float(np.linalg.norm(idle[pm.joints[j.name].idx_v])) for j in pm.record.joints
               if j.kind == "revolute" and j.name not in actuated}
    if not weights or max(weights.values()) < 1e-6:
        return None
    joint = max(weights, key=lambda n: weights[n])
    # rounded (the note states it exactly): the declaration closes the rest again around it
    return joint, round(file_tree.wrapped_angle(float(q[pm.joints[joint].idx_q])), 4)


ASSEMBLY_STARTS = 64
"""Random configurations inside the joint ranges tried when the file's configuration
closes outside them."""


def _wrapped(mech: Any, q: np.ndarray) -> np.ndarray:
    """``q`` with every revolute angle in [-pi, pi)."""
    q = q.copy()
    for j in mech.model.joints.values():
        if j.kind == "revolute":
            q[j.idx_q] = file_tree.wrapped_angle(q[j.idx_q])
    return q


def _outside_limits(mech: Any, q: np.ndarray) -> str:
    """The first 1-DoF joint outside its range at ``q`` (angles wrapped), as text, or ''."""
    pm = mech.model
    for spec in pm.record.joints:
        j = pm.joints[spec.name]
        if j.kind not in ("revolute", "prismatic") or (j.kind == "revolute" and spec.upper - spec.lower >= 2 * math.pi):
            continue
        v = float(q[j.idx_q])
        if j.kind == "revolute":  # the turn of the angle inside the range, if any
            v = spec.lower + (v - spec.lower) % (2 * math.pi)
        if not spec.lower - 1e-9 <= v <= spec.upper + 1e-9:
            return f"{spec.name} ({float(q[j.idx_q]):.4g} against [{spec.lower:.4g}, {spec.upper:.4g}])"
    return ""


def _assembly_inside_limits(mech: Any, q_file: np.ndarray, path: Path, outside: str) -> tuple[np.ndarray, int]:
    """The closed configuration inside every joint range nearest the file's (wrapped
    joint-space distance), closed from seeded random starts inside the ranges."""
    from pardesign.kinematics.closure import solve

    pm = mech.model
    rng = np.random.default_rng(0)
    best, best_distance, found = None, math.inf, 0
    for _ in range(ASSEMBLY_STARTS):
        q0 = q_file.copy()
        for spec in pm.record.joints:
            j = pm.joints[spec.name]
            if j.kind in ("revolute", "prismatic"):
                q0[j.idx_q] = rng.uniform(max(spec.lower, -math.pi), min(spec.upper, math.pi))
        try:
            q = _true_welds(mech, _wrapped(mech, solve(mech, q0, what="assembly").q), path)
        except (ClosureError, MechanismFileError):
            continue
        if _outside_limits(mech, q):
            continue
        found += 1
        gap = _wrapped(mech, q - q_file)
        if float(np.linalg.norm(gap)) < best_distance:
            best, best_distance = q, float(np.linalg.norm(gap))
    if best is None:
        raise MechanismFileError(f"{path}: the file's configuration closes with {outside} outside its range, and no "
                                 f"assembly inside the joint ranges was found from {ASSEMBLY_STARTS} starts; give joint "
                                 "values to close from (--home-q)")
    return best, found


def _world_axes(mech: Any, q: np.ndarray) -> list[tuple[str, np.ndarray]]:
    """Every joint's kind and world axis at ``q`` (none for spherical and universal joints)."""
    pm = mech.model
    pm.update(q, jacobians=False)
    out = []
    for j in pm.record.joints:
        R = np.array(pm.data.oMi[pm.joints[j.name].pin_id].rotation)
        if j.kind in ("spherical", "universal"):
            out.append((j.kind, np.zeros(3)))
        else:
            out.append((j.kind, R @ np.asarray(j.axes[0], dtype=float).reshape(3)))
    return out


def _planar_task(kind: str, platform: str, plane: str | None, dim: int) -> TaskSpace:
    """The point or planar task in ``plane`` of the file's axes (None: the file's x-y)."""
    if plane is None or plane == "xy":
        return task_space(kind, platform, dim)
    first, second, normal = (("x", "y", "z")[k] for k in file_tree.PLANES[plane])
    where = (f"in the file's {plane} plane: the model's world is the file's turned so that {first}, {second}, {normal} "
             "are its x, y, z (gravity turned with it)")
    if kind == "planar":
        return TaskSpace((first, second, "phi"), ("m", "m", "rad"), "planar",
                         f"frame {platform} at ({first}, {second}), turned by phi about {normal}, {where}")
    return TaskSpace((first, second, normal)[:dim], ("m", "m", "m")[:dim], "point", f"origin of frame {platform} [m] {where}")


def declare(*, path: Path, data: bytes, fmt: str, reader: Any, arguments: dict[str, Any], joints: list[FileJoint],
            bodies: list[FileBody], frames: list[FileFrame], closures: list[tuple[str, str, str, str]],
            q_file: np.ndarray, actuated: list[str], platform: str, kind: str | None,
            like: str | None, like_decl: MechanismDeclaration | None, like_design: dict[str, float],
            parameters: Sequence[PlacementParameter], characteristic_length: float | None,
            actuator_stiffness: tuple[float, ...], workspace: tuple[tuple[float, float], ...],
            stored_box: tuple[tuple[float, float], ...], name: str | None,
            gravity: tuple[float, float, float], plane: str | None = None, task_frame: str | None = None,
            home_q: Mapping[str, float] | None = None, notes: Sequence[str] = (), summary: str = "",
            idle_frozen: Mapping[str, float] | None = None) -> FileDeclaration:
    """The declaration of the records read from ``path`` (see the module docstring):
    the home values applied, coaxial weld spins fixed, the task frame chosen, the file's
    configuration closed and the mobility checked against the actuators and the task.
    A motion of the closed chain that moves neither an actuator nor the platform (a rod
    between two ball joints spinning about its own axis) is an idle spin: a revolute that
    carries it is made fixed at its closed value (``idle_frozen``, found here) and the
    records declared again."""
    from pardesign.kinematics.closure import solve_far
    from pardesign.model.mechanism import Mechanism

    joints_in, bodies_in, frames_in, q_file_in, notes_in = joints, bodies, frames, q_file, tuple(notes)  # for a new declaration
    notes = list(notes)
    if platform not in {f.name for f in frames}:
        raise MechanismFileError(f"platform frame {platform!r} is not in {path.name}; frames: "
                                 f"{', '.join(f.name for f in frames) or 'none'}")
    by_frame = {f.name: f for f in frames}
    if by_frame[platform].joint == "universe":
        raise MechanismFileError(f"platform frame {platform!r} is fixed to the base of {path.name}: it does not move; name a "
                                 "frame of the moving platform (--platform)")
    for cname, _, f1, f2 in closures:
        if by_frame[f1].joint == by_frame[f2].joint:
            raise MechanismFileError(f"closure {cname}: its frames {f1} and {f2} are on one body (joint "
                                     f"{by_frame[f1].joint}); a closure joins two bodies")
    values = file_tree.split_configuration(joints, q_file)
    values = home_values(joints, values, home_q or {})
    for closure, fixed, other in file_tree.coaxial_weld_spins(joints, frames, closures, platform):
        at = float(values[fixed][0])
        joints, bodies, frames, values = file_tree.freeze(joints, bodies, frames, values, fixed)
        notes.append(f"closure {closure}: the weld joins the revolutes {other} and {fixed} about one line, which leaves "
                     f"the welded bodies a free spin; {fixed} is made fixed at {at:g} rad (its body moves with its parent)")
    for fixed, at in (idle_frozen or {}).items():
        values = dict(values, **{fixed: np.array([at])})
        joints, bodies, frames, values = file_tree.freeze(joints, bodies, frames, values, fixed)
    q_file = file_tree.join_configuration(joints, values)
    placements, params = placement_parameters(parameters, joints, frames)
    R_world, o_world = np.eye(3), np.zeros(3)
    if task_frame is not None:
        f = next((x for x in frames if x.name == task_frame), None)
        if f is None or f.joint != "universe":
            fixed_frames = [x.name for x in frames if x.joint == "universe"]
            raise MechanismFileError(f"task frame {task_frame!r} is not a frame fixed to the base of {path.name}; "
                                     f"frames fixed to the base: {', '.join(fixed_frames) or 'none'}")
        R_world, o_world = np.array(f.rotation), np.array(f.translation)
    if plane is not None:
        if plane not in file_tree.PLANES:
            raise MechanismFileError(f"plane {plane!r} unknown; allowed: {', '.join(file_tree.PLANES)}")
        R_world = R_world @ file_tree.plane_rotation(plane)
    options = {"actuated": list(actuated), "platform": platform, "task": kind, "like": like,
               "parameters": [vars(p) for p in placements], "characteristic_length": characteristic_length,
               "actuator_stiffness": list(actuator_stiffness), "plane": plane, "task_frame": task_frame,
               "home_q": {k: float(v) for k, v in (home_q or {}).items()}, "home_key": arguments.get("home_key"),
               "format": fmt, "idle_frozen": dict(idle_frozen or {})}
    digest = hashlib.sha256(data + json.dumps(options, sort_keys=True, default=str).encode()).hexdigest()
    # FILE.xml -> FILE_xml: never a registered mechanism's name, and valid in CasADi function names
    stem = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9]", "_", name or path.name)).strip("_")
    stem = stem if stem[:1].isalpha() else f"m_{stem}"
    attrs: dict[str, Any] = {
        "name": stem,
        "summary": summary or (f"imported from {fmt.upper()} ({path.name})" + (f", task coordinates of {like}" if like else "")),
        "source": str(path),
        "parameters": params,
        "task": like_decl.task if like_decl is not None else task_space(kind or "point", platform),
        "path": str(path),
        "digest": digest,
        "joints_": tuple(joints),
        "bodies_": tuple(bodies),
        "frames_": tuple(frames),
        "closures_": tuple(closures),
        "platform_": platform,
        "placement_parameters": placements,
        "file_q": q_file,
        "like": like_decl,
        "like_design": like_design,
        "characteristic_length": characteristic_length if characteristic_length is not None else (
            like_decl.characteristic_length if like_decl is not None else 1.0),
        "actuator_stiffness": tuple(actuator_stiffness) or (like_decl.actuator_stiffness if like_decl is not None else ()),
        "prescribed_workspace": tuple(workspace) or tuple(stored_box) or (
            like_decl.prescribed_workspace if like_decl is not None else ()),
        "import_arguments": arguments,
        "reader": reader,
        "import_notes": tuple(notes),
    }
    decl = FileDeclaration(**attrs)
    mech = Mechanism(decl)
    pm = mech.model
    if pm.nq != q_file.size:
        raise MechanismFileError(f"{path}: internal layout mismatch (nq {pm.nq} against {q_file.size})")
    residual = pm.closure_residual(q_file)
    try:
        # the actuators at the file's values first (the assembly those motor values give),
        # then every joint free
        motors = np.array([pm.joints[a].idx_v for a in actuated], dtype=int)
        try:
            closed = solve_far(mech, q_file, what=f"{path.name} assembly from the file's configuration", locked_v=motors).q
        except ClosureError:
            closed = solve_far(mech, q_file, what=f"{path.name} assembly from the file's configuration").q
    except ClosureError as e:
        raise MechanismFileError(f"{path}: the file's configuration cannot be closed ({e})") from None
    closed = _true_welds(mech, closed, path)
    outside = _outside_limits(mech, closed)
    if outside:
        closed, found = _assembly_inside_limits(mech, q_file, path, outside)
        notes.append(f"assembly: the least-squares closure of the file's configuration puts {outside} outside its range; "
                     f"assembled instead from {ASSEMBLY_STARTS} starts inside the joint ranges ({found} assemblies "
                     "found there): the one nearest the file's configuration (--home-q chooses another)")
    elif residual.size and float(np.abs(residual).max()) > 1e-6:
        notes.append(f"assembly: the file's configuration is not closed (residual {float(np.abs(residual).max()):.3g} m "
                     "or rad); closed by least squares from it (--home-q gives joint values to close from)")
    pm.update(closed)
    Jc = pm.constraint_jacobian()
    mobility = pm.nv - (rank(Jc) if Jc.size else 0)
    spin = _idle_spin(mech, closed, actuated) if len(actuated) < mobility else None
    if spin is not None and len(idle_frozen or {}) < MAX_IDLE_SPINS:
        joint, at = spin
        return declare(path=path, data=data, fmt=fmt, reader=reader, arguments=arguments, joints=joints_in, bodies=bodies_in,
                       frames=frames_in, closures=closures, q_file=q_file_in, actuated=actuated, platform=platform, kind=kind,
                       like=like, like_decl=like_decl, like_design=like_design, parameters=parameters,
                       characteristic_length=characteristic_length, actuator_stiffness=actuator_stiffness,
                       workspace=workspace, stored_box=stored_box, name=name, gravity=gravity, plane=plane,
                       task_frame=task_frame, home_q=home_q, summary=summary, idle_frozen={**(idle_frozen or {}), joint: at},
                       notes=list(notes_in) + [f"idle spin: a motion of the closed chain moves neither an actuator nor the "
                                               f"platform (a link spinning about its own axis); {joint} is made fixed at "
                                               f"{at:g} rad, its closed value to 1e-4 rad"])
    if len(actuated) < mobility:
        raise MechanismFileError(f"{path.name} has mobility {mobility} but {len(actuated)} actuated joint(s) "
                                 f"({', '.join(actuated)}); name at least {mobility}")
    normal = file_tree.planar_normal(_world_axes(mech, closed))
    if like_decl is None and kind is None:  # the file names no task: a planar mechanism's point or pose
        if normal is None or mobility not in (2, 3):
            raise MechanismFileError(f"{path}: name the task: one of {', '.join(TASK_KINDS)} (the mechanism is "
                                     f"{'not planar' if normal is None else 'planar'}, mobility {mobility})")
        kind = "point" if mobility == 2 else "planar"
        notes.append(f"task: {kind} (the file names none; the mechanism is planar with mobility {mobility})")
    if like_decl is None and kind in ("point", "planar") and plane is None and normal is not None:
        plane_found = file_tree.plane_of_normal(R_world.T @ normal)
        if plane_found is None:
            raise MechanismFileError(f"{path.name} is planar with its joint axes along {vec_text(normal)}, not along a "
                                     "world axis; give a task frame fixed to the base whose z is that normal (--task-frame)")
        if plane_found != "xy":
            plane = plane_found
            R_world = R_world @ file_tree.plane_rotation(plane_found)
            notes.append(f"plane: {plane_found} (found from the joint axes)")
    if like_decl is None and kind in ("point", "planar") and normal is not None and \
            abs(abs(float((R_world.T @ normal)[2])) - 1.0) > 1e-9:
        raise MechanismFileError(f"{path.name} moves in the plane across {vec_text(normal)} (file axes): the "
                                 f"{'plane ' + plane if plane else 'task frame'} given is not that plane; "
                                 f"{'give --plane ' + str(file_tree.plane_of_normal(normal)) if file_tree.plane_of_normal(normal) else 'give a task frame whose z is that direction'}")
    task = like_decl.task if like_decl is not None else _planar_task(
        str(kind), platform, plane, mobility if mobility in (2, 3) else 3) if kind in ("point", "planar") else task_space(str(kind), platform)
    g = R_world.T @ np.asarray(gravity, dtype=float)
    decl = dataclasses.replace(
        decl, world_rotation=tuple(tuple(float(v) for v in row) for row in R_world),
        world_origin=(float(o_world[0]), float(o_world[1]), float(o_world[2])),
        gravity=(float(g[0]), float(g[1]), float(g[2])), task=task,
        file_q=closed, file_closure_residual=float(np.abs(residual).max()) if residual.size else 0.0,
        expected_mobility=mobility, import_notes=tuple(notes))
    pm = Mechanism(decl).model
    pm.update(closed, jacobians=False)
    decl = dataclasses.replace(decl, home_rotation=np.array(pm.data.oMf[pm.platform_frame_id].rotation))
    if decl.task.dim != mobility:
        raise MechanismFileError(f"{path.name} has mobility {mobility}: task {decl.task.kind!r} with {decl.task.dim} coordinates "
                                 f"({', '.join(decl.task.names)}) cannot describe it" +
                                 ("; for 2 or 3 DoF of a point use --task point" if mobility in (2, 3) else ""))
    if decl.prescribed_workspace and len(decl.prescribed_workspace) != decl.task.dim:
        raise MechanismFileError(f"workspace box has {len(decl.prescribed_workspace)} ranges; the task has {decl.task.dim} "
                                 f"coordinates ({', '.join(decl.task.names)})")
    return decl


__all__ = ["FileDeclaration", "declare", "task_space", "placement_parameters", "checked_actuated", "TASK_KINDS"]

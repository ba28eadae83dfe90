"""How a mechanism is declared: design parameters, joints, bodies, frames, loop closures.

A declaration is a ``MechanismDeclaration`` subclass whose ``build(b, p)`` method calls the
``Builder`` methods with placements and inertias written as expressions of the design
parameters ``p`` using ``pardesign.model.symbolic``. The same ``build`` is run with floats (for the
Pinocchio model) and with CasADi symbols (for the symbolic twin), so nothing is written
twice. Joint placements are given at the mechanism's home configuration; 1-DoF joints may
carry a ``home`` value, and the home configuration of the declaration must be closed.

Conventions: lengths [m], angles [rad], masses [kg], inertias [kg m^2] about the centre
of mass in the joint frame. Spatial vectors are (linear; angular), as in Pinocchio.
"""

from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from pardesign.model import symbolic as sm
from pardesign.errors import DeclarationError, DesignParameterError, did_you_mean

JOINT_KINDS = {"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 3}
"""Joint kinds and their degrees of freedom (tangent-space dimension)."""

CLOSURE_KINDS = ("point", "weld")
"""``point``: the loop is cut at a spherical joint (3 equations, Pinocchio ``CONTACT_3D``);
``weld``: the end of a chain is a copy of a body of the tree (6 equations, ``CONTACT_6D``)."""


@dataclass(frozen=True)
class Parameter:
    """A named design parameter with its default, bounds, unit and meaning."""

    name: str
    default: float
    lower: float
    upper: float
    unit: str
    doc: str
    integer: bool = False  # structural (e.g. number of legs): never symbolic

    def check(self, value: Any) -> float:
        """Return ``value`` as a float, or raise naming the value and the allowed range."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise DesignParameterError(
                f"parameter {self.name}={value!r} is not a number; allowed: "
                f"{self.lower:g} <= {self.name} <= {self.upper:g} [{self.unit}]"
            ) from None
        if not math.isfinite(v) or not (self.lower <= v <= self.upper):
            raise DesignParameterError(
                f"parameter {self.name}={_brief(value)} is out of bounds; allowed: "
                f"{self.lower:g} <= {self.name} <= {self.upper:g} [{self.unit}]"
            )
        if self.integer and v != round(v):
            raise DesignParameterError(
                f"parameter {self.name}={_brief(value)} must be a whole number in "
                f"[{self.lower:g}, {self.upper:g}]"
            )
        return v


def _brief(value: Any) -> str:
    """A short ``repr`` for messages (a long list or a large array is cut; a numpy
    number shows as a plain number, not ``np.float64(...)``)."""
    text = repr(float(value)) if isinstance(value, (float, np.floating)) else repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def require_declaration(declaration: Any, where: str) -> "MechanismDeclaration":
    """``declaration`` if it is a ``MechanismDeclaration``; else a ``DeclarationError``
    saying what ``where`` (e.g. "Mechanism") takes and how to get one."""
    if isinstance(declaration, MechanismDeclaration):
        return declaration
    if isinstance(declaration, type) and issubclass(declaration, MechanismDeclaration):
        hint = f"an instance: {declaration.__name__}()"
    elif isinstance(declaration, str):
        hint = f"pardesign.load({declaration!r})"
    else:
        hint = "pardesign.load(NAME)"
    raise DeclarationError(f"{where} takes a mechanism declaration (a MechanismDeclaration), not {_brief(declaration)} "
                           f"of type {type(declaration).__name__}; use {hint}")


@dataclass(frozen=True)
class TaskSpace:
    """The task coordinates of the platform and how they are read.

    ``kind`` is one of ``pardesign.model.kernel.TASK_KINDS``: ``"planar"`` (x, y [m] of
    the platform origin in the world xy-plane and its rotation phi [rad] about z) and
    ``"point"`` (the first 2 or 3 coordinates [m] of the platform origin, orientation
    free) need no task maps of their own; ``"orientation"`` (the platform rotates about a
    fixed point; the task residual is the rotation error) or ``"translation"`` (the platform translates with a
    constant orientation; the residual is the position error).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    kind: str
    convention: str

    @property
    def dim(self) -> int:
        return len(self.names)


@dataclass
class Placement:
    """A rigid placement: ``rotation`` (3x3) and ``translation`` (3), either backend."""

    rotation: Any
    translation: Any

    def compose(self, other: "Placement") -> "Placement":
        """``self * other``: ``other`` expressed in the frame of ``self``."""
        return Placement(
            sm.matmul(self.rotation, other.rotation),
            self.translation + sm.matmul(self.rotation, other.translation),
        )

    def inverse(self) -> "Placement":
        """The inverse placement: ``self.inverse().compose(self)`` is the identity."""
        rt = sm.transpose(self.rotation)
        return Placement(rt, -sm.matmul(rt, self.translation))


def placement(rotation: Any = None, translation: Any = None) -> Placement:
    """A placement from an optional rotation and an optional translation."""
    like = None
    for a in (rotation, translation):
        if a is not None and sm.is_symbolic(a):
            like = a
    R = rotation if rotation is not None else sm.identity3(like)
    t = sm.as_vector(translation) if translation is not None else sm.vec3(0.0, 0.0, 0.0)
    return Placement(R, t)


@dataclass
class JointSpec:
    """A declared joint: its parent, kind, placement at q = 0, axes, actuation, home value and bounds."""
    name: str
    parent: str  # a joint name or "universe"
    kind: str
    placement: Placement  # of the joint frame in the parent joint frame, at q = 0
    axes: tuple[Any, ...]  # unit axes in the joint frame: 1 for R/P, 2 for U, 0 for S
    actuated: bool
    home: float  # home value of a 1-DoF joint [rad or m]
    lower: float
    upper: float


@dataclass
class BodySpec:
    """A rigid body fixed to a joint: mass [kg], centre of mass [m] and inertia [kg m^2] in the joint frame."""
    joint: str
    mass: Any
    com: Any  # in the joint frame [m]
    inertia: Any  # 3x3 about the centre of mass, joint-frame axes [kg m^2]
    name: str = ""


@dataclass
class FrameSpec:
    """An operational frame fixed to a joint (or the universe)."""
    name: str
    joint: str
    placement: Placement


@dataclass
class ClosureSpec:
    """A loop closure between two frames: ``point`` (cut spherical joint) or ``weld``."""
    name: str
    kind: str
    frame1: str
    frame2: str


@dataclass
class Builder:
    """Records a declaration: joints, bodies, frames, closures and the platform frame."""

    joints: list[JointSpec] = field(default_factory=list)
    bodies: list[BodySpec] = field(default_factory=list)
    frames: list[FrameSpec] = field(default_factory=list)
    closures: list[ClosureSpec] = field(default_factory=list)
    platform_frame: str = ""

    def _joint_names(self) -> set[str]:
        return {j.name for j in self.joints}

    def joint(
        self,
        name: str,
        parent: str,
        kind: str,
        where: Placement,
        axes: Sequence[Any] = (),
        *,
        actuated: bool = False,
        home: float = 0.0,
        lower: float = -math.pi,
        upper: float = math.pi,
    ) -> str:
        """Add a joint ``name`` below ``parent`` ("universe" for the base).

        ``axes``: for ``revolute``/``prismatic`` one unit axis, for ``universal`` two
        orthogonal unit axes (the first turns with the parent, the second with the child),
        all in the joint frame; nothing for ``spherical``. Defaults: z for R/P, (x, y) for U.
        ``home``, ``lower``, ``upper``: value at home and bounds of a 1-DoF joint.
        """
        if kind not in JOINT_KINDS:
            raise DeclarationError(f"joint {name}: kind {kind!r} unknown; allowed: {sorted(JOINT_KINDS)}")
        if name in self._joint_names() or name == "universe":
            raise DeclarationError(f"joint name {name!r} used twice")
        if parent != "universe" and parent not in self._joint_names():
            raise DeclarationError(f"joint {name}: parent {parent!r} is not declared before it")
        if actuated and JOINT_KINDS[kind] != 1:
            raise DeclarationError(f"joint {name}: only revolute or prismatic joints can be actuated")
        if not axes:
            axes = {"revolute": ((0, 0, 1),), "prismatic": ((0, 0, 1),), "universal": ((1, 0, 0), (0, 1, 0)), "spherical": ()}[kind]
        expected = {"revolute": 1, "prismatic": 1, "universal": 2, "spherical": 0}[kind]
        if len(axes) != expected:
            raise DeclarationError(f"joint {name}: a {kind} joint takes {expected} axes, got {len(axes)}")
        self.joints.append(
            JointSpec(name, parent, kind, where, tuple(sm.as_vector(a) for a in axes), actuated, home, lower, upper)
        )
        return name

    def body(self, joint: str, mass: Any, com: Any, inertia: Any, name: str = "") -> None:
        """Attach a rigid body (mass [kg], centre of mass [m], inertia [kg m^2]) to ``joint``."""
        if joint != "universe" and joint not in self._joint_names():
            raise DeclarationError(f"body {name}: joint {joint!r} is not declared")
        self.bodies.append(BodySpec(joint, mass, sm.as_vector(com), inertia, name))

    def frame(self, name: str, joint: str, where: Placement) -> str:
        """Add an operational frame fixed to ``joint`` (or "universe")."""
        if name in {f.name for f in self.frames}:
            raise DeclarationError(f"frame name {name!r} used twice")
        if joint != "universe" and joint not in self._joint_names():
            raise DeclarationError(f"frame {name}: joint {joint!r} is not declared")
        self.frames.append(FrameSpec(name, joint, where))
        return name

    def closure(self, name: str, kind: str, frame1: str, frame2: str) -> None:
        """Close a loop: ``point`` makes the origins of the two frames coincide (a cut
        spherical joint), ``weld`` makes the two frames coincide."""
        if kind not in CLOSURE_KINDS:
            raise DeclarationError(f"closure {name}: kind {kind!r} unknown; allowed: {CLOSURE_KINDS}")
        names = {f.name for f in self.frames}
        for f in (frame1, frame2):
            if f not in names:
                raise DeclarationError(f"closure {name}: frame {f!r} is not declared")
        self.closures.append(ClosureSpec(name, kind, frame1, frame2))

    def platform(self, frame: str) -> None:
        """Name the frame whose placement the task coordinates describe."""
        if frame not in {f.name for f in self.frames}:
            raise DeclarationError(f"platform frame {frame!r} is not declared")
        self.platform_frame = frame

    def validate(self) -> None:
        """Check that the record names a platform frame and at least one actuated joint."""
        if not self.platform_frame:
            raise DeclarationError("the declaration names no platform frame")
        if not any(j.actuated for j in self.joints):
            raise DeclarationError("the declaration has no actuated joint")


class MechanismDeclaration(abc.ABC):
    """What every mechanism provides. Subclasses set the class attributes and implement
    ``build``, ``task_rotation``/``task_position`` and ``task_from_rotation``/``..._position``."""

    name: ClassVar[str]
    summary: ClassVar[str]
    source: ClassVar[str]
    parameters: ClassVar[tuple[Parameter, ...]]
    task: ClassVar[TaskSpace]
    expected_mobility: ClassVar[int]
    # Index settings (see design/indices.py). The characteristic length [m] converts
    # prismatic actuator rates to the units of revolute ones when both are present.
    characteristic_length: ClassVar[float] = 1.0
    # Stiffness of each actuator in the order of the actuated joints [N/m or N m/rad];
    # a single value applies to every actuator.
    actuator_stiffness: ClassVar[tuple[float, ...]] = ()
    # Prescribed task workspace: (low, high) per task coordinate, in the task units.
    prescribed_workspace: ClassVar[tuple[tuple[float, float], ...]] = ()

    @abc.abstractmethod
    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        """Declare joints, bodies, frames, closures and the platform frame."""

    @abc.abstractmethod
    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of the home configuration."""

    # Orientation tasks implement these two (planar tasks have them: a rotation about z):
    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        """Platform rotation (3x3, world from platform) for task coordinates ``x``."""
        if self.task.kind == "planar":
            return sm.rot_z(x[2])
        raise NotImplementedError

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform rotation (inverse of task_rotation)."""
        raise NotImplementedError

    # Translation tasks implement these two (planar and point tasks have them):
    def task_position(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        """Platform frame origin [m] for task coordinates ``x``."""
        if self.task.kind in ("planar", "point"):
            return sm.vec3(x[0], x[1], x[2] if self.task.kind == "point" and self.task.dim == 3 else 0.0)
        raise NotImplementedError

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform position [m] (inverse of task_position)."""
        if self.task.kind == "point":
            return np.array(t, dtype=float)[: self.task.dim]  # a copy: t may be a view of Pinocchio data
        raise NotImplementedError

    def task_from_placement(self, R: np.ndarray, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform placement (rotation, origin [m])."""
        if self.task.kind == "orientation":
            return np.asarray(self.task_from_rotation(R, p), dtype=float)
        if self.task.kind == "planar":
            return np.array([t[0], t[1], math.atan2(R[1, 0], R[0, 0])])
        return np.asarray(self.task_from_position(t, p), dtype=float)

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        """Optional fast path: actuated coordinates of pose ``x`` in closed form, written
        with ``pardesign.model.symbolic`` (so it also runs on CasADi symbols). Returns a list, or
        ``None`` when the mechanism has none (the generic closure is then the only path).
        Tests hold it equal to the generic closure."""
        return None

    def cartesian_stiffness(self, x: Sequence[Any], p: Mapping[str, Any], qa: Sequence[Any]) -> Any:
        """Optional: the task-space stiffness matrix (n x n, generalised forces per task
        displacement) of a stiffness model richer than actuator springs (e.g. struts in
        series), written with ``pardesign.model.symbolic``. ``None`` selects the actuator-spring
        model ``J^-T diag(actuator_stiffness) J^-1``."""
        return None

    def home_configuration(self, design: Mapping[str, float]) -> np.ndarray | None:
        """Optional: the whole closed home configuration ``q`` (Pinocchio's layout) at a
        numeric design, for declarations whose home cannot be written as joint ``home``
        values (imported models, whose balls may be turned at home). ``None`` (the
        default): 1-DoF joints at their declared ``home``, the others neutral."""
        return None

    def trajectory_owner(self) -> str:
        """The registered mechanism whose built-in trajectories (task coordinates over
        time) this declaration can follow: itself, or the one an import borrows its task
        coordinates from."""
        return self.name

    def elastic_links(self, p: Mapping[str, float]) -> list:
        """Optional: the flexible links (``pardesign.model.elastic.ElasticLink``) of the
        stiffness models, at numeric design values; none by default (rigid links)."""
        return []

    # ---- helpers shared by every declaration -------------------------------------
    def cache_key(self, structural: Mapping[str, float]) -> tuple:
        """What identifies the CasADi models built from this declaration: its class, its
        instance state (none for the built-in ones) and the structural parameter values
        (``pardesign.caching``)."""
        state = tuple(sorted((k, repr(v)) for k, v in vars(self).items()))
        return (type(self).__module__, type(self).__qualname__, state, tuple(sorted(structural.items())))

    def structural_design(self, design: Mapping[str, float]) -> dict[str, float]:
        """The structural (integer) parameters of a resolved design."""
        return {prm.name: design[prm.name] for prm in self.parameters if prm.integer}

    @classmethod
    def parameter(cls, name: str) -> Parameter:
        """The design parameter ``name``, or a ``DesignParameterError`` naming the allowed ones."""
        for prm in cls.parameters:
            if prm.name == name:
                return prm
        if not cls.parameters:
            raise DesignParameterError(f"unknown parameter {name!r}: {cls.name} has no design parameters (an MJCF file "
                                       "declares them with --length or --offset)")
        names = [q.name for q in cls.parameters]
        raise DesignParameterError(
            f"unknown parameter {name!r} for {cls.name}{did_you_mean(name, names)}; allowed: {', '.join(names)}"
        )

    @classmethod
    def defaults(cls) -> dict[str, float]:
        """Every design parameter at its default value."""
        return {prm.name: prm.default for prm in cls.parameters}

    @classmethod
    def resolve_design(cls, overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Defaults updated with ``overrides``, every value checked against its bounds."""
        design = cls.defaults()
        if overrides is not None and not isinstance(overrides, Mapping):
            raise DesignParameterError(
                f"a design of {cls.name} is a mapping of parameter names to values, not a {type(overrides).__name__} "
                f"({_brief(overrides)}); parameters: {', '.join(q.name for q in cls.parameters) or 'none'}")
        for key, value in (overrides or {}).items():
            if not isinstance(key, str):
                raise DesignParameterError(f"design parameter name {_brief(key)} of {cls.name} must be a str; "
                                           f"allowed: {', '.join(q.name for q in cls.parameters) or 'none'}")
            design[key] = cls.parameter(key).check(value)
        return design

    @classmethod
    def continuous_parameters(cls) -> tuple[Parameter, ...]:
        """The parameters that can vary continuously (symbolic in the twin): all but the integer ones."""
        return tuple(prm for prm in cls.parameters if not prm.integer)


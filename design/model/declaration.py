"""How a mechanism is declared: design parameters, joints, bodies, frames, loop closures.

A declaration is a ``MechanismDeclaration``: a frozen value (its subclasses are dataclasses)
whose ``build(b, p)`` method calls the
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
import dataclasses
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

import numpy as np

if TYPE_CHECKING:  # type checkers read every subclass as a frozen, keyword-only dataclass (PEP 681)
    from typing_extensions import dataclass_transform
else:
    def dataclass_transform(**kwargs: Any) -> Any:
        return lambda cls: cls

from pardesign.model import symbolic as sm
from pardesign.model.tasks import KINDS, TaskKind, task_kind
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

    ``kind`` names one of ``pardesign.model.tasks.KINDS`` (``spec`` is its rules):
    ``"planar"`` (x, y [m] of the platform origin in the world xy-plane and its rotation
    phi [rad] about z) and ``"point"`` (the first 2 or 3 coordinates [m] of the platform
    origin, orientation free) need no task maps of their own; ``"orientation"`` (the
    platform rotates about a fixed point; the task residual is the rotation error) or
    ``"translation"`` (the platform translates with a constant orientation; the residual
    is the position error).
    """

    names: tuple[str, ...]
    units: tuple[str, ...]
    kind: str
    convention: str

    def __post_init__(self) -> None:
        task_kind(self.kind)  # a DeclarationError naming the kinds
        if len(self.names) != len(self.units):
            raise DeclarationError(f"task coordinates {self.names} and units {self.units} differ in number")

    @property
    def dim(self) -> int:
        return len(self.names)

    @property
    def spec(self) -> TaskKind:
        """The rules of this task's kind (``pardesign.model.tasks``)."""
        return KINDS[self.kind]

    def motion_rows(self) -> list[int]:
        """Rows of the platform's frame Jacobian (linear; angular) the task describes."""
        return self.spec.motion_rows(self.dim)

    def motion_jacobian(self, J: Any, R: Any) -> Any:
        """The task's platform velocity rows of a 6 x n world-aligned Jacobian at platform
        rotation ``R`` (``TaskKind.motion_jacobian``: rows or, for 3T2R, a projection)."""
        return self.spec.motion_jacobian(J, R, self.dim)

    def linear_rows(self) -> list[int]:
        """Which task velocity rows are linear [m/s] (the characteristic length weighs them)."""
        return self.spec.linear_rows(self.dim)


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

    @property
    def turns_fully(self) -> bool:
        """Whether its coordinates are angles whose range spans a whole turn (the
        declarations' default, -pi..pi): such an angle has no limit. Closures continue
        angles without wrapping them, so an angle that has turned past pi is the same
        configuration as its wrapped value, not a joint at its limit."""
        if self.kind not in ("revolute", "universal"):
            return False
        try:
            return float(self.upper) - float(self.lower) >= 2 * math.pi - 1e-9
        except (TypeError, RuntimeError):  # a symbolic range
            return False

    @property
    def limited_coordinates(self) -> int:
        """How many of its coordinates ``lower`` and ``upper`` bound: none for a spherical
        joint (no coordinate limits) or an angle that turns fully, else one per degree of
        freedom (the first ones of its configuration)."""
        return 0 if self.kind == "spherical" or self.turns_fully else JOINT_KINDS[self.kind]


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
class ConeLimit:
    """A cone limit of a spherical joint, in the tree or cut by a closure: the angle between
    ``axis1`` of frame ``frame1`` and ``axis2`` of frame ``frame2`` (unit vectors, each in its
    frame) stays at most ``half_angle`` [rad]. A passive joint limit as a U joint's box is:
    the numeric closure and the generic path check it (``cone_margin``), the closed form does not."""
    name: str
    frame1: str
    axis1: Any
    frame2: str
    axis2: Any
    half_angle: Any


def cone_margin(cone: ConeLimit, rotation: Callable[[str], Any]) -> Any:
    """``cos(angle) - cos(half_angle)`` of ``cone``, ``rotation(frame)`` giving a frame's world
    rotation (numeric or CasADi; ``"universe"``, the world itself, is not asked): non-negative
    inside the cone. The cosine, not the angle, so that the margin stays smooth where the
    axes agree (the home of a joint)."""
    def world(frame: str, axis: Any) -> Any:
        return axis if frame == "universe" else sm.matmul(rotation(frame), axis)

    return sm.dot(world(cone.frame1, cone.axis1), world(cone.frame2, cone.axis2)) - sm.cos(cone.half_angle)


@dataclass
class Builder:
    """Records a declaration: joints, bodies, frames, closures, cone limits and the platform frame."""

    joints: list[JointSpec] = field(default_factory=list)
    bodies: list[BodySpec] = field(default_factory=list)
    frames: list[FrameSpec] = field(default_factory=list)
    closures: list[ClosureSpec] = field(default_factory=list)
    cones: list[ConeLimit] = field(default_factory=list)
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

    def cone_limit(self, name: str, frame1: str, frame2: str, half_angle: Any, axis1: Any = (0.0, 0.0, 1.0),
                   axis2: Any = (0.0, 0.0, 1.0)) -> None:
        """Limit a spherical joint to a cone: the angle between ``axis1`` of ``frame1`` and
        ``axis2`` of ``frame2`` (default: their z axes) at most ``half_angle`` [rad]
        (``ConeLimit``). Typically ``frame1`` on the stud, ``frame2`` on the socket, both
        axes along the stud at home; ``"universe"`` names the world (an axis fixed in the
        base needs no frame)."""
        names = {f.name for f in self.frames} | {"universe"}
        for f in (frame1, frame2):
            if f not in names:
                raise DeclarationError(f"cone limit {name}: frame {f!r} is not declared")
        if name in {c.name for c in self.cones}:
            raise DeclarationError(f"cone limit name {name!r} used twice")
        if not sm.is_symbolic(half_angle) and not 0.0 < float(half_angle) < math.pi:
            raise DeclarationError(f"cone limit {name}: half-angle {half_angle!r} must be in (0, pi) [rad]")
        self.cones.append(ConeLimit(name, frame1, sm.normalize(sm.as_vector(axis1)), frame2,
                                    sm.normalize(sm.as_vector(axis2)), half_angle))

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


GRAVITY = (0.0, 0.0, -9.81)
"""Gravity [m/s^2] in world axes unless a declaration says otherwise (Pinocchio's default ``model.gravity``)."""


DECLARATION_FIELDS = ("name", "task", "expected_mobility")
"""The fields every concrete declaration sets (the others have defaults)."""


@dataclass_transform(kw_only_default=True, frozen_default=True, field_specifiers=(dataclasses.field,))
@dataclass(frozen=True, kw_only=True)
class MechanismDeclaration(abc.ABC):
    """What every mechanism provides: a frozen value (a dataclass), so a variant is
    ``dataclasses.replace(decl, actuator_stiffness=(1e5,))`` and pickling, equality and
    cache keys follow from the fields.

    A subclass sets the fields as class attributes and implements ``build`` and
    ``home_pose`` (and the task maps its kind needs: ``task_rotation``/``task_from_rotation``
    or ``task_position``/``task_from_position``). Every subclass is made a frozen dataclass
    when it is defined (``__init_subclass__``): a class attribute that names a field is that
    field's default, an annotated class attribute is a new field (e.g. a material constant a
    variant may change), a plain one stays a class constant."""

    name: str
    summary: str = ""
    source: str = ""
    parameters: tuple[Parameter, ...] = ()
    task: TaskSpace
    expected_mobility: int
    # Index settings (see design/indices.py). The characteristic length [m] converts
    # prismatic actuator rates to the units of revolute ones when both are present.
    characteristic_length: float = 1.0
    # Stiffness of each actuator in the order of the actuated joints [N/m or N m/rad];
    # a single value applies to every actuator.
    actuator_stiffness: tuple[float, ...] = ()
    # Prescribed task workspace: (low, high) per task coordinate, in the task units.
    prescribed_workspace: tuple[tuple[float, float], ...] = ()
    # Gravity [m/s^2] in the declaration's world axes (an imported file's, re-expressed in
    # its task frame).
    gravity: tuple[float, float, float] = GRAVITY

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        known = {f.name for f in dataclasses.fields(cls)}  # the base's fields (cls is not a dataclass yet)
        annotations = cls.__dict__.get("__annotations__", {})
        for attr, value in list(cls.__dict__.items()):
            if attr in known and attr not in annotations and not callable(value) and not isinstance(value, property):
                cls.__annotations__ = {**cls.__dict__.get("__annotations__", {}), attr: "Any"}
        dataclass(frozen=True, kw_only=True)(cls)
        if not getattr(cls, "__abstractmethods__", None):  # a concrete declaration
            missing = [f.name for f in dataclasses.fields(cls) if f.name in DECLARATION_FIELDS
                       and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING]
            if missing:
                raise DeclarationError(f"declaration {cls.__name__} sets no {', '.join(missing)}; every declaration sets "
                                       f"{', '.join(DECLARATION_FIELDS)} (e.g. name = \"my_robot\")")

    @abc.abstractmethod
    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        """Declare joints, bodies, frames, closures and the platform frame."""

    @abc.abstractmethod
    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of the home configuration."""

    # Orientation tasks implement these two (planar tasks have them: a rotation about z):
    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        """Platform rotation (3x3, world from platform) for task coordinates ``x``."""
        R = self.task.spec.default_rotation(x)
        if R is None:
            raise NotImplementedError(f"{self.name}: a {self.task.kind} task declares task_rotation")
        return R

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform rotation (inverse of task_rotation)."""
        x = self.task.spec.default_from_rotation(R)
        if x is not None:
            return x
        raise NotImplementedError(f"{self.name}: a {self.task.kind} task declares task_from_rotation")

    # Translation tasks implement these two (planar and point tasks have them):
    def task_position(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        """Platform frame origin [m] for task coordinates ``x``."""
        t = self.task.spec.default_position(x, self.task.dim)
        if t is None:
            raise NotImplementedError(f"{self.name}: a {self.task.kind} task declares task_position")
        return t

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform position [m] (inverse of task_position)."""
        x = self.task.spec.default_from_position(t, self.task.dim)
        if x is None:
            raise NotImplementedError(f"{self.name}: a {self.task.kind} task declares task_from_position")
        return x

    def task_from_placement(self, R: np.ndarray, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        """Task coordinates of a numeric platform placement (rotation, origin [m])."""
        return self.task.spec.from_placement(self, R, t, p)

    @property
    def has_closed_form(self) -> bool:
        """Whether the declaration gives a closed-form inverse kinematics (``explicit_actuated_ik``)."""
        return type(self).explicit_actuated_ik is not MechanismDeclaration.explicit_actuated_ik

    @property
    def index_paths(self) -> tuple[str, ...]:
        """How its indices can be computed: ``closed-form`` first where it has one, and the
        ``generic`` closure always (``pardesign.analysis.indices.PATHS``)."""
        return ("closed-form", "generic") if self.has_closed_form else ("generic",)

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
        fields (exact: floats by ``repr``) and the structural parameter values
        (``pardesign.caching``)."""
        state = self.__dict__.get("_cache_state")
        if state is None:  # the fields' text, once per value (a map asks for it at every design)
            state = tuple((f.name, repr(getattr(self, f.name))) for f in dataclasses.fields(self) if f.compare)
            object.__setattr__(self, "_cache_state", state)  # frozen, so it cannot go stale
        return (type(self).__module__, type(self).__qualname__, state, tuple(sorted(structural.items())))

    def structural_design(self, design: Mapping[str, float]) -> dict[str, float]:
        """The structural (integer) parameters of a resolved design."""
        return {prm.name: design[prm.name] for prm in self.parameters if prm.integer}

    def parameter(self, name: str) -> Parameter:
        """The design parameter ``name``, or a ``DesignParameterError`` naming the allowed ones."""
        for prm in self.parameters:
            if prm.name == name:
                return prm
        if not self.parameters:
            raise DesignParameterError(f"unknown parameter {name!r}: {self.name} has no design parameters (a mechanism "
                                       "file declares them with --length or --offset)")
        names = [q.name for q in self.parameters]
        raise DesignParameterError(
            f"unknown parameter {name!r} for {self.name}{did_you_mean(name, names)}; allowed: {', '.join(names)}"
        )

    def defaults(self) -> dict[str, float]:
        """Every design parameter at its default value."""
        return {prm.name: prm.default for prm in self.parameters}

    def resolve_design(self, overrides: Mapping[str, Any] | None = None) -> dict[str, float]:
        """Defaults updated with ``overrides``, every value checked against its bounds."""
        design = self.defaults()
        if overrides is not None and not isinstance(overrides, Mapping):
            raise DesignParameterError(
                f"a design of {self.name} is a mapping of parameter names to values, not a {type(overrides).__name__} "
                f"({_brief(overrides)}); parameters: {', '.join(q.name for q in self.parameters) or 'none'}")
        for key, value in (overrides or {}).items():
            if not isinstance(key, str):
                raise DesignParameterError(f"design parameter name {_brief(key)} of {self.name} must be a str; "
                                           f"allowed: {', '.join(q.name for q in self.parameters) or 'none'}")
            design[key] = self.parameter(key).check(value)
        return design

    def continuous_parameters(self) -> tuple[Parameter, ...]:
        """The parameters that can vary continuously (symbolic in the twin): all but the integer ones."""
        return tuple(prm for prm in self.parameters if not prm.integer)

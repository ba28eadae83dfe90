"""An optimization problem of design: the varied parameters and their box, the objective (a
workspace mean of a local index, or a trajectory objective), the constraints (index
bounds, passive limits, stroke margin, trajectory constraints) and the result record.

See ``pardesign.synthesis.optimization`` for the problem statement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np


from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import DesignParameterError, OptimizationError
from pardesign.analysis.indices import GENERIC_ONLY, LOCAL_INDICES, IndexSettings, available_paths, resolve_index




PASSIVE_LIMITS = "passive_limits"
"""The constraint that every passive joint stays inside its declared range at every pose."""


@dataclass(frozen=True)
class Constraint:
    """A per-pose constraint ``INDEX>=VALUE`` or ``INDEX<=VALUE`` on a local index."""
    index: str
    op: str  # ">=" or "<="
    value: float

    @staticmethod
    def parse(text: str) -> "Constraint":
        """A constraint from its text, or an ``OptimizationError`` naming the allowed syntax."""
        if text.strip() == PASSIVE_LIMITS:
            return Constraint(PASSIVE_LIMITS, ">=", 0.0)
        for op in (">=", "<="):
            if op in text:
                name, _, value = text.partition(op)
                try:
                    v = float(value)
                except ValueError:
                    raise OptimizationError(f"constraint {text!r}: {value!r} is not a number") from None
                if not math.isfinite(v):
                    raise OptimizationError(f"constraint {text!r}: the bound must be finite")
                return Constraint(resolve_index(name.strip()), op, v)
        raise OptimizationError(f"constraint {text!r} must be INDEX>=VALUE or INDEX<=VALUE (a local index at every pose), "
                                f"or {PASSIVE_LIMITS}")

    def __str__(self) -> str:
        return PASSIVE_LIMITS if self.index == PASSIVE_LIMITS else f"{self.index}{self.op}{self.value:g}"

    @property
    def needs_generic_path(self) -> bool:
        """Passive joint limits and indices of the passive joints need the generic path."""
        return self.index == PASSIVE_LIMITS or self.index in GENERIC_ONLY


@dataclass(frozen=True)
class DesignBox:
    """The varied design parameters with their bounds [their units] and the unit box
    [0, 1]^k that the optimizers see: ``z = (value - lower) / (upper - lower)``."""
    vary: tuple[tuple[str, float, float], ...]

    @property
    def names(self) -> list[str]:
        return [n for n, _, _ in self.vary]

    @property
    def lower(self) -> np.ndarray:
        return np.array([lo for _, lo, _ in self.vary], dtype=float)

    @property
    def span(self) -> np.ndarray:
        """``upper - lower`` per parameter: the derivative of a value by its unit coordinate."""
        return np.array([hi - lo for _, lo, hi in self.vary], dtype=float)

    def values(self, z: Any) -> np.ndarray:
        """The parameter values of unit-box coordinates ``z``."""
        return self.lower + self.span * np.asarray(z, dtype=float)

    def design(self, z: Any, base: Mapping[str, float]) -> dict[str, float]:
        """``base`` with the varied parameters at unit-box coordinates ``z``."""
        d = dict(base)
        d.update({n: float(v) for n, v in zip(self.names, self.values(z))})
        return d

    def unit(self, design: Mapping[str, float]) -> np.ndarray:
        """The unit-box coordinates of a design's varied parameters."""
        return (np.array([float(design[n]) for n in self.names]) - self.lower) / self.span


@dataclass
class Problem:
    """A design optimization: objective (an index's workspace mean, or with
    ``trajectory_objective`` a trajectory quantity to minimise), variables with bounds,
    constraints, fixed design and workspace grid."""
    declaration: MechanismDeclaration
    objective: str
    vary: list[tuple[str, float, float]]
    constraints: list[Constraint] = field(default_factory=list)
    base: Mapping[str, Any] | None = None
    counts: int = 20
    settings: IndexSettings = field(default_factory=IndexSettings)
    stroke_margin: float = 0.0  # every actuated coordinate this far inside its range [m or rad]
    path: str | None = None  # index path: None = the closed form where it exists, agrees and suffices
    trajectories: list[Any] = field(default_factory=list)  # TrajectoryConstraint: forces along motions
    trajectory_objective: Any = None  # TrajectoryObjective (its motion loaded): minimised instead of an index's mean
    mode: str | None = None  # an assembly mode (signature) other than the base design's home's: the generic path

    def __post_init__(self) -> None:
        if self.trajectory_objective is None:
            self.objective = resolve_index(self.objective)
        else:
            if self.trajectory_objective.motion is None:
                raise OptimizationError(f"objective {self.trajectory_objective}: its trajectory is not loaded")
            self.objective = str(self.trajectory_objective)
        self.base_design = self.declaration.resolve_design(self.base)
        if not self.vary:
            raise OptimizationError("vary at least one design parameter (--vary NAME=LO:HI)")
        seen = set()
        for name, lo, hi in self.vary:
            prm = self.declaration.parameter(name)
            if prm.integer:
                raise OptimizationError(f"{name} is a structural (integer) parameter; fix it with --set and optimise the others")
            if name in seen:
                raise OptimizationError(f"parameter {name} is varied twice")
            seen.add(name)
            prm.check(lo)
            prm.check(hi)
            if not hi > lo:
                raise DesignParameterError(f"--vary {name}={lo}:{hi}: the upper bound must exceed the lower")
        if not (math.isfinite(self.stroke_margin) and 0 <= self.stroke_margin <= MAX_STROKE_MARGIN):
            raise OptimizationError(f"stroke margin {self.stroke_margin!r} must be a number in 0..{MAX_STROKE_MARGIN:g} [m or rad]")
        generic_needed = any(c.needs_generic_path for c in self.constraints) or (
            self.trajectory_objective is None and self.objective in GENERIC_ONLY)
        if self.path == "closed-form" and generic_needed:
            raise OptimizationError("passive joint limits and type2_measure need the generic path, not --path closed-form")
        if self.mode is not None:
            if self.path == "closed-form":
                raise OptimizationError(f"the closed form of {self.declaration.name} follows its home's branch; an "
                                        f"optimization in mode {self.mode} takes the generic path")
            if self.trajectories or self.trajectory_objective is not None:
                raise OptimizationError("--mode with trajectory constraints or objectives is not supported: the motions are "
                                        "closed from the declared home's mode")
            self.path = "generic"
        if self.path is None:
            from pardesign.analysis.paths import choose_path

            self.path = "generic" if generic_needed else choose_path(self.declaration, None, self.base_design)[0]
        elif self.path == "closed-form" and "closed-form" not in available_paths(self.declaration):
            raise OptimizationError(f"{self.declaration.name} has no closed-form inverse kinematics; it has the generic path only")

    @property
    def box(self) -> DesignBox:
        """The varied parameters' box and its unit scaling."""
        return DesignBox(tuple((n, float(lo), float(hi)) for n, lo, hi in self.vary))

    @property
    def sense(self) -> float:
        """+1 to maximise, -1 to minimise the objective (a trajectory objective is minimised)."""
        if self.trajectory_objective is not None:
            return -1.0
        return 1.0 if LOCAL_INDICES[self.objective].better == "higher" else -1.0

    @property
    def objective_label(self) -> str:
        """How results name the objective: ``mean INDEX`` or the trajectory quantity."""
        return self.objective if self.trajectory_objective is not None else f"mean {self.objective}"


@dataclass
class Result:
    """An optimizer's answer: the design, objective, margins, active and violated constraints, and its counts."""
    method: str
    status: str  # "optimal", "infeasible", "not converged", ...
    feasible: bool
    design: dict[str, float]
    objective: float
    index_values: dict[str, float]
    min_margins: dict[str, float]  # smallest margin of every constraint family (>= 0 feasible)
    active: list[str]
    violated: list[str]
    evaluations: int  # objective (index) evaluations
    gradient_evaluations: int
    iterations: int
    starts: int = 1
    numeric_check: dict = field(default_factory=dict)
    start_reports: list = field(default_factory=list)  # multistart: every start's status and objective
    screening_rounds: int = 0  # IPOPT solves, each on the poses screened so far (constraint screening)

    def as_dict(self) -> dict:
        """The result as a JSON-ready dict."""
        return dict(self.__dict__)

MAX_STROKE_MARGIN = 1000.0
"""Largest stroke margin [m or rad]: more than any stroke, and far larger ones leave IPOPT
on numbers it cannot scale (1e200 ran without end)."""

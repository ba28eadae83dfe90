"""Design optimization: gradient-based (IPOPT), multistart, and a grid search baseline.

Problem: choose a subset of continuous design parameters within bounds to maximise (or
minimise, by the index's ``better``) the workspace mean of a local index over the
prescribed workspace, subject to, at **every** pose of the workspace grid:

- reachability: every square-root argument of the closed-form inverse kinematics >= 0;
- the declared home configuration exists (its square-root arguments >= 0: the numeric
  path starts every closure there);
- actuator strokes: every actuated coordinate inside its declared range, by at least
  ``stroke_margin``;
- user constraints ``INDEX>=VALUE`` / ``INDEX<=VALUE`` on local indices (e.g.
  ``sigma_min>=0.1`` or ``inv_kappa>=0.05``: a singularity margin).

With every pose feasible the mean has no mask, so the objective and the constraints are
smooth CasADi expressions of the design (closure inside), with exact derivatives: IPOPT
(limited-memory Hessian) gets exact gradients and constraint Jacobians. Variables are
scaled to [0, 1]. The result records the optimum, the index values, the active
constraints, the solver status and the number of index evaluations; a design that
violates a constraint at the end is reported as infeasible with the violated constraints,
never as an optimum. ``solve`` then checks the design with the Pinocchio path on a coarse
workspace grid (passive joint limits and constraint singularities, which the closed-form
path does not see) and reports a failure there as infeasible too.

Trajectory constraints (``peak_force[TRAJ]<=F`` ...) add per-sample families along a
motion; a trajectory objective (``peak_force[TRAJ,ACTUATOR]`` ...) replaces the mean by the
largest value along the motion, minimised in epigraph form (``_screened_solve``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import DesignParameterError, MechanismError, OptimizationError
from pardesign.analysis.indices import GENERIC_ONLY, LOCAL_INDICES, IndexSettings, available_paths, index_model, resolve_index
from pardesign.analysis.workspace import box_grid
from pardesign.synthesis.trajectory_constraints import trajectory_key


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
        if self.path is None:
            from pardesign.analysis.paths import choose_path

            self.path = "generic" if generic_needed else choose_path(self.declaration, None, self.base_design)[0]
        elif self.path == "closed-form" and "closed-form" not in available_paths(self.declaration):
            raise OptimizationError(f"{self.declaration.name} has no closed-form inverse kinematics; it has the generic path only")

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


class _ScaledProblem:
    """What both index paths' NLPs share: the index model and grid of a problem, its
    variables scaled to [0, 1], the per-pose margins of strokes and of the user's
    constraints, and the assessment of the margins at a design."""

    labels: list[str]

    def __init__(self, problem: Problem, path: str):
        decl = problem.declaration
        self.problem = problem
        self.model = index_model(decl, problem.base_design, problem.settings, path)
        self.grid = box_grid(decl, counts=problem.counts, design=problem.base_design)
        self.p0 = self.model.parameter_vector(problem.base_design)
        names = [prm.name for prm in self.model.parameters]
        self.var_index = [names.index(n) for n, _, _ in problem.vary]
        self.lo = np.array([lo for _, lo, _ in problem.vary])
        self.hi = np.array([hi for _, _, hi in problem.vary])

    def pose_margins(self) -> tuple[list[ca.SX], list[str]]:
        """Per-pose margins (>= 0 when met) of the actuator strokes, the passive joint
        limits (``passive_limits``, generic path) and the user's index constraints."""
        model, problem = self.model, self.problem
        margins: list[ca.SX] = []
        labels: list[str] = []
        if problem.stroke_margin > 0 and all(j.turns_fully for j in model.actuated):
            raise OptimizationError(f"--stroke-margin {problem.stroke_margin:g}: the actuators of {problem.declaration.name} "
                                    "turn fully and have no stroke to keep inside")
        for i, j in enumerate(model.actuated):
            if j.turns_fully:  # an angle with no limit
                continue
            margins += [model.qa[i] - j.lower - problem.stroke_margin, j.upper - model.qa[i] - problem.stroke_margin]
            labels += [f"stroke {j.name}", f"stroke {j.name}"]
        if any(c.index == PASSIVE_LIMITS for c in problem.constraints):
            twin = model.twin
            for j in twin.record.joints:
                if j.actuated:
                    continue
                for k in range(j.limited_coordinates):
                    v = model.q[twin.idx_q[j.name] + k]
                    margins += [v - j.lower, j.upper - v]
                    labels += [f"passive {j.name}", f"passive {j.name}"]
        for c in problem.constraints:
            if c.index == PASSIVE_LIMITS:
                continue
            v = model.local(c.index)
            margins.append(v - c.value if c.op == ">=" else c.value - v)
            labels.append(str(c))
        return margins, labels

    def design_of(self, zv: np.ndarray) -> dict[str, float]:
        d = dict(self.problem.base_design)
        for k, (name, _, _) in enumerate(self.problem.vary):
            d[name] = float(self.lo[k] + (self.hi[k] - self.lo[k]) * zv[k])
        return d

    def margins(self, zv: np.ndarray) -> np.ndarray:
        """Every family's margin at every pose (families x poses) at scaled variables ``zv``."""
        raise NotImplementedError

    def assess(self, zv: np.ndarray, tol: float = 1e-7) -> tuple[dict[str, float], list[str], list[str]]:
        """Smallest margin per family, the active and the violated families."""
        g = np.asarray(self.margins(zv))
        mins: dict[str, float] = {}
        for label, row in zip(self.labels, g):
            mins[label] = min(mins.get(label, math.inf), float(row.min()))
        violated = [k for k, v in mins.items() if v < -tol * max(1.0, abs(v))]
        scale = {label: max(1e-12, float(_finite_abs_max(row[None, :])[0, 0])) for label, row in zip(self.labels, g)}
        active = [k for k, v in mins.items() if abs(v) <= 1e-6 * scale[k]]
        return mins, active, violated


def _finite_abs_max(M: np.ndarray) -> np.ndarray:
    """Largest finite |margin| per family (rows; ``keepdims``): a family's absent columns are +inf."""
    A = np.where(np.isfinite(M), np.abs(M), 0.0)
    return A.max(axis=1, keepdims=True) if A.size else np.zeros((M.shape[0], 1))


SCREEN_MARGIN = 0.1
"""Poses whose margin in some family is within this share of the family's range of
violation are among the constraints IPOPT sees (constraint screening)."""
SCREEN_PER_FAMILY = 8
"""The poses of smallest margin in each family are always among them too."""
SCREEN_ROUNDS = 8
"""Solves at most: after each, the whole grid is checked and its violators added."""
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
"""IPOPT return statuses that count as a success; any other is a failed start."""


@dataclass
class _Evaluation:
    """Everything an NLP needs at one design, from one compiled call over the grid."""
    means: np.ndarray  # workspace means of the objective and the extra indices
    d_means: np.ndarray  # (means x variables)
    margins: np.ndarray  # per-pose families x poses (>= 0 when met)
    d_margins: np.ndarray  # families x poses x variables
    roots: np.ndarray  # the home assembly's conditions (design only)
    d_roots: np.ndarray  # roots x variables
    epigraph: np.ndarray | None = None  # a trajectory objective's values (rows x samples, -inf where absent): the objective is their maximum
    d_epigraph: np.ndarray | None = None  # rows x samples x variables


class _GridFunctions(_ScaledProblem):
    """The objective and margins of a problem on either index path: per pose the local
    indices and margins with their total design derivatives (``IndexModel.d_dp``: the
    closed form's, or the implicit function theorem through the closure), one compiled
    call over the grid (after its closure on the generic path). Families: reachable
    (closed form: its square-root arguments; generic: the pose closes), home assembly,
    strokes, passive joint limits (with ``passive_limits``), the user's constraints.
    ``extra`` indices get their workspace means too (a Pareto front's second index)."""

    def __init__(self, problem: Problem, extra: Sequence[str] = (), gradient: bool = True):
        from pardesign.codegen import BufferedCall, compiled
        from pardesign.kinematics.grid_closure import COMPILE_MIN_POSES, GridClosure

        super().__init__(problem, problem.path or "closed-form")
        decl, model, grid = problem.declaration, self.model, self.grid
        self.generic = model.path == "generic"
        # the home assembly's conditions depend on the design alone: evaluated apart from
        # the grid, so that they stay smooth (and guide IPOPT back) where the closure fails
        roots = ca.vertcat(*model.design_roots) if model.design_roots else ca.SX(0, 1)
        self.design_roots = ca.Function("design_roots", [model.p], [roots, ca.jacobian(roots, model.p)])
        self.n_roots = roots.shape[0]
        reach = [] if self.generic else list(model.roots)
        self.n_reach = 1 if self.generic else len(reach)
        margins, labels = self.pose_margins()
        self.labels = ["reachable"] * self.n_reach + ["home assembly"] * self.n_roots + labels
        self.extra = tuple(resolve_index(e) for e in extra)
        self.n_means = 1 + len(self.extra)
        self.epigraph = problem.trajectory_objective is not None  # the objective is a trajectory maximum
        self.n_grid_means = self.n_means - (1 if self.epigraph else 0)  # means over the workspace grid
        objective = [] if self.epigraph else [model.local_implicit(problem.objective)]
        outs = ca.vertcat(*objective, *[model.local_implicit(e) for e in self.extra], *reach, *margins)
        self.gradient = gradient  # without: values only (a grid search), derivatives zero
        derivatives = model.d_dp(outs) if gradient else ca.SX(outs.shape[0], model.p.numel())
        outs = model.explicit(outs)
        per_pose = ca.Function("nlp_pose", model.pose_inputs, [outs, derivatives], {"cse": True})
        tag = f"{decl.name}_{model.path.replace('-', '_')}_{grid.size}_{outs.shape[0]}{'' if gradient else '_values'}"
        mapped = per_pose.map(f"nlp_{tag}", "serial", grid.size, [1], [])
        native = not self.generic or grid.size >= COMPILE_MIN_POSES  # small generic grids: compiling costs more than it saves
        self.function = BufferedCall(compiled(mapped)[0] if native else mapped)
        self.closure = GridClosure(model.twin, grid.size, native=native) if self.generic else None
        self.nz = len(problem.vary)
        self._cache: tuple[bytes, _Evaluation] | None = None
        self._trajectory_families(problem)

    def _trajectory_families(self, problem: Problem) -> None:
        """The trajectory constraints' families (labels) and functions (one per motion)."""
        from pardesign.synthesis.trajectory_constraints import TrajectoryFunctions

        # (function, kind, output row, limit, sign): a peak gives two families, limit - value and limit + value
        self.trajectory_rows: list[tuple[Any, str, int, float, float]] = []
        self.trajectory_functions: dict[str, Any] = {}
        self.objective_rows: list[tuple[Any, str, int, float]] = []  # (function, kind, output row, sign)
        self._trajectory_cache: tuple[bytes | None, dict] = (None, {})
        goal = problem.trajectory_objective
        if not problem.trajectories and goal is None:
            return
        model = self.model if self.generic else index_model(problem.declaration, problem.base_design, problem.settings, "generic")
        actuators = [j.name for j in model.actuated]
        motions = [(c.spec.kind, c.trajectory) for c in problem.trajectories] + ([(goal.kind, goal.motion)] if goal else [])
        keys = [trajectory_key(traj) for _, traj in motions]
        for (kind, traj), key in zip(motions, keys):
            if key not in self.trajectory_functions:  # one function per motion, with powers if anything on it needs them
                power = any(k2 == "peak_power" for (k2, _), other in zip(motions, keys) if other == key)
                # compiled from 50 samples: an optimizer calls it at every iterate
                self.trajectory_functions[key] = TrajectoryFunctions(model, traj, native=traj.size >= 50, power=power)
        if goal is not None:
            if goal.actuator is not None and goal.actuator not in actuators:
                raise OptimizationError(f"objective {goal}: {goal.actuator!r} is not an actuated joint; allowed: {', '.join(actuators)}")
            kinds = {j.kind for j in model.actuated if goal.actuator in (None, j.name)}
            if goal.kind != "peak_power" and len(kinds) > 1:  # a largest force over N and N m means nothing
                raise OptimizationError(f"objective {goal}: the actuators are forces [N] and torques [N m]; name one: "
                                        + ", ".join(f"{goal.kind}[{goal.trajectory},{a}]" for a in actuators))
            self.objective_unit = "W" if goal.kind == "peak_power" else ("N" if kinds == {"prismatic"} else "N m")
            fn = self.trajectory_functions[keys[-1]]
            for k, name in enumerate(actuators):
                if goal.actuator not in (None, name):
                    continue
                if goal.kind == "rms_force":
                    self.objective_rows.append((fn, "rms", k, 1.0))
                else:
                    for sign in (1.0, -1.0):
                        self.objective_rows.append((fn, "peak", k if goal.kind == "peak_force" else fn.na + k, sign))
            self.trajectory_rows.append((fn, "closes", 0, 0.0, 0.0))  # every sample of the objective's motion must close
            self.labels.append(f"{goal} samples close")
        for c, key in zip(problem.trajectories, keys):
            spec, traj = c.spec, c.trajectory
            if spec.actuator is not None and spec.actuator not in actuators:
                raise OptimizationError(f"constraint {spec}: {spec.actuator!r} is not an actuated joint; allowed: {', '.join(actuators)}")
            fn = self.trajectory_functions[key]
            for k, name in enumerate(actuators):
                if spec.actuator not in (None, name):
                    continue
                label = f"{spec} {name}"
                if spec.kind == "rms_force":
                    self.trajectory_rows.append((fn, "rms", k, spec.limit, 1.0))
                    self.labels.append(label)
                else:
                    row = k if spec.kind == "peak_force" else fn.na + k
                    for sign in (1.0, -1.0):
                        self.trajectory_rows.append((fn, "peak", row, spec.limit, sign))
                        self.labels.append(label)

    def _trajectory_margins(self, zv: np.ndarray, p: np.ndarray, dz: np.ndarray) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Per family, the margins (>= 0 when met) over its samples and their derivatives
        in the scaled variables: ``limit -/+ value`` per sample for a peak, ``limit - rms``
        once for an RMS. A sample that does not close violates the family (-1)."""
        values = self._trajectory_values(zv, p, dz)
        rows, d_rows = [], []
        for fn, kind, row, limit, sign in self.trajectory_rows:
            outs, jac, closed = values[id(fn)]
            v, dv = outs[row], jac[row]
            if kind == "closes":
                margin, d = np.where(closed, 1.0, -1.0), np.zeros((closed.size, self.nz))
            elif kind == "rms":
                rms, d_rms = _rms(v, dv)
                margin, d = np.array([limit - rms]), -d_rms[None, :]
                if not closed.all():
                    margin, d = np.array([-1.0]), np.zeros((1, self.nz))
            else:  # limit - sign * value: limit >= value (sign +) and value >= -limit (sign -)
                margin = limit - sign * v
                d = -sign * dv
                margin = np.where(closed, margin, -1.0)
                d = np.where(closed[:, None], d, 0.0)
            rows.append(margin)
            d_rows.append(d)
        return rows, d_rows

    def _trajectory_values(self, zv: np.ndarray, p: np.ndarray, dz: np.ndarray) -> dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Per trajectory function: forces (and powers), their derivatives in the scaled
        variables, and which samples closed, at ``zv`` (one evaluation per design)."""
        key = zv.tobytes()
        if self._trajectory_cache[0] != key:
            design = self.design_of(zv)
            values = {}
            for fn in self.trajectory_functions.values():
                outs, jac, closed = fn.evaluate(self.problem.declaration, design, p)
                values[id(fn)] = (outs, jac[:, :, self.var_index] * dz, closed)
            self._trajectory_cache = (key, values)
        return self._trajectory_cache[1]

    def _objective_rows(self, zv: np.ndarray, p: np.ndarray, dz: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """A trajectory objective's values (rows x samples: each actuator's signed force or
        power per sample for a peak, its RMS once) and their derivatives; samples that do
        not close are -inf (their own family makes the design infeasible)."""
        values = self._trajectory_values(zv, p, dz)
        width = max(values[id(fn)][0].shape[1] for fn, *_ in self.objective_rows)
        W = np.full((len(self.objective_rows), width), -np.inf)
        dW = np.zeros((len(self.objective_rows), width, self.nz))
        for r, (fn, kind, row, sign) in enumerate(self.objective_rows):
            outs, jac, closed = values[id(fn)]
            v, dv = outs[row], jac[row]
            if kind == "rms":
                if closed.all():
                    W[r, 0], dW[r, 0] = _rms(v, dv)
            else:
                W[r, : v.size] = np.where(closed, sign * v, -np.inf)
                dW[r, : v.size] = np.where(closed[:, None], sign * dv, 0.0)
        return W, dW

    def p_of(self, zv: np.ndarray) -> np.ndarray:
        p = self.p0.copy()
        p[self.var_index] = self.lo + (self.hi - self.lo) * np.asarray(zv, dtype=float)
        return p

    def evaluate(self, zv: np.ndarray) -> _Evaluation:
        """Means, margins and their derivatives in the scaled variables at ``zv``."""
        zv = np.asarray(zv, dtype=float)
        if np.all((zv > -1e-6) & (zv < 1 + 1e-6)):  # IPOPT may step a hair outside the bounds
            zv = np.clip(zv, 0.0, 1.0)  # (a design far outside, such as a paper's, is evaluated where it is)
        key = zv.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        grid, n_p = self.grid, self.p0.size
        p = self.p_of(zv)
        dz = self.hi - self.lo  # dp/dz on the varied columns
        if self.generic:
            assert self.closure is not None
            try:
                q, reason = self.closure.solve_design(grid.points, grid.shape, self.problem.declaration, self.design_of(zv))
            except MechanismError:  # the design cannot be assembled
                reason, q = np.full(grid.size, 1), np.zeros((self.model.twin.nq, grid.size))
            closed = reason == 0
            outs, jac = self.function(grid.points, p, q)
        else:
            closed = np.ones(grid.size, dtype=bool)
            outs, jac = self.function(grid.points, p)
        jac = jac.reshape(outs.shape[0], grid.size, n_p)[:, :, self.var_index] * dz  # pose blocks side by side
        m = self.n_grid_means
        w = grid.weights * closed
        W = max(float(w.sum()), 1e-300)
        values = np.where(closed & np.isfinite(outs[:m]), outs[:m], 0.0)
        means = values @ w / W
        d_means = np.einsum("i,mik->mk", w, np.nan_to_num(jac[:m])) / W
        epigraph = d_epigraph = None
        if self.epigraph:  # the objective: the largest value of the trajectory quantity
            epigraph, d_epigraph = self._objective_rows(zv, p, dz)
            finite = np.isfinite(epigraph)
            if finite.any():
                r, c = np.unravel_index(np.argmax(np.where(finite, epigraph, -np.inf)), epigraph.shape)
                top, d_top = float(epigraph[r, c]), d_epigraph[r, c]
            else:
                top, d_top = math.nan, np.zeros(self.nz)
            means = np.concatenate([[top], means])
            d_means = np.vstack([d_top[None, :], d_means])
        margins, d_margins = outs[m:], jac[m:]
        if self.generic:  # reachable: the pose closes
            margins = np.vstack([np.where(closed, 1.0, -1.0)[None, :], margins])
            d_margins = np.concatenate([np.zeros((1, grid.size, self.nz)), d_margins], axis=0)
        broken = ~closed | ~np.all(np.isfinite(margins), axis=0)  # a pose that does not close violates every family
        margins[:, broken] = -1.0
        d_margins[:, broken, :] = 0.0
        if self.trajectory_rows:  # families over the trajectory samples: columns beyond a family's own are +inf (absent)
            t_rows, t_d = self._trajectory_margins(zv, p, dz)
            width = max([grid.size] + [r.size for r in t_rows])
            pad = lambda m, d: (np.concatenate([m, np.full(width - m.size, np.inf)]),  # noqa: E731
                                np.concatenate([d, np.zeros((width - m.size, self.nz))], axis=0))
            padded = [pad(m, d) for m, d in zip(list(margins) + t_rows, list(d_margins) + t_d)]
            margins = np.vstack([m for m, _ in padded])
            d_margins = np.stack([d for _, d in padded])
        r, dr = self.design_roots(p)
        result = _Evaluation(means, d_means, margins, d_margins, np.asarray(r).ravel(),
                             np.asarray(dr).reshape(self.n_roots, n_p)[:, self.var_index] * dz, epigraph, d_epigraph)
        self._cache = (key, result)
        return result

    def mean(self, zv: np.ndarray) -> float:
        return float(self.evaluate(zv).means[0])

    def margins(self, zv: np.ndarray) -> np.ndarray:
        """Every family at every pose (families x poses, in the order of ``labels``)."""
        e = self.evaluate(zv)
        home = np.repeat(e.roots[:, None], e.margins.shape[1], axis=1)
        return np.vstack([e.margins[: self.n_reach], home, e.margins[self.n_reach:]])

    def mean_and_margins(self, zv: np.ndarray) -> tuple[float, np.ndarray]:
        return self.mean(zv), self.margins(zv)

    def screen(self, zv: np.ndarray) -> np.ndarray:
        """Which margins (families x poses, boolean) are near violation at ``zv``: within
        ``SCREEN_MARGIN`` of their family's range, or among its ``SCREEN_PER_FAMILY`` smallest."""
        return _near_violation(self.evaluate(zv).margins)

    def screen_epigraph(self, zv: np.ndarray, bound: float) -> np.ndarray:
        """Which values of a trajectory objective (rows x samples) are near the epigraph
        ``bound``: its margins ``bound - value`` screened as ``screen`` does."""
        e = self.evaluate(zv)
        assert e.epigraph is not None
        return _near_violation(bound - e.epigraph)


def _rms(v: np.ndarray, dv: np.ndarray) -> tuple[float, np.ndarray]:
    """Root mean square of samples ``v`` and its derivative from theirs (samples x variables)."""
    rms = math.sqrt(float(np.mean(v * v)))
    return rms, (v[:, None] * dv).mean(axis=0) / max(rms, 1e-300)


def _near_violation(M: np.ndarray) -> np.ndarray:
    """The screening rule (``_GridFunctions.screen``) on margins ``M`` (rows x columns)."""
    scale = np.maximum(_finite_abs_max(M), 1e-12)
    near = M <= SCREEN_MARGIN * scale
    k = min(SCREEN_PER_FAMILY, M.shape[1])
    if M.size:
        smallest = np.argpartition(M, k - 1, axis=1)[:, :k]
        near[np.arange(M.shape[0])[:, None], smallest] = True
    return near & np.isfinite(M)  # +inf: a column that a family does not have


class _ScreenedNLP(ca.Callback):
    """The NLP on a set of margins (``selected``: families x poses, boolean) as a CasADi
    function of the scaled variables with its exact Jacobian: ``z -> (means, g)`` with
    ``g`` the home assembly's conditions and the selected margins. IPOPT sees an ordinary
    NLP while each evaluation is one compiled call over the whole grid (cached per design).
    With a trajectory objective the input is ``(z, s)``, ``s`` the epigraph bound in units
    of ``scale`` (the start's value: IPOPT's tolerances are absolute, and a peak torque of
    0.016 N m would otherwise be minimised only to 1e-6 of itself), and ``g`` adds
    ``s - value / scale`` at the ``selected_epigraph`` values (rows x samples)."""

    def __init__(self, fn: _GridFunctions, selected: np.ndarray, selected_epigraph: np.ndarray | None = None, scale: float = 1.0):
        ca.Callback.__init__(self)
        self.fn, self.selected, self.scale = fn, np.asarray(selected, dtype=bool), scale
        self.selected_epigraph = None if selected_epigraph is None else np.asarray(selected_epigraph, dtype=bool)
        self.nx = fn.nz + (0 if self.selected_epigraph is None else 1)
        self.ng = fn.n_roots + int(self.selected.sum()) + (0 if self.selected_epigraph is None else int(self.selected_epigraph.sum()))
        self._jacobian: ca.Callback | None = None
        self.construct("screened_design_nlp", {"enable_fd": False})

    def g_of(self, e: _Evaluation, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``g`` and its Jacobian in ``x`` (the scaled variables, then ``s`` if any)."""
        g = [e.roots, e.margins[self.selected]]
        dg = [e.d_roots, e.d_margins[self.selected]]
        if self.selected_epigraph is not None:
            assert e.epigraph is not None and e.d_epigraph is not None
            g.append(x[-1] - e.epigraph[self.selected_epigraph] / self.scale)
            dg.append(-e.d_epigraph[self.selected_epigraph] / self.scale)
            dg = [np.hstack([d, np.zeros((d.shape[0], 1))]) for d in dg]
            dg[-1][:, -1] = 1.0
        return np.concatenate(g), np.vstack(dg)

    def _evaluate(self, arg: ca.DM) -> tuple[_Evaluation, np.ndarray]:
        x = np.asarray(arg).ravel()
        return self.fn.evaluate(x[: self.fn.nz]), x

    def d_means(self, e: _Evaluation) -> np.ndarray:
        if self.selected_epigraph is None:
            return e.d_means
        return np.hstack([e.d_means, np.zeros((e.d_means.shape[0], 1))])

    def get_n_in(self) -> int:
        return 1

    def get_n_out(self) -> int:
        return 2

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.nx, 1)

    def get_sparsity_out(self, i: int) -> ca.Sparsity:
        return ca.Sparsity.dense(self.fn.n_means, 1) if i == 0 else ca.Sparsity.dense(self.ng, 1)

    def eval(self, arg: Sequence[ca.DM]) -> list:
        e, x = self._evaluate(arg[0])
        return [ca.DM(e.means), ca.DM(self.g_of(e, x)[0])]

    def has_jacobian(self) -> bool:
        return True

    def get_jacobian(self, name: str, inames: Sequence[str], onames: Sequence[str], opts: Mapping[str, Any]) -> ca.Function:
        outer = self

        class Jacobian(ca.Callback):
            def __init__(self) -> None:
                ca.Callback.__init__(self)
                self.construct(name, {"enable_fd": False})

            def get_n_in(self) -> int:
                return 3

            def get_n_out(self) -> int:
                return 2

            def get_sparsity_in(self, i: int) -> ca.Sparsity:
                return [ca.Sparsity.dense(outer.nx, 1), ca.Sparsity.dense(outer.fn.n_means, 1), ca.Sparsity.dense(outer.ng, 1)][i]

            def get_sparsity_out(self, i: int) -> ca.Sparsity:
                return ca.Sparsity.dense(outer.fn.n_means, outer.nx) if i == 0 else ca.Sparsity.dense(outer.ng, outer.nx)

            def eval(self, arg: Sequence[ca.DM]) -> list:
                e, x = outer._evaluate(arg[0])
                return [ca.DM(outer.d_means(e)), ca.DM(outer.g_of(e, x)[1])]

        self._jacobian = Jacobian()  # kept alive: CasADi holds only a reference
        return self._jacobian


def _functions(problem: Problem, extra: Sequence[str] = ()) -> _GridFunctions:
    """The objective and margins of ``problem`` on its index path."""
    return _GridFunctions(problem, extra)


MAX_STROKE_MARGIN = 1000.0
"""Largest stroke margin [m or rad]: more than any stroke, and far larger ones leave IPOPT
on numbers it cannot scale (1e200 ran without end)."""


def _result(fn: _GridFunctions, method: str, status: str, zv: np.ndarray, evals: int, grads: int, iters: int, starts: int = 1) -> Result:
    mins, active, violated = fn.assess(zv)
    for k, (name, lo, hi) in enumerate(fn.problem.vary):
        if zv[k] <= 1e-7:
            active.append(f"{name} at its lower bound {lo:g}")
        elif zv[k] >= 1 - 1e-7:
            active.append(f"{name} at its upper bound {hi:g}")
    objective = float(fn.mean(zv))
    feasible = not violated and math.isfinite(objective) and all(math.isfinite(v) for v in mins.values())
    return Result(
        method=method, status=status if feasible else "infeasible", feasible=feasible, design=fn.design_of(zv),
        objective=objective, index_values={fn.problem.objective_label: objective}, min_margins=mins,
        active=active, violated=violated, evaluations=evals, gradient_evaluations=grads, iterations=iters, starts=starts,
    )


def _screened_solve(fn: _GridFunctions, z0: np.ndarray, max_iter: int,
                    mean_bounds: Sequence[tuple[float, float]] = ()) -> tuple[np.ndarray, str, dict[str, int]]:
    """IPOPT with constraint screening: solve on the poses near violation, check the whole
    grid at the solution, add its violators and the poses now near violation, solve
    again from there; until the whole grid is met (or ``SCREEN_ROUNDS``). ``mean_bounds``:
    (lower, upper) on the extra means, in order. Returns the scaled design, IPOPT's status
    of the last solve and the counts."""
    sense = fn.problem.sense
    counts = {"evaluations": 0, "gradients": 0, "iterations": 0, "rounds": 0}
    selected = fn.screen(z0)
    zv, status = np.asarray(z0, dtype=float), "not solved"
    # a trajectory objective: minimise s with s >= every value (the epigraph of their maximum), from s at the start's maximum
    bound = float(fn.mean(zv)) if fn.epigraph else math.nan
    selected_epigraph = fn.screen_epigraph(zv, bound) if fn.epigraph and math.isfinite(bound) else None
    if fn.epigraph and selected_epigraph is None:  # the start's motion does not close: start the bound anywhere
        bound = 0.0
        selected_epigraph = np.zeros_like(fn.evaluate(zv).epigraph, dtype=bool)
    unit = abs(bound) if fn.epigraph and abs(bound) > 0 else 1.0  # the epigraph bound in units of the start's value
    opts: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-8,
                            # no relaxation of g >= 0: an active stroke must not end a hair (1e-8) outside its
                            # range, where the numeric check (exact joint limits) would call the design infeasible
                            "ipopt.bound_relax_factor": 0.0,
                            "ipopt.max_iter": max_iter, "ipopt.hessian_approximation": "limited-memory"}
    for _ in range(SCREEN_ROUNDS):
        nlp_f = _ScreenedNLP(fn, selected, selected_epigraph, unit)
        x = ca.MX.sym("x", nlp_f.nx)
        means, g = nlp_f(x)
        lbg = [0.0] * nlp_f.ng + [lo for lo, _ in mean_bounds]
        ubg = [ca.inf] * nlp_f.ng + [hi for _, hi in mean_bounds]
        g_all = ca.vertcat(g, means[1:]) if fn.n_means > 1 else g
        f = x[fn.nz] if fn.epigraph else -sense * means[0]
        solver = ca.nlpsol("design", "ipopt", {"x": x, "f": f, "g": g_all}, opts)
        x0 = np.concatenate([zv, [bound / unit]]) if fn.epigraph else zv
        lbx = [0.0] * fn.nz + ([-ca.inf] if fn.epigraph else [])
        ubx = [1.0] * fn.nz + ([ca.inf] if fn.epigraph else [])
        sol = solver(x0=x0, lbx=ca.DM(lbx), ubx=ca.DM(ubx), lbg=ca.DM(lbg), ubg=ca.DM(ubg))
        st = solver.stats()
        counts["evaluations"] += int(st.get("n_call_nlp_f", 0))
        counts["gradients"] += int(st.get("n_call_nlp_grad_f", 0))
        counts["iterations"] += int(st.get("iter_count", 0))
        counts["rounds"] += 1
        status = str(st["return_status"])
        xs = np.asarray(sol["x"]).ravel()
        zv = np.clip(xs[: fn.nz], 0, 1)
        if not np.all(np.isfinite(zv)):
            return np.clip(np.nan_to_num(zv, nan=0.5), 0, 1), status, counts
        e = fn.evaluate(zv)
        M = e.margins
        scale = np.maximum(_finite_abs_max(M), 1.0)
        missing = (M < -1e-7 * scale) & ~selected
        missing_epigraph = None
        if fn.epigraph:
            assert e.epigraph is not None and selected_epigraph is not None
            bound = float(xs[fn.nz]) * unit
            E = bound - e.epigraph
            missing_epigraph = (E < -1e-7 * np.maximum(_finite_abs_max(E), 1.0)) & ~selected_epigraph
        if not missing.any() and (missing_epigraph is None or not missing_epigraph.any()):
            break  # every margin of the grid (and every value of the objective) that IPOPT did not see is met
        selected = selected | missing | fn.screen(zv)
        if missing_epigraph is not None:
            assert selected_epigraph is not None
            top = fn.mean(zv)
            bound = top if math.isfinite(top) else bound  # the next solve starts feasible
            selected_epigraph = selected_epigraph | missing_epigraph | fn.screen_epigraph(zv, bound)
    return zv, status, counts


def solve_ipopt(problem: Problem, z0: np.ndarray | None = None, fn: _GridFunctions | None = None, max_iter: int = 200) -> Result:
    """IPOPT from ``z0`` (scaled variables, default the middle of the box) with exact
    gradients and constraint screening (``_screened_solve``); at the returned design the
    whole grid is checked (``Result.violated``)."""
    fn = fn or _functions(problem)
    k = len(problem.vary)
    z0 = np.full(k, 0.5) if z0 is None else np.asarray(z0, dtype=float)
    zv, status, counts = _screened_solve(fn, z0, max_iter)
    result = _result(fn, "ipopt", "optimal" if status in SUCCESS else status, zv, counts["evaluations"], counts["gradients"], counts["iterations"])
    result.screening_rounds = counts["rounds"]
    return result  # status: "optimal", "infeasible" (a violated constraint) or IPOPT's failure


def solve_multistart(problem: Problem, starts: int = 8, seed: int = 0, report: Callable[[str], None] | None = None) -> Result:
    """IPOPT from the middle of the box and ``starts - 1`` seeded random starts: the best
    feasible result of a start that succeeded. A start fails if IPOPT does not succeed or
    its objective or a margin is not finite; failed starts are reported
    (``Result.start_reports``) and never chosen. ``report`` receives one line per start
    as it ends (progress of a long run)."""
    fn = _functions(problem)
    rng = np.random.default_rng(seed)
    k = len(problem.vary)
    z_starts = np.vstack([np.full((1, k), 0.5), rng.uniform(0, 1, (starts - 1, k))])
    best: Result | None = None
    evals = grads = iters = 0
    reports = []
    for number, z0 in enumerate(z_starts, start=1):
        r = solve_ipopt(problem, z0, fn)
        evals, grads, iters = evals + r.evaluations, grads + r.gradient_evaluations, iters + r.iterations
        failed = r.status not in ("optimal", "infeasible") or not math.isfinite(r.objective) \
            or not all(math.isfinite(v) for v in r.min_margins.values())
        if report is not None:
            where = ", ".join(f"{n}={r.design[n]:.4g}" for n, _, _ in problem.vary)
            report(f"start {number}/{starts}: {'failed (' + r.status + ')' if failed else r.status}, "
                   f"{problem.objective_label} {r.objective:.6g} at {where} ({r.evaluations} evaluations, "
                   f"{r.iterations} iterations{'' if r.feasible or failed else '; infeasible'})")
        reports.append({"start": {n: float(lo + (hi - lo) * z) for (n, lo, hi), z in zip(problem.vary, z0)},
                        "status": r.status, "feasible": r.feasible and not failed, "failed": failed,
                        "objective": r.objective if math.isfinite(r.objective) else None,
                        "design": {n: r.design[n] for n, _, _ in problem.vary}})
        if failed:
            continue
        if best is None or (r.feasible and not best.feasible) or (r.feasible == best.feasible and problem.sense * r.objective > problem.sense * best.objective):
            best = r
    if best is None:  # every start failed: report the middle start, never as feasible
        best = _result(fn, "multistart", "every start failed", np.full(k, 0.5), 0, 0, 0)
        best.feasible, best.status = False, "every start failed"
    best.method, best.evaluations, best.gradient_evaluations, best.iterations, best.starts = "multistart", evals, grads, iters, starts
    best.start_reports = reports
    return best


def solve_grid(problem: Problem, points: int = 11, fn: _GridFunctions | None = None) -> Result:
    """The best feasible design of a full grid (``points`` per varied parameter; values
    only: a grid search needs no derivatives)."""
    fn = fn or _GridFunctions(problem, gradient=False)
    axes = [np.linspace(0, 1, points)] * len(problem.vary)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(problem.vary))
    best_z, best_val = None, -math.inf
    for zv in mesh:
        mean, g = fn.mean_and_margins(zv)
        if not (g.min() >= 0 and math.isfinite(mean)):
            continue
        v = problem.sense * float(mean)
        if v > best_val:
            best_z, best_val = zv, v
    if best_z is None:
        r = _result(fn, "grid", "infeasible", mesh[len(mesh) // 2], len(mesh), 0, 0)
        r.feasible, r.status = False, "infeasible"
        return r
    return _result(fn, "grid", "optimal", best_z, len(mesh), 0, 0)


def numeric_check(problem: Problem, result: Result, counts: int = 5) -> Result:
    """Check the final design with the Pinocchio path on a coarse grid of the workspace:
    numeric closure, passive joint limits, type-I/II singularity measures (what the
    closed-form fast path of the optimizer does not see, e.g. the 3-PUU's constraint
    singularities). A pose that fails makes the result infeasible."""
    from pardesign.errors import InfeasibleDesignError
    from pardesign.analysis.indices import REASONS
    from pardesign.model.mechanism import Mechanism
    from pardesign.analysis.workspace import numeric_feasibility

    decl = problem.declaration
    try:
        mech = Mechanism(decl, result.design)
    except InfeasibleDesignError as exc:
        result.feasible, result.status = False, "infeasible"
        result.violated.append(f"numeric check: {exc}")
        result.numeric_check = {"error": str(exc)}
        return result
    grid = box_grid(decl, counts=counts, design=result.design)
    measures: dict = {}
    reasons, _ = numeric_feasibility(mech, grid, problem.settings.singular_tolerance, problem.settings.characteristic_length, measures)
    counts_by_reason = {REASONS[k]: int(np.sum(reasons == k)) for k in range(len(REASONS)) if np.any(reasons == k)}
    result.numeric_check = {
        "poses": grid.size, "reasons": counts_by_reason,
        "min_type1_inverse_condition": float(np.nanmin(measures["type1_inverse_condition"])),
        "min_type2_inverse_condition": float(np.nanmin(measures["type2_inverse_condition"])),
    }
    bad = {k: v for k, v in counts_by_reason.items() if k != "feasible"}
    if bad:
        result.feasible, result.status = False, "infeasible"
        result.violated.append("numeric check: " + ", ".join(f"{v} of {grid.size} poses {k}" for k, v in bad.items()))
    if problem.trajectories or problem.trajectory_objective is not None:
        result.numeric_check["trajectories"] = _numeric_trajectory_check(problem, mech, result)
    from pardesign.analysis.paths import closed_form_disagreement, sample_poses

    if problem.path != "closed-form":
        return result  # the generic path ran on the closure itself
    # the optimizer ran on the closed form: it must be the closure's branch at the optimum
    off_branch = closed_form_disagreement(decl, result.design, sample_poses(grid.points))
    result.numeric_check["closed_form_agrees"] = off_branch is None
    if off_branch:
        result.feasible, result.status = False, "infeasible"
        result.violated.append(f"numeric check: {off_branch}")
    return result


TRAJECTORY_CHECK_TOL = 1e-6
"""Relative excess over a trajectory bound that the numeric check tolerates (IPOPT's
constraint tolerance and the twin's closure tolerance are far below it)."""


def _numeric_trajectory_check(problem: Problem, mech: Any, result: Result) -> dict[str, float]:
    """Each trajectory constraint's value at the result by the Pinocchio dynamics (RNEA
    and closure multipliers along the motion); an excess makes the result infeasible."""
    from pardesign.analysis.dynamics import inverse_dynamics
    from pardesign.errors import MechanismError

    out: dict[str, float] = {}
    runs: dict[str, Any] = {}  # one Pinocchio run per motion, however many constraints use it
    goal = problem.trajectory_objective
    if goal is not None:  # the objective's value by Pinocchio (its largest over the actuators named)
        key = trajectory_key(goal.motion)
        try:
            runs[key] = inverse_dynamics(mech, goal.motion)
            r = runs[key]
            out[f"objective {goal}"] = max(_pinocchio_value(goal.kind, r, k) for k, name in enumerate(r.actuators)
                                            if goal.actuator in (None, name))
        except MechanismError as exc:
            result.feasible, result.status = False, "infeasible"
            result.violated.append(f"numeric check: objective {goal}: {exc}")
    for c in problem.trajectories:
        spec, key = c.spec, trajectory_key(c.trajectory)
        try:
            if key not in runs:
                runs[key] = inverse_dynamics(mech, c.trajectory)
            r = runs[key]
        except MechanismError as exc:
            result.feasible, result.status = False, "infeasible"
            result.violated.append(f"numeric check: {spec}: {exc}")
            continue
        for k, name in enumerate(r.actuators):
            if spec.actuator not in (None, name):
                continue
            value = _pinocchio_value(spec.kind, r, k)
            out[f"{spec} {name}"] = value
            if value > spec.limit * (1 + TRAJECTORY_CHECK_TOL):
                result.feasible, result.status = False, "infeasible"
                result.violated.append(f"numeric check: {spec} {name} = {value:.6g} (Pinocchio dynamics)")
    return out


def _pinocchio_value(kind: str, run: Any, k: int) -> float:
    """A trajectory quantity of actuator ``k`` from a Pinocchio inverse-dynamics run."""
    series = run.power[:, k] if kind == "peak_power" else run.tau[:, k]
    return float(np.sqrt(np.mean(series ** 2))) if kind == "rms_force" else float(np.abs(series).max())


def solve(problem: Problem, method: str = "ipopt", check: bool = True, report: Callable[[str], None] | None = None,
          **kwargs) -> Result:
    """Solve with ``method``, then (``check``) verify the design with the numeric path;
    ``report`` receives a line per start and per phase (progress)."""
    if method == "ipopt":
        result = solve_ipopt(problem)
    elif method == "multistart":
        kwargs["report"] = report
        result = solve_multistart(problem, **kwargs)
    elif method == "grid":
        result = solve_grid(problem, **kwargs)
    else:
        raise OptimizationError(f"method {method!r} must be ipopt, multistart or grid")
    if check and result.feasible:
        if report is not None:
            report("checking the optimum on the Pinocchio path")
        return numeric_check(problem, result)
    return result


def pareto_front(problem: Problem, second: str, levels: Sequence[float] | np.ndarray) -> list[Result]:
    """Epsilon-constraint Pareto front: the problem's objective optimised with the mean of
    ``second`` held at or beyond each level (in its own ``better`` direction); either path."""
    second = resolve_index(second)
    sense2 = 1.0 if LOCAL_INDICES[second].better == "higher" else -1.0
    fn = _functions(problem, [second])
    out = []
    z0 = np.full(len(problem.vary), 0.5)
    for level in levels:
        bounds = [(level, ca.inf) if sense2 > 0 else (-ca.inf, level)]
        zv, status, counts = _screened_solve(fn, z0, 200, bounds)
        r = _result(fn, "pareto", "optimal" if status in SUCCESS else status, zv, counts["evaluations"], counts["gradients"], counts["iterations"])
        r.screening_rounds = counts["rounds"]
        m2 = float(fn.evaluate(zv).means[1])
        r.index_values[f"mean {second}"] = m2
        if not (sense2 * (m2 - level) >= -1e-7 * max(1, abs(level))) or status not in SUCCESS:
            r.feasible, r.status = False, "infeasible" if status in SUCCESS else status
            r.violated.append(f"mean {second} {'>=' if sense2 > 0 else '<='} {level:g}")
        out.append(r)
        if r.feasible:
            z0 = zv
    return out


def pareto_study(problem: Problem, second: str, n: int) -> list[dict]:
    """Pareto front between the problem's objective and the mean of ``second``: levels
    from the value of ``second`` at the first objective's optimum to its own optimum."""
    first_opt = solve_ipopt(problem)
    other = Problem(problem.declaration, second, problem.vary, problem.constraints, problem.base, problem.counts, problem.settings,
                    problem.stroke_margin, problem.path, trajectories=problem.trajectories)  # every constraint of the problem
    second_opt = solve_ipopt(other)
    fn_other = _functions(other)
    z_first = np.array([(first_opt.design[nm] - lo) / (hi - lo) for nm, lo, hi in problem.vary])
    levels = np.linspace(float(fn_other.mean(z_first)), second_opt.objective, n)
    front = pareto_front(problem, other.objective, levels)
    rows = [{"level": float(lv), **r.index_values, "feasible": r.feasible, "design": {k: r.design[k] for k, _, _ in problem.vary}}
            for lv, r in zip(levels, front)]
    return rows


def optimum_map(problem: Problem, result: Result, points: int = 15):
    """A design map of the objective over the first one or two variables around the
    optimum (the other variables held at the optimum); designs that lose poses are NaN."""
    from pardesign.analysis.maps import design_map

    if problem.trajectory_objective is not None:
        return _trajectory_objective_map(problem, result, points)
    vary = [(n, np.linspace(lo, hi, points)) for n, lo, hi in problem.vary[:2]]
    ds = design_map(problem.declaration, vary, [problem.objective], dict(result.design), counts=problem.counts, path=problem.path)
    ds[problem.objective] = ds[problem.objective].where(ds["coverage"] > 1 - 1e-9)  # designs that lose poses: blank
    code, constraints, _ = _exclusions(problem, result, [a for _, a in vary])
    return _with_exclusions(problem, ds, code, constraints)


EXCLUDED_BY_REACH = ("reachable", "home assembly")
"""Families that mean "part of the workspace lost", shown apart from the other constraints."""


def _map_designs(problem: Problem, result: Result, axes: list[np.ndarray]):
    """``(index, scaled design)`` of every cell of a map over the first ``len(axes)``
    variables, the others held at the optimum."""
    z_opt = np.array([(result.design[n] - lo) / (hi - lo) for n, lo, hi in problem.vary])
    for idx in np.ndindex(*(a.size for a in axes)):
        zv = z_opt.copy()
        for k, i in enumerate(idx):
            zv[k] = (axes[k][i] - problem.vary[k][1]) / (problem.vary[k][2] - problem.vary[k][1])
        yield idx, zv


def _exclusion_code(violated: list[str], constraints: list[str]) -> int:
    """0 when nothing is violated, -1 when part of the workspace is lost (first: the other
    margins mean little at poses not reached), else 1 + the first violated constraint's index."""
    if any(v in EXCLUDED_BY_REACH for v in violated):
        return -1
    return next((constraints.index(v) + 1 for v in violated if v in constraints), 0)


def _with_exclusions(problem: Problem, ds, code: np.ndarray, constraints: list[str]):
    """``ds`` with ``excluded`` (``_exclusion_code`` per design, the constraints named in
    ``excluded.attrs["constraints"]``) and every map variable blank where a constraint
    fails, so no "best" sits on an excluded design."""
    import xarray as xr

    dims = [n for n, _, _ in problem.vary[: code.ndim]]
    ds["excluded"] = xr.Variable(dims, code, {"long_name": "0: every constraint holds; -1: part of the workspace lost; "
                                                         "k > 0: constraint k - 1 of 'constraints' violated",
                                              "constraints": "; ".join(constraints)})
    for name in [v for v in ds.data_vars if v not in ("coverage", "excluded")]:
        if set(ds[name].dims) == set(dims):
            ds[name] = ds[name].where(ds["excluded"] == 0)
    return ds


def _exclusions(problem: Problem, result: Result, axes: list[np.ndarray], fn: "_GridFunctions | None" = None,
                objective: bool = False) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Per design of the map: its exclusion code, the constraints named by the codes, and
    (``objective``) its objective value, from one assessment each."""
    fn = fn or _GridFunctions(problem, gradient=False)
    constraints = [c for c in dict.fromkeys(fn.labels) if c not in EXCLUDED_BY_REACH]
    shape = tuple(a.size for a in axes)
    code, values = np.zeros(shape, dtype=np.int16), np.full(shape, np.nan)
    for idx, zv in _map_designs(problem, result, axes):
        code[idx] = _exclusion_code(fn.assess(zv)[2], constraints)
        if objective:
            value = fn.mean(zv)
            values[idx] = value if math.isfinite(value) else np.nan
    return code, constraints, values


def _trajectory_objective_map(problem: Problem, result: Result, points: int = 15):
    """``optimum_map`` of a trajectory objective: its value over the first one or two
    variables (the others at the optimum), NaN where a design misses part of the workspace
    or a sample of the motion, or violates a constraint."""
    import xarray as xr

    fn = _GridFunctions(problem, gradient=False)
    axes = [np.linspace(lo, hi, points) for _, lo, hi in problem.vary[:2]]
    code, constraints, values = _exclusions(problem, result, axes, fn, objective=True)
    coverage = (code == 0).astype(float)
    decl = problem.declaration
    dims = [n for n, _, _ in problem.vary[:2]]
    coords = {n: xr.Variable(n, a, {"units": decl.parameter(n).unit, "long_name": decl.parameter(n).doc}) for n, a in zip(dims, axes)}
    goal = problem.trajectory_objective
    ds = xr.Dataset(coords=coords)
    name = problem.objective.replace(",", " ")  # the variable list of a map is comma-separated
    ds[name] = xr.Variable(dims, values, {"long_name": f"{goal} along {goal.motion.name} (minimised)",
                                          "units": fn.objective_unit, "better": "lower"})
    ds["coverage"] = xr.Variable(dims, coverage, {"long_name": "1 where every constraint of the problem holds", "units": "1"})
    ds.attrs.update({"kind": "design map", "mechanism": decl.name, "indices": name})
    return _with_exclusions(problem, ds, code, constraints)

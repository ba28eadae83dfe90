"""The objective and margins of a problem over its workspace grid, with their exact design
derivatives, from one compiled call per design (``GridFunctions``), on the unit box of
the varied parameters (``ScaledProblem``)."""

from __future__ import annotations

import math
from typing import Any, Sequence

from dataclasses import dataclass

import casadi as ca
import numpy as np

from pardesign.errors import MechanismError, OptimizationError
from pardesign.analysis.indices import ClosedFormModes, in_branch, index_model, resolve_index
from pardesign.analysis.workspace import box_grid
from pardesign.model.declaration import cone_margin
from pardesign.synthesis.trajectory_constraints import trajectory_key
from pardesign.synthesis.problem import PASSIVE_LIMITS, Problem
from pardesign.synthesis.screening import finite_abs_max, near_violation




class ScaledProblem:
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
        self.box = problem.box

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
            for cone in twin.record.cones:  # cos(angle) - cos(half-angle): smooth where the axes agree
                margins.append(cone_margin(cone, lambda f: twin.oMf[f][0]))
                labels.append(f"passive {cone.name}")
        for c in problem.constraints:
            if c.index == PASSIVE_LIMITS:
                continue
            v = model.local(c.index)
            margins.append(v - c.value if c.op == ">=" else c.value - v)
            labels.append(str(c))
        return margins, labels

    def design_of(self, zv: np.ndarray) -> dict[str, float]:
        return self.box.design(zv, self.problem.base_design)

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
        scale = {label: max(1e-12, float(finite_abs_max(row[None, :])[0, 0])) for label, row in zip(self.labels, g)}
        active = [k for k, v in mins.items() if abs(v) <= 1e-6 * scale[k]]
        return mins, active, violated


@dataclass
class Evaluation:
    """Everything an NLP needs at one design, from one compiled call over the grid."""
    means: np.ndarray  # workspace means of the objective and the extra indices
    d_means: np.ndarray  # (means x variables)
    margins: np.ndarray  # per-pose families x poses (>= 0 when met)
    d_margins: np.ndarray  # families x poses x variables
    roots: np.ndarray  # the home assembly's conditions (design only)
    d_roots: np.ndarray  # roots x variables
    epigraph: np.ndarray | None = None  # a trajectory objective's values (rows x samples, -inf where absent): the objective is their maximum
    d_epigraph: np.ndarray | None = None  # rows x samples x variables


class GridFunctions(ScaledProblem):
    """The objective and margins of a problem on either index path: per pose the local
    indices and margins with their total design derivatives (``IndexModel.d_dp``: the
    closed form's, or the implicit function theorem through the closure), one compiled
    call over the grid (after its closure on the generic path). Families: reachable
    (closed form: its square-root arguments; generic: the pose closes), home assembly,
    strokes, passive joint limits (with ``passive_limits``), the user's constraints.
    ``extra`` indices get their workspace means too (a Pareto front's second index)."""

    def __init__(self, problem: Problem, extra: Sequence[str] = (), gradient: bool = True):
        from pardesign.codegen import mapped_call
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
        # the closed form's det(dqa/dx) per pose, for its assembly mode (``in_branch``), from the same call
        det = None if self.generic else model.branch_determinant
        per_pose = ca.Function("nlp_pose", model.pose_inputs, [outs, derivatives] + ([det] if det is not None else []), {"cse": True})
        tag = f"{decl.name}_{model.path.replace('-', '_')}_{outs.shape[0]}{'' if gradient else '_values'}"
        native = not self.generic or grid.size >= COMPILE_MIN_POSES  # small generic grids: compiling costs more than it saves
        self.function, _ = mapped_call(per_pose, f"nlp_{tag}", grid.size, [1], native=native, hoist=1)  # design parts once per call
        self.closure = GridClosure(model.twin, grid.size, native=native) if self.generic else None
        self.closed_form_modes = ClosedFormModes(model, grid.size, native) if not self.generic else None
        if self.closure is not None and problem.mode is not None:  # the asked mode, continued from the base design
            self.closure.set_reference(decl, problem.base_design, problem.mode)
        elif self.closure is not None:
            try:  # every design's poses in the base design's mode: the optimizer never crosses modes
                self.closure.set_reference(decl, problem.base_design)
            except MechanismError:
                pass  # the base cannot be assembled: the first design evaluated sets the mode
        self.nz = len(problem.vary)
        self._cache: tuple[bytes, Evaluation] | None = None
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
        # what the names refer to, checked before anything is compiled (a refusal costs no build)
        if goal is not None:
            if goal.actuator is not None and goal.actuator not in actuators:
                raise OptimizationError(f"objective {goal}: {goal.actuator!r} is not an actuated joint; allowed: {', '.join(actuators)}")
            kinds = {j.kind for j in model.actuated if goal.actuator in (None, j.name)}
            if goal.kind != "peak_power" and len(kinds) > 1:  # a largest force over N and N m means nothing
                raise OptimizationError(f"objective {goal}: the actuators are forces [N] and torques [N m]; name one: "
                                        + ", ".join(f"{goal.kind}[{goal.trajectory},{a}]" for a in actuators))
        for c in problem.trajectories:
            if c.spec.actuator is not None and c.spec.actuator not in actuators:
                raise OptimizationError(f"constraint {c.spec}: {c.spec.actuator!r} is not an actuated joint; allowed: "
                                        f"{', '.join(actuators)}")
        motions = [(c.spec.kind, c.trajectory) for c in problem.trajectories] + ([(goal.kind, goal.motion)] if goal else [])
        keys = [trajectory_key(traj) for _, traj in motions]
        for (kind, traj), key in zip(motions, keys):
            if key not in self.trajectory_functions:  # one function per motion, with powers if anything on it needs them
                power = any(k2 == "peak_power" for (k2, _), other in zip(motions, keys) if other == key)
                # compiled from 50 samples: an optimizer calls it at every iterate
                self.trajectory_functions[key] = TrajectoryFunctions(model, traj, native=traj.size >= 50, power=power)
                try:  # the motion's samples in the base design's mode too
                    self.trajectory_functions[key].closure.set_reference(problem.declaration, problem.base_design)
                except MechanismError:
                    pass  # the base cannot be assembled: the first design evaluated sets the mode
        if goal is not None:
            kinds = {j.kind for j in model.actuated if goal.actuator in (None, j.name)}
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
        p[self.var_index] = self.box.values(zv)
        return p

    def evaluate(self, zv: np.ndarray) -> Evaluation:
        """Means, margins and their derivatives in the scaled variables at ``zv``."""
        zv = np.asarray(zv, dtype=float)
        if np.all((zv > -1e-6) & (zv < 1 + 1e-6)):  # IPOPT may step a hair outside the bounds
            zv = np.clip(zv, 0.0, 1.0)  # (a design far outside, such as a paper's, is evaluated where it is)
        key = zv.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        grid, n_p = self.grid, self.p0.size
        p = self.p_of(zv)
        dz = self.box.span  # dp/dz on the varied columns
        if self.generic:
            assert self.closure is not None
            try:
                q, reason = self.closure.solve_design(grid.points, grid.shape, self.problem.declaration, self.design_of(zv))
            except MechanismError:  # the design cannot be assembled
                reason, q = np.full(grid.size, 1), np.zeros((self.model.twin.nq, grid.size))
            closed = reason == 0
            outs, jac = self.function(grid.points, p, q)
        else:  # the closed form's poses in another assembly mode than the design's home: no weight
            assert self.closed_form_modes is not None
            outs, jac, *det = self.function(grid.points, p)
            sign = self.closed_form_modes.home_sign(p, self.design_of(zv))
            closed = in_branch(det[0].ravel(), sign).astype(bool) if det else np.ones(grid.size, dtype=bool)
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
        result = Evaluation(means, d_means, margins, d_margins, np.asarray(r).ravel(),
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
        return near_violation(self.evaluate(zv).margins)

    def screen_epigraph(self, zv: np.ndarray, bound: float) -> np.ndarray:
        """Which values of a trajectory objective (rows x samples) are near the epigraph
        ``bound``: its margins ``bound - value`` screened as ``screen`` does."""
        e = self.evaluate(zv)
        assert e.epigraph is not None
        return near_violation(bound - e.epigraph)


def _rms(v: np.ndarray, dv: np.ndarray) -> tuple[float, np.ndarray]:
    """Root mean square of samples ``v`` and its derivative from theirs (samples x variables)."""
    rms = math.sqrt(float(np.mean(v * v)))
    return rms, (v[:, None] * dv).mean(axis=0) / max(rms, 1e-300)

def grid_functions(problem: Problem, extra: Sequence[str] = ()) -> GridFunctions:
    """The objective and margins of ``problem`` on its index path."""
    return GridFunctions(problem, extra)

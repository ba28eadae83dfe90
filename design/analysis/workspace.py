"""Task-space grids with quadrature weights, and pose-by-pose feasibility.

A ``TaskGrid`` is a box of task coordinates sampled at cell centres (the midpoint rule),
``counts[i]`` cells along coordinate i. Each point carries the weight
``cell volume * sqrt(det(E^T E))``: the measure that the task parameterisation induces
on the platform's motions (``E`` maps task rates to the angular or linear platform
velocity). For three rotation angles this is the Haar measure of SO(3) (for the
Tait-Bryan angles used here, ``cos`` of the middle angle); for the ankle's two angles
(``Rot(x) Rot(y)``, orthonormal columns of E) and for translations it is uniform, as in
the source papers. A workspace mean ``sum_i w_i f_i / sum_i w_i`` over the feasible
points is the quadrature of ``int_W f dW / int_W dW``.

``numeric_feasibility`` is the reference path: Pinocchio with numeric closure pose by
pose (continuation along the grid), giving the reason of every infeasible point,
passive joint limits included.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import casadi as ca
import numpy as np

from pardesign.codegen import mapped_call
from pardesign.kinematics import closure, modes
from pardesign.analysis import dynamics
from pardesign.kinematics import velocity as kinematics
from pardesign.model.declaration import MechanismDeclaration, require_declaration
from pardesign.errors import ClosureError, WorkspaceError
from pardesign.model.mechanism import Mechanism, task_rate_map_expr
from pardesign.model.kernel import Reason, actuator_rate_scale


@dataclass
class TaskGrid:
    """A midpoint grid of a task box with its quadrature weights."""
    names: tuple[str, ...]
    units: tuple[str, ...]
    axes: tuple[np.ndarray, ...]  # cell centres along each coordinate
    points: np.ndarray  # n x N, C order over the axes (last axis fastest)
    weights: np.ndarray  # N quadrature weights
    bounds: tuple[tuple[float, float], ...] = ()  # the box: (low, high) per coordinate

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.size for a in self.axes)

    @property
    def size(self) -> int:
        return self.points.shape[1]


MAX_POSES = 1_000_000
"""Most poses in one task grid: beyond, the per-pose arrays outgrow memory."""
FULL_TURN = 2 * np.pi
"""Widest range of an angular task coordinate [rad]: a wider one holds some orientations
twice, and the mean and the coverage would count them twice."""


def grid_counts(declaration: MechanismDeclaration, counts: "int | Sequence[int]") -> list[int]:
    """``counts`` as one positive integer per task coordinate, their product at most
    ``MAX_POSES`` (a ``WorkspaceError`` naming the bad value otherwise, before any array is made)."""
    task = declaration.task
    try:
        if isinstance(counts, (int, np.integer)) and not isinstance(counts, bool):
            per = [int(counts)] * task.dim
        elif isinstance(counts, (str, bytes, bool)) or not all(isinstance(c, (int, np.integer)) and not isinstance(c, bool)
                                                                for c in counts):
            raise TypeError
        else:
            per = [int(c) for c in counts]
    except TypeError:
        raise WorkspaceError(f"grid counts {counts!r} must be an integer or {task.dim} integers (cells per task coordinate)") from None
    if len(per) != task.dim or min(per) < 1:
        raise WorkspaceError(f"grid counts {per} must be {task.dim} positive integers (cells along {', '.join(task.names)})")
    poses = int(np.prod(per, dtype=object))
    if poses > MAX_POSES:
        raise WorkspaceError(f"grid counts {per}: {poses:,} poses in the task grid of {declaration.name}; at most {MAX_POSES:,}")
    return per


DENSITY_COMPILE_MIN_POSES = 200_000
"""Grids at least this large compute the measure's density compiled (a build of about
0.3 s, against about 2 us per pose on the virtual machine)."""


def box_grid(declaration: MechanismDeclaration, bounds: Sequence[tuple[float, float]] | None = None,
             counts: int | Sequence[int] = 20, design: dict | None = None) -> TaskGrid:
    """Midpoint grid of a task box (default: the declaration's prescribed workspace)."""
    declaration = require_declaration(declaration, "box_grid")
    task = declaration.task
    try:
        bounds = tuple((float(lo), float(hi)) for lo, hi in (bounds if bounds is not None else declaration.prescribed_workspace))
    except (TypeError, ValueError):
        raise WorkspaceError(f"{declaration.name}: workspace {bounds!r} must be (low, high) pairs of numbers for "
                             f"{', '.join(task.names)}") from None
    if len(bounds) != task.dim:
        raise WorkspaceError(f"{declaration.name}: workspace needs {task.dim} (low, high) pairs for {', '.join(task.names)}, got {len(bounds)}")
    counts = grid_counts(declaration, counts)
    axes, widths = [], []
    for (lo, hi), n, name, unit in zip(bounds, counts, task.names, task.units):
        if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo and np.isfinite(hi - lo)):
            raise WorkspaceError(f"workspace range of {name} [{lo:g}, {hi:g}] must be finite with high > low "
                                 "(and a finite width)")
        if unit == "rad" and hi - lo > FULL_TURN * (1 + 1e-12):
            raise WorkspaceError(f"workspace range of {name} [{lo:g}, {hi:g}] rad is {hi - lo:.6g} rad wide, more than a full "
                                 f"turn (2 pi = {FULL_TURN:.6g}): it would count some orientations twice")
        h = (hi - lo) / n
        axes.append(lo + h * (np.arange(n) + 0.5))
        widths.append(h)
    mesh = np.meshgrid(*axes, indexing="ij")
    points = np.vstack([m.ravel() for m in mesh])
    x = ca.SX.sym("x", task.dim)
    E = task_rate_map_expr(declaration, x, declaration.resolve_design(design))
    density = ca.Function("density", [x], [ca.sqrt(ca.det(ca.mtimes(E.T, E)))])
    # through bound buffers (no conversion of the grid to a CasADi matrix); compiled only
    # for large grids, as the design's numbers are in the function
    native = points.shape[1] >= DENSITY_COMPILE_MIN_POSES
    weights = mapped_call(density, "density", points.shape[1], [], native=native)[0](points)[0].ravel() * float(np.prod(widths))
    return TaskGrid(tuple(task.names), tuple(task.units), tuple(axes), points, weights,
                    tuple((float(lo), float(hi)) for lo, hi in bounds))


def numeric_feasibility(mech: Mechanism, grid: TaskGrid, singular_tolerance: float = 1e-3,
                        characteristic_length: float | None = None, measures: dict | None = None,
                        mode: tuple[modes.ModeReference, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Reason codes (``pardesign.analysis.indices.REASONS``) and ``inv_kappa`` at every grid point,
    through Pinocchio and numeric closure, pose by pose. Each pose is warm-started from
    a solved grid neighbour (one cell back along a coordinate), else solved by continuation
    from home; a pose closed in another assembly or working mode than home's
    (``pardesign.kinematics.modes``) gets the reason ``other assembly mode`` and starts no
    neighbour, so the grid stays in the home's mode.
    ``inv_kappa`` comes from the SVD of ``E J D^-1`` with J from the constraint Jacobians
    (an independent path from the closed-form one of ``pardesign.analysis.indices``). If a dict is
    passed as ``measures``, it receives the type-I and type-II inverse condition numbers
    of ``pardesign.kinematics.velocity`` and the condition number of the task-space inertia
    (``pardesign.analysis.dynamics.inertia_condition``) at every closed pose, joint limits or not (NaN
    where the pose is not closed). ``mode``: another mode to keep than the home's, with a
    closed configuration at the home pose in it (continuation from home starts there)."""
    Lc = characteristic_length or mech.declaration.characteristic_length
    D_inv = np.diag([1.0 / s for s in actuator_rate_scale([j.kind for j in mech.model.record.joints if j.actuated], Lc)])
    reasons = np.zeros(grid.size, dtype=np.int8)
    inv_kappa = np.zeros(grid.size)
    type1, type2 = np.full(grid.size, np.nan), np.full(grid.size, np.nan)
    inertia = np.full(grid.size, np.nan)
    solved: dict[int, np.ndarray] = {}
    # every pose kept in the home's assembly and working mode (or in ``mode``)
    reference, home_q = mode if mode is not None else (modes.reference_mode(mech), None)
    x_home = mech.home_pose()
    strides = np.cumprod((grid.shape[1:] + (1,))[::-1])[::-1]

    def in_mode(q: np.ndarray) -> bool:
        return bool(modes.agrees(modes.signature(mech, reference.structure, q), reference.signs)[0])

    def neighbours(i: int, ahead: bool) -> list[int]:
        """One cell back along each coordinate (the last coordinate's first), and with
        ``ahead`` one cell forward too."""
        index = np.unravel_index(i, grid.shape)
        out = [i - int(strides[a]) for a in reversed(range(len(index))) if index[a] > 0]
        if ahead:
            out += [i + int(strides[a]) for a in reversed(range(len(index))) if index[a] < grid.shape[a] - 1]
        return out

    tried: set[tuple[int, int]] = set()  # (pose, neighbour) continuations already run: none twice

    def from_neighbours(i: int, ahead: bool) -> closure.ClosureResult | None:
        for back in (b for b in neighbours(i, ahead) if b in solved and (i, b) not in tried):
            tried.add((i, back))
            try:
                # continuation from the neighbour (steps of 0.05): a direct Newton jump of a
                # whole cell could land on another working mode
                res = closure.inverse_kinematics(mech, grid.points[:, i], q_start=solved[back], x_start=grid.points[:, back],
                                                 check_limits=False)
            except ClosureError:
                continue
            if in_mode(res.q):
                return res
        return None  # none, or each into another mode

    def accept(i: int, res: closure.ClosureResult) -> None:
        x = grid.points[:, i]
        reasons[i] = Reason.FEASIBLE
        solved[i] = res.q
        va = kinematics.velocity_analysis(mech, res.q)
        type1[i], type2[i] = va.type1.inverse_condition, va.type2.inverse_condition
        if measures is not None and not va.type1.singular:
            inertia[i] = dynamics.inertia_condition(mech, res.q, x)
        if closure.limit_violations(mech, res.q):
            reasons[i] = Reason.JOINT_LIMIT
            return
        if va.J is None:
            reasons[i] = Reason.SINGULAR
            return
        s = np.linalg.svd(mech.task_rate_map(x, Lc) @ va.J @ D_inv, compute_uv=False)[: mech.task.dim]
        inv_kappa[i] = s[-1] / s[0]
        if inv_kappa[i] < singular_tolerance:
            reasons[i] = Reason.SINGULAR

    for i in range(grid.size):
        res = from_neighbours(i, ahead=False)
        try:
            res = res or closure.inverse_kinematics(mech, grid.points[:, i], q_start=home_q, check_limits=False,
                                                    x_start=None if home_q is None else x_home)
        except ClosureError as exc:
            reasons[i] = {"unreachable": Reason.UNREACHABLE, "joint limit": Reason.JOINT_LIMIT}.get(exc.reason, Reason.NOT_CONVERGED)
            continue
        if not in_mode(res.q):
            reasons[i] = Reason.OTHER_ASSEMBLY_MODE  # closed, but not in the home's mode: no start for its neighbours
            continue
        accept(i, res)
    # poses that neither a neighbour before them nor home reached: from any solved
    # neighbour, until no more close (a region the raster order enters from its far side)
    for _ in range(grid.size):
        found = False
        for k in np.flatnonzero(np.isin(reasons, (Reason.NOT_CONVERGED, Reason.OTHER_ASSEMBLY_MODE, Reason.UNREACHABLE))):
            j = int(k)
            if j in solved or not any(b in solved and (j, b) not in tried for b in neighbours(j, ahead=True)):
                continue
            res = from_neighbours(j, ahead=True)
            if res is not None:
                accept(j, res)
                found = True
        if not found:
            break
    if measures is not None:
        measures.update(type1_inverse_condition=type1, type2_inverse_condition=type2, inertia_condition=inertia)
    return reasons, inv_kappa

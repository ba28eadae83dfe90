"""Global indices: workspace means of local indices as one CasADi function of the design.

``eta_f(p) = sum_i w_i m_i(p) f(x_i, p) / sum_i w_i m_i(p)`` over the points ``x_i`` of a
``TaskGrid`` with quadrature weights ``w_i`` and the feasibility mask ``m_i`` (reason 0
of ``pardesign.analysis.indices``), the quadrature of ``int_W f dW / int_W dW`` over the feasible part
of the workspace. For ``f = inv_kappa`` this is Gosselin and Angeles' global conditioning
index. The closure is inside (closed-form inverse kinematics), so the gradient in ``p``
is exact; the mask is piecewise constant in ``p`` and the gradient is that of the current
feasible set (its changes are reported as ``coverage``, the feasible fraction of the
workspace measure, and as constraints to the optimizer, never averaged away silently).

The whole grid is one call: the per-pose expressions are mapped over the grid with sums
as reductions (no Python loop over poses) and the mapped function is compiled to native
code by ``pardesign.codegen`` (CasADi virtual machine as the fallback).
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass
from typing import Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.codegen import mapped_call
from pardesign.kinematics.grid_closure import COMPILE_MIN_POSES, GridClosure
from pardesign.kinematics.mode_homes import ModeHomes
from pardesign.kinematics.modes import ModeReference, agrees, block_expressions, layout_key, reference_mode
from pardesign.analysis.indices import ClosedFormModes, IndexModel, IndexSettings, in_branch, index_model, resolve_indices
from pardesign.analysis.workspace import TaskGrid, box_grid
from pardesign.errors import DesignParameterError, IndexSetupError, InfeasibleDesignError, MechanismError
from pardesign.model.declaration import MechanismDeclaration, require_declaration
from pardesign.model.kernel import Reason


@dataclass
class GlobalValues:
    """Workspace means of some indices at one design, their design gradients and the coverage."""
    names: tuple[str, ...]
    values: np.ndarray  # workspace means, one per index
    gradients: np.ndarray | None  # (indices x parameters)
    coverage: float  # feasible share of the workspace measure [0, 1]
    parameters: tuple[str, ...]

    def as_dict(self) -> dict:
        """The values as a JSON-ready dict."""
        out = {"coverage": self.coverage, "values": dict(zip(self.names, self.values.tolist()))}
        if self.gradients is not None:
            out["gradients"] = {n: dict(zip(self.parameters, g.tolist())) for n, g in zip(self.names, self.gradients)}
        return out


class GlobalIndex:
    """Compiled workspace means (and optionally their design gradients) on one grid.

    On the generic path each evaluation first closes every pose of the grid
    (``GridClosure``: warm-started from the last design's solutions, cold from the home
    assembly, every pose in the mode of ``reference_design``'s home), then the masked sums and their total design gradients come from one
    compiled call; poses that do not close carry no weight (their reason is kept in
    ``last_reason``)."""

    def __init__(self, model: IndexModel, grid: TaskGrid, names: Sequence[str], gradient: bool = True, native: bool = True,
                 reference_design: Mapping[str, float] | None = None, reference: ModeReference | None = None,
                 homes: ModeHomes | None = None):
        if not isinstance(model, IndexModel):
            raise IndexSetupError(f"GlobalIndex takes an index model (pardesign.index_model(declaration, design)), not "
                                  f"{type(model).__name__}")
        if not isinstance(grid, TaskGrid):
            raise IndexSetupError(f"GlobalIndex takes a task grid (pardesign.box_grid(declaration, ...)), not {type(grid).__name__}")
        task = model.declaration.task
        if grid.names != tuple(task.names) or grid.units != tuple(task.units):
            raise IndexSetupError(f"the grid is over ({', '.join(grid.names)}) but {model.declaration.name}'s task is "
                                  f"({', '.join(task.names)}): build it with box_grid({model.declaration.name} declaration)")
        resolved = resolve_indices(names)
        self.model, self.grid = model, grid
        self.names = tuple(resolved)
        self.gradient = gradient
        generic = model.path == "generic"
        w = ca.SX.sym("w")
        # the closed form: a pose whose det(dqa/dx) has the sign opposite to the home's
        # (another assembly mode, beyond a type-II singularity) weighs nothing, decided in this call
        det = None if generic else model.branch_determinant
        home_sign = ca.SX.sym("home_sign")
        weight = w if det is None else w * in_branch(det, home_sign)
        feasible = model.reason == int(Reason.FEASIBLE)
        num = ca.vertcat(*[ca.if_else(feasible, weight * model.local_implicit(n), 0) for n in self.names])
        den = ca.if_else(feasible, weight, 0)
        # summed exactly: coverage is exactly 1 when every pose is feasible (a pose the generic
        # path could not close comes with weight 0)
        count = ca.if_else(ca.logic_and(feasible, weight > 0), 1, 0)
        outs = [model.explicit(num), den] + ([model.d_dp(num)] if gradient else []) + [count]
        summed = list(range(len(outs)))
        native = native and (not generic or grid.size >= COMPILE_MIN_POSES)  # see grid_closure.COMPILE_MIN_POSES
        self.closure: GridClosure | None = GridClosure(model.twin, grid.size, native=native) if generic else None
        inputs = [model.x, w, model.p] + ([home_sign] if det is not None else [])
        self._layout: tuple | None = None
        if self.closure is not None:
            # the poses of every design are kept in the mode of ``reference`` (or of this
            # design's home; by default of the first design evaluated); the signs of the
            # poses warm-started from the last design come from this function, where the
            # Jacobians are computed anyway (GridClosure.solve's check_warm)
            if homes is not None:  # an asked mode: its home at each design by continuation (ModeHomes)
                self.closure.homes = homes
                self.closure.reference = homes.reference
            elif reference is not None:
                self.closure.reference = reference
            elif reference_design is not None:
                self.closure.set_reference(model.declaration, reference_design)
            layout = self.closure.reference or _layout_reference(model)
            inputs.append(model.q)
            if layout is not None:
                U = ca.SX.sym("U", *layout.structure.reduction.shape)
                inputs.append(U)
                outs += list(block_expressions(model.twin, layout.structure, model.x, U))
                self._layout = layout_key(layout.structure)
                self._u_shape = layout.structure.reduction.shape
        per_pose = ca.Function("per_pose", inputs, outs, {"cse": True})
        tag = hashlib.sha1(repr((model.declaration.name, model.path, self.names, gradient, self._layout)).encode()).hexdigest()[:10]
        self.function, self.native = mapped_call(per_pose, f"global_{model.declaration.name}_{tag}", grid.size, [2] + ([3] if det is not None else []) + ([4] if self._layout else []),
                                                 summed, native, hoist=2)  # the design's geometry once per call
        self._n_summed = len(summed)
        # the closed form's poses beyond a type-II singularity (another assembly mode) carry no weight
        if homes is not None and not generic:
            raise IndexSetupError(f"the closed form of {model.declaration.name} follows its home's branch; mode {homes.text} "
                                  "takes the generic path")
        self.closed_form_modes = ClosedFormModes(model, grid.size, native) if not generic else None
        self._points = grid.points
        self._weights = grid.weights.reshape(1, -1)
        self._total = float(grid.weights.sum())
        self._local = threading.local()  # per thread: the last call's reasons (see GridClosure on warm starts)

    @property
    def last_reason(self) -> np.ndarray | None:
        """Generic path: the closure's reason per pose at this thread's last evaluation."""
        return getattr(self._local, "reason", None)

    def _design_of(self, p: np.ndarray) -> dict[str, float]:
        design = dict(zip((prm.name for prm in self.model.parameters), map(float, p)))
        design.update(self.model.structural_of())
        return design

    def _generic_call(self, p: np.ndarray) -> list[np.ndarray]:
        """The compiled call on the closed grid (generic path): every pose in the reference
        mode, the signs of the warm-started ones read from the call itself, which is
        repeated without the poses in another mode (closed again from their neighbours)
        where there are any."""
        closure = self.closure
        assert closure is not None
        fused = self._layout is not None and closure.reference is not None and layout_key(closure.reference.structure) == self._layout
        q, reason = closure.solve_design(self.grid.points, self.grid.shape, self.model.declaration, self._design_of(p),
                                         check_warm=not fused)
        if self._layout is None:
            extra = []
        else:  # the reduction U of the reference (zeros of the compiled layout's shape where it has another)
            extra = [closure.reference.structure.reduction if fused else np.zeros(self._u_shape)]  # type: ignore[union-attr]
        out = self.function(self._points, self._weights * (reason == int(Reason.FEASIBLE)), p, q, *extra)
        if fused:
            assert closure.reference is not None
            closed = reason == int(Reason.FEASIBLE)
            signs = closure.reference.structure.signatures_from_dets(out[-2], out[-1])
            wrong = closed & ~agrees(signs, closure.reference.signs)
            if wrong.any():
                q, reason = closure.reject(wrong)
                out = self.function(self._points, self._weights * (reason == int(Reason.FEASIBLE)), p, q, *extra)
        self._local.reason = reason
        return out

    def evaluate_vector(self, p: np.ndarray) -> GlobalValues:
        """Global values at a vector of the model's continuous parameters."""
        try:
            p = np.asarray(p, dtype=float)
        except (TypeError, ValueError):
            raise DesignParameterError(f"parameter vector {p!r:.60} must be numbers") from None
        names = [prm.name for prm in self.model.parameters]
        if p.shape != (len(names),) or not np.all(np.isfinite(p)):
            raise DesignParameterError(f"parameter vector of shape {p.shape} must hold {len(names)} finite numbers, one per "
                                       f"{', '.join(names)}")
        if self.closure is None:
            assert self.closed_form_modes is not None
            if self.closed_form_modes.active:  # the poses' signs against the home's, in the call
                out = self.function(self._points, self._weights, p, self.closed_form_modes.home_sign(p, self._design_of(p)))
            else:
                out = self.function(self._points, self._weights, p)
        else:
            out = self._generic_call(np.asarray(p, dtype=float))
        den = float(out[1][0, 0])
        feasible_poses = int(round(float(out[self._n_summed - 1][0, 0])))
        coverage = 1.0 if feasible_poses == self.grid.size else min(den / self._total, 1.0)
        params = tuple(prm.name for prm in self.model.parameters)
        if den <= 0:
            nan = np.full(len(self.names), np.nan)
            return GlobalValues(self.names, nan, None if not self.gradient else np.full((len(self.names), len(params)), np.nan), 0.0, params)
        values = np.asarray(out[0]).ravel() / den
        grads = np.asarray(out[2]).reshape(len(self.names), -1) / den if self.gradient else None
        return GlobalValues(self.names, values, grads, coverage, params)

    def evaluate(self, design: Mapping[str, float]) -> GlobalValues:
        """Global values at a (resolved) design; ``InfeasibleDesignError`` if no pose of
        the workspace is feasible."""
        design = self.model.declaration.resolve_design(design)  # checked, and completed by the defaults
        res = self.evaluate_vector(self.model.parameter_vector(design))
        if res.coverage == 0:
            raise InfeasibleDesignError(f"no pose of the workspace is feasible for {self.model.declaration.name} at this design")
        return res


def _layout_reference(model: IndexModel) -> ModeReference | None:
    """A mode at the default design of the model's structural parameters: the layout of
    the signs the compiled function computes (None if that design cannot be assembled)."""
    from pardesign.model.mechanism import Mechanism

    try:
        return reference_mode(Mechanism(model.declaration, model.declaration.resolve_design(model.structural_of())))
    except MechanismError:
        return None


class WorkspaceMean:
    """The workspace mean of one local index as a function of chosen design parameters,
    with its exact gradient: ``value, gradient = f(z)`` for ``z`` the values of ``wrt``.

    Built once (compiled); the other parameters stay at ``design`` (default: the
    declaration's defaults). ``bounds`` are the parameters' declared bounds, in the order
    of ``wrt``, ready for ``scipy.optimize.minimize(..., jac=True, bounds=f.bounds)``.
    A design out of bounds raises ``DesignParameterError``; one with no feasible pose,
    ``InfeasibleDesignError``.
    """

    def __init__(self, declaration: MechanismDeclaration, index: str, wrt: Sequence[str],
                 design: Mapping[str, float] | None = None, workspace: Sequence[tuple[float, float]] | None = None,
                 counts: int | Sequence[int] = 20, settings: IndexSettings | None = None):
        self.declaration = require_declaration(declaration, "WorkspaceMean")
        if not isinstance(index, str):
            raise IndexSetupError(f"index {index!r:.60} must be one index name (a str), e.g. 'gci'")
        if isinstance(wrt, str) or not isinstance(wrt, (list, tuple)) or not all(isinstance(n, str) for n in wrt):
            raise DesignParameterError(f"wrt {wrt!r} must be a list of design parameter names, e.g. [{wrt!r}]"
                                       if isinstance(wrt, str) else f"wrt {wrt!r} must be a list of design parameter names")
        if len(set(wrt)) != len(wrt) or not wrt:
            raise DesignParameterError(f"wrt {list(wrt)!r} must name each design parameter once, at least one")
        self.base = declaration.resolve_design(design)
        grid = box_grid(declaration, workspace, counts, self.base)  # before the model: a bad grid is refused at once
        self.model = index_model(declaration, self.base, settings)
        names = [prm.name for prm in self.model.parameters]
        for n in wrt:
            if n not in names:
                raise DesignParameterError(f"{n!r} is not a continuous design parameter of {declaration.name}; allowed: {', '.join(names)}")
        self.wrt = tuple(wrt)
        self._columns = [names.index(n) for n in self.wrt]
        self.bounds = [(declaration.parameter(n).lower, declaration.parameter(n).upper) for n in self.wrt]
        self.global_index = GlobalIndex(self.model, grid, [index], reference_design=self.base)
        self.index = self.global_index.names[0]
        self._local = threading.local()

    @property
    def coverage(self) -> float:
        """The feasible share of the workspace at this thread's last evaluation (NaN before one)."""
        return getattr(self._local, "coverage", float("nan"))

    def design_of(self, z: Sequence[float]) -> dict[str, float]:
        """The full design for values ``z`` of the chosen parameters (checked against bounds)."""
        try:
            values = np.asarray(z, dtype=float)
        except (TypeError, ValueError):
            raise DesignParameterError(f"design values {z!r} must be {len(self.wrt)} numbers, one per {', '.join(self.wrt)}") from None
        if values.ndim == 0 and len(self.wrt) == 1:  # one parameter: its value alone is unambiguous
            values = values.reshape(1)
        if values.ndim != 1 or values.size != len(self.wrt):
            shown = values.tolist() if values.size <= 8 else f"an array of shape {values.shape}"
            raise DesignParameterError(f"design values {shown} must be a vector of {len(self.wrt)} numbers, one per "
                                       f"{', '.join(self.wrt)} (in that order)")
        design = dict(self.base)
        design.update({n: float(v) for n, v in zip(self.wrt, values)})
        return self.declaration.resolve_design(design)

    def __call__(self, z: Sequence[float]) -> tuple[float, np.ndarray]:
        res = self.global_index.evaluate(self.design_of(z))
        self._local.coverage = res.coverage
        assert res.gradients is not None
        return float(res.values[0]), res.gradients[0, self._columns].copy()

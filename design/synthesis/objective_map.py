"""The objective over a grid of designs around an optimum, with the designs each constraint
excludes (``optimum.png``)."""

from __future__ import annotations

import math

import numpy as np

from pardesign.synthesis.grid_functions import GridFunctions
from pardesign.synthesis.problem import Problem, Result




def optimum_map(problem: Problem, result: Result, points: int = 15):
    """A design map of the objective over the first one or two variables around the
    optimum (the other variables held at the optimum), from the problem's own compiled
    grid functions (one evaluation per design gives the objective and every margin):
    designs that lose poses or violate a constraint are blank."""
    import xarray as xr

    from pardesign.analysis.indices import LOCAL_INDICES, index_unit

    if problem.trajectory_objective is not None:
        return _trajectory_objective_map(problem, result, points)
    fn = GridFunctions(problem, gradient=False)
    axes = [np.linspace(lo, hi, points) for _, lo, hi in problem.vary[:2]]
    code, constraints, values = _exclusions(problem, result, axes, fn, objective=True)
    decl, name = problem.declaration, problem.objective
    dims = [n for n, _, _ in problem.vary[:2]]
    coords = {n: xr.Variable(n, a, {"units": decl.parameter(n).unit, "long_name": decl.parameter(n).doc}) for n, a in zip(dims, axes)}
    info = LOCAL_INDICES[name]
    ds = xr.Dataset(coords=coords)
    ds[name] = xr.Variable(dims, values, {"long_name": f"workspace mean of {name}: {info.doc}",
                                          "units": index_unit(name, decl.task), "better": info.better})
    ds["coverage"] = xr.Variable(dims, (code != -1).astype(float), {"long_name": "1 where every pose of the workspace is reached",
                                                                     "units": "1"})
    ds.attrs.update({"kind": "design map", "mechanism": decl.name, "indices": name, "index_path": fn.model.path})
    return _with_exclusions(problem, ds, code, constraints)


EXCLUDED_BY_REACH = ("reachable", "home assembly")
"""Families that mean "part of the workspace lost", shown apart from the other constraints."""


def _map_designs(problem: Problem, result: Result, axes: list[np.ndarray]):
    """``(index, scaled design)`` of every cell of a map over the first ``len(axes)``
    variables, the others held at the optimum."""
    z_opt = problem.box.unit(result.design)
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


def _exclusions(problem: Problem, result: Result, axes: list[np.ndarray], fn: "GridFunctions | None" = None,
                objective: bool = False) -> tuple[np.ndarray, list[str], np.ndarray]:
    """Per design of the map: its exclusion code, the constraints named by the codes, and
    (``objective``) its objective value, from one assessment each."""
    fn = fn or GridFunctions(problem, gradient=False)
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

    fn = GridFunctions(problem, gradient=False)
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

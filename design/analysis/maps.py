"""Performance maps as xarray Datasets: design maps and workspace maps.

- A **design map** is a global index (the workspace mean of a local index, see
  ``pardesign.analysis.global_indices``) over a grid of one or more design parameters, with the
  feasible share of the workspace (``coverage``) at every design. Designs whose
  geometry cannot be built (e.g. an SPM whose links cannot join) are NaN with
  ``design_status`` = 1.
- A **workspace map** is local indices over a task grid of one design, with the reason
  code of every pose (``pardesign.analysis.indices.REASONS``, stored with CF ``flag_values`` /
  ``flag_meanings``).

Coordinates carry their units; the Dataset's attributes say how it was made (mechanism,
base design, workspace box and grid, quadrature, index settings, software versions).
Writing them is ``pardesign.io.stores``.
"""

from __future__ import annotations

import collections
import itertools
import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Callable, Mapping, Protocol, Sequence

import numpy as np
import xarray as xr

from pardesign.codegen import thread_limit, threads
from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import ClosureError, DesignParameterError, InfeasibleDesignError, ModeChangeError
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import (
    LOCAL_INDICES,
    ClosedFormModes,
    PATHS,
    REASONS,
    IndexSettings,
    available_paths,
    index_model,
    index_unit,
    resolve_indices,
)
from pardesign.analysis.paths import choose_path, path_for_indices, sample_poses
from pardesign.errors import IndexSetupError
from pardesign.kinematics import modes
from pardesign.kinematics.mode_homes import ModeHomes
from pardesign.kinematics.grid_closure import GridClosure
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.workspace import TaskGrid, box_grid, numeric_feasibility
from pardesign.model.kernel import Reason


def _provenance() -> dict[str, str]:
    """Store attributes (strings: NetCDF and Zarr keep them as they are)."""
    import json

    from pardesign.provenance import provenance

    record = provenance()
    return {"created": record["created"], "provenance": json.dumps(record),
            "software": f"pardesign {record['pardesign']}; casadi {record['libraries']['casadi']}; pinocchio {record['libraries']['pinocchio']}; xarray {xr.__version__}"}


def _grid_attrs(grid: TaskGrid, settings: IndexSettings) -> dict[str, Any]:
    return {
        "workspace_coordinates": ", ".join(f"{n} [{u}]" for n, u in zip(grid.names, grid.units)),
        "workspace_counts": list(grid.shape),
        "workspace_lows": [lo for lo, _ in grid.bounds],
        "workspace_highs": [hi for _, hi in grid.bounds],
        "quadrature": "midpoint rule, weights = cell volume x sqrt(det(E^T E)) (Haar measure for 3 rotation angles)",
        "characteristic_length_m": float(settings.characteristic_length or float("nan")),
        "singular_tolerance": settings.singular_tolerance,
        "threshold_deflection": settings.threshold_deflection,
    }


def parse_vary(text: str, declaration: MechanismDeclaration) -> tuple[str, np.ndarray]:
    """``NAME=LO:HI:N`` -> (name, N values from LO to HI inclusive), checked against the
    parameter's bounds."""
    if "=" not in text:
        raise DesignParameterError(f"--vary {text!r} must be NAME=LO:HI:N")
    name, rng = (t.strip() for t in text.split("=", 1))
    prm = declaration.parameter(name)
    parts = rng.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        lo, hi, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise DesignParameterError(f"--vary {text!r} must be NAME=LO:HI:N with numbers LO, HI and an integer N") from None
    if n < 1 or not (np.isfinite(lo) and np.isfinite(hi)):
        raise DesignParameterError(f"--vary {text!r}: N must be >= 1 and LO, HI finite")
    if hi < lo:
        raise DesignParameterError(f"--vary {text!r}: LO must not exceed HI (a grid runs upwards)")
    if n == 1 and lo != hi:
        raise DesignParameterError(f"--vary {text!r}: one value (N = 1) needs LO = HI; give N >= 2 to span {lo:g}..{hi:g}, or --set {name}=VALUE")
    if n > 1 and lo == hi:
        raise DesignParameterError(f"--vary {text!r}: {n} values of one design (LO = HI); give HI > LO, or --set {name}={lo:g}")
    prm.check(lo)
    prm.check(hi)
    values = np.linspace(lo, hi, n)
    if prm.integer:
        values = np.unique(np.round(values))
    return name, values


MIN_DESIGNS_PER_THREAD = 8
"""A design map shares its designs between threads only where each gets at least this many."""


def design_map(declaration: MechanismDeclaration, vary: Sequence[tuple[str, np.ndarray]], indices: Sequence[str],
               base: Mapping[str, Any] | None = None, bounds: Sequence[tuple[float, float]] | None = None,
               counts: int | Sequence[int] = 20, settings: IndexSettings | None = None, progress: ProgressFactory | None = None,
               path: str | None = None, mode: str | None = None) -> xr.Dataset:
    """Global indices over the grid of design values ``vary`` (the other parameters at
    ``base``). ``path``: None takes the closed form at every design where it agrees with
    the closure from home (checked at each design's home pose, and at sample poses of the
    base design), the generic path elsewhere; ``"closed-form"`` or ``"generic"`` forces
    one (a forced closed form that disagrees leaves the design NaN, status 3).

    Every design is kept in the base design's home mode, or in ``mode`` (a signature; the
    generic path): each design's home in that mode is continued from the nearest design
    solved (``ModeHomes``); a design it does not continue to is status 4.

    The designs are shared between the cores (``codegen.threads``) in fixed consecutive
    blocks, one thread each; with ``mode`` they are solved in order on one."""
    settings = (settings or IndexSettings()).with_length(declaration)
    names = resolve_indices(indices)
    path = path_for_indices(path, names)
    base_design = declaration.resolve_design(base)
    grid = box_grid(declaration, bounds, counts, base_design)
    shape = tuple(v.size for _, v in vary)
    data = {n: np.full(shape, np.nan) for n in names}
    coverage = np.zeros(shape)
    status = np.zeros(shape, dtype=np.int8)
    used = np.full(shape, -1, dtype=np.int8)  # index path per design: 0 closed form, 1 generic
    notes: list[str] = []
    evaluators: dict[tuple, GlobalIndex] = {}
    samples = sample_poses(grid.points)
    # every design is kept in the base design's assembly and working mode (or the asked one)
    homes = None
    if mode is not None:
        if path == "closed-form":
            raise IndexSetupError(f"the closed form of {declaration.name} follows its home's branch; a design map in mode "
                                  f"{mode} takes the generic path")
        homes = ModeHomes(declaration, base_design, mode)
        path = "generic"
    reference = homes.reference if homes is not None else modes.reference_mode(Mechanism(declaration, base_design))
    if path != "generic" and "closed-form" in available_paths(declaration):
        base_path, note = choose_path(declaration, path, base_design, samples)  # the sample poses, once
        if note:
            notes.append(f"base design: {note}")
            if path is None:
                path = "generic"  # off branch inside the workspace: the whole map on the closure
    combos = list(itertools.product(*[range(s) for s in shape]))
    bar = progress(len(combos), f"{declaration.name} design map", "design") if progress else _NoBar()
    lock = threading.Lock()
    said: dict[tuple, tuple[str, bool]] = {}  # per design: its note, and whether it is always kept

    def one(idx: tuple) -> None:
        """Evaluate one design into the arrays (each design writes its own cells)."""
        design = dict(base_design)
        design.update({name: float(values[i]) for (name, values), i in zip(vary, idx)})
        design = declaration.resolve_design(design)
        try:
            chosen, note = choose_path(declaration, path, design)
        except IndexSetupError as exc:  # a forced closed form off the closure's branch
            status[idx] = 3
            said[idx] = (str(exc), True)
            return
        if note:
            said[idx] = (note, False)
        try:
            if homes is not None:
                homes.at(design)  # the asked mode continued to this design (ModeChangeError if it does not)
                home_agrees = True
            else:
                home_agrees = modes.home_in_mode(declaration, design, reference)
        except ModeChangeError:
            home_agrees = False
        except (InfeasibleDesignError, ClosureError):
            home_agrees = True  # cannot be assembled: the evaluation says so
        if not home_agrees:
            status[idx] = 4
            return
        model = index_model(declaration, design, settings, chosen)
        key = (tuple(sorted(model.structural_of().items())), chosen)
        with lock:
            if key not in evaluators:
                evaluators[key] = GlobalIndex(model, grid, names, gradient=False, reference=reference, homes=homes)
        used[idx] = PATHS.index(chosen)
        try:
            res = evaluators[key].evaluate(design)
        except ModeChangeError:
            status[idx] = 4
        except InfeasibleDesignError:
            status[idx] = 2
        else:
            for n, v in zip(names, res.values):
                data[n][idx] = v
            coverage[idx] = res.coverage

    def run(block: Sequence[tuple]) -> None:
        for idx in block:
            one(idx)
            with lock:
                bar.update(1)

    # designs in consecutive blocks, one thread each (its compiled calls on that thread
    # alone), so every thread evaluates a fixed sequence of designs: a generic path's warm
    # starts, and so its values, do not depend on how the threads interleave. An asked
    # mode continues each design's home from the nearest one solved so far: in order.
    workers = 1 if homes is not None else min(threads(), len(combos) // MIN_DESIGNS_PER_THREAD or 1)
    if workers == 1:
        run(combos)
    else:
        blocks = [combos[round(k * len(combos) / workers):round((k + 1) * len(combos) / workers)] for k in range(workers)]

        def run_alone(block: Sequence[tuple]) -> None:
            with thread_limit(1):
                run(block)

        with ThreadPoolExecutor(workers, thread_name_prefix="pardesign-design-map") as pool:
            for done in [pool.submit(run_alone, block) for block in blocks]:
                done.result()  # an error of a design is raised here, as in one thread
    for idx in combos:  # the notes in the designs' order, at most 10 besides the refusals
        if idx in said and (said[idx][1] or len(notes) < 10):
            notes.append(said[idx][0])
    mode_changes = int(np.sum(status == 4))
    bar.close()
    coords = {}
    for name, values in vary:
        prm = declaration.parameter(name)
        coords[name] = xr.Variable(name, values, {"units": prm.unit, "long_name": prm.doc})
    dims = [name for name, _ in vary]
    ds = xr.Dataset(coords=coords)
    for n in names:
        info = LOCAL_INDICES[n]
        ds[n] = xr.Variable(dims, data[n], {"long_name": f"workspace mean of {n}: {info.doc}",
                                            "units": index_unit(n, declaration.task), "better": info.better})
    ds["coverage"] = xr.Variable(dims, coverage, {"long_name": "feasible share of the workspace measure", "units": "1"})
    ds["design_status"] = xr.Variable(dims, status, {"flag_values": [0, 2, 3, 4], "flag_meanings":
                                                     "evaluated no_feasible_pose closed_form_off_branch assembly_mode_changes"})
    ds["index_path"] = xr.Variable(dims, used, {"long_name": "index path of the design", "flag_values": [-1, 0, 1],
                                                "flag_meanings": "none closed_form generic"})
    ds.attrs.update(_provenance())
    ds.attrs.update(_grid_attrs(grid, settings))
    ds.attrs.update({
        "kind": "design map", "mechanism": declaration.name, "source": declaration.source,
        "base_design": str({k: base_design[k] for k in base_design}),
        "indices": ", ".join(names),
        "path_notes": "; ".join(dict.fromkeys(notes)) or "none",
        "assembly_mode": reference.text, "assembly_mode_signs": "; ".join(reference.structure.describe()),
        "assembly_mode_from": "asked" if homes is not None else "home",
        "designs_in_another_mode": mode_changes,
    })
    return ds


def workspace_map(declaration: MechanismDeclaration, indices: Sequence[str], design: Mapping[str, Any] | None = None,
                  bounds: Sequence[tuple[float, float]] | None = None, counts: int | Sequence[int] = 40,
                  settings: IndexSettings | None = None, numeric: bool = False, path: str | None = None,
                  mode: str | None = None) -> xr.Dataset:
    """Local indices and feasibility reasons over a task grid of one design, every pose in
    the home's assembly mode (or in ``mode``, a signature: on the generic path, from a
    configuration in that mode at the home pose). With ``numeric``, also the reasons of the
    Pinocchio path (passive joint limits included), its type-I and type-II inverse
    condition numbers and the condition number of the task-space inertia (slower: pose by
    pose), and how many poses the two paths give different reasons (``path_disagreements``).
    ``path`` as in ``design_map``."""
    settings = (settings or IndexSettings()).with_length(declaration)
    names = resolve_indices(indices)
    path = path_for_indices(path, names)
    design = declaration.resolve_design(design)
    grid = box_grid(declaration, bounds, counts, design)
    samples = sample_poses(grid.points)
    mech = Mechanism(declaration, design)
    reference = modes.reference_mode(mech)
    home_q = None
    if mode is not None:  # another mode than the home's: the closed form has the home's branch only
        if path == "closed-form":
            raise IndexSetupError(f"the closed form of {declaration.name} follows its home's branch; a workspace map in mode "
                                  f"{mode} takes the generic path")
        signs = reference.structure.parse(mode)
        home_q = modes.configuration_in_mode(mech, reference, signs)
        reference = modes.ModeReference(reference.structure, signs)
        path = "generic"
    chosen, note = choose_path(declaration, path, design, samples)
    model = index_model(declaration, design, settings, chosen)
    f = model.local_function(names).map(grid.size)
    p = model.parameter_vector(design)
    if chosen == "generic":
        closure = GridClosure(model.twin, grid.size)
        closure.reference = reference
        q, closed = closure.solve_design(grid.points, grid.shape, declaration, design, home_q)
        values, reason = f(grid.points, p, q)
        reason = np.where(closed == Reason.FEASIBLE, np.asarray(reason).ravel(), closed)
    else:
        values, reason = f(grid.points, p)
        in_mode = ClosedFormModes(model, grid.size).in_mode(grid.points, p, design)
        reason = np.where(in_mode, np.asarray(reason).ravel(), int(Reason.OTHER_ASSEMBLY_MODE))
    values = np.asarray(values).reshape(len(names), *grid.shape)
    reason = np.asarray(reason).reshape(grid.shape).astype(np.int8)
    coords = {n: xr.Variable(n, a, {"units": u}) for n, a, u in zip(grid.names, grid.axes, grid.units)}
    ds = xr.Dataset(coords=coords)
    dims = list(grid.names)
    for n, v in zip(names, values):
        info = LOCAL_INDICES[n]
        v = np.where(reason == Reason.FEASIBLE, v, np.nan)
        ds[n] = xr.Variable(dims, v, {"long_name": info.doc, "units": index_unit(n, declaration.task), "better": info.better})
    ds["reason"] = xr.Variable(dims, reason, {
        "long_name": "feasibility of the pose", "flag_values": list(range(len(REASONS))),
        "flag_meanings": " ".join(r.replace(" ", "_") for r in REASONS),
    })
    ds["weight"] = xr.Variable(dims, grid.weights.reshape(grid.shape), {"long_name": "quadrature weight", "units": "task measure"})
    if numeric:
        measures: dict = {}
        reasons, _ = numeric_feasibility(mech, grid, settings.singular_tolerance, settings.characteristic_length, measures,
                                         (reference, home_q) if home_q is not None else None)
        ds["reason_numeric"] = xr.Variable(dims, reasons.reshape(grid.shape), dict(ds["reason"].attrs, long_name="feasibility, numeric closure"))
        differ = reason.ravel() != reasons
        kinds = collections.Counter((REASONS[a], REASONS[b]) for a, b in zip(reason.ravel()[differ], reasons[differ]))
        ds.attrs["path_disagreements"] = int(differ.sum())
        ds.attrs["path_disagreement_kinds"] = "; ".join(f"{chosen} {a}, Pinocchio {b}: {n}" for (a, b), n in sorted(kinds.items())) or "none"
        for key, label in (("type1_inverse_condition", "type-I (inverse kinematic)"), ("type2_inverse_condition", "type-II (direct kinematic)")):
            ds[key] = xr.Variable(dims, measures[key].reshape(grid.shape), {
                "long_name": f"{label} singularity measure: inverse condition number", "units": "1", "better": "higher",
                "plot_scale": "log"})
        ds["inertia_condition"] = xr.Variable(dims, measures["inertia_condition"].reshape(grid.shape), {
            "long_name": "condition number of the task-space inertia J^-T M J^-1 (generalised inertia ellipsoid)",
            "units": "1", "better": "lower"})
    ds.attrs.update(_provenance())
    ds.attrs.update(_grid_attrs(grid, settings))
    ds.attrs.update({"kind": "workspace map", "mechanism": declaration.name, "source": declaration.source,
                     "design": str(design), "indices": ", ".join(names), "index_path": chosen, "path_notes": note or "none",
                     "assembly_mode": reference.text, "assembly_mode_signs": "; ".join(reference.structure.describe()),
                     "assembly_mode_from": "asked" if mode is not None else "home"})
    return ds


FULL_COVERAGE = 1.0
"""Default ``min_coverage`` of ``best_point``: designs that reach the whole workspace."""


def best_point(ds: xr.Dataset, index: str, min_coverage: float = FULL_COVERAGE) -> dict[str, float] | None:
    """Coordinates and value of the best finite entry of ``index`` (by its ``better``);
    in a design map only among designs whose ``coverage`` (the feasible share of the
    workspace) is at least ``min_coverage``, and the coverage is given with it."""
    v = np.asarray(ds[index].values, dtype=float)
    coverage = ds["coverage"].transpose(*ds[index].dims).values if "coverage" in ds and set(ds["coverage"].dims) == set(ds[index].dims) else None
    if coverage is not None:
        v = np.where(coverage >= min_coverage, v, np.nan)
    if not np.isfinite(v).any():
        return None
    flat = np.nanargmax(v) if ds[index].attrs.get("better", "higher") == "higher" else np.nanargmin(v)
    idx = np.unravel_index(flat, v.shape)
    out = {str(d): float(ds[d].values[i]) for d, i in zip(ds[index].dims, idx)}
    out[index] = float(v[idx])
    if coverage is not None:
        out["coverage"] = float(coverage[idx])
    return out


class Progress(Protocol):
    """What a progress display offers (``pardesign.viz.progress.progress_bar``)."""

    def update(self, n: int) -> Any: ...

    def close(self) -> Any: ...


ProgressFactory = Callable[[int, str, str], Progress]
"""``(total, label, unit) -> Progress``: how long runs report their progress."""


class _NoBar:
    def update(self, n: int) -> None:
        pass

    def close(self) -> None:
        pass

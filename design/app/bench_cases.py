"""The benchmark cases of ``bench``: each a speed ratio against a baseline measured in the same run.

``global_index_case``: the global conditioning index (workspace mean of ``inv_kappa``)
with its exact design gradient over a task grid of at least 10,000 poses, one compiled
call, against the same index computed pose by pose through Pinocchio with numeric
closure (Gauss-Newton warm-started from the neighbouring pose, Jacobian by the split
formula, SVD), without any gradient. The baseline runs on a coarser grid of the same
box (``baseline_poses``) and is scaled to the full grid by its time per pose; both
timings are medians of repeated runs.

``dynamics_case``: see its docstring. Every case reports ``seconds``, its baseline and
their ``ratio``; absolute times vary between machines, ratios much less.
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import time
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import available_paths, index_model
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.workspace import box_grid, numeric_feasibility
from pardesign.model.kernel import Reason

from pardesign.app.bench_compare import SCHEMA


def median_time(fn, repeats: int) -> float:
    """Median wall time [s] of ``repeats`` calls of ``fn``."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def global_index_case(name: str, min_poses: int = 10_000, baseline_poses: int = 1_000, repeats: int = 15) -> dict[str, Any]:
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    n = decl.task.dim
    grid = box_grid(decl, counts=math.ceil(min_poses ** (1 / n)))
    model = index_model(decl, design)
    t0 = time.perf_counter()
    gi = GlobalIndex(model, grid, ["inv_kappa"], gradient=True)
    build = time.perf_counter() - t0
    p = model.parameter_vector(design)
    result = gi.evaluate_vector(p)
    fast = median_time(lambda: gi.evaluate_vector(p), repeats)

    coarse = box_grid(decl, counts=max(2, math.ceil(baseline_poses ** (1 / n))))
    mech = Mechanism(decl, design)

    def baseline() -> float:
        reasons, inv_kappa = numeric_feasibility(mech, coarse)
        ok = reasons == Reason.FEASIBLE
        return float(np.average(inv_kappa[ok], weights=coarse.weights[ok]))

    baseline_value = baseline()
    slow = median_time(baseline, max(1, repeats // 5))
    per_pose = slow / coarse.size
    return {
        "name": f"global_conditioning_with_gradient/{name}",
        "poses": grid.size,
        "native": gi.native,
        "build_seconds": build,
        "seconds": fast,
        "baseline": "pose-by-pose Pinocchio + numeric closure, index only",
        "baseline_poses": coarse.size,
        "baseline_seconds_per_pose": per_pose,
        "baseline_seconds_full_grid": per_pose * grid.size,
        "ratio": per_pose * grid.size / fast,
        "value": float(result.values[0]),
        "baseline_value_coarse_grid": baseline_value,
        "gradient": dict(zip(result.parameters, map(float, result.gradients[0]))) if result.gradients is not None else {},
    }


def generic_index_case(name: str, min_poses: int = 10_000, baseline_poses: int = 1_000, repeats: int = 9) -> dict[str, Any]:
    """The GCI with its exact gradient on the generic path (grid closure of the twin,
    warm-started from a design 1 % away, as an optimizer or a sweep steps), against the
    closed-form path and the Pinocchio pose-by-pose loop, all in this run."""
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    n = decl.task.dim
    grid = box_grid(decl, counts=math.ceil(min_poses ** (1 / n)))
    t0 = time.perf_counter()
    generic = GlobalIndex(index_model(decl, design, path="generic"), grid, ["inv_kappa"], gradient=True)
    build = time.perf_counter() - t0
    first = next(prm.name for prm in decl.continuous_parameters() if prm.unit in ("m", "rad"))
    nearby = decl.resolve_design(dict(design, **{first: design[first] * 1.01}))
    result = generic.evaluate(design)  # cold: continuation from home over the grid

    def alternate() -> None:  # every call a new design, warm-started from the last one
        generic.evaluate(nearby)
        generic.evaluate(design)

    fast = median_time(alternate, repeats) / 2
    closed = None
    if "closed-form" in available_paths(decl):
        cf = GlobalIndex(index_model(decl, design, path="closed-form"), grid, ["inv_kappa"], gradient=True)
        p = cf.model.parameter_vector(design)
        closed = median_time(lambda: cf.evaluate_vector(p), repeats)
        closed_value = float(cf.evaluate_vector(p).values[0])
    coarse = box_grid(decl, counts=max(2, math.ceil(baseline_poses ** (1 / n))))
    mech = Mechanism(decl, design)
    slow = median_time(lambda: numeric_feasibility(mech, coarse), max(1, repeats // 5))
    per_pose = slow / coarse.size
    out = {
        "name": f"generic_conditioning_with_gradient/{name}",
        "poses": grid.size, "native": generic.native, "build_seconds": build, "seconds": fast,
        "baseline": "pose-by-pose Pinocchio + numeric closure, index only",
        "baseline_poses": coarse.size, "baseline_seconds_per_pose": per_pose, "baseline_seconds_full_grid": per_pose * grid.size,
        "ratio": per_pose * grid.size / fast, "value": float(result.values[0]),
    }
    if closed is not None:
        out.update({"closed_form_seconds": closed, "generic_over_closed_form": fast / closed,
                    "closed_form_value": closed_value})
    return out


LINK_STIFFNESS_CASES = {"puu3": "link_stiffness_min_translation", "spm_coaxial": "link_stiffness_min_rotation"}
"""The link-compliant stiffness benchmark: the 3-PUU's struts (straight beams) and the coaxial SPM's curved links."""


def link_stiffness_case(name: str, min_poses: int = 1000, baseline_poses: int = 64, repeats: int = 7) -> dict[str, Any]:
    """The workspace mean of a link-compliant stiffness index (the VJM on the twin) with
    its exact design gradient over >= ``min_poses`` poses, compiled, warm-started from a
    design 1 % away, against the numpy VJM pose loop (Pinocchio closure from the
    neighbouring pose, ``vjm_compliance``, principal stiffnesses; no gradient) on a
    coarser grid of the same box, scaled by its time per pose."""
    from pardesign.analysis import stiffness
    from pardesign.kinematics import closure

    decl = mechanisms.get(name)
    index = LINK_STIFFNESS_CASES[name]
    design = decl.resolve_design()
    n = decl.task.dim
    grid = box_grid(decl, counts=math.ceil(min_poses ** (1 / n)))
    t0 = time.perf_counter()
    gi = GlobalIndex(index_model(decl, design, path="generic"), grid, [index], gradient=True)
    first = next(prm.name for prm in decl.continuous_parameters() if prm.unit in ("m", "rad"))
    nearby = decl.resolve_design(dict(design, **{first: design[first] * 1.01}))
    result = gi.evaluate(design)
    build = time.perf_counter() - t0

    def alternate() -> None:
        gi.evaluate(nearby)
        gi.evaluate(design)

    fast = median_time(alternate, repeats) / 2
    coarse = box_grid(decl, counts=max(2, math.ceil(baseline_poses ** (1 / n))))
    mech = Mechanism(decl, design)

    def loop() -> None:
        q, last = None, None
        for x in coarse.points.T:  # each pose continued from the previous one
            q = closure.inverse_kinematics(mech, x, q_start=q, x_start=last).q
            last = x
            report = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, q), decl.task)
            float(report.rotational.min() if index.endswith("rotation") else report.translational.min())

    slow = median_time(loop, max(1, repeats // 3))
    per_pose = slow / coarse.size
    return {
        "name": f"link_stiffness_with_gradient/{name}", "index": index,
        "poses": grid.size, "native": gi.native, "build_seconds": build, "seconds": fast,
        "baseline": "pose-by-pose Pinocchio closure + numpy VJM, index only", "baseline_poses": coarse.size,
        "baseline_seconds_per_pose": per_pose, "ratio": per_pose * grid.size / fast, "value": float(result.values[0]),
    }


def dynamics_case(name: str, trajectory: str, samples: int = 1000, repeats: int = 10) -> dict[str, Any]:
    """Full closed-chain inverse dynamics of a trajectory (closure, motion, forces): one
    compiled call (twin, Kane's equations, closure by Newton from the configurations of a
    design 1 % different, as in an optimizer step) against the Pinocchio loop (numeric
    closure along the path, RNEA, multipliers) in the same run."""
    import casadi as ca

    from pardesign.model.casadi_twin import CasadiTwin
    from pardesign.codegen import compiled
    from pardesign.analysis.dynamics import inverse_dynamics
    from pardesign.analysis.dynamics_twin import DynamicsTwin
    from pardesign.analysis.trajectories import builtin

    decl = mechanisms.get(name)
    design = decl.resolve_design()
    traj = builtin(trajectory, name, samples)
    mech = Mechanism(decl, design)
    t0 = time.perf_counter()
    reference = inverse_dynamics(mech, traj)
    slow = time.perf_counter() - t0
    first_length = next(p.name for p in decl.parameters if p.unit == "m")
    nearby = dict(design, **{first_length: design[first_length] * 1.01})
    guess = inverse_dynamics(Mechanism(decl, nearby), traj).motion.q
    dyn = DynamicsTwin(CasadiTwin(decl))
    t0 = time.perf_counter()
    fn, native = compiled(dyn.inverse_dynamics_function.map(traj.size))
    build = time.perf_counter() - t0
    args = [ca.DM(traj.x.T), ca.DM(traj.xd.T), ca.DM(traj.xdd.T), ca.DM(guess.T), ca.DM(dyn.twin.parameter_vector(design))]
    out = fn(*args)
    fast = median_time(lambda: fn(*args), repeats)
    tau = np.asarray(out[0]).T
    return {
        "name": f"closed_chain_inverse_dynamics/{name}/{trajectory}",
        "samples": traj.size, "native": native, "build_seconds": build, "seconds": fast,
        "baseline": "Pinocchio loop: numeric closure along the path, RNEA, multipliers",
        "baseline_seconds": slow, "ratio": slow / fast,
        "max_relative_difference": float(np.abs(tau - reference.tau).max() / np.abs(reference.tau).max()),
        "max_closure_residual": float(np.asarray(out[2]).max()),
    }


def trajectory_constraint_case(name: str = "ankle_uprs", trajectory: str = "ankle_gait", samples: int = 1000,
                               repeats: int = 7) -> dict[str, Any]:
    """A trajectory constraint of ``optimize`` with its exact design gradient (the actuator
    forces and powers at every sample, closed along the path from the last design's
    solution, derivatives through the closure), each call at a design 1 % from the last,
    against the compiled closed-chain inverse dynamics value alone (``dynamics_case``'s
    function, closure from the nearby design's configurations) in the same run. The
    ratio here is constraint time / inverse-dynamics time (the issue's bound: 3)."""
    import casadi as ca

    from pardesign.analysis.dynamics import inverse_dynamics
    from pardesign.analysis.dynamics_twin import DynamicsTwin
    from pardesign.analysis.trajectories import builtin
    from pardesign.codegen import compiled
    from pardesign.model.casadi_twin import twin_of
    from pardesign.synthesis.trajectory_constraints import TrajectoryFunctions

    decl = mechanisms.get(name)
    design = decl.resolve_design()
    traj = builtin(trajectory, name, samples)
    first_length = next(p.name for p in decl.parameters if p.unit == "m")
    nearby = decl.resolve_design(dict(design, **{first_length: design[first_length] * 1.01}))
    model = index_model(decl, design, path="generic")
    t0 = time.perf_counter()
    tf = TrajectoryFunctions(model, traj, native=True, power=False)  # a peak-force constraint
    p, p_near = model.parameter_vector(design), model.parameter_vector(nearby)
    tf.evaluate(decl, design, p)
    build = time.perf_counter() - t0

    def constraint() -> None:
        tf.evaluate(decl, nearby, p_near)
        tf.evaluate(decl, design, p)

    with_gradient = median_time(constraint, repeats) / 2
    dyn = DynamicsTwin(twin_of(decl))
    fn, _ = compiled(dyn.inverse_dynamics_function.map(traj.size))
    guess = inverse_dynamics(Mechanism(decl, nearby), traj).motion.q
    args = [ca.DM(traj.x.T), ca.DM(traj.xd.T), ca.DM(traj.xdd.T), ca.DM(guess.T), ca.DM(p)]
    fn(*args)
    value_only = median_time(lambda: fn(*args), repeats)
    outs, _, closed = tf.evaluate(decl, design, p)
    reference = inverse_dynamics(Mechanism(decl, design), traj).tau
    return {
        "name": f"trajectory_constraint_with_gradient/{name}/{trajectory}", "samples": traj.size, "build_seconds": build,
        "seconds": with_gradient, "baseline": "compiled closed-chain inverse dynamics, values only",
        "baseline_seconds": value_only, "ratio": value_only / with_gradient, "time_over_inverse_dynamics": with_gradient / value_only,
        "value": float(np.abs(outs[: tf.na]).max()), "closed_samples": int(closed.sum()),
        "max_relative_difference": float(np.abs(outs[: tf.na].T - reference).max() / np.abs(reference).max()),
    }


def closure_case(name: str = "ankle_uprs", poses: int = 200, repeats: int = 5) -> dict[str, Any]:
    """Inverse kinematics of a pose path: the compiled CasADi rootfinder (fast_newton,
    warm start from the previous design's solutions) against Pinocchio Gauss-Newton."""
    import casadi as ca

    from pardesign.kinematics import closure
    from pardesign.kinematics.symbolic_closure import inverse_kinematics_function
    from pardesign.model.casadi_twin import CasadiTwin
    from pardesign.codegen import compiled

    decl = mechanisms.get(name)
    mech = Mechanism(decl)
    grid = box_grid(decl, counts=math.ceil(poses ** (1 / decl.task.dim)))
    path = grid.points.T
    t0 = time.perf_counter()
    res = closure.inverse_kinematics_path(mech, path)
    slow = time.perf_counter() - t0
    q = np.array([r.q for r in res]).T
    twin = CasadiTwin(decl)
    fn, native = compiled(inverse_kinematics_function(twin).map(path.shape[0]))
    args = [ca.DM(path.T), ca.DM(twin.parameter_vector(mech.design)), ca.DM(q)]
    out = fn(*args)
    fast = median_time(lambda: fn(*args), repeats)
    return {"name": f"closure/{name}", "poses": path.shape[0], "native": native, "seconds": fast,
            "baseline": "Pinocchio Gauss-Newton along the path", "baseline_seconds": slow, "ratio": slow / fast,
            "value": float(np.abs(np.asarray(out[0]) - q).max())}


def stiffness_case(name: str = "spm_coaxial", repeats: int = 5) -> dict[str, Any]:
    """VJM against MSA on the same elastic model (their agreement is the value)."""
    from pardesign.kinematics import closure
    from pardesign.analysis import stiffness

    mech = Mechanism(mechanisms.get(name))
    q = closure.inverse_kinematics(mech, mech.home_pose()).q
    Cv, Cm = stiffness.vjm_compliance(mech, q), stiffness.msa_compliance(mech, q)
    fast = median_time(lambda: stiffness.vjm_compliance(mech, q), repeats)
    slow = median_time(lambda: stiffness.msa_compliance(mech, q), repeats)
    return {"name": f"stiffness/{name}", "native": False, "seconds": fast, "baseline": "matrix structural analysis",
            "baseline_seconds": slow, "ratio": slow / fast, "value": float(np.abs(Cv).max()),
            "vjm_msa_relative_difference": float(np.abs(Cv - Cm).max() / np.abs(Cv).max())}


CERTIFY_CASES: tuple[tuple[str, float, float], ...] = (("fivebar", 0.01, 10.0), ("agile_eye", 0.01, 120.0))
"""The certification cases: mechanism, precision, the issue's target [s] (a 2-DOF workspace
on the generic path, the Agile Eye's 3-DOF one on the closed form)."""


def certify_case(name: str, precision: float, target: float, smoke: bool = False) -> dict[str, Any]:
    """``certify`` of the default design over the prescribed workspace, against a grid map
    of the same box on the same path at the paving's finest resolution (one cell per
    precision along each side, at most 100 per side): the ratio says how many such maps
    one certificate costs."""
    from pardesign.analysis.certify import certify
    from pardesign.analysis.maps import workspace_map

    decl = mechanisms.get(name)
    precision = 0.25 if smoke else precision
    paving = certify(decl, None, None, precision=precision)
    summary = paving.summary()
    counts = min(100, int(round(1 / precision)))
    t0 = time.perf_counter()
    workspace_map(decl, ["inv_kappa"], None, None, counts, path=paving.path)
    grid = time.perf_counter() - t0
    return {"name": f"certify/{name}", "native": False, "seconds": paving.seconds, "path": paving.path,
            "precision": precision, "boxes": sum(summary["boxes"].values()), "evaluations": summary["evaluations"],
            "proved_share": summary["volume_shares"]["proved"], "target_seconds": target,
            "within_target": bool(paving.seconds <= target), "baseline": f"a {counts}^{decl.task.dim} grid map on the same path",
            "baseline_seconds": grid, "ratio": grid / paving.seconds}


OPTIMIZATION_CASES = {
    "ankle_uprs": [("r", 0.04, 0.08), ("L", 0.08, 0.12)],
    "puu3": [("R", 0.3, 0.8), ("phi", 0.3, 1.4)],
    "ups3s": [("l", 0.5, 1.0), ("l1", 0.15, 0.4)],
    "agile_eye": [("alpha1", 1.2, 1.9), ("alpha2", 1.2, 1.9)],
}
"""Two design variables of each source mechanism for the optimizer against a grid search."""


def optimization_case(name: str, min_poses: int = 8000, repeats: int = 5) -> dict[str, Any]:
    """One IPOPT start (GCI, exact gradients, constraint screening) against a 21 x 21 grid
    search over the same variables with the same compiled per-pose function (values
    only for the grid: it needs no derivatives), on a workspace grid of at least
    ``min_poses`` poses (20^3 for the 3-D tasks, 90^2 for the ankle); both built and warm
    before timing."""
    from pardesign.synthesis import optimization as opt

    decl = mechanisms.get(name)
    counts = math.ceil(min_poses ** (1 / decl.task.dim) - 1e-9)
    problem = opt.Problem(decl, "inv_kappa", OPTIMIZATION_CASES[name], counts=counts)
    fn, values_only = opt.GridFunctions(problem), opt.GridFunctions(problem, gradient=False)

    def ipopt() -> Any:
        fn._cache = None  # every run evaluates from scratch
        return opt.solve_ipopt(problem, fn=fn)

    best = ipopt()
    fast = median_time(ipopt, repeats)
    t0 = time.perf_counter()
    grid = opt.solve_grid(problem, 21, values_only)
    slow = time.perf_counter() - t0
    return {"name": f"optimization/{name}_gci", "native": True, "poses": fn.grid.size, "seconds": fast, "baseline": "21 x 21 grid search",
            "baseline_seconds": slow, "ratio": slow / fast, "value": best.objective, "grid_value": grid.objective,
            "at_least_as_good_as_the_grid": bool(best.objective >= grid.objective - 1e-9),
            "evaluations": best.evaluations, "grid_evaluations": grid.evaluations, "screening_rounds": best.screening_rounds}


def optimize_against_map_case(name: str = "agile_eye", min_poses: int = 10_000) -> dict[str, Any]:
    """The whole ``optimize`` solve (multistart, 4 starts, screening, the numeric check of
    the optimum) over >= ``min_poses`` poses and two variables, against one design map of
    21 x 21 designs over the same workspace, each from its own model build (compiled
    code already in the cache, as on a second run)."""
    from pardesign.analysis.maps import design_map
    from pardesign.synthesis import optimization as opt

    decl = mechanisms.get(name)
    counts = math.ceil(min_poses ** (1 / decl.task.dim))
    vary = OPTIMIZATION_CASES[name]
    axes = [(n, np.linspace(lo, hi, 21)) for n, lo, hi in vary]

    def optimize() -> Any:
        problem = opt.Problem(decl, "inv_kappa", vary, counts=counts)
        return opt.solve(problem, "multistart", starts=4)

    def mapping() -> Any:
        return design_map(decl, axes, ["inv_kappa"], counts=counts)

    optimize(), mapping()  # compile once (the cache), as a user's second run
    t0 = time.perf_counter()
    result = optimize()
    fast = time.perf_counter() - t0
    t0 = time.perf_counter()
    ds = mapping()
    slow = time.perf_counter() - t0
    best_map = float(np.nanmax(np.where(ds["coverage"] > 1 - 1e-9, ds["inv_kappa"], np.nan)))
    return {"name": f"optimize_against_design_map/{name}_gci", "native": True, "poses": counts ** decl.task.dim,
            "seconds": fast, "baseline": "one 21 x 21 design map", "baseline_seconds": slow, "ratio": slow / fast,
            "value": result.objective, "map_best_value": best_map, "feasible": result.feasible}


PEERS = "benchmarks/peers"
"""Where a checkout keeps the hand-written peers (not installed with the package)."""


def _peer_module(name: str) -> Any:
    """A peer module of the checkout's ``benchmarks/peers`` (``FileNotFoundError`` if the
    package is not run from a checkout)."""
    import importlib.util
    from pathlib import Path

    import pardesign

    path = Path(pardesign.__file__).resolve().parents[1] / PEERS / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"pardesign_peer_{name}", path)
    if spec is None or spec.loader is None or not path.is_file():
        raise FileNotFoundError(f"no {PEERS}/{name}.py next to the package (run from a checkout of the repository)")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def value_peers_case(min_poses: int = 10_000, repeats: int = 15) -> dict[str, Any]:
    """The Agile Eye's compiled value path (``inv_kappa`` mean, no gradient, one thread)
    against the hand-written C loop of ``benchmarks/peers`` (its fast variant, compiled
    with the toolkit's flags, one thread): ``ratio`` = C time / toolkit time (1: as fast
    as hand C). Also the careful C variant and the numpy peer, and the largest relative
    difference of the peers' values from the toolkit's. ``{"skipped": why}`` where the
    peers cannot be built (no checkout, no C compiler)."""
    from pardesign.codegen import thread_limit

    try:
        c_peer, numpy_peer = _peer_module("agile_eye"), _peer_module("agile_eye_numpy")
        fast, careful = c_peer.build(variant="fast"), c_peer.build(variant="careful")
    except (FileNotFoundError, RuntimeError) as exc:  # the peer's NoCompilerError is a RuntimeError
        return {"name": "value_path_against_hand_c/agile_eye", "skipped": str(exc)}
    decl = mechanisms.get("agile_eye")
    design = decl.resolve_design()
    grid = box_grid(decl, counts=math.ceil(min_poses ** (1 / decl.task.dim)), design=design)
    model = index_model(decl, design, path="closed-form")
    gi = GlobalIndex(model, grid, ["inv_kappa"], gradient=False)
    p = model.parameter_vector(design)
    value = float(gi.evaluate_vector(p).values[0])
    peers = {"c_fast": lambda: fast(design, grid.points, grid.weights), "c_careful": lambda: careful(design, grid.points, grid.weights),
             "numpy": lambda: numpy_peer.gci(design, grid.points, grid.weights)}
    with thread_limit(1):
        seconds = min(median_time(lambda: gi.evaluate_vector(p), repeats) for _ in range(2))
    times = {k: min(median_time(f, repeats if k != "numpy" else max(1, repeats // 5)) for _ in range(2)) for k, f in peers.items()}
    difference = max(abs(float(f()) - value) / abs(value) for f in peers.values())
    return {"name": "value_path_against_hand_c/agile_eye", "native": gi.native, "poses": grid.size, "threads": 1,
            "seconds": seconds, "baseline": "the hand-written C loop (fast variant, the toolkit's compiler flags), one thread",
            "baseline_seconds": times["c_fast"], "ratio": times["c_fast"] / seconds,
            "peer_seconds": times, "max_relative_difference": difference, "value": value}


def design_map_threads_case(name: str = "agile_eye", min_poses: int = 10_000, size: int = 21) -> dict[str, Any]:
    """One ``size`` x ``size`` design map over >= ``min_poses`` poses with every core this
    process may use (``codegen.threads``) against the same map on one thread, in this
    process (compiled code already in the cache)."""
    from pardesign.analysis.maps import design_map
    from pardesign.codegen import thread_limit, threads

    decl = mechanisms.get(name)
    counts = math.ceil(min_poses ** (1 / decl.task.dim))
    axes = [(n, np.linspace(lo, hi, size)) for n, lo, hi in OPTIMIZATION_CASES[name]]

    def mapping() -> Any:
        return design_map(decl, axes, ["inv_kappa"], counts=counts)

    mapping()  # the models and compiled code, once
    with thread_limit(1):
        t0 = time.perf_counter()
        one = mapping()
        slow = time.perf_counter() - t0
    t0 = time.perf_counter()
    many = mapping()
    fast = time.perf_counter() - t0
    difference = float(np.nanmax(np.abs(many["inv_kappa"].values - one["inv_kappa"].values)))
    return {"name": f"design_map_threads/{name}", "native": True, "poses": counts ** decl.task.dim, "designs": size * size,
            "threads": threads(), "seconds": fast, "baseline": "the same design map on one thread", "baseline_seconds": slow,
            "ratio": slow / fast, "max_difference": difference, "value": float(np.nanmean(many["inv_kappa"].values))}


def million_poses_case(name: str = "agile_eye", poses: int = 1_000_000, repeats: int = 3) -> dict[str, Any]:
    """Building the grid and the global index (with its gradient) over >= ``poses`` poses
    against one call of it (compiled code already in the cache), and the process's peak
    memory after both."""
    import resource

    decl = mechanisms.get(name)
    design = decl.resolve_design()
    model = index_model(decl, design)
    GlobalIndex(model, box_grid(decl, counts=4, design=design), ["inv_kappa"], gradient=True).evaluate(design)  # compiled once
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t0 = time.perf_counter()
    grid = box_grid(decl, counts=math.ceil(poses ** (1 / decl.task.dim)), design=design)
    gi = GlobalIndex(model, grid, ["inv_kappa"], gradient=True)
    setup = time.perf_counter() - t0
    p = model.parameter_vector(design)
    result = gi.evaluate_vector(p)
    call = median_time(lambda: gi.evaluate_vector(p), repeats)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # [MB] on Linux (kB there)
    return {"name": f"million_poses_setup/{name}", "native": gi.native, "poses": grid.size, "seconds": setup,
            "baseline": "one call of the global index with its gradient", "baseline_seconds": call, "ratio": call / setup,
            "peak_memory_mb": peak, "peak_memory_before_mb": before, "value": float(result.values[0])}


def machine() -> dict[str, Any]:
    return {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(), "system": platform.system()}


_THUNKS: dict[str, Any] = {}
"""The last run's cases by name, each a call that measures it again (``remeasure``)."""


def run(names: list[str] | None = None, quick: bool = False, sweep: bool = False, generic: bool = False,
        smoke: bool = False, certify: bool = False) -> dict[str, Any]:
    """The suite's cases for ``names``: ``quick`` with fewer repeats and a smaller baseline;
    ``smoke`` (``PARDESIGN_SMOKE=1``, implies quick) on grids of about a hundred poses, one
    repeat each: it runs every case's code, and its ratios say nothing about speed."""
    names = names or [mechanisms.DEFAULT_MECHANISM]
    quick = quick or smoke
    kwargs: dict[str, int] = {"min_poses": 100, "baseline_poses": 20, "repeats": 1} if smoke else (
        {"baseline_poses": 200, "repeats": 5} if quick else {})
    few = 1 if smoke else 3  # repeats of the quick suite's other cases
    thunks: list[Any] = [lambda n=n: global_index_case(n, **kwargs) for n in names if "closed-form" in available_paths(mechanisms.get(n))]
    if generic:
        thunks += [lambda n=n: generic_index_case(n, **kwargs) for n in names]
        thunks += [lambda n=n: link_stiffness_case(n, **({"min_poses": 27, "baseline_poses": 8, "repeats": 1} if smoke else {"repeats": 3 if quick else 7}))
                   for n in names if n in LINK_STIFFNESS_CASES]
        if "ankle_uprs" in names:
            thunks.append(lambda: trajectory_constraint_case(samples=31 if smoke else 1000, repeats=1 if smoke else (3 if quick else 7)))
    for n in names:
        trajectory = DYNAMICS_TRAJECTORY.get(n)
        if trajectory:
            thunks.append(lambda n=n, t=trajectory: dynamics_case(n, t, **({"samples": 31, "repeats": 1} if smoke else {"repeats": 3 if quick else 10})))
    if not quick or "agile_eye" in names:  # the hand-written peers: the Agile Eye's value path
        thunks.append(lambda: value_peers_case(**({"min_poses": 100, "repeats": 1} if smoke else {"repeats": few if quick else 15})))
    thunks += [lambda: closure_case(poses=20 if smoke else 200, repeats=1 if smoke else (3 if quick else 10)),
               lambda: stiffness_case(repeats=1 if smoke else 5)]
    thunks += [lambda n=n: optimization_case(n, **({"min_poses": 100, "repeats": 1} if smoke else {"repeats": few if quick else 5}))
               for n in (OPTIMIZATION_CASES if not quick else names) if n in OPTIMIZATION_CASES]
    if not quick:
        thunks += [optimize_against_map_case, design_map_threads_case, million_poses_case]
    if sweep:
        thunks.append(lambda: sweep_case(size=4, counts=4) if smoke else sweep_case())
    if certify:
        thunks += [lambda c=c: certify_case(c[0], c[1], c[2], smoke) for c in CERTIFY_CASES]
    cases, skipped = [], []
    _THUNKS.clear()
    for thunk in thunks:
        case = thunk()
        if "skipped" in case:  # a peer that cannot be built here: said, not measured
            skipped.append(f"{case['name']}: {case['skipped']}")
            continue
        _THUNKS[case["name"]] = thunk
        cases.append(case)
    return {"schema": SCHEMA, "machine": machine(), "quick": quick, **({"smoke": True} if smoke else {}), "cases": cases,
            **({"skipped": skipped} if skipped else {})}


def remeasure(name: str) -> dict[str, Any]:
    """Measure a case of the last ``run`` again (a suspected regression under noise)."""
    return _THUNKS[name]()


# Regression thresholds of ``compare`` (documented in the README):


DYNAMICS_TRAJECTORY = {"ankle_uprs": "ankle_gait", "ups3s": "staicu_general", "puu3": "puu3_circle"}


def sweep_case(workers: tuple[int, ...] = (1, 2), size: int = 24, counts: int = 22) -> dict[str, Any]:
    """Throughput of a Dask sweep with one and with two local worker processes (compute
    time after the workers are warm: imports, models and compiled code)."""
    import shutil
    import tempfile
    from pathlib import Path

    from pardesign.synthesis.sweeps import run_sweep

    vary = [("l", np.linspace(0.6, 0.9, size)), ("l1", np.linspace(0.2, 0.3, size))]
    out: dict[str, Any] = {"name": "dask_sweep_throughput/ups3s", "designs": size * size, "poses": counts**3}
    tmp = Path(tempfile.mkdtemp())
    try:
        run_sweep(mechanisms.get("ups3s"), vary[:1] + [("l1", np.array([0.25]))], ["inv_kappa_acceleration"], tmp / "warm.zarr", counts=counts, workers=1)
        for w in workers:
            res = run_sweep(mechanisms.get("ups3s"), vary, ["inv_kappa_acceleration"], tmp / f"w{w}.zarr", counts=counts, workers=w)
            out[f"seconds_{w}_workers"] = res["compute_seconds"]
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out["seconds"] = out[f"seconds_{workers[-1]}_workers"]
    out["baseline"] = f"the same sweep on {workers[0]} worker"
    out["ratio"] = out[f"seconds_{workers[0]}_workers"] / out["seconds"]
    out["native"] = True
    return out

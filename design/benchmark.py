"""Speed benchmarks, reported as ratios against a baseline measured in the same run.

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

import mechanisms
from design.global_indices import GlobalIndex
from design.indices import index_model
from design.mechanism import Mechanism
from design.workspace import box_grid, numeric_feasibility

SCHEMA = "pardesign-bench/1"


def _median_time(fn, repeats: int) -> float:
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
    fast = _median_time(lambda: gi.evaluate_vector(p), repeats)

    coarse = box_grid(decl, counts=max(2, math.ceil(baseline_poses ** (1 / n))))
    mech = Mechanism(decl, design)

    def baseline() -> float:
        reasons, inv_kappa = numeric_feasibility(mech, coarse)
        ok = reasons == 0
        return float(np.average(inv_kappa[ok], weights=coarse.weights[ok]))

    baseline_value = baseline()
    slow = _median_time(baseline, max(1, repeats // 5))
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
        "gradient": dict(zip(result.parameters, map(float, result.gradients[0]))),
    }


def dynamics_case(name: str, trajectory: str, samples: int = 1000, repeats: int = 10) -> dict[str, Any]:
    """Full closed-chain inverse dynamics of a trajectory (closure, motion, forces): one
    compiled call (twin, Kane's equations, closure by Newton from the configurations of a
    design 1 % different, as in an optimizer step) against the Pinocchio loop (numeric
    closure along the path, RNEA, multipliers) in the same run."""
    import casadi as ca

    from design.casadi_twin import CasadiTwin
    from design.codegen import compiled
    from design.dynamics import inverse_dynamics
    from design.dynamics_twin import DynamicsTwin
    from design.trajectories import builtin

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
    fast = _median_time(lambda: fn(*args), repeats)
    tau = np.asarray(out[0]).T
    return {
        "name": f"closed_chain_inverse_dynamics/{name}/{trajectory}",
        "samples": traj.size, "native": native, "build_seconds": build, "seconds": fast,
        "baseline": "Pinocchio loop: numeric closure along the path, RNEA, multipliers",
        "baseline_seconds": slow, "ratio": slow / fast,
        "max_relative_difference": float(np.abs(tau - reference.tau).max() / np.abs(reference.tau).max()),
        "max_closure_residual": float(np.asarray(out[2]).max()),
    }


def machine() -> dict[str, Any]:
    return {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(), "system": platform.system()}


def run(names: list[str] | None = None, quick: bool = False) -> dict[str, Any]:
    names = names or [mechanisms.DEFAULT_MECHANISM]
    kwargs = {"baseline_poses": 200, "repeats": 5} if quick else {}
    cases = [global_index_case(n, **kwargs) for n in names]
    for n in names:
        trajectory = DYNAMICS_TRAJECTORY.get(n)
        if trajectory:
            cases.append(dynamics_case(n, trajectory, repeats=3 if quick else 10))
    return {"schema": SCHEMA, "machine": machine(), "quick": quick, "cases": cases}


DYNAMICS_TRAJECTORY = {"ankle_uprs": "ankle_gait", "ups3s": "staicu_general", "puu3": "puu3_circle"}

"""Speed benchmarks, reported as ratios against a baseline measured in the same run.

``global_index_case``: the global conditioning index (workspace mean of ``inv_kappa``)
with its exact design gradient over a task grid of at least 10,000 poses, one compiled
call, against the same index computed pose by pose through Pinocchio with numeric
closure (Gauss-Newton warm-started from the neighbouring pose, Jacobian by the split
formula, SVD), without any gradient. The baseline runs on a coarser grid of the same
box (``baseline_poses``) and is scaled to the full grid by its time per pose; both
timings are medians of repeated runs.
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


def machine() -> dict[str, Any]:
    return {"python": platform.python_version(), "machine": platform.machine(), "cpus": os.cpu_count(), "system": platform.system()}


def run(names: list[str] | None = None, quick: bool = False) -> dict[str, Any]:
    names = names or [mechanisms.DEFAULT_MECHANISM]
    kwargs = {"baseline_poses": 200, "repeats": 5} if quick else {}
    return {"schema": SCHEMA, "machine": machine(), "quick": quick, "cases": [global_index_case(n, **kwargs) for n in names]}

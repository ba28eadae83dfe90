"""Type-I and type-II singularity measures (Pinocchio path) on a workspace section of each source mechanism.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.maps import workspace_map
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.model.kernel import Reason
from pardesign.viz.plots import plot_map

DEG = math.pi / 180


SINGULARITY_SECTIONS = {
    "ankle_uprs": ([(-75 * DEG, 75 * DEG), (-75 * DEG, 75 * DEG)], [40, 40]),
    "puu3": ([(-1.0, 1.0), (-0.01, 0.01), (-2.4, 0.0)], [41, 1, 48]),
    "ups3s": ([(-60 * DEG, 60 * DEG), (-60 * DEG, 60 * DEG), (-0.5 * DEG, 0.5 * DEG)], [40, 40, 1]),
    "spm_coaxial": ([(-90 * DEG, 180 * DEG), (-90 * DEG, 90 * DEG), (-0.5 * DEG, 0.5 * DEG)], [40, 40, 1]),
}


def singularities(out: Path, reduced: bool = False) -> dict[str, Any]:
    """Type-I and type-II singularity measures (numeric path) on a section of each
    source mechanism's workspace, and how much of it is reachable."""
    summary: dict[str, Any] = {}
    for name, (box, counts) in SINGULARITY_SECTIONS.items():
        counts = [max(1, c // 4) for c in counts] if reduced else counts
        decl = mechanisms.get(name)
        ds = workspace_map(decl, ["inv_kappa"], None, box, counts, numeric=True)
        if name == "puu3":
            ds = ds.transpose("x", "z", "y")
        write_store(ds, out / f"singularities_{name}.nc")
        fig = ds.assign_attrs(indices="type1_inverse_condition, type2_inverse_condition")
        plot_map(fig, out / f"singularities_{name}.png", f"{name}: singularity measures (numeric path, log scale) on a workspace section",
                 reason_variable="reason_numeric")
        r = ds["reason_numeric"].values
        summary[name] = {
            "closed_share": float(np.mean(r != Reason.UNREACHABLE)), "singular_share": float(np.mean(r == Reason.SINGULAR)),
            "joint_limit_share": float(np.mean(r == 2)),
            "type1_min": float(np.nanmin(ds["type1_inverse_condition"].values)),
            "type2_min": float(np.nanmin(ds["type2_inverse_condition"].values)),
            # feasible in both paths, or infeasible in both (the fast path sees no passive limits)
            "fast_and_numeric_feasibility_agree": float(np.mean(((ds["reason"].values == Reason.FEASIBLE) == (r == Reason.FEASIBLE))
                                                         | ((r == Reason.JOINT_LIMIT) & (ds["reason"].values == Reason.FEASIBLE)))),
        }
    write_json(summary, out / "singularities.json")
    return summary

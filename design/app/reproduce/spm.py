"""The coaxial SPM study: workspace and singularity maps for 3, 4 and 5 legs.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.indices import IndexSettings
from pardesign.analysis.maps import workspace_map
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.model.kernel import Reason
from pardesign.viz.plots import plot_map

DEG = math.pi / 180


def spm(out: Path, reduced: bool = False) -> dict[str, Any]:
    decl = mechanisms.get("spm_coaxial")
    c = 12 if reduced else 90
    box = [(-90 * DEG, 180 * DEG), (-90 * DEG, 90 * DEG), (-1 * DEG, 1 * DEG)]
    summary: dict[str, Any] = {}
    for legs in (3, 4, 5):
        ds = workspace_map(decl, ["inv_kappa"], {"legs": legs}, box, [c, c, 1], IndexSettings(singular_tolerance=1e-3))
        write_store(ds, out / f"spm_coaxial_{legs}legs_workspace.nc")
        plot_map(ds, out / f"spm_coaxial_{legs}legs_workspace.png",
                 f"coaxial SPM, {legs} legs: inv_kappa over roll, pitch (yaw = 0); black: singular")
        r = ds["reason"].values
        summary[f"{legs}_legs"] = {"feasible_share": float(np.mean(r == Reason.FEASIBLE)), "unreachable_share": float(np.mean(r == Reason.UNREACHABLE)),
                                   "singular_share": float(np.mean(r == Reason.SINGULAR)),
                                   "inv_kappa_max": float(np.nanmax(ds["inv_kappa"].values)) if (r == Reason.FEASIBLE).any() else None}
    write_json(summary, out / "spm_coaxial_workspace.json")
    return summary

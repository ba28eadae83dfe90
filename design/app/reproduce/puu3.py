"""The 3-PUU study: its stiffness and isotropy (Cn) maps (Fig. 6) and the low- against high-slope comparison of its Table 2.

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


def _puu3_fig6_design() -> dict[str, float]:
    phi = 72 * DEG
    return {"phi": phi, "R": 0.9 / math.tan(phi)}


def puu3(out: Path, reduced: bool = False) -> dict[str, Any]:
    decl = mechanisms.get("puu3")
    settings = IndexSettings(threshold_deflection=1e-4)
    c = 12 if reduced else 60
    # Fig. 6: a horizontal section of the workspace through the home depth (0.963 m)
    fig6 = _puu3_fig6_design()
    box = [(-0.4, 0.4), (-0.4, 0.4), (-0.97, -0.955)]
    ds = workspace_map(decl, ["min_force", "stiffness_isotropy"], fig6, box, [c, c, 1], settings)
    write_store(ds, out / "puu3_stiffness_map.nc")
    plot_map(ds, out / "puu3_stiffness_map.png",
             "3-PUU, slope 72 deg, |OV0| = 0.9 m: smallest force for a 0.1 mm deflection, and Cn (z = -0.9625 m)")
    feasible = ds["reason"].values == Reason.FEASIBLE
    fmin = ds["min_force"].values[feasible]
    cn = ds["stiffness_isotropy"].values[feasible]
    summary: dict[str, Any] = {"fig6": {"design": fig6, "threshold_deflection_m": 1e-4,
                                        "min_force_N": [float(fmin.min()), float(fmin.max())],
                                        "Cn": [float(cn.min()), float(cn.max())], "share_Cn_below_5": float(np.mean(cn < 5))}}
    # Table 2: low- and high-slope guides, Table 1's R, r, L, over one box that holds
    # both workspaces (the sliders run from the base plane, 0 <= q <= 1.2 m)
    big = [(-1.0, 1.0), (-1.0, 1.0), (-2.8, 0.0)]
    counts = [11, 11, 20] if reduced else [41, 41, 70]  # odd: the middle section is y = 0
    cell = float(np.prod([(hi - lo) / k for (lo, hi), k in zip(big, counts)]))
    table: dict[str, Any] = {}
    for label, phi in (("low_slope_30deg", 30 * DEG), ("high_slope_72deg", 72 * DEG)):
        ws = workspace_map(decl, ["stiffness_isotropy", "stiffness_min"], {"phi": phi}, big, counts, settings)
        write_store(ws, out / f"puu3_workspace_{label}.nc")
        middle = counts[1] // 2  # the section y = 0 (odd counts), drawn alone: the figure is of that section
        plot_map(ws.transpose("x", "z", "y").isel(y=slice(middle, middle + 1)), out / f"puu3_workspace_{label}.png",
                 f"3-PUU, slope {phi / DEG:.0f} deg (R = 0.5 m, r = 0.12 m, L = 0.85 m): section y = 0")
        ok = ws["reason"].values == Reason.FEASIBLE
        layer_ok = ok.any(axis=(0, 1))
        z = ws["z"].values
        kmin = np.where(ok, ws["stiffness_min"].values, np.nan)
        layer_k = np.nanmean(kmin[:, :, layer_ok], axis=(0, 1))  # mean per height, bottom first
        cn_ws = ws["stiffness_isotropy"].values[ok]
        table[label] = {
            "reachable_volume_m3": float(ok.sum() * cell),
            "vertical_extent_m": [float(z[layer_ok].min()), float(z[layer_ok].max())],
            "width_m": float(np.ptp(ws["x"].values[ok.any(axis=(1, 2))])),
            "singular_share_of_reachable": float(np.mean(ws["reason"].values == Reason.SINGULAR) / max(np.mean(ws["reason"].values != Reason.UNREACHABLE), 1e-12)),
            "Cn_median": float(np.median(cn_ws)), "share_Cn_below_5": float(np.mean(cn_ws < 5)),
            "stiffness_min_near_base_N_per_m": float(layer_k[-1]), "stiffness_min_far_N_per_m": float(layer_k[0]),
            "stiffness_far_over_near": float(layer_k[0] / layer_k[-1]),
        }
    summary["table2"] = table
    write_json(summary, out / "puu3_maps.json")
    return summary

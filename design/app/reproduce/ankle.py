"""The ankle study: velocity, acceleration and inertial-force global indices of the UP+R+S ankle over r, L (its paper's section 3.4).

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.maps import best_point, design_map
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.viz.plots import plot_map



def ankle(out: Path, reduced: bool = False) -> dict[str, Any]:
    decl = mechanisms.get("ankle_uprs")
    n = 5 if reduced else 21
    vary = [("r", np.linspace(0.04, 0.08, n)), ("L", np.linspace(0.08, 0.12, n))]
    names = ["inv_kappa", "inv_kappa_acceleration", "inv_kappa_inertial"]
    ds = design_map(decl, vary, names, counts=10 if reduced else 60)
    write_store(ds, out / "ankle_index_maps.nc")
    plot_map(ds, out / "ankle_index_maps.png", "UP+R+S ankle: workspace means over theta_x, theta_y in [-45, 45] deg (L_c = 1 cm)")
    summary: dict[str, Any] = {"paper": {"inv_kappa": [0.14, 0.26, "r = 4 cm, L = 8-12 cm"],
                         "inv_kappa_acceleration": [0.06, 0.105, "r = 4 cm, L = 8-12 cm"],
                         "inv_kappa_inertial": [0.69, 0.71, "L = 8-9 cm, r = 7-8 cm"]}}
    for name in names:
        v = ds[name].values
        summary[name] = {"min": float(np.nanmin(v)), "max": float(np.nanmax(v)), "best": best_point(ds, name),
                         "spread_over_L_at_r_min": float(np.ptp(v[0])), "spread_over_L_at_r_max": float(np.ptp(v[-1]))}
    summary["coverage_min"] = float(ds["coverage"].min())
    write_json(summary, out / "ankle_index_maps.json")
    return summary

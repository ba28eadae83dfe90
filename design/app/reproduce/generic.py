"""The generic closure path on mechanisms without closed forms (3-RPR, five-bar, Delta) and the 3-PUU's type-II-constrained optimum.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.maps import best_point, design_map, workspace_map
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.model.kernel import REASONS as REASON_LABELS
from pardesign.model.kernel import Reason
from pardesign.viz.plots import plot_map



def generic(out: Path, reduced: bool = False) -> dict[str, Any]:
    """The generic closure path on mechanisms declared without closed forms (planar 3-RPR,
    five-bar, Delta): a workspace map, a design map and an optimum each (their kinematics are
    checked against independently written closed forms in the tests), and the 3-PUU
    optimized with and without the type-II measure as a constraint, each optimum checked
    by the numeric (Pinocchio) path's type-II measure on a finer workspace map."""
    from pardesign.synthesis import optimization as opt
    from pardesign.viz.optimization_plots import plot_optimum

    summary: dict[str, Any] = {}
    cases = {
        "rpr3": ([("base_radius", np.linspace(0.3, 0.8, 4 if reduced else 11)), ("platform_radius", np.linspace(0.1, 0.3, 3 if reduced else 9))],
                 [("base_radius", 0.3, 0.8), ("platform_radius", 0.1, 0.3)]),
        "fivebar": ([("d", np.linspace(0.05, 0.4, 4 if reduced else 15)), ("l2", np.linspace(0.25, 0.4, 3 if reduced else 11))],
                    [("d", 0.05, 0.4), ("l2", 0.25, 0.4)]),
        "delta": ([("arm", np.linspace(0.15, 0.3, 3 if reduced else 9)), ("forearm", np.linspace(0.4, 0.6, 3 if reduced else 9))],
                  [("arm", 0.15, 0.3), ("forearm", 0.4, 0.6)]),
    }
    for name, (grid_vary, bounds) in cases.items():
        decl = mechanisms.get(name)
        ws = workspace_map(decl, ["inv_kappa", "type2_measure"], counts=(6 if reduced else 25) if decl.task.dim < 3 or name == "rpr3" else (4 if reduced else 12))
        write_store(ws, out / f"{name}_workspace.nc")
        plot_map(ws, out / f"{name}_workspace.png", f"{name} (generic closure path): local conditioning and type-II measure")
        dm = design_map(decl, grid_vary, ["inv_kappa"], counts=3 if reduced else (6 if name == "delta" else 8))
        write_store(dm, out / f"{name}_design_map.nc")
        plot_map(dm, out / f"{name}_design_map.png", f"{name} (generic closure path): GCI over the design")
        problem = opt.Problem(decl, "inv_kappa", bounds, counts=3 if reduced else 6)
        result = opt.solve_multistart(problem, 2 if reduced else 4, seed=0)
        plot_optimum(problem, result, opt.optimum_map(problem, result, 5 if reduced else 11), out / f"optimum_{name}.png")
        summary[name] = {
            "index_path": ws.attrs["index_path"],
            "workspace": {"feasible_share": float(np.mean(ws["reason"].values == Reason.FEASIBLE)),
                          "inv_kappa_range": [float(np.nanmin(ws["inv_kappa"].values)), float(np.nanmax(ws["inv_kappa"].values))]},
            "design_map_best": best_point(dm, "inv_kappa"),
            "optimum": {"design": {k: result.design[k] for k, _, _ in bounds}, "gci": result.objective, "status": result.status,
                        "feasible": result.feasible},
        }
    decl = mechanisms.get("puu3")
    vary = [("phi", 0.8, 1.4), ("L", 0.7, 1.2)]
    study: dict[str, Any] = {"vary": [list(v) for v in vary], "fixed": {"R": 0.8}}
    start = np.array([0.75, 0.1])
    free = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, base={"R": 0.8}, counts=3 if reduced else 5, path="generic"), start)
    check_counts = 4 if reduced else 10
    ws = workspace_map(decl, ["type2_measure"], free.design, counts=3 if reduced else 5, path="generic")
    threshold = round(float(np.nanmin(ws["type2_measure"].values)) + 0.02, 3)
    study["threshold"] = threshold
    cons = [opt.Constraint.parse(f"type2_measure>={threshold}"), opt.Constraint.parse("passive_limits")]
    constrained = opt.solve_ipopt(opt.Problem(decl, "inv_kappa", vary, cons, base={"R": 0.8}, counts=3 if reduced else 5), start)
    for label, result in (("unconstrained", free), ("type2_measure constrained", constrained)):
        fine = workspace_map(decl, ["inv_kappa", "type2_measure"], result.design, counts=check_counts, numeric=True, path="generic")
        study[label] = {"design": {k: result.design[k] for k, _, _ in vary}, "gci": result.objective, "status": result.status,
                        "min_type2_measure_fine_grid": float(np.nanmin(fine["type2_measure"].values)),
                        "min_numeric_type2_inverse_condition_fine_grid": float(np.nanmin(fine["type2_inverse_condition"].values)),
                        "numeric_reasons": {REASON_LABELS[k]: int(np.sum(fine["reason_numeric"].values == k)) for k in range(len(REASON_LABELS))
                                            if np.any(fine["reason_numeric"].values == k)}}
        stem = "unconstrained" if label == "unconstrained" else "constrained"
        write_store(fine, out / f"puu3_type2_{stem}.nc")
        plot_map(fine, out / f"puu3_type2_{stem}.png", f"puu3, {label} optimum: numeric type-II measure")
    summary["puu3_type2_study"] = study
    write_json(summary, out / "generic_path.json")
    return summary

"""Six-coordinate pose tasks: the Gough-Stewart platform and the 6-RUS hexapod.

A task of ``reproduce`` (``pardesign.app.reproduce``). For ``stewart``: a workspace map of
the prescribed 6-D box (slices), a design map of the GCI over the two radii, and the GCI
optimum over the radii and the pair half-angles under a type-II constraint and the U-joint
limits (the leg strokes are joint limits: a pose beyond them is not feasible). Each GCI is
compared with the same workspace mean of an independent screw model written here (rows
``[u_i, (R p_i) x u_i]``, the Haar weight ``cos(theta)`` of the roll-pitch-yaw angles, numpy's
SVD), and the optimum's leg lengths over the grid with the stroke. For ``hexapod_rus``
(generic path only): a workspace map and a design map over the crank and rod lengths.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.maps import best_point, design_map, workspace_map
from pardesign.analysis.workspace import box_grid
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.model.kernel import Reason
from pardesign.viz.plots import plot_map


def _screw_rows(p: Mapping[str, float], x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths [m] and the rows ``[u_i, (R p_i) x u_i]`` of the Stewart platform at pose
    ``x``, from the geometry of the declaration's docstring (not from the declaration)."""
    phi, theta, psi = x[3:]
    cx, sx, cy, sy, cz, sz = math.cos(phi), math.sin(phi), math.cos(theta), math.sin(theta), math.cos(psi), math.sin(psi)
    R = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) \
        @ np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    lengths, rows = [], []
    for k in range(3):
        c = 2 * math.pi * k / 3
        for a, b in ((c - p["alpha_b"], c - math.pi / 3 + p["alpha_p"]), (c + p["alpha_b"], c + math.pi / 3 - p["alpha_p"])):
            B = p["rb"] * np.array([math.cos(a), math.sin(a), 0.0])
            P = R @ (p["rp"] * np.array([math.cos(b), math.sin(b), 0.0]))
            leg = x[:3] + P - B
            lengths.append(float(np.linalg.norm(leg)))
            u = leg / lengths[-1]
            rows.append(np.concatenate([u, np.cross(P, u)]))
    return np.array(lengths), np.array(rows)


def screw_gci(p: Mapping[str, float], counts: int, box: list[tuple[float, float]], length: float) -> tuple[float, float, float]:
    """The GCI (mean inverse condition number of ``[L u_i, (R p_i) x u_i]``) over the midpoint
    grid of ``box`` with the Haar weight ``cos(theta)``, and the shortest and longest leg [m]."""
    axes = [lo + (hi - lo) / counts * (np.arange(counts) + 0.5) for lo, hi in box]
    total = weight = 0.0
    shortest, longest = math.inf, 0.0
    W = np.diag([length, length, length, 1.0, 1.0, 1.0])
    for x in np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 6):
        legs, A = _screw_rows(p, x)
        s = np.linalg.svd(A @ W, compute_uv=False)
        w = math.cos(x[4])
        total += w * s[-1] / s[0]
        weight += w
        shortest, longest = min(shortest, float(legs.min())), max(longest, float(legs.max()))
    return total / weight, shortest, longest


def six_dof(out: Path, reduced: bool = False) -> dict[str, Any]:
    from pardesign.mechanisms.stewart import Stewart
    from pardesign.synthesis import optimization as opt
    from pardesign.viz.optimization_plots import plot_optimum

    summary: dict[str, Any] = {}
    decl = mechanisms.get("stewart")
    assert isinstance(decl, Stewart)  # its stroke fields
    box = [(float(lo), float(hi)) for lo, hi in decl.prescribed_workspace]
    L = decl.characteristic_length
    counts = 2 if reduced else 4
    ws = workspace_map(decl, ["inv_kappa", "type2_measure"], counts=counts)
    write_store(ws, out / "stewart_workspace.nc")
    plot_map(ws, out / "stewart_workspace.png", "stewart: local conditioning and type-II measure (slices of the 6-D box)")
    design_counts = 2 if reduced else 3
    vary = [("rb", np.linspace(0.35, 0.7, 3 if reduced else 8)), ("rp", np.linspace(0.15, 0.45, 3 if reduced else 7))]
    dm = design_map(decl, vary, ["inv_kappa"], counts=design_counts)
    write_store(dm, out / "stewart_design_map.nc")
    plot_map(dm, out / "stewart_design_map.png", f"stewart: GCI over the radii ({design_counts}^6 poses per design)")
    best = best_point(dm, "inv_kappa")
    best_design = {**decl.defaults(), **({"rb": best["rb"], "rp": best["rp"]} if best is not None else {})}
    bounds = [("rb", 0.35, 0.7), ("rp", 0.15, 0.45), ("alpha_b", 0.05, 0.5), ("alpha_p", 0.05, 0.5)]
    constraints = [opt.Constraint.parse("type2_measure>=0.3"), opt.Constraint.parse("passive_limits")]
    problem = opt.Problem(decl, "inv_kappa", bounds, constraints, counts=design_counts)
    result = opt.solve_multistart(problem, 2 if reduced else 3, seed=0)
    plot_optimum(problem, result, opt.optimum_map(problem, result, 4 if reduced else 9), out / "optimum_stewart.png")
    screw_default, _, _ = screw_gci(decl.defaults(), counts, box, L)
    default_cells = box_grid(decl, counts=counts)  # the map's grid: its feasible share decides the comparison
    feasible = ws["reason"].values == Reason.FEASIBLE
    weights = default_cells.weights.reshape(ws["inv_kappa"].shape)
    tool_default = float(np.sum(np.where(feasible, ws["inv_kappa"].values, 0.0) * weights) / np.sum(weights * feasible))
    screw_best, _, _ = screw_gci(best_design, design_counts, box, L)
    screw_optimum, shortest, longest = screw_gci(result.design, design_counts, box, L)
    summary["stewart"] = {
        "index_path": ws.attrs["index_path"],
        "workspace": {"feasible_share": float(np.mean(feasible)),
                      "inv_kappa_range": [float(np.nanmin(ws["inv_kappa"].values)), float(np.nanmax(ws["inv_kappa"].values))],
                      "type2_measure_min": float(np.nanmin(ws["type2_measure"].values)),
                      "gci": tool_default, "gci_screw_model": screw_default},
        "design_map_best": best, "design_map_best_gci_screw_model": screw_best,
        "optimum": {"design": {k: result.design[k] for k, _, _ in bounds}, "gci": result.objective, "status": result.status,
                    "feasible": result.feasible, "constraints": [str(c) for c in constraints],
                    "gci_screw_model": screw_optimum, "legs_m": [shortest, longest],
                    "stroke_m": [decl.leg_min, decl.leg_max]},
    }
    hexapod = mechanisms.get("hexapod_rus")
    ws = workspace_map(hexapod, ["inv_kappa", "type2_measure"], counts=2 if reduced else 3)
    write_store(ws, out / "hexapod_rus_workspace.nc")
    plot_map(ws, out / "hexapod_rus_workspace.png", "hexapod_rus (generic closure path): conditioning and type-II measure")
    dm = design_map(hexapod, [("a", np.linspace(0.2, 0.4, 3 if reduced else 5)), ("b", np.linspace(0.55, 0.85, 3 if reduced else 5))],
                    ["inv_kappa"], counts=2)
    write_store(dm, out / "hexapod_rus_design_map.nc")
    plot_map(dm, out / "hexapod_rus_design_map.png", "hexapod_rus (generic closure path): GCI over crank and rod (2^6 poses per design)")
    summary["hexapod_rus"] = {
        "index_path": ws.attrs["index_path"],
        "workspace": {"feasible_share": float(np.mean(ws["reason"].values == Reason.FEASIBLE)),
                      "inv_kappa_range": [float(np.nanmin(ws["inv_kappa"].values)), float(np.nanmax(ws["inv_kappa"].values))]},
        "design_map_best": best_point(dm, "inv_kappa"),
    }
    write_json(summary, out / "six_dof.json")
    return summary

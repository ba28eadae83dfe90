"""A reduced pose task: the 5-UPS/UPU platform (``pentapod_upu``) and its 3T2R task.

A task of ``reproduce`` (``pardesign.app.reproduce``): a workspace map of the prescribed
5-D box (slices) and a design map of the GCI over the two radii. Each GCI is compared with
the workspace mean of an independent model written here from the declaration's stated
geometry: the legs' screw rows ``[u_k, (R p_k) x u_k]``, the spine's five joint screws
``B`` (rotations about its base U axes through the origin, the slide, rotations about its
platform U axes through the centre), the tool-axis rows ``S`` (the angular velocity on two
axes normal to the tool axis), so leg rates per task rate are ``A B (S B)^-1 E`` with
``E = diag(1, 1, 1, 1, cos(phi))``, weighted by ``cos(phi)`` (the area on the sphere of
tool directions).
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

EX, EY = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _leg_rates_per_task_rate(p: Mapping[str, float], x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Leg lengths [m] and ``A B (S B)^-1 E`` at task pose ``x`` (module docstring)."""
    t = x[:3]
    d = t / np.linalg.norm(t)
    a1, b1 = math.atan2(-d[1], d[2]), math.asin(d[0])
    R1 = _rx(a1) @ _ry(b1)
    a = np.array([math.cos(x[3]) * math.sin(x[4]), -math.sin(x[3]), math.cos(x[3]) * math.cos(x[4])])
    c = R1.T @ a
    a2, b2 = math.atan2(-c[1], c[2]), math.asin(c[0])
    R = R1 @ _rx(a2) @ _ry(b2)
    axes = [EX, _rx(a1) @ EY]
    B = np.column_stack([np.concatenate([np.cross(w, t), w]) for w in axes] + [np.concatenate([d, np.zeros(3)])]
                        + [np.concatenate([np.zeros(3), w]) for w in (R1 @ EX, R1 @ _rx(a2) @ EY)])
    u = np.array([a[2], 0.0, -a[0]]) / math.hypot(a[0], a[2])
    S = np.zeros((5, 6))
    S[:3, :3] = np.eye(3)
    S[3, 3:], S[4, 3:] = u, np.cross(a, u)
    lengths, rows = [], []
    for k in range(5):  # the Stewart arrangement's first five legs
        centre = 2 * math.pi * (k // 2) / 3
        sign = -1 if k % 2 == 0 else 1
        base = p["rb"] * np.array([math.cos(centre + sign * p["alpha_b"]), math.sin(centre + sign * p["alpha_b"]), 0.0])
        beta = centre + sign * (math.pi / 3 - p["alpha_p"])
        P = R @ (p["rp"] * np.array([math.cos(beta), math.sin(beta), 0.0]))
        leg = t + P - base
        lengths.append(float(np.linalg.norm(leg)))
        rows.append(np.concatenate([leg / lengths[-1], np.cross(P, leg / lengths[-1])]))
    A = np.array(rows)
    return np.array(lengths), A @ B @ np.linalg.inv(S @ B) @ np.diag([1.0, 1.0, 1.0, 1.0, math.cos(x[3])])


def spine_screw_gci(p: Mapping[str, float], counts: int, box: list[tuple[float, float]], length: float) -> float:
    """The GCI of the independent model: the ``cos(phi)``-weighted mean, over the midpoint grid
    of ``box``, of the inverse condition number of the leg rates per task velocity with the
    linear rows times ``length`` [m]."""
    axes = [lo + (hi - lo) / counts * (np.arange(counts) + 0.5) for lo, hi in box]
    total = weight = 0.0
    for x in np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, 5):
        _, K = _leg_rates_per_task_rate(p, x)
        s = np.linalg.svd(K @ np.diag([length, length, length, 1.0, 1.0 / math.cos(x[3])]), compute_uv=False)
        total += math.cos(x[3]) * s[-1] / s[0]
        weight += math.cos(x[3])
    return total / weight


def _grid_mean(ds: Any, grid: Any) -> float:
    feasible = ds["reason"].values == Reason.FEASIBLE
    w = grid.weights.reshape(ds["inv_kappa"].shape)
    return float(np.sum(np.where(feasible, ds["inv_kappa"].values, 0.0) * w) / np.sum(w * feasible))


def reduced_pose(out: Path, reduced: bool = False) -> dict[str, Any]:
    decl = mechanisms.get("pentapod_upu")
    box = [(float(lo), float(hi)) for lo, hi in decl.prescribed_workspace]
    L = decl.characteristic_length
    counts = 2 if reduced else 4
    ws = workspace_map(decl, ["inv_kappa", "type2_measure"], counts=counts)
    write_store(ws, out / "pentapod_upu_workspace.nc")
    plot_map(ws, out / "pentapod_upu_workspace.png", "pentapod_upu (3T2R): local conditioning and type-II measure (slices of the 5-D box)")
    design_counts = 2 if reduced else 3
    vary = [("rb", np.linspace(0.35, 0.75, 3 if reduced else 7)), ("rp", np.linspace(0.15, 0.45, 3 if reduced else 7))]
    dm = design_map(decl, vary, ["inv_kappa"], counts=design_counts)
    write_store(dm, out / "pentapod_upu_design_map.nc")
    plot_map(dm, out / "pentapod_upu_design_map.png", f"pentapod_upu: GCI over the radii ({design_counts}^5 poses per design)")
    best = best_point(dm, "inv_kappa")
    best_design = {**decl.defaults(), **({"rb": best["rb"], "rp": best["rp"]} if best is not None else {})}
    summary = {"pentapod_upu": {
        "index_path": ws.attrs["index_path"],
        "task": {"kind": decl.task.kind, "unprescribed": decl.task.spec.unprescribed},
        "workspace": {"feasible_share": float(np.mean(ws["reason"].values == Reason.FEASIBLE)),
                      "inv_kappa_range": [float(np.nanmin(ws["inv_kappa"].values)), float(np.nanmax(ws["inv_kappa"].values))],
                      "type2_measure_min": float(np.nanmin(ws["type2_measure"].values)),
                      "gci": _grid_mean(ws, box_grid(decl, counts=counts)),
                      "gci_spine_screw_model": spine_screw_gci(decl.defaults(), counts, box, L)},
        "design_map_best": best,
        "design_map_best_gci_spine_screw_model": spine_screw_gci(best_design, design_counts, box, L),
    }}
    write_json(summary, out / "reduced_pose.json")
    return summary

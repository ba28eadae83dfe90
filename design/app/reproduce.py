"""Regenerate the maps, tables and pictures of ``results/`` (``python optimize.py reproduce``).

Each task writes its xarray store(s), PNG figure(s) and a JSON summary of the numbers
that ``results/VALIDATION.md`` compares with the source papers:

- ``ankle``: the velocity, acceleration and inertial-force global indices of the UP+R+S
  ankle over r = 4-8 cm, L = 8-12 cm (the paper's section 3.4) on its prescribed
  workspace theta_x, theta_y in [-pi/4, pi/4];
- ``puu3``: the stiffness map of the 3-PUU (Fig. 6: slope 72 deg, |OV0| = 0.9 m, i.e.
  R = 0.9 m / tan 72 deg), its isotropy (Cn) map, and the low- versus high-slope
  comparison of its Table 2;
- ``spm``: the coaxial SPM's workspace and singularity maps for 3, 4 and 5 legs;
- ``singularities``: type-I and type-II measures (Pinocchio path) on a workspace section
  of each of the four source mechanisms;
- ``dynamics``: inverse dynamics along the ankle's gait, Staicu's three motions and the
  3-PUU circle (CSV, plots), the ankle's forces and component velocities against its
  paper, and its small-angle simplified model against the full closed-chain model
  (relative error and speed ratio, both compiled);
- ``stiffness``: the coaxial SPM's deflections under W = [30, 30, 30 N, 0, 0, 0] for 3, 4
  and 5 legs (VJM and MSA), the 3-PUU stiffness model of its paper against the VJM, the
  ankle's principal stiffnesses, and the convex actuator-stiffness allocations;
- ``optimization``: optimal designs of the four source mechanisms for their papers'
  objectives (multistart IPOPT), compared with the papers' designs, and the ankle's Pareto
  front of conditioning against its smallest principal stiffness;
- ``show``: a drawing of every mechanism.
"""

from __future__ import annotations


import math
from pathlib import Path
from typing import Any, Callable

import numpy as np

from pardesign import mechanisms
from pardesign.mechanisms.puu3 import Puu3
from pardesign.kinematics import closure
from pardesign.app.benchmark import median_time
from pardesign.viz.drawing import draw
from pardesign.analysis.indices import IndexSettings
from pardesign.analysis.maps import best_point, design_map, workspace_map
from pardesign.io.documents import write_json
from pardesign.io.stores import write_store
from pardesign.model.kernel import REASONS as REASON_LABELS
from pardesign.model.kernel import Reason
from pardesign.model.mechanism import Mechanism
from pardesign.model.mechanism import pose_offset
from pardesign.viz.plots import plot_map

DEG = math.pi / 180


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


PAPER_ANKLE_VELOCITIES = {  # the ankle paper's component velocity table [m/s]
    "foot": {"vx": (-0.06, 0.04), "vy": (-0.04, 0.04), "vz": (-0.03, 0.03)},
    "fork": {"vy": (-0.02, 0.03), "vz": (-0.01, 0.01)},
    "slider": {"vz": (-0.06, 0.04)},
    "upper_rod": {"vz": (-0.06, 0.04)},
    "lower_rod": {"vx": (-0.02, 0.02), "vy": (-0.03, 0.03), "vz": (-0.06, 0.04)},
}


def dynamics_results(out: Path, reduced: bool = False) -> dict[str, Any]:
    """Inverse dynamics along the papers' trajectories: CSV, plots and comparisons."""
    import casadi as ca

    from pardesign.analysis import dynamics
    from pardesign.analysis import trajectories
    from pardesign.model.casadi_twin import CasadiTwin
    from pardesign.codegen import compiled
    from pardesign.analysis.dynamics_twin import DynamicsTwin
    from pardesign.mechanisms.ankle_simplified import simplified_inverse_dynamics
    from pardesign.io.dynamics_csv import write_csv
    from pardesign.viz.dynamics_plot import plot_dynamics

    samples = 61 if reduced else 1000
    summary: dict[str, Any] = {}
    for mech_name, traj_name in (("ankle_uprs", "ankle_gait"), ("ups3s", "staicu_z"), ("ups3s", "staicu_x"),
                                 ("ups3s", "staicu_general"), ("puu3", "puu3_circle")):
        decl = mechanisms.get(mech_name)
        mech = Mechanism(decl)
        traj = trajectories.builtin(traj_name, mech_name, samples)
        res = dynamics.inverse_dynamics(mech, traj)
        stem = f"dynamics_{mech_name}_{traj_name}"
        write_csv(res, traj, list(decl.task.names), out / f"{stem}.csv")
        plot_dynamics(res, traj, f"{mech_name}: {traj_name}", out / f"{stem}.png")
        entry: dict[str, Any] = {f"{n} [{u}]": [float(res.tau[:, i].min()), float(res.tau[:, i].max())] for i, (n, u) in enumerate(zip(res.actuators, res.units))}
        entry["power_peak_W"] = float(np.abs(res.power).max())
        if mech_name == "ups3s":
            from scipy.integrate import simpson

            entry["work_J"] = float(simpson(res.power.sum(axis=1), x=traj.t))
            entry["potential_change_J"] = float(res.potential[-1] - res.potential[0])
            entry["max_spread_of_three_forces_N"] = float(np.ptp(res.tau, axis=1).max())
            entry["max_difference_A_B_N"] = float(np.abs(res.tau[:, 0] - res.tau[:, 1]).max())
        if mech_name == "ankle_uprs":
            velocities = dynamics.body_velocities(mech, res.motion)
            entry["velocities_m_per_s"] = {
                body: {axis: {"here": [float(velocities[body][:, k].min()), float(velocities[body][:, k].max())], "paper": rng}
                       for axis, rng in comps.items() for k in ["xyz".index(axis[1])]}
                for body, comps in PAPER_ANKLE_VELOCITIES.items()}
            entry["paper"] = {"slider force [N]": [-3.2, -2.8], "motor torque [N m]": [-0.035, 0.015]}
            simple = simplified_inverse_dynamics(mech.design).map(traj.size)
            tau_s = np.asarray(simple(traj.x.T, traj.xd.T, traj.xdd.T)).T
            entry["simplified_relative_error"] = (np.abs(tau_s - res.tau).max(axis=0) / np.abs(res.tau).max(axis=0)).tolist()
            dyn = DynamicsTwin(CasadiTwin(decl))
            full, native_full = compiled(dyn.inverse_dynamics_function.map(traj.size))
            fast, native_simple = compiled(simple)
            p = dyn.twin.parameter_vector(mech.design)
            args = [ca.DM(traj.x.T), ca.DM(traj.xd.T), ca.DM(traj.xdd.T), ca.DM(res.motion.q.T), ca.DM(p)]
            t_full = median_time(lambda: full(*args), 20)
            t_simple = median_time(lambda: fast(*args[:3]), 20)
            entry["speed"] = {"full_closed_chain_seconds": t_full, "simplified_seconds": t_simple,
                              "ratio": t_full / t_simple, "compiled": bool(native_full and native_simple), "samples": traj.size}
        summary[f"{mech_name}/{traj_name}"] = entry
    write_json(summary, out / "dynamics.json")
    return summary


def stiffness_results(out: Path, reduced: bool = False) -> dict[str, Any]:
    """SPM deflection table (Table 1), VJM against MSA, the 3-PUU model of its paper, the
    ankle's principal stiffnesses, and the convex allocations."""
    from pardesign.analysis import stiffness
    from pardesign.errors import SingularPoseError
    from pardesign.synthesis.stiffness_allocation import (
        max_min_stiffness,
        min_condition,
        physical_rows,
        torque_distribution,
    )
    from pardesign.analysis.workspace import box_grid

    summary: dict[str, Any] = {}
    # --- coaxial SPM, W = [30 N, 30 N, 30 N, 0, 0, 0] over its workspace
    decl = mechanisms.get("spm_coaxial")
    grid = box_grid(decl, counts=3 if reduced else 6)
    W = np.array([30.0, 30.0, 30.0, 0.0, 0.0, 0.0])
    table: dict[str, Any] = {}
    for legs in (3, 4, 5):
        mech = Mechanism(decl, {"legs": legs})
        defl, diffs, status = [], [], "ok"
        for x in grid.points.T:
            res = closure.inverse_kinematics(mech, x, check_limits=False)
            try:
                Cv = stiffness.vjm_compliance(mech, res.q)
            except SingularPoseError as exc:
                status = str(exc)
                break
            Cm = stiffness.msa_compliance(mech, res.q)
            dv, dm = Cv @ W, Cm @ W
            defl.append(dv)
            diffs.append([np.linalg.norm(dm[:3] - dv[:3]) / np.linalg.norm(dv[:3]), np.linalg.norm(dm[3:] - dv[3:]) / np.linalg.norm(dv[3:])])
        if status != "ok":
            table[f"{legs}_legs"] = {"status": status}
            continue
        d = np.abs(np.array(defl))
        table[f"{legs}_legs"] = {
            "status": "ok", "poses": len(defl),
            "max_translation_mm": (1e3 * d[:, :3].max(axis=0)).tolist(), "min_translation_mm": (1e3 * d[:, :3].min(axis=0)).tolist(),
            "max_rotation_rad": d[:, 3:].max(axis=0).tolist(), "min_rotation_rad": d[:, 3:].min(axis=0).tolist(),
            "vjm_msa_mean_relative_difference": np.mean(diffs, axis=0).tolist(),
        }
    table["paper_table1_3_legs"] = {"max_translation": [0.19, 0.1563, 0.0583], "max_rotation": [0.003, 0.0233, 0.0222],
                                    "min_translation": [0.0498, 0.0388, 0.0384], "min_rotation": [0.0153, 0.0113, 0.0032]}
    table["paper_table1_5_legs"] = {"max_translation": [0.1212, 0.1007, 0.0358], "max_rotation": [0.0014, 0.0144, 0.017]}
    summary["spm_table1"] = table
    # --- 3-PUU: the paper's series model, the VJM with axial-only struts, the VJM with beams
    decl = mechanisms.get("puu3")
    mech = Mechanism(decl)
    x = mech.home_pose()
    q = closure.inverse_kinematics(mech, x).q
    from pardesign.analysis.indices import index_model

    model = index_model(decl, mech.design)
    import casadi as ca

    K_paper = np.asarray(ca.Function("K", [model.x, model.p], [model.K_task])(x, model.parameter_vector(mech.design)))
    axial_only = Puu3(strut_bending=False)  # struts rigid in bending: the paper's series model
    C_axial = stiffness.vjm_compliance(Mechanism(axial_only, mech.design), q)[:3, :3]
    C_beam = stiffness.vjm_compliance(mech, q)[:3, :3]
    delta = 1e-4
    summary["puu3"] = {
        "pose_m": x.tolist(), "k_q_N_per_um": decl.actuator_stiffness[0] * 1e-6,
        "paper_model_principal_N_per_m": np.linalg.eigvalsh(K_paper).tolist(),
        "vjm_axial_struts_principal_N_per_m": (1 / np.linalg.eigvalsh(C_axial)[::-1]).tolist(),
        "vjm_beam_struts_principal_N_per_m": (1 / np.linalg.eigvalsh(C_beam)[::-1]).tolist(),
        "min_force_0.1mm_paper_model_N": float(delta * np.linalg.eigvalsh(K_paper)[0]),
        "min_force_0.1mm_vjm_beams_N": float(delta / np.linalg.eigvalsh(C_beam)[-1]),
    }
    # --- ankle: principal stiffnesses and the 600 N stance load, UP+R+S against UP+R
    ankle_summary: dict[str, Any] = {"paper": {"translational": "1e14 - 1e16 N/m", "max_deflection_600N_mm": {"UP+R+S": 0.0006, "UP+R": 0.7}}}
    for mech_name in ("ankle_uprs", "ankle_upr"):
        mech = Mechanism(mechanisms.get(mech_name))
        poses: dict[str, Any] = {}
        for label, a in (("pi/12", math.pi / 12), ("pi/6", math.pi / 6), ("pi/3", math.pi / 3)):
            res = closure.inverse_kinematics(mech, [a, a], check_limits=False)
            C = stiffness.vjm_compliance(mech, res.q)
            rep = stiffness.principal_stiffnesses(C, mech.task)
            load = np.array([0.0, 0.0, -600.0])
            lever = mech.target_rotation(np.array([a, a])) @ np.array([float(mech.design["r"]), 0.0, 0.0])
            w_centre = np.concatenate([load, np.zeros(3)])
            w_lever = np.concatenate([load, np.cross(lever, load)])
            poses[label] = {
                "translational_N_per_m": [None if not math.isfinite(v) else v for v in rep.translational],
                "rotational_N_m_per_rad": [None if not math.isfinite(v) else v for v in rep.rotational],
                "joint_limits_respected": not closure.limit_violations(mech, res.q),
                "deflection_600N_at_O_mm": float(1e3 * np.linalg.norm((C @ w_centre)[:3])),
                "rotation_600N_at_C_rad": float(np.linalg.norm((C @ w_lever)[3:])),
            }
        ankle_summary[mech_name] = poses
    summary["ankle"] = ankle_summary
    # --- convex allocation of actuator stiffness over the prescribed workspace (3^n poses)
    alloc: dict[str, Any] = {}
    # (not the ankle: a common budget over a motor [N m/rad] and a slider [N/m] has no meaning)
    for name, budget in (("puu3", 7.5e7), ("ups3s", 6e7), ("agile_eye", 3e6)):
        m = Mechanism(mechanisms.get(name))
        pts = box_grid(m.declaration, counts=3).points.T
        stiffest, even = max_min_stiffness(m, pts, budget), min_condition(m, pts, budget)
        alloc[name] = {"budget": budget, "max_min": {"k": stiffest.k.tolist(), "smallest_stiffness": stiffest.objective,
                                                      "equal_allocation": stiffest.equal_allocation_objective, "gain": stiffest.gain},
                       "min_condition": {"k": even.k.tolist(), "condition": even.objective, "equal_allocation": even.equal_allocation_objective,
                                         "gain": even.equal_allocation_objective / even.objective}}
    summary["allocation"] = alloc
    m = Mechanism(mechanisms.get("spm_coaxial"), {"legs": 5})
    rows = physical_rows(m, [m.home_pose()])[0]
    dist = torque_distribution(rows, np.array([1.0, 2.0, 0.5]), 10.0)
    summary["spm5_torque_distribution"] = {"moment_N_m": [1.0, 2.0, 0.5], "tau_max_N_m": 10.0, "tau_N_m": dist.tau.tolist(), "norm": dist.norm}
    write_json(summary, out / "stiffness.json")
    return summary


OPTIMIZATIONS = {  # the papers' objectives, variables and ranges (see results/VALIDATION.md)
    "ankle_uprs": ("inv_kappa", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], [], 20),
    "puu3": ("inv_stiffness_isotropy", [("R", 0.3, 0.8), ("phi", 0.3, 1.4), ("L", 0.6, 1.2)], ["stiffness_isotropy<=5"], 8),
    "ups3s": ("inv_kappa", [("l", 0.5, 1.2), ("l1", 0.1, 0.5), ("l3", 0.8, 1.8)], [], 6),
    "spm_coaxial": ("inv_kappa", [("alpha1", 0.9, 2.0), ("alpha2", 0.9, 2.0), ("beta", 0.9, 2.4)], ["inv_kappa>=0.05"], 6),
}


def optimization_results(out: Path, reduced: bool = False) -> dict[str, Any]:
    """Optimal designs of the four source mechanisms (multistart IPOPT) against their
    papers' designs, with maps, and the ankle's Pareto front."""
    from pardesign.synthesis import optimization as opt
    from pardesign.viz.optimization_plots import plot_optimum, plot_pareto

    summary: dict[str, Any] = {}
    for name, (objective, vary, cons, counts) in OPTIMIZATIONS.items():
        decl = mechanisms.get(name)
        problem = opt.Problem(decl, objective, vary, [opt.Constraint.parse(c) for c in cons], counts=3 if reduced else counts)
        result = opt.numeric_check(problem, opt.solve_multistart(problem, 2 if reduced else 4, seed=0))
        paper = opt.Problem(decl, objective, vary, problem.constraints, counts=problem.counts)
        fn = opt.grid_functions(paper)
        z_paper = np.array([(decl.defaults()[n] - lo) / (hi - lo) for n, lo, hi in vary])
        mins, _, violated = fn.assess(z_paper)  # the papers' designs may lie outside the ranges
        summary[name] = {
            "objective": f"mean {objective}", "constraints": cons, "result": result.as_dict(),
            "paper_design": {n: decl.defaults()[n] for n, _, _ in vary},
            "paper_design_objective": float(fn.mean(z_paper)), "paper_design_violates": violated,
        }
        plot_optimum(problem, result, opt.optimum_map(problem, result), out / f"optimum_{name}.png")
    problem = opt.Problem(mechanisms.get("ankle_uprs"), "inv_kappa", [("r", 0.04, 0.08), ("L", 0.08, 0.12)], counts=4 if reduced else 20)
    summary["pareto_ankle"] = opt.pareto_study(problem, "stiffness_min", 3 if reduced else 8)
    plot_pareto(problem, "stiffness_min", summary["pareto_ankle"], out / "pareto_ankle.png")
    write_json(summary, out / "optimization.json")
    return summary


def show(out: Path, reduced: bool = False) -> dict[str, Any]:
    written = {}
    for name in mechanisms.names():
        mech = Mechanism(mechanisms.get(name))
        x = mech.home_pose() + pose_offset(mech, (0.2, -0.15, 0.1), (0.04, -0.03, -0.05))
        res = closure.inverse_kinematics(mech, x)
        label = ", ".join(f"{n}={v:.3g} {u}" for n, v, u in zip(mech.task.names, x, mech.task.units))
        written[name] = str(draw(mech, res.q, out / f"show_{name}.png", f"{name} at {label}"))
    return written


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


FORCE_LIMITS = {"R_motor": 0.018, "P_slider": 1.3}
"""Stated actuator limits of the ankle's torque-limited design [N m, N]: the unconstrained
GCI optimum needs 0.0158 N m and 1.40 N along the gait."""


def forces(out: Path, reduced: bool = False) -> dict[str, Any]:
    """Design for dynamics: the ankle's GCI optimum with its motor torque and slider force
    along the gait below ``FORCE_LIMITS`` (trajectory constraints of ``optimize``), checked
    after the solve by the Pinocchio dynamics (and written as a ``dynamics`` CSV)."""
    from pardesign.analysis import dynamics, trajectories
    from pardesign.io.dynamics_csv import write_csv
    from pardesign.model.mechanism import Mechanism
    from pardesign.synthesis import optimization as opt
    from pardesign.synthesis.trajectory_constraints import TrajectoryConstraint, TrajectorySpec
    from pardesign.viz.dynamics_plot import plot_dynamics

    decl = mechanisms.get("ankle_uprs")
    samples = 41 if reduced else 301
    gait = trajectories.builtin("ankle_gait", "ankle_uprs", samples)
    vary = OPTIMIZATIONS["ankle_uprs"][1]
    counts = 4 if reduced else OPTIMIZATIONS["ankle_uprs"][3]
    starts = 2 if reduced else 4
    free = opt.solve_multistart(opt.Problem(decl, "inv_kappa", vary, counts=counts), starts, seed=0)
    limits = [TrajectoryConstraint(TrajectorySpec("peak_force", "ankle_gait", a, v), gait) for a, v in FORCE_LIMITS.items()]
    problem = opt.Problem(decl, "inv_kappa", vary, counts=counts, trajectories=limits)
    limited = opt.numeric_check(problem, opt.solve_multistart(problem, starts, seed=0))
    summary: dict[str, Any] = {"limits": dict(FORCE_LIMITS), "trajectory": "ankle_gait", "samples": samples}
    for key, result in (("unconstrained", free), ("force_limited", limited)):
        mech = Mechanism(decl, result.design)
        r = dynamics.inverse_dynamics(mech, gait)
        summary[key] = {"result": result.as_dict(),
                        "pinocchio_peaks": {a: float(np.abs(r.tau[:, k]).max()) for k, a in enumerate(r.actuators)}}
        if key == "force_limited":
            stem = "dynamics_ankle_uprs_force_limited"
            write_csv(r, gait, list(decl.task.names), out / f"{stem}.csv",
                      {"mechanism": decl.name, "design": mech.design, "trajectory": "ankle_gait", "samples": samples})
            plot_dynamics(r, gait, "ankle_uprs, force-limited GCI optimum: ankle_gait", out / f"{stem}.png")
    summary["spm_link_section"] = spm_link_section(reduced)
    summary["puu3_mass_stiffness"] = puu3_mass_stiffness(out, reduced)
    write_json(summary, out / "forces.json")
    return summary


PUU3_MASS_STIFFNESS = [("R", 0.5, 0.8), ("phi", 0.9, 1.4), ("L", 0.7, 1.0), ("strut_radius", 0.01, 0.03)]
"""The 3-PUU's variables of the moving-mass / link-stiffness trade-off [m, rad, m, m]."""


def puu3_mass_stiffness(out: Path, reduced: bool = False) -> list[dict[str, Any]]:
    """The 3-PUU's Pareto front of its moving mass against the workspace mean of its
    smallest principal translational stiffness with the struts as beams (the VJM on the
    twin), over R, phi, L and the strut radius; each point's mean recomputed pose by pose
    with the numpy MSA and the Pinocchio closure."""
    from pardesign.analysis import stiffness
    from pardesign.analysis.workspace import box_grid
    from pardesign.kinematics.closure import inverse_kinematics
    from pardesign.model.mechanism import Mechanism
    from pardesign.synthesis import optimization as opt
    from pardesign.viz.optimization_plots import plot_pareto

    decl = mechanisms.get("puu3")
    problem = opt.Problem(decl, "link_stiffness_min_translation", PUU3_MASS_STIFFNESS, counts=3 if reduced else 4)
    rows = opt.pareto_study(problem, "moving_mass", 2 if reduced else 6)
    for row in rows:
        if not row.get("feasible"):
            continue
        design = decl.resolve_design(dict(problem.base_design, **row["design"]))
        mech = Mechanism(decl, design)
        grid = box_grid(decl, counts=problem.counts, design=design)
        total = 0.0
        for x, w in zip(grid.points.T, grid.weights):
            C = stiffness.msa_compliance(mech, inverse_kinematics(mech, x).q)
            total += w * stiffness.principal_stiffnesses(C, mech.task).translational.min()
        row["msa_mean_link_stiffness_min_translation"] = total / float(grid.weights.sum())
    plot_pareto(problem, "moving_mass", rows, out / "pareto_puu3_mass_stiffness.png")
    return rows


PAPER_WRENCH = np.array([30.0, 30.0, 30.0, 0.0, 0.0, 0.0])
"""The coaxial SPM stiffness paper's load at the platform origin [N, N m]."""


def spm_link_section(reduced: bool = False) -> list[dict[str, float]]:
    """The coaxial SPM at home under the paper's wrench, against the thickness of its
    curved links (width 10 mm): the platform's deflection by the VJM on the twin (with its
    exact derivative in the thickness) and by the numpy MSA, and the moving mass, which
    follows the section (Pinocchio's total mass)."""
    import casadi as ca
    import pinocchio as pin

    from pardesign.analysis import stiffness
    from pardesign.analysis.link_stiffness import LinkCompliance
    from pardesign.kinematics.closure import assemble
    from pardesign.kinematics.grid_closure import home_assembly
    from pardesign.model.casadi_twin import twin_of
    from pardesign.model.mechanism import Mechanism

    decl = mechanisms.get("spm_coaxial")
    twin = twin_of(decl, decl.structural_design(decl.resolve_design()))
    base = decl.resolve_design()
    C = LinkCompliance(twin, home_assembly(decl, base), base).compliance_expr()
    d = ca.mtimes(C, ca.DM(PAPER_WRENCH))
    magnitudes = ca.vertcat(ca.norm_2(d[:3]), ca.norm_2(d[3:]))
    k = [prm.name for prm in twin.parameters].index("link_thickness")
    f = ca.Function("deflection", [twin.q, twin.p], [magnitudes, ca.jacobian(magnitudes, twin.p)[:, k]])
    rows = []
    for t in ((0.004, 0.01) if reduced else (0.004, 0.005, 0.006, 0.008, 0.01)):
        mech = Mechanism(decl, {"link_thickness": t})
        q = assemble(mech).q  # the section does not move the home configuration
        value, slope = (np.asarray(v).ravel() for v in f(q, twin.parameter_vector(mech.design)))
        msa = stiffness.msa_compliance(mech, q) @ PAPER_WRENCH
        rows.append({"link_thickness_m": t, "translation_m": float(value[0]), "rotation_rad": float(value[1]),
                     "d_translation_d_thickness": float(slope[0]), "msa_translation_m": float(np.linalg.norm(msa[:3])),
                     "msa_rotation_rad": float(np.linalg.norm(msa[3:])),
                     "moving_mass_kg": float(pin.computeTotalMass(mech.model.model))})
    return rows


def mujoco(out: Path, reduced: bool = False) -> dict[str, Any]:
    """MuJoCo as an independent judge of the inverse dynamics (``pardesign.app.mujoco_judge``)."""
    from pardesign.app.mujoco_judge import write_figure

    return write_figure(out, reduced)


TASKS: dict[str, Callable[..., dict]] = {"ankle": ankle, "puu3": puu3, "spm": spm, "singularities": singularities,
                                         "dynamics": dynamics_results, "stiffness": stiffness_results,
                                         "optimization": optimization_results, "show": show, "generic": generic,
                                         "mujoco": mujoco, "forces": forces}


def run(out: Path, only: list[str] | None = None, reduced: bool = False) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    return {name: TASKS[name](out, reduced) for name in (only or list(TASKS))}


TIMING_KEYS = ("seconds", "speedup", "time", "ratio", "evaluations", "iterations", "starts", "provenance")
"""Summary keys that measure or describe the run, not the result: not compared."""


def compare_summaries(old_dir: Path, new_dir: Path, rel_tol: float = 1e-6) -> list[str]:
    """Differences between the JSON summaries of two ``reproduce`` runs: numbers beyond
    ``rel_tol`` (relative; 1e-12 absolute near zero), keys, lengths and texts (paths of
    the two directories aside). Timings and solver counters are not compared."""
    problems: list[str] = []

    def walk(a: Any, b: Any, where: str) -> None:
        if any(k in where.rsplit(".", 1)[-1].lower() for k in TIMING_KEYS):
            return
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) ^ set(b)):
                problems.append(f"{where}.{k}: only in the {'old' if k in a else 'new'} run")
            for k in sorted(set(a) & set(b)):
                walk(a[k], b[k], f"{where}.{k}")
        elif isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                problems.append(f"{where}: {len(a)} entries, now {len(b)}")
            for i, (u, v) in enumerate(zip(a, b)):
                walk(u, v, f"{where}[{i}]")
        elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) and not isinstance(b, bool):
            if not (math.isclose(a, b, rel_tol=rel_tol, abs_tol=1e-12) or (math.isnan(a) and math.isnan(b))):
                problems.append(f"{where}: {a!r}, now {b!r}")
        elif isinstance(a, str) and isinstance(b, str):
            if a.replace(str(old_dir), "") != b.replace(str(new_dir), ""):
                problems.append(f"{where}: {a!r}, now {b!r}")
        elif a != b:
            problems.append(f"{where}: {a!r}, now {b!r}")

    import json

    for old in sorted(Path(old_dir).glob("*.json")):
        if old.name == "bench.json":
            continue  # timings: compared by `bench --compare`
        new = Path(new_dir) / old.name
        if not new.exists():
            problems.append(f"{old.name}: not written by the new run")
            continue
        walk(json.loads(old.read_text()), json.loads(new.read_text()), old.name)
    return problems

"""Stiffness: the coaxial SPM's deflections (VJM, MSA), the 3-PUU's paper model against the VJM, the ankle's principal stiffnesses, the convex allocations, the SPM link section.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.mechanisms.puu3 import Puu3
from pardesign.kinematics import closure
from pardesign.io.documents import write_json
from pardesign.model.mechanism import Mechanism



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

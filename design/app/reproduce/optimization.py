"""Optimal designs of the source mechanisms for their papers' objectives, the ankle's Pareto front, the 3-PUU's mass-stiffness front.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any


from pardesign import mechanisms
from pardesign.io.documents import write_json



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
        z_paper = problem.box.unit(decl.defaults())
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

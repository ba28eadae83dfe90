"""Actuator forces along the ankle's gait as constraints and objective of its optimal design.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.io.documents import write_json


from pardesign.app.reproduce.optimization import OPTIMIZATIONS, puu3_mass_stiffness  # noqa: E402
from pardesign.app.reproduce.stiffness import spm_link_section  # noqa: E402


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



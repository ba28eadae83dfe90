"""Inverse dynamics along the ankle's gait, Staicu's motions and the 3-PUU circle, against the papers and the ankle's simplified model.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.app.bench_cases import median_time
from pardesign.io.documents import write_json
from pardesign.model.mechanism import Mechanism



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

"""Figure of a closed-chain inverse dynamics run: actuator forces and powers over time."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from pardesign.analysis.dynamics import InverseDynamics  # noqa: E402
from pardesign.analysis.trajectories import Trajectory  # noqa: E402
from pardesign.viz.plots import save_figure  # noqa: E402


def plot_dynamics(result: InverseDynamics, traj: Trajectory, title: str, path: str | os.PathLike) -> Path:
    """Forces and powers over time, one curve per actuator (like the papers' figures)."""
    path = Path(path)
    units = list(dict.fromkeys(result.units))  # one force panel per unit (N, N m)
    fig, axes = plt.subplots(len(units) + 1, 1, figsize=(7, 3 + 2 * len(units)), sharex=True, layout="constrained")
    for ax, unit in zip(axes, units):
        for i, (n, u) in enumerate(zip(result.actuators, result.units)):
            if u == unit:
                ax.plot(traj.t, result.tau[:, i], label=n)
        ax.set_ylabel(f"{'force' if unit == 'N' else 'torque'} [{unit}]")
    for i, n in enumerate(result.actuators):
        axes[-1].plot(traj.t, result.power[:, i], label=n)
    axes[-1].set_ylabel("power [W]")
    axes[-1].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=10)
    return save_figure(fig, path)

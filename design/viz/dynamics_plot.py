"""Figure of a closed-chain inverse dynamics run: actuator forces and powers over time.

Curves that coincide (Staicu's vertical motion: three equal piston forces) are drawn
dashed on top of each other and named together in the legend ("P_A = P_B = P_C"), so no
curve hides another unsaid; samples at a type-II singularity are shaded."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pardesign.analysis.dynamics import InverseDynamics  # noqa: E402
from pardesign.analysis.trajectories import Trajectory  # noqa: E402
from pardesign.viz.plots import save_figure  # noqa: E402


def _groups(values: np.ndarray, names: list[str], rel_tol: float = 1e-9) -> list[list[int]]:
    """Indices of curves (columns of ``values``) grouped by equality within ``rel_tol``."""
    scale = max(float(np.abs(values).max()), 1e-300)
    groups: list[list[int]] = []
    for i in range(values.shape[1]):
        for g in groups:
            if np.abs(values[:, i] - values[:, g[0]]).max() <= rel_tol * scale:
                g.append(i)
                break
        else:
            groups.append([i])
    return groups


NEAR = 0.01
"""Curves closer than this share of the panel's range look like one: the later is dashed
and its legend entry says how close it is to the earlier."""


def _curves(ax, t: np.ndarray, values: np.ndarray, names: list[str], unit: str) -> None:
    groups = _groups(values, names)
    span = max(float(np.ptp(values)), 1e-300)
    drawn: list[int] = []
    for g in groups:
        label = " = ".join(names[i] for i in g) + (" (identical)" if len(g) > 1 else "")
        column = values[:, g[0]]
        close = [d for d in drawn if np.abs(column - values[:, d]).max() <= NEAR * span]
        if close:
            gap = np.abs(column - values[:, close[0]]).max()
            label += f" (within {gap:.2g} {unit} of {names[close[0]]})"
        ax.plot(t, column, label=label, ls="--" if (len(g) > 1 or close) else "-")
        drawn.append(g[0])


def plot_dynamics(result: InverseDynamics, traj: Trajectory, title: str, path: str | os.PathLike) -> Path:
    """Forces and powers over time, one curve per actuator (like the papers' figures)."""
    path = Path(path)
    units = list(dict.fromkeys(result.units))  # one force panel per unit (N, N m)
    fig, axes = plt.subplots(len(units) + 1, 1, figsize=(7, 3 + 2 * len(units)), sharex=True, layout="constrained")
    for ax, unit in zip(axes, units):
        cols = [i for i, u in enumerate(result.units) if u == unit]
        _curves(ax, traj.t, result.tau[:, cols], [result.actuators[i] for i in cols], unit)
        ax.set_ylabel(f"{'force' if unit == 'N' else 'torque'} [{unit}]")
    _curves(axes[-1], traj.t, result.power, list(result.actuators), "W")
    axes[-1].set_ylabel("power [W]")
    axes[-1].set_xlabel("t [s]")
    singular = result.singular_samples() if result.actuation_condition is not None else np.zeros(0, dtype=int)
    for ax in axes:
        for k in singular:
            ax.axvspan(traj.t[max(k - 1, 0)], traj.t[min(k + 1, traj.size - 1)], color="0.85", zorder=0)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if singular.size:
        axes[0].set_title("shaded: samples at a type-II singularity (forces not reliable)", fontsize=8)
    fig.suptitle(f"{title}: actuator efforts by closed-chain inverse dynamics", fontsize=10)
    return save_figure(fig, path)

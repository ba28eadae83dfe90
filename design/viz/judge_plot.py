"""The figure of MuJoCo's verdict on the inverse dynamics (``mujoco_judge.png``)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pardesign.analysis.mujoco_verdict import JudgeResult  # noqa: E402
from pardesign.viz.plots import save_figure  # noqa: E402


def plot_judge(results: list[JudgeResult], path: str | Path) -> Path:
    """A figure for a design review: per case (a column), the prescribed and simulated
    task coordinates (top; degrees for angles) and the tracking errors on a log scale
    (bottom), with the computed forces and with them scaled by the perturbation."""
    from matplotlib.lines import Line2D

    fig, axes = plt.subplots(2, len(results), figsize=(6.0 * len(results), 7.6), layout="constrained", squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    styles: dict[str, dict[str, Any]] = {"prescribed": {"lw": 4.5, "alpha": 0.3}, "computed": {"lw": 1.3, "ls": "--"},
                                         "perturbed": {"lw": 1.0, "ls": ":"}}
    for col, r in enumerate(results):
        top, bottom = axes[0, col], axes[1, col]
        scale = np.array([180 / math.pi if u == "rad" else 1.0 for u in r.task_units])
        unit = "deg" if all(u == "rad" for u in r.task_units) else "/".join(dict.fromkeys(r.task_units))
        ref, nom, per = r.x_prescribed * scale, r.x_nominal * scale, r.x_perturbed * scale
        for i in range(len(r.task_names)):
            c = colors[i % len(colors)]
            top.plot(r.t, ref[:, i], color=c, **styles["prescribed"])
            top.plot(r.t, nom[:, i], color=c, **styles["computed"])
            top.plot(r.t, per[:, i], color=c, **styles["perturbed"])
        lo, hi = float(ref.min()), float(ref.max())
        margin = 0.6 * max(hi - lo, 1e-9)
        top.set_ylim(lo - margin, hi + margin)  # the prescribed range: the perturbed runs leave it
        outside = np.flatnonzero(((per < lo - margin) | (per > hi + margin)).any(axis=1))
        if outside.size:
            top.text(0.99, 0.03, f"forces x {r.perturbation:g}: off this scale from t = {r.t[outside[0]]:.2f} s",
                     transform=top.transAxes, ha="right", va="bottom", fontsize=8, color="0.3")
        top.legend([Line2D([], [], color=colors[i % len(colors)], lw=2) for i in range(len(r.task_names))],
                   [f"{n} [{unit}]" for n in r.task_names], fontsize=8, loc="upper left", title="task coordinate",
                   title_fontsize=8)
        top.set_ylabel(f"task coordinates [{unit}]")
        top.set_xlabel("t [s]")
        top.set_title(f"{r.mechanism} along {r.trajectory}: platform motion", fontsize=10)
        top.grid(alpha=0.3)
        u = r.error_unit
        bottom.semilogy(r.t[1:], r.error_nominal[1:], color="C0", label=f"computed forces: max {r.max_error_nominal:.2g} {u}")
        bottom.semilogy(r.t[1:], r.error_perturbed[1:], color="C3",
                        label=f"forces x {r.perturbation:g}: max {r.max_error_perturbed:.2g} {u} ({r.factor:.1e} times)")
        early = r.t[1:][0.5 * r.perturbed_acceleration * (r.t[1:] - r.t[0]) ** 2 <= r.max_error_perturbed]
        bottom.semilogy(early, 0.5 * r.perturbed_acceleration * (early - r.t[0]) ** 2, color="0.25", lw=1.0, ls="--",
                        label=f"a t\u00b2/2, a = {r.perturbed_acceleration:.2g} {u}/s\u00b2: extra platform acceleration at t = 0")
        bottom.set_ylabel("platform rotation error [rad]" if u == "rad" else f"platform position error [{u}]")
        bottom.set_xlabel("t [s]")
        bottom.grid(alpha=0.3, which="major")
        bottom.legend(fontsize=8, loc="center left", bbox_to_anchor=(0.1, 0.45))  # between the two curves
        id_text = ", ".join(f"{a} {e:.0e}" for a, e in zip(r.actuators, r.id_relative_error))
        bottom.set_title(f"tracking error (open loop). MuJoCo: RK4, dt = {r.timestep * 1e3:.3g} ms, closures "
                         f"solref ({r.time_constant * 1e3:.3g} ms, 1), solimp {r.impedance:g}\n"
                         f"MuJoCo's inverse dynamics vs ours (relative to peak): {id_text}", fontsize=8)
    handles = [Line2D([], [], color="0.2", **styles[k]) for k in styles]
    labels = ["prescribed", "MuJoCo driven by the computed forces", f"MuJoCo driven by the forces x {results[0].perturbation:g}"]
    fig.legend(handles, labels, loc="outside lower center", ncol=3, fontsize=9, frameon=False)
    worst = max(r.max_error_nominal for r in results)
    exponent = math.floor(math.log10(worst))
    fig.suptitle("MuJoCo judges the computed actuator forces (open loop, no feedback)\n"
                 f"driven by them, the platform follows the prescribed motion to within {worst / 10**exponent:.1f}e{exponent} rad; "
                 f"with {100 * (results[0].perturbation - 1):.0f} % more force it falls away", fontsize=11)
    return save_figure(fig, path)

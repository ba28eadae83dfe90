"""The figure of a certificate (``pardesign.analysis.certify.Paving``): its sub-boxes drawn
over the task box, green where proved, red where a property is violated, amber where
undecided (violet where the generic path's continued branch leaves the home's mode or a
limit); a task of three coordinates as four slices of the third (the boxes that meet
each slice), one of more as the slice through the box's centre in every coordinate after
the first two (the shares in the legend are of the whole box). Written to a temporary file and renamed."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Patch, Rectangle  # noqa: E402
from matplotlib.ticker import FormatStrFormatter  # noqa: E402

from pardesign.analysis.certify import PROVED, UNDECIDED, VIOLATED, Paving  # noqa: E402
from pardesign.io.atomic import atomic_output  # noqa: E402

BRANCH = "branch"
"""The figure's own class: undecided boxes where the branch continued from home (the
generic path) leaves the home's mode or a limit, not bisected further."""
COLOURS = {PROVED: "#4caf50", VIOLATED: "#d32f2f", UNDECIDED: "#ffb300", BRANCH: "#9575cd"}
LABELS = {PROVED: "proved", VIOLATED: "violated", UNDECIDED: "undecided",
          BRANCH: "undecided: branch from home\nleaves its mode or a limit"}


def _classes(paving: Paving) -> list[str]:
    return [BRANCH if s == UNDECIDED and r.startswith("the branch continued from home") else s
            for s, r in zip(paving.status, paving.reasons)]
SLICES = 4
"""Slices of the third coordinate drawn for a task of three coordinates."""


def _panel(ax, paving: Paving, keep: np.ndarray, title: str) -> None:
    classes = _classes(paving)
    for status in (PROVED, VIOLATED, UNDECIDED, BRANCH):
        boxes = [Rectangle((lo[0], lo[1]), hi[0] - lo[0], hi[1] - lo[1])
                 for lo, hi, s, k in zip(paving.lows, paving.highs, classes, keep) if k and s == status]
        if boxes:
            ax.add_collection(PatchCollection(boxes, facecolor=COLOURS[status], edgecolor="white", linewidth=0.2))
    (x0, x1), (y0, y1) = paving.bounds[0], paving.bounds[1]
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.xaxis.set_major_formatter(FormatStrFormatter("%.4g"))
    ax.yaxis.set_major_formatter(FormatStrFormatter("%.4g"))
    ax.set_xlabel(f"{paving.names[0]} [{paving.units[0]}]")
    ax.set_ylabel(f"{paving.names[1]} [{paving.units[1]}]")
    ax.set_title(title, fontsize=9)


def plot_paving(paving: Paving, path: str | os.PathLike) -> Path:
    """Write the figure of ``paving`` to ``path`` (PNG)."""
    shares = paving.shares()
    dim = len(paving.names)
    if dim == 2:
        fig, axes = plt.subplots(1, 1, figsize=(7.5, 6.4))
        _panel(axes, paving, np.ones(len(paving.status), dtype=bool), "")
        axes_list = [axes]
    elif dim == 3:
        fig, grid = plt.subplots(1, SLICES, figsize=(4.2 * SLICES, 4.6))
        lo, hi = paving.bounds[2]
        axes_list = list(grid)
        for ax, value in zip(axes_list, lo + (np.arange(SLICES) + 0.5) * (hi - lo) / SLICES):
            keep = (paving.lows[:, 2] <= value) & (value <= paving.highs[:, 2])
            _panel(ax, paving, keep, f"{paving.names[2]} = {value:.4g} [{paving.units[2]}]")
    else:  # the slice through the box's centre in every coordinate after the first two
        fig, axes = plt.subplots(1, 1, figsize=(7.5, 6.4))
        centre = [0.5 * (lo + hi) for lo, hi in paving.bounds[2:]]
        keep = np.all([(paving.lows[:, k + 2] <= c) & (c <= paving.highs[:, k + 2]) for k, c in enumerate(centre)], axis=0)
        _panel(axes, paving, keep, "slice through the centre: " + ", ".join(
            f"{n} = {c:.4g} [{u}]" for n, u, c in zip(paving.names[2:], paving.units[2:], centre)))
        axes_list = [axes]
    classes = _classes(paving)
    widths = np.array([hi - lo for lo, hi in paving.bounds])
    volume = np.prod((paving.highs - paving.lows) / widths, axis=1) if len(classes) else np.zeros(0)
    branch = float(volume[[k for k, c in enumerate(classes) if c == BRANCH]].sum()) if BRANCH in classes else 0.0
    values = {PROVED: shares[PROVED], VIOLATED: shares[VIOLATED], UNDECIDED: shares[UNDECIDED] - branch, BRANCH: branch}
    shown = [PROVED, VIOLATED, UNDECIDED] + ([BRANCH] if BRANCH in classes else [])
    handles = [Patch(color=COLOURS[s], label=f"{LABELS[s]} ({values[s]:.1%} of the box)") for s in shown]
    fig.legend(handles=handles, loc="lower center", ncol=2, fontsize=9, frameon=False)
    violated: dict[str, int] = {}
    for s, r in zip(paving.status, paving.reasons):
        if s == VIOLATED:
            violated[r] = violated.get(r, 0) + 1
    detail = ("\nviolated: " + ", ".join(f"{r} ({n} boxes)" for r, n in violated.items())) if violated else ""
    fig.suptitle(f"{paving.mechanism}: certified workspace ({paving.path} path)\nprecision {paving.precision:g} of each side, "
                 f"{'stroke' if paving.path == 'closed-form' else 'joint limit'} margin {paving.margin:g}{detail}", fontsize=10)
    fig.tight_layout(rect=(0, 0.07 if dim == 3 else 0.1, 1, 0.9))
    with atomic_output(path) as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)
    return Path(path)

"""Figures of an optimization: the objective map around the optimum, and a Pareto front."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import xarray as xr  # noqa: E402

from pardesign.analysis.indices import index_unit  # noqa: E402
from pardesign.synthesis.optimization import Problem, Result  # noqa: E402
from pardesign.viz.plots import plot_map, save_figure  # noqa: E402


def plot_optimum(problem: Problem, result: Result, ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """The objective map ``ds`` (``optimization.optimum_map``) with the best grid point
    marked and the optimum's coordinates in the title."""
    where = ", ".join(f"{n}={result.design[n]:.4g}" for n, _, _ in problem.vary)
    held = ", ".join(f"{n}={result.design[n]:.4g}" for n, _, _ in problem.vary[2:])
    return plot_map(ds, path, f"{problem.declaration.name}: mean {problem.objective} (blank: part of the workspace lost); "
                    f"{result.method} optimum ({result.status}, X) at {where}"
                    + (f"\nslice through the optimum: {held} held there" if held else ""), mark=result.design)


def plot_pareto(problem: Problem, second: str, rows: list[dict], path: str | os.PathLike) -> Path:
    """The feasible points of an epsilon-constraint front (``optimization.pareto_study``)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    pts = [(r[f"mean {second}"], r[f"mean {problem.objective}"]) for r in rows if r["feasible"]]
    if pts:
        ax.plot(*zip(*pts), "o-")
    ax.set_xlabel(f"mean {second} [{index_unit(second, problem.declaration.task.kind)}]")
    ax.set_ylabel(f"mean {problem.objective}")
    ax.set_title(f"{problem.declaration.name}: Pareto front (epsilon-constraint)", fontsize=10)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)

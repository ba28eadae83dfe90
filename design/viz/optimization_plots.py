"""Figures of an optimization: the objective map around the optimum, and a Pareto front."""

from __future__ import annotations

import math

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pardesign.analysis.indices import index_unit  # noqa: E402
from pardesign.synthesis.optimization import Problem, Result  # noqa: E402
from pardesign.viz.plots import plot_map, save_figure  # noqa: E402


def plot_optimum(problem: Problem, result: Result, ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """The objective map ``ds`` (``optimization.optimum_map``) with the best grid point
    marked and the optimum's coordinates in the title."""
    def value(n: str) -> str:
        prm = problem.declaration.parameter(n)
        v = result.design[n]
        return f"{n}={math.degrees(v):.4g} deg" if prm.unit == "rad" else f"{n}={v:.4g} {prm.unit}"

    where = ", ".join(value(n) for n, _, _ in problem.vary)
    held = ", ".join(value(n) for n, _, _ in problem.vary[2:])
    notes = []
    if held:
        notes.append(f"slice through the optimum: {held} held there")
    if problem.mode is not None:
        notes.append(f"every design in assembly mode {problem.mode} (asked)")
    ok = [s for s in result.start_reports if not s["failed"] and s["feasible"] and s["objective"] is not None]
    if ok:
        best = max(s["objective"] for s in ok) if problem.sense > 0 else min(s["objective"] for s in ok)
        at_best = [s for s in ok if abs(s["objective"] - best) <= 1e-6 * max(abs(best), 1e-12)]
        spread = max((float(np.abs(problem.box.unit(a["design"]) - problem.box.unit(b["design"])).max())
                      for a in at_best for b in at_best), default=0.0)
        if spread > 0.02:
            notes.append(f"not unique: {len(at_best)} starts reach {best:.6g} at designs up to {spread:.0%} of the box apart (a ridge)")
    exclusions = "excluded" if "excluded" in ds else None  # hatched by the constraint that excludes each design
    blank = "" if exclusions else " (blank: part of the workspace lost)"
    return plot_map(ds, path, f"{problem.declaration.name}: {problem.objective_label}{blank}; "
                    f"{result.method} optimum ({result.status}, X) at {where}" + "".join("\n" + n for n in notes), mark=result.design,
                    exclusions=exclusions)


def plot_pareto(problem: Problem, second: str, rows: list[dict], path: str | os.PathLike) -> Path:
    """The feasible points of an epsilon-constraint front (``optimization.pareto_study``)."""
    fig, ax = plt.subplots(figsize=(5.5, 4.2), layout="constrained")
    pts = [(r[f"mean {second}"], r[problem.objective_label]) for r in rows if r["feasible"]]
    if pts:
        ax.plot(*zip(*pts), "o-")
    ax.set_xlabel(f"mean {second} [{index_unit(second, problem.declaration.task)}]")
    unit = "N, N m or W" if problem.trajectory_objective is not None else index_unit(problem.objective, problem.declaration.task)
    ax.set_ylabel(f"{problem.objective_label} [{unit}]")
    ax.set_title(f"{problem.declaration.name}: Pareto front (epsilon-constraint)", fontsize=10)
    ax.grid(alpha=0.3)
    return save_figure(fig, path)

"""PNG figures of performance maps (matplotlib, no screen needed).

Design maps: one panel per index, a colour map over two design parameters (or a curve
over one), the first horizontal, axes labelled with units, a colour bar (logarithmic when
the values span decades), designs that miss part of the workspace hatched, and the best
design marked. Workspace maps: one panel per index over two task coordinates (the middle
slice of a third one, named in the title), infeasible poses grey and singular poses black
(both in the legend), the best pose marked (not on singularity measures). Panels wrap
into rows of three.
Figures are written to a temporary file and renamed.
"""

from __future__ import annotations

import math
import os
from typing import Any
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from pardesign.analysis.maps import best_point  # noqa: E402
from pardesign.io.atomic import atomic_output  # noqa: E402
from pardesign.model.kernel import Reason  # noqa: E402


def _label(ds: xr.Dataset, name: str) -> str:
    unit = ds[name].attrs.get("units", "")
    return f"{name} [{'deg' if unit == 'rad' else unit}]" if unit else name


def _axis_values(ds: xr.Dataset, name: str) -> np.ndarray:
    v = ds[name].values.astype(float)
    return np.degrees(v) if ds[name].attrs.get("units") == "rad" else v


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Write a figure as PNG through a temporary file and a rename, then close it."""
    target = Path(path)
    try:
        with atomic_output(target) as tmp:
            fig.savefig(tmp, dpi=110, bbox_inches="tight", format="png")
    finally:
        plt.close(fig)
    return target


def _index_vars(ds: xr.Dataset) -> list[str]:
    return [n.strip() for n in ds.attrs.get("indices", "").split(",") if n.strip()]


def _hatch_partial(ax, x: np.ndarray, y: np.ndarray, partial: np.ndarray, hatch: str = "///") -> bool:
    """Hatch the cells of a 2-D map where ``partial`` holds (e.g. designs that miss part
    of the workspace)."""
    from matplotlib.patches import Rectangle

    def edges(v: np.ndarray) -> np.ndarray:
        mid = (v[1:] + v[:-1]) / 2 if v.size > 1 else np.array([])
        first = v[0] - (mid[0] - v[0] if mid.size else 0.5)
        last = v[-1] + (v[-1] - mid[-1] if mid.size else 0.5)
        return np.concatenate([[first], mid, [last]])

    ex, ey = edges(np.asarray(x, dtype=float)), edges(np.asarray(y, dtype=float))
    for i, j in zip(*np.nonzero(partial)):
        ax.add_patch(Rectangle((ex[j], ey[i]), ex[j + 1] - ex[j], ey[i + 1] - ey[i], fill=False, hatch=hatch,
                               edgecolor="0.85", linewidth=0))
    return bool(partial.any())


EXCLUSION_HATCHES = ("///", "\\\\\\", "xx", "...", "++", "oo", "--", "||")
"""Hatches of the groups of excluded designs: the workspace lost first, then each constraint."""
FLAT_RELATIVE = 1e-5
"""A panel whose finite values agree to this share of their size is flat: its colours
would show only rounding (or the solver's tolerance), so it is said to be flat."""
PANELS_PER_ROW = 3
"""Panels of a multi-index map wrap into rows of this many."""
DECADES_FOR_LOG = 3.0
"""A colour scale is logarithmic when the positive values span this many decades."""
NO_BEST = ("type1_inverse_condition", "type2_inverse_condition", "type2_measure", "inertia_condition")
"""Singularity and inertia measures: no "best" pose is marked on a workspace map of them."""


def _norm(da: xr.DataArray, values: np.ndarray | None = None):
    """A log colour norm where asked or where the positive values (``values``, default
    ``da``'s) span decades (outliers would swamp a linear scale), else None (linear)."""
    values = np.asarray(da.values if values is None else values, dtype=float)
    positive = values[np.isfinite(values) & (values > 0)]
    if positive.size == 0 or (np.isfinite(values) & (values <= 0)).any():
        return None
    if da.attrs.get("plot_scale") == "log" or np.log10(positive.max() / positive.min()) >= DECADES_FOR_LOG:
        return matplotlib.colors.LogNorm(vmin=max(positive.min(), 1e-12), vmax=positive.max())
    return None


def cut_map(ds: xr.Dataset, cuts: dict[str, float]) -> tuple[xr.Dataset, str]:
    """The map cut at the cells nearest ``cuts`` (dimension -> value, in its SI unit), and
    the cut as text for a title; a ``WorkspaceError`` names a dimension the map does not
    have or a value outside its cells."""
    from pardesign.errors import WorkspaceError

    dims = [str(d) for d in ds.dims if d in ds.coords]
    index: dict[str, int] = {}
    for name, value in cuts.items():
        if name not in dims:
            raise WorkspaceError(f"--slice {name}: the map has no coordinate {name!r}; its coordinates: {', '.join(dims)}")
        axis = np.asarray(ds[name].values, dtype=float)
        half = (axis[1] - axis[0]) / 2 if axis.size > 1 else math.inf  # one cell: the whole box (its bounds are not stored)
        if not np.isfinite(value) or not axis[0] - half - 1e-12 <= value <= axis[-1] + half + 1e-12:
            raise WorkspaceError(f"--slice {name}={value!r} is outside the map: its cells span {axis[0] - half:.6g} to "
                                 f"{axis[-1] + half:.6g} [{ds[name].attrs.get('units', '-')}]")
        index[name] = int(np.argmin(np.abs(axis - value)))
    text = ", ".join(f"{d} = {_fmt_coord(ds, d, i)}" for d, i in index.items())
    return ds.isel(index), text


def plot_map(ds: xr.Dataset, path: str | os.PathLike, title: str | None = None, mark: dict | None = None,
             min_coverage: float = 1.0, reason_variable: str = "reason", exclusions: str | None = None,
             cuts: dict[str, float] | None = None) -> Path:
    """Figure of a design or workspace map (see the module docstring); ``mark`` (a
    coordinate -> value dict) draws an extra point, e.g. an optimizer's optimum. The first
    coordinate is horizontal; panels wrap into rows of ``PANELS_PER_ROW``; a third
    dimension is drawn as small multiples of slices (``_slices``: spread over the slices
    that hold a value, the best's slice among them, each panel titled with where it is cut), and the best point is starred once,
    in its own slice: the best the command prints. In a workspace map, infeasible poses are
    grey and singular ones black, both in the legend. In a design map, designs that miss
    part of the workspace (coverage below 1) are hatched (2-D) or drawn as open circles
    (1-D), and the best design is chosen among those reaching ``min_coverage``. The mask
    of a workspace map comes from ``reason_variable`` (``reason_numeric``: the Pinocchio
    path's, joint limits of passive joints included). A colour scale whose top is a few
    outliers is clipped at the 99th percentile (the colour bar says so). A panel whose
    values agree to ``FLAT_RELATIVE`` is said to be flat instead of coloured by rounding.
    ``exclusions`` names a variable of constraint codes (``optimization._with_exclusions``):
    its designs are hatched by the constraint that excludes them, each in the legend,
    and the designs that lose part of the workspace apart. ``cuts`` (``--slice``: dimension
    -> value) draws the map cut there (``cut_map``); its star is then the best of the cut,
    said so in the legend and the title."""
    from matplotlib.patches import Patch

    cut_text = ""
    if cuts:
        ds, cut_text = cut_map(ds, cuts)

    names = _index_vars(ds)
    workspace = ds.attrs.get("kind") == "workspace map"
    panels = [(name, sel, best) for name in names for sel, best in _slices(ds, name, workspace, min_coverage)]
    sliced = {name: sum(1 for n, _, _ in panels if n == name) > 1 for name in names}
    figure_masks: dict[str, Any] = {}  # the exclusions' legend, once for the figure
    # one colour scale per index over all its slices: small multiples are read against each other
    scale_values = {name: np.concatenate([np.asarray(ds[name].isel(sel).values, dtype=float).ravel()
                                          for n, sel, _ in panels if n == name]) for name in names}
    ncols = min(PANELS_PER_ROW, max(1, len(panels)))
    nrows = -(-len(panels) // ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(5.4 * ncols, 4.4 * nrows), squeeze=False, layout="constrained")
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax, (name, mid, best) in zip(axes.flat, panels):
        da = ds[name]
        dims = [str(d) for d in da.dims]
        extra = "".join(f", {d} = {_fmt_coord(ds, d, i)}" for d, i in mid.items())
        da = da.isel(mid)
        dims = dims[:2]
        reason = ds[reason_variable].isel(mid) if workspace else None
        coverage = ds["coverage"].isel(mid) if (not workspace and "coverage" in ds) else None
        hatched, masks = False, []
        partial_1d = None
        if da.ndim == 1:
            x = _axis_values(ds, dims[0])
            ax.plot(x, da.values, "-o", ms=3)
            if coverage is not None:
                partial_1d = coverage.values < 1.0
                if partial_1d.any():
                    ax.plot(x[partial_1d], da.values[partial_1d], "o", ms=7, mfc="white", mec="C3", label="part of the workspace unreachable")
            ax.set_xlabel(_label(ds, dims[0]))
            ax.set_ylabel(name)
        else:
            xs, ys = dims[0], dims[1]  # the first coordinate horizontal
            x, y = _axis_values(ds, xs), _axis_values(ds, ys)
            Z = da.transpose(ys, xs).values
            if workspace:
                assert reason is not None
                r = reason.transpose(ys, xs).values
                other = r == Reason.OTHER_ASSEMBLY_MODE
                ax.pcolormesh(x, y, np.where(r == Reason.SINGULAR, 1.0, np.where(other, 0.25, np.where(r != Reason.FEASIBLE, 0.5, np.nan))),
                              cmap="gray_r", vmin=0, vmax=1, shading="nearest")
                shown = ~np.isfinite(Z)  # where the grey and black layer is not covered by values
                if ((r != Reason.FEASIBLE) & (r != Reason.SINGULAR) & ~other & shown).any():
                    masks.append(Patch(facecolor="0.5", label="not feasible (unreachable, joint limit, not converged)"))
                if (other & shown).any():
                    masks.append(Patch(facecolor="0.75", label="only in another assembly mode (beyond a singularity)"))
                if ((r == Reason.SINGULAR) & shown).any():
                    masks.append(Patch(facecolor="black", label="singular (inverse condition below the tolerance)"))
                if (r == Reason.SINGULAR).all():
                    ax.text(0.5, 0.5, "every pose of this slice is singular:\nthe index is not defined here", transform=ax.transAxes,
                            ha="center", va="center", color="white", fontsize=9)
            norm = _norm(da, scale_values[name])
            every = scale_values[name][np.isfinite(scale_values[name])]
            top = float(np.percentile(every, 99)) if every.size else np.nan
            clipped = norm is None and every.size > 20 and every.max() - every.min() > 3 * (top - every.min()) > 0
            flat = every.size > 1 and float(every.max() - every.min()) <= FLAT_RELATIVE * max(float(np.abs(every).max()), 1e-300)
            if flat:  # one colour, and the panel says what the value is
                norm, clipped = None, False
                ax.text(0.5, 0.04, f"flat: {float(every.mean()):.6g} to within {float(every.max() - every.min()):.1g} "
                        "(not coloured by rounding)", transform=ax.transAxes, ha="center", fontsize=8,
                        bbox={"facecolor": "white", "alpha": 0.85, "linewidth": 0})
            if np.isfinite(Z).any() and flat:  # one colour: the value is in the panel's text
                ax.pcolormesh(x, y, np.where(np.isfinite(Z), 0.6, np.nan), shading="nearest", cmap="viridis", vmin=0, vmax=1)
            elif np.isfinite(Z).any():  # a slice with no value at all gets no colour bar that would mean nothing
                limits = {} if norm is not None else {"vmin": float(every.min()), "vmax": top if clipped else float(every.max())}
                mesh = ax.pcolormesh(x, y, Z, shading="nearest", cmap="viridis", norm=norm, **limits)
                fig.colorbar(mesh, ax=ax, extend="max" if clipped else "neither",
                             label=f"{name} [{da.attrs.get('units', '-')}]" + (f" (clipped at the 99th percentile; max {every.max():.3g})" if clipped else ""))
            if workspace:  # a measure shown where the pose is not feasible (a joint limit): hatched over it
                covered = (r != Reason.FEASIBLE) & np.isfinite(Z)
                if covered.any() and _hatch_partial(ax, x, y, covered):
                    masks.append(Patch(facecolor="none", edgecolor="0.5", hatch="///",
                                       label="not feasible, measure shown (e.g. a joint limit)"))
            if exclusions is not None:
                codes = ds[exclusions].isel(mid).transpose(ys, xs).values
                constraints = [c for c in str(ds[exclusions].attrs.get("constraints", "")).split("; ") if c]
                groups = [(-1, "part of the workspace unreachable")] + [(k + 1, f"excluded by {c}") for k, c in enumerate(constraints)]
                for (code_value, label), hatch in zip(groups, EXCLUSION_HATCHES):
                    if _hatch_partial(ax, x, y, codes == code_value, hatch):
                        masks.append(Patch(facecolor="none", edgecolor="0.5", hatch=hatch, label=label))
            elif coverage is not None:
                hatched = _hatch_partial(ax, x, y, coverage.transpose(ys, xs).values < 1.0)
                if hatched:
                    masks.append(Patch(facecolor="none", edgecolor="0.5", hatch="///", label="part of the workspace unreachable"))
            ax.set_xlabel(_label(ds, xs))
            ax.set_ylabel(_label(ds, ys))
        handles = []
        if best is not None:  # the best of the whole map, drawn in the slice that holds it (the one the command prints)
            label = f"best {best[name]:.4g}" + (" of this cut" + (" and its slices" if sliced[name] else "") if cut_text
                                                 else " (of every slice)" if sliced[name] else "")
            if da.ndim == 1:
                handles += ax.plot([_conv(ds, dims[0], best[dims[0]])], [best[name]], "r*", ms=14, label=label)
            else:
                handles += ax.plot([_conv(ds, dims[0], best[dims[0]])], [_conv(ds, dims[1], best[dims[1]])], "r*", ms=14,
                                   label=label)
        if mark is not None and da.ndim == 2:
            handles += ax.plot([_conv(ds, dims[0], mark[dims[0]])], [_conv(ds, dims[1], mark[dims[1]])], "wX", ms=12,
                               markeredgecolor="k", label="optimum")
        if masks and exclusions is not None:  # under the figure: the optimum may sit in any corner of a panel
            figure_masks.update({str(m.get_label()): m for m in masks})
        elif masks:  # what the grey, black and hatched areas are
            ax.add_artist(ax.legend(handles=masks, loc="lower left", fontsize=7, framealpha=0.85))
        if handles or (partial_1d is not None and partial_1d.any()):
            ax.legend(loc="upper right", fontsize=8, framealpha=0.85)
        ax.set_title(f"{name}{extra}", fontsize=10)
    if figure_masks:
        fig.legend(handles=list(figure_masks.values()), loc="outside lower center", ncols=min(3, len(figure_masks)), fontsize=8)
    kind = ds.attrs.get("kind", "map")
    fig.suptitle((title or f"{ds.attrs.get('mechanism', '')}: {kind}") + (f", cut at {cut_text}" if cut_text else ""), fontsize=11)
    return save_figure(fig, path)


SLICES = 4
"""Slices drawn of a map's third dimension (small multiples), the best's slice among them."""


def _slices(ds: xr.Dataset, name: str, workspace: bool, min_coverage: float) -> list[tuple[dict[str, int], dict | None]]:
    """The panels of one index: ``(selection of the dimensions past the first two, the
    map's best point if it lies in that slice)``. A map of two dimensions or fewer is one
    panel; a third dimension is drawn as ``SLICES`` slices spread over it, always
    including the one that holds the best point; dimensions past the third are held at
    the best point (their middle where there is none). So the star is drawn once, where
    the best that the command prints is."""
    da = ds[name]
    dims = [str(d) for d in da.dims]
    sub = ds[[name] + (["coverage"] if not workspace and "coverage" in ds else [])]
    best = None if (workspace and name in NO_BEST) else best_point(sub, name, min_coverage)
    if len(dims) <= 2:
        return [({}, best)]
    at = {d: (int(np.argmin(np.abs(ds[d].values - best[d]))) if best is not None else da.sizes[d] // 2) for d in dims[2:]}
    third, n = dims[2], da.sizes[dims[2]]
    held = {d: at[d] for d in dims[3:]}
    # spread over the slices that hold a value (a slice wholly outside the workspace shows nothing)
    filled = np.flatnonzero(np.isfinite(np.asarray(da.isel(held).transpose(third, ...).values, dtype=float)).reshape(n, -1).any(axis=1))
    first, last = (int(filled[0]), int(filled[-1])) if filled.size else (0, n - 1)
    count = min(last - first + 1, SLICES)
    chosen = sorted(set(np.linspace(first, last, count).round().astype(int).tolist()) | {at[third]})
    if len(chosen) > SLICES:  # the best's slice replaces its nearest neighbour among the spread ones
        nearest = min((c for c in chosen if c != at[third]), key=lambda c: abs(c - at[third]))
        chosen.remove(nearest)
    return [({third: k, **held}, best if k == at[third] else None) for k in chosen]


def _conv(ds: xr.Dataset, dim: str, value: float) -> float:
    return float(np.degrees(value)) if ds[dim].attrs.get("units") == "rad" else value


def _fmt_coord(ds: xr.Dataset, dim: str, i: int) -> str:
    v = float(ds[dim].values[i])
    unit = ds[dim].attrs.get("units", "")
    return f"{np.degrees(v):.3g} deg" if unit == "rad" else f"{v:.3g} {unit}"

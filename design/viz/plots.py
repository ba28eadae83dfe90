"""PNG figures of performance maps (matplotlib, no screen needed).

Design maps: one panel per index, a colour map over two design parameters (or a curve
over one), axes labelled with units, a colour bar, and the best design marked. Workspace
maps: one panel per index over two task coordinates (the middle slice of a third one,
named in the title), infeasible poses grey, singular poses black, the best pose marked.
Figures are written to a temporary file and renamed.
"""

from __future__ import annotations

import os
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


def _hatch_partial(ax, x: np.ndarray, y: np.ndarray, partial: np.ndarray) -> bool:
    """Hatch the cells of a 2-D design map whose designs miss part of the workspace."""
    from matplotlib.patches import Rectangle

    def edges(v: np.ndarray) -> np.ndarray:
        mid = (v[1:] + v[:-1]) / 2 if v.size > 1 else np.array([])
        first = v[0] - (mid[0] - v[0] if mid.size else 0.5)
        last = v[-1] + (v[-1] - mid[-1] if mid.size else 0.5)
        return np.concatenate([[first], mid, [last]])

    ex, ey = edges(np.asarray(x, dtype=float)), edges(np.asarray(y, dtype=float))
    for i, j in zip(*np.nonzero(partial)):
        ax.add_patch(Rectangle((ex[j], ey[i]), ex[j + 1] - ex[j], ey[i + 1] - ey[i], fill=False, hatch="///",
                               edgecolor="0.85", linewidth=0))
    return bool(partial.any())


def plot_map(ds: xr.Dataset, path: str | os.PathLike, title: str | None = None, mark: dict | None = None,
             min_coverage: float = 1.0) -> Path:
    """Figure of a design or workspace map (see the module docstring); ``mark`` (a
    coordinate -> value dict) draws an extra point, e.g. an optimizer's optimum. In a
    design map, designs that miss part of the workspace (coverage below 1) are hatched
    (2-D) or drawn as open circles (1-D), and the best design is chosen among those
    reaching ``min_coverage``."""
    names = _index_vars(ds)
    workspace = ds.attrs.get("kind") == "workspace map"
    fig, axes = plt.subplots(1, len(names), figsize=(5.6 * len(names), 4.4), squeeze=False, layout="constrained")
    for ax, name in zip(axes[0], names):
        da = ds[name]
        dims = [str(d) for d in da.dims]
        mid = {d: da.sizes[d] // 2 for d in dims[2:]}  # middle slice of extra dimensions
        extra = "".join(f", {d} = {_fmt_coord(ds, d, i)}" for d, i in mid.items())
        da = da.isel(mid)
        dims = dims[:2]
        reason = ds["reason"].isel(mid) if workspace else None
        coverage = ds["coverage"].isel(mid).transpose(*dims) if (not workspace and "coverage" in ds) else None
        partial = coverage.values < 1.0 if coverage is not None else None
        hatched = False
        if da.ndim == 1:
            x = _axis_values(ds, dims[0])
            ax.plot(x, da.values, "-o", ms=3)
            if partial is not None and partial.any():
                ax.plot(x[partial], da.values[partial], "o", ms=7, mfc="white", mec="C3", label="part of the workspace unreachable")
            ax.set_xlabel(_label(ds, dims[0]))
            ax.set_ylabel(name)
        else:
            y, x = _axis_values(ds, dims[0]), _axis_values(ds, dims[1])
            if workspace:
                assert reason is not None
                r = reason.values
                ax.pcolormesh(x, y, np.where(r == Reason.SINGULAR, 1.0, np.where(r != Reason.FEASIBLE, 0.5, np.nan)), cmap="gray_r", vmin=0, vmax=1, shading="nearest")
            norm = None
            if da.attrs.get("plot_scale") == "log" and np.nanmax(da.values) > 0:
                positive = da.values[da.values > 0]
                norm = matplotlib.colors.LogNorm(vmin=max(positive.min(), 1e-6), vmax=positive.max())
            mesh = ax.pcolormesh(x, y, da.values, shading="nearest", cmap="viridis", norm=norm)
            fig.colorbar(mesh, ax=ax, label=f"{name} [{da.attrs.get('units', '-')}]")
            if partial is not None:
                hatched = _hatch_partial(ax, x, y, partial)
            ax.set_xlabel(_label(ds, dims[1]))
            ax.set_ylabel(_label(ds, dims[0]))
        one = da.to_dataset(name=name)
        if coverage is not None:
            one["coverage"] = coverage
        best = best_point(one, name, min_coverage)
        if best is not None:
            if da.ndim == 1:
                ax.plot([_conv(ds, dims[0], best[dims[0]])], [best[name]], "r*", ms=14, label="best")
            else:
                ax.plot([_conv(ds, dims[1], best[dims[1]])], [_conv(ds, dims[0], best[dims[0]])], "r*", ms=14, label=f"best {best[name]:.4g}")
        if mark is not None and da.ndim == 2:
            ax.plot([_conv(ds, dims[1], mark[dims[1]])], [_conv(ds, dims[0], mark[dims[0]])], "wX", ms=12,
                    markeredgecolor="k", label="optimum")
        if hatched:
            from matplotlib.patches import Patch

            ax.add_artist(ax.legend(handles=[Patch(facecolor="none", edgecolor="0.5", hatch="///",
                                                   label="part of the workspace unreachable")], loc="lower left", fontsize=8))
        if best is not None or mark is not None or (partial is not None and da.ndim == 1 and partial.any()):
            ax.legend(loc="best", fontsize=8)
        ax.set_title(f"{name}{extra}", fontsize=10)
    kind = ds.attrs.get("kind", "map")
    fig.suptitle(title or f"{ds.attrs.get('mechanism', '')}: {kind}", fontsize=11)
    return save_figure(fig, path)


def _conv(ds: xr.Dataset, dim: str, value: float) -> float:
    return float(np.degrees(value)) if ds[dim].attrs.get("units") == "rad" else value


def _fmt_coord(ds: xr.Dataset, dim: str, i: int) -> str:
    v = float(ds[dim].values[i])
    unit = ds[dim].attrs.get("units", "")
    return f"{np.degrees(v):.3g} deg" if unit == "rad" else f"{v:.3g} {unit}"

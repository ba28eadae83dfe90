"""Interactive maps: a self-contained HTML page of a design or workspace map (plotly, the
optional extra ``[html]``; the page carries plotly.js and needs no network).

One heatmap per index over the map's first two dimensions (the first horizontal, angles
in degrees), as in the PNG figure. Hovering any cell, a blank one included, shows its
coordinates, every index of the map, and why it is what it is: the coverage and status of
a design, the feasibility reason of a pose, the constraint that excludes a design of an
optimizer's objective map. A third dimension is a slider; dimensions past it are held at
the best point (or where ``--slice`` cut them), named in the title. The best point of
each index is starred and an optimizer's optimum crossed.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from pardesign.analysis.maps import best_point
from pardesign.errors import UsageError
from pardesign.io.atomic import atomic_output
from pardesign.model.kernel import REASONS

INSTALL_HINT = "pip install 'parallel-design[html]' (or pip install plotly)"


def require_plotly(option: str = "--html") -> None:
    """A usage error naming the install command when plotly is missing (checked before
    any work)."""
    try:
        import plotly  # noqa: F401
    except ImportError:
        raise UsageError(f"{option} writes an interactive page with plotly, which is not installed: {INSTALL_HINT}") from None


def _index_names(ds: xr.Dataset) -> list[str]:
    return [n.strip() for n in str(ds.attrs.get("indices", "")).split(",") if n.strip() in ds]


def _shown(ds: xr.Dataset, dim: str) -> tuple[np.ndarray, str]:
    """A dimension's values as shown (degrees for radians) and its unit."""
    v = np.asarray(ds[dim].values, dtype=float)
    unit = str(ds[dim].attrs.get("units", ""))
    return (np.degrees(v), "deg") if unit == "rad" else (v, unit)


def _number(v: float, unit: str = "") -> str:
    if not math.isfinite(v):
        return "none"
    return f"{v:.5g}" + (f" {unit}" if unit and unit not in ("1", "-") else "")


def _flag_labels(da: xr.DataArray) -> dict[int, str]:
    values = da.attrs.get("flag_values")
    meanings = str(da.attrs.get("flag_meanings", "")).split()
    if values is None or len(meanings) != len(np.atleast_1d(values)):
        return {}
    return {int(k): m.replace("_", " ") for k, m in zip(np.atleast_1d(values), meanings)}


def _exclusion_labels(da: xr.DataArray) -> dict[int, str]:
    constraints = [c for c in str(da.attrs.get("constraints", "")).split("; ") if c]
    return {0: "every constraint holds", -1: "part of the workspace lost", **{k + 1: f"violates {c}" for k, c in enumerate(constraints)}}


def _flag(code: Any, table: dict[int, str]) -> str:
    """The label of a stored flag (blank in an optimizer's map where a constraint excludes the design)."""
    value = float(code)
    return "none" if not math.isfinite(value) else table.get(int(value), str(int(value)))


def hover_texts(ds: xr.Dataset) -> np.ndarray:
    """The hover text of every cell of ``ds`` (an array of its index variables' shape):
    coordinates, every index, and the coverage, status, reason or exclusion there."""
    names = _index_names(ds)
    dims = [str(d) for d in ds[names[0]].dims]
    shape = ds[names[0]].shape
    columns: list[tuple[str, Any]] = []
    for d in dims:
        values, unit = _shown(ds, d)
        columns.append((d, lambda idx, d=d, values=values, unit=unit: _number(float(values[idx[dims.index(d)]]), unit)))
    for n in names:
        arr = np.asarray(ds[n].transpose(*dims).values, dtype=float)
        unit = str(ds[n].attrs.get("units", ""))
        columns.append((n, lambda idx, arr=arr, unit=unit: _number(float(arr[idx]), unit)))
    if "coverage" in ds and set(ds["coverage"].dims) == set(dims):
        cov = np.asarray(ds["coverage"].transpose(*dims).values, dtype=float)
        if "workspace" in str(ds["coverage"].attrs.get("long_name", "")):
            columns.append(("coverage", lambda idx: f"{100 * cov[idx]:.1f} % of the workspace" if math.isfinite(cov[idx]) else "none"))
        else:  # an optimizer's map of a trajectory objective: 1 where every constraint holds
            columns.append(("every constraint holds", lambda idx: "none" if not math.isfinite(cov[idx]) else ("yes" if cov[idx] > 0.5 else "no")))
    reasons = dict(enumerate(REASONS))
    for var, labels in (("design_status", None), ("reason", reasons), ("reason_numeric", reasons), ("excluded", None)):
        if var in ds and set(ds[var].dims) == set(dims):
            codes = np.asarray(ds[var].transpose(*dims).values)
            table = labels or (_exclusion_labels(ds[var]) if var == "excluded" else _flag_labels(ds[var]))
            columns.append((var.replace("_", " "), lambda idx, codes=codes, table=table: _flag(codes[idx], table)))
    out = np.empty(shape, dtype=object)
    for idx in np.ndindex(*shape):
        out[idx] = "<br>".join(f"{label} = {fmt(idx)}" for label, fmt in columns)
    return out


def _held(ds: xr.Dataset, name: str, min_coverage: float) -> dict[str, int]:
    """Cells at which the dimensions past the third are held: the best point of ``name``
    (the middle where there is none)."""
    dims = [str(d) for d in ds[name].dims]
    if len(dims) <= 3:
        return {}
    sub = ds[[name] + (["coverage"] if "coverage" in ds else [])]
    best = best_point(sub, name, min_coverage)
    return {d: (int(np.argmin(np.abs(ds[d].values - best[d]))) if best is not None else ds.sizes[d] // 2) for d in dims[3:]}


def map_figure(ds: xr.Dataset, title: str, min_coverage: float = 1.0, mark: dict[str, float] | None = None,
               cut_text: str = "", mark_text: str = "", mark_value: float | None = None) -> Any:
    """The plotly figure of a map (see the module docstring); ``mark`` (coordinate ->
    value, SI) is drawn as a cross, e.g. an optimizer's optimum, with ``mark_text`` as its
    hover and ``mark_value`` as its height on a map of one coordinate."""
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    names = _index_names(ds)
    if not names:
        raise UsageError("the map has no index to draw")
    held = _held(ds, names[0], min_coverage)
    if held:
        ds = ds.isel(held)
        cut_text = ", ".join([t for t in [cut_text] if t] + [f"{d} held at {_number(float(_shown(ds, d)[0]), _shown(ds, d)[1])}" for d in held])
    dims = [str(d) for d in ds[names[0]].dims]
    texts = hover_texts(ds)
    cols = min(len(names), 2)
    rows = math.ceil(len(names) / cols)
    fig = make_subplots(rows=rows, cols=cols, subplot_titles=[f"{n} [{ds[n].attrs.get('units', '-')}]" for n in names],
                        horizontal_spacing=0.14, vertical_spacing=0.16 if rows > 1 else 0.1)
    x, xunit = _shown(ds, dims[0])
    y, yunit = _shown(ds, dims[1]) if len(dims) > 1 else (None, "")
    third = dims[2] if len(dims) > 2 else None
    start = 0
    if third is not None:  # the slider starts at the best point's slice
        best = best_point(ds[[names[0]] + (["coverage"] if "coverage" in ds else [])], names[0], min_coverage)
        start = int(np.argmin(np.abs(ds[third].values - best[third]))) if best is not None else ds.sizes[third] // 2

    # one colour scale per index over the whole map: a slider's slices compare
    scales = {n: (float(np.nanmin(v)), float(np.nanmax(v))) if np.isfinite(v := np.asarray(ds[n].values, dtype=float)).any() else (None, None)
              for n in names}

    def panel(n: str, k: int | None) -> Any:
        z = np.asarray(ds[n].transpose(*dims).values, dtype=float)
        t = texts
        if k is not None:
            z, t = z[:, :, k], texts[:, :, k]
        if y is None:
            return go.Scatter(x=x, y=z, text=t, mode="lines+markers", hovertemplate="%{text}<extra></extra>", showlegend=False)
        # plotly's heatmap rows are y: the transposed grid (first dimension horizontal)
        return go.Heatmap(x=x, y=y, z=z.T, text=t.T, hovertemplate="%{text}<extra></extra>", hoverongaps=True,
                          zmin=scales[n][0], zmax=scales[n][1], colorscale="Viridis", reversescale=ds[n].attrs.get("better") == "lower",
                          colorbar={"len": 0.9 / rows, "y": 1 - (names.index(n) // cols + 0.5) / rows, "x": 0.45 + 0.55 * (names.index(n) % cols)
                                    if cols > 1 else 1.02, "thickness": 12})

    def conv(at: dict[str, float], d: str, unit: str) -> float:
        return float(np.degrees(at[d])) if unit == "deg" else float(at[d])

    bests = {n: best_point(ds[[n] + (["coverage"] if "coverage" in ds else [])], n, min_coverage) for n in names}
    marks = [("best", "star", "white")] + ([("optimum", "x", "red")] if mark else [])

    def markers(n: str, k: int | None) -> list[Any]:
        """The star of ``n``'s best (and the optimum's cross), drawn on the slice that holds it only."""
        out = []
        for label, symbol, colour in marks:
            at: dict[str, float] = (bests[n] if label == "best" else mark) or {}
            here = bool(at) and all(d in at for d in dims[: 1 if y is None else 2]) and (
                k is None or third not in at or int(np.argmin(np.abs(ds[third].values - at[third]))) == k)
            if label == "best":  # the best is a cell of the map: its hover is the cell's
                cell_index = tuple(int(np.argmin(np.abs(ds[d].values - at[d]))) if d in at else 0 for d in dims)
                text, height = (str(texts[cell_index]), at.get(n)) if here else ("", None)
            else:  # the optimum lies between cells: its own design and value
                text, height = mark_text, mark_value
            if y is None:  # a map of one coordinate: the marker at its value
                here = here and height is not None and math.isfinite(height)
                px, py = ([conv(at, dims[0], xunit)], [height]) if here else ([], [])
            else:
                px, py = ([conv(at, dims[0], xunit)], [conv(at, dims[1], yunit)]) if here else ([], [])
            heading = label + (f" of {n}" if label == "best" else "")
            out.append(go.Scatter(x=px, y=py, mode="markers", name=label, showlegend=n == names[0], legendgroup=label,
                                  marker={"symbol": symbol, "size": 14, "color": colour, "line": {"width": 1.5, "color": "black"}},
                                  hovertemplate=f"<b>{heading}</b><br>{text}<extra></extra>"))
        return out

    k0 = start if third else None
    for i, n in enumerate(names):
        fig.add_trace(panel(n, k0), row=i // cols + 1, col=i % cols + 1)
    for i, n in enumerate(names):
        for trace in markers(n, k0):
            fig.add_trace(trace, row=i // cols + 1, col=i % cols + 1)
    fig.update_xaxes(showgrid=False, zeroline=False)
    fig.update_yaxes(showgrid=False, zeroline=False)
    for i in range(len(names)):
        fig.update_xaxes(title_text=f"{dims[0]} [{xunit or '-'}]", row=i // cols + 1, col=i % cols + 1)
        if y is not None:
            fig.update_yaxes(title_text=f"{dims[1]} [{yunit or '-'}]", row=i // cols + 1, col=i % cols + 1)
    if third is not None:
        values, unit = _shown(ds, third)
        fig.frames = [go.Frame(name=str(k), data=[panel(n, k) for n in names] + [t for n in names for t in markers(n, k)],
                               traces=list(range(len(names) * (1 + len(marks))))) for k in range(ds.sizes[third])]
        fig.update_layout(sliders=[{"active": start, "currentvalue": {"prefix": f"{third} = "}, "pad": {"t": 40},
                                    "steps": [{"label": _number(float(values[k]), unit), "method": "animate",
                                               "args": [[str(k)], {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
                                                                   "transition": {"duration": 0}}]}
                                              for k in range(ds.sizes[third])]}])
    note = "; ".join([t for t in [cut_text] if t] + ["grey: no value (hover for the reason)"])
    heading = f"{title}<br><sup>{note}</sup>"
    fig.update_layout(title={"text": heading}, plot_bgcolor="#d0d0d0", height=430 * rows + (90 if third else 40), width=1000 if cols > 1 else 640,
                      legend={"orientation": "h", "x": 1.0, "xanchor": "right", "y": 1.0, "yanchor": "bottom"}, template="plotly_white")
    return fig


def write_html(fig: Any, path: str | os.PathLike) -> Path:
    """``fig`` as one self-contained page (plotly.js inside, the figure's title as the
    page's), written atomically."""
    import html
    import re

    path = Path(path)
    page = fig.to_html(include_plotlyjs=True, full_html=True, div_id="pardesign-map", auto_play=False,
                       config={"displaylogo": False, "responsive": True})
    heading = re.sub(r"<[^>]+>", " ", str(fig.layout.title.text or "pardesign")).split("  ")[0].strip()
    page = page.replace("<head>", f"<head><title>{html.escape(heading)}</title>", 1)
    with atomic_output(path) as tmp:
        Path(tmp).write_text(page, encoding="utf-8")
    return path

"""An interactive drawing: the mechanism with a slider for each design parameter and each
task coordinate (``show --out FILE.html``; plotly, the optional extra ``[html]``).

Every slider varies one quantity over its range (a parameter's bounds, a coordinate's
prescribed workspace), the others at the base design and pose; moving one puts the others
back at their base values, and the title says what is drawn. Each step is a configuration
the tool closed (``closure.inverse_kinematics``, continued from the home assembly of that
design, so a step never jumps to another assembly mode); a step that does not close is
drawn empty, with the reason in the title. The drawing is the PNG drawing's scene
(``pardesign.viz.drawing.scene``), so both show the same links, joints and platform.
Parameters that do not move the drawing (masses, sections) get no slider and are named.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from pardesign.errors import MechanismError
from pardesign.kinematics import closure
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism
from pardesign.viz.drawing import Scene, scene

KIND_SYMBOLS = {"revolute": "circle", "prismatic": "square", "universal": "diamond", "spherical": "x"}
TRACES = ("links", "guides", "anchors", *KIND_SYMBOLS, "actuated", "cuts", "frame x", "frame y", "frame z", "platform")
"""The page's traces, one per kind of element, in this order: each step restyles all of them."""


def _polyline(parts: list[np.ndarray]) -> np.ndarray:
    """Polylines as one array with NaN rows between them (one trace, gaps between parts)."""
    if not parts:
        return np.zeros((0, 3))
    rows: list[np.ndarray] = []
    for p in parts:
        rows += [np.atleast_2d(p), np.full((1, 3), np.nan)]
    return np.vstack(rows[:-1])


def _points(sc: Scene) -> dict[str, np.ndarray]:
    """Each trace's points (n x 3) of a scene."""
    out = {"links": _polyline(sc.links), "guides": _polyline(sc.guides),
           "anchors": np.array(sc.anchors).reshape(-1, 3)}
    for kind in KIND_SYMBOLS:
        out[kind] = np.array([p for p, k, act, _ in sc.joints if k == kind and not act]).reshape(-1, 3)
    out["actuated"] = np.array([p for p, _, act, _ in sc.joints if act]).reshape(-1, 3)
    out["cuts"] = np.array([p for p, _ in sc.cuts]).reshape(-1, 3)
    for start, tip, colour in sc.frame:
        out["frame " + {"r": "x", "g": "y", "b": "z"}[colour]] = np.vstack([start, tip])
    for axis in ("x", "y", "z"):
        out.setdefault("frame " + axis, np.zeros((0, 3)))
    out["platform"] = np.vstack([sc.platform, sc.platform[:1]]) if sc.platform is not None else np.zeros((0, 3))
    return out


def _coords(a: np.ndarray) -> list[list[float | None]]:
    """x, y, z lists for plotly, NaN as None (a gap)."""
    return [[None if not math.isfinite(v) else float(v) for v in a[:, k]] for k in range(3)]


def _shown(value: float, unit: str) -> str:
    shown = math.degrees(value) if unit == "rad" else value
    return f"{shown + 0.0:.3g} {'deg' if unit == 'rad' else unit}".replace("-0 ", "0 ")  # no "-0 deg"


def _steps(lower: float, upper: float, base: float, count: int) -> list[float]:
    """``count`` values over [lower, upper], the base value among them: it replaces the
    grid value within a hundredth of a step of it, or is added between two."""
    grid = np.linspace(lower, upper, count)
    near = np.abs(grid - base) <= 0.01 * (upper - lower) / max(count - 1, 1)
    return sorted([float(v) for v in grid[~near]] + [float(base)])


def _same(a: Scene, b: Scene) -> bool:
    """Whether two scenes draw the same (every trace's points equal to 1e-12 m)."""
    pa, pb = _points(a), _points(b)
    return all(pa[t].shape == pb[t].shape and np.allclose(pa[t], pb[t], atol=1e-12, equal_nan=True) for t in TRACES)


class _Step:
    """One slider position: its label, the title it sets and the scene drawn (None: does not close)."""

    def __init__(self, label: str, title: str, sc: Scene | None):
        self.label, self.title, self.scene = label, title, sc


def drawing_figure(decl: MechanismDeclaration, design: dict[str, float], pose: np.ndarray, steps: int = 9) -> Any:
    """The interactive drawing of ``decl`` at ``design`` and ``pose`` (see the module docstring)."""
    import plotly.graph_objects as go

    base_mech = Mechanism(decl, design)
    base_q = closure.inverse_kinematics(base_mech, pose).q
    base_scene = scene(base_mech, base_q)
    planar = base_scene.planar
    pose_text = ", ".join(f"{n} = {_shown(float(v), u)}" for n, v, u in zip(base_mech.task.names, pose, base_mech.task.units))

    def closed(mech: Mechanism, x: np.ndarray) -> tuple[Scene | None, str]:
        try:
            # steps far from home (a redundant SPM, a bound of a length) meet singular
            # Jacobians on the way; each step is kept only if the closure converged
            with np.errstate(all="ignore"):
                return scene(mech, closure.inverse_kinematics(mech, x).q), ""
        except MechanismError as exc:
            return None, str(exc)

    sliders: list[tuple[str, int, list[_Step]]] = []  # (quantity, base step, steps)
    unmoved: list[str] = []
    structural = [prm.name for prm in decl.parameters if prm.integer]
    for prm in decl.parameters:
        if prm.integer:
            continue  # a structural choice (number of legs): another mechanism, not a slider
        base_value = float(base_mech.design[prm.name])
        values = _steps(prm.lower, prm.upper, base_value, steps)
        row: list[_Step] = []
        for v in values:
            try:
                mech = Mechanism(decl, {**base_mech.design, prm.name: v})
                sc, why = closed(mech, pose)
            except MechanismError as exc:
                sc, why = None, str(exc)
            state = f"{prm.name} = {_shown(v, prm.unit)}; the rest at the base design and pose"
            row.append(_Step(_shown(v, prm.unit), state + (f"<br><sup>does not close: {why}</sup>" if sc is None else ""), sc))
        if all(s.scene is not None and _same(s.scene, base_scene) for s in row):
            unmoved.append(prm.name)
            continue
        sliders.append((prm.name, values.index(base_value), row))
    for k, (name, unit) in enumerate(zip(base_mech.task.names, base_mech.task.units)):
        lo, hi = decl.prescribed_workspace[k]
        values = _steps(lo, hi, float(pose[k]), steps)
        row = []
        for v in values:
            x = np.array(pose, dtype=float)
            x[k] = v
            sc, why = closed(base_mech, x)
            state = f"pose {name} = {_shown(v, unit)}; the rest at the base design and pose"
            row.append(_Step(_shown(v, unit), state + (f"<br><sup>does not close: {why}</sup>" if sc is None else ""), sc))
        sliders.append((f"pose {name}", values.index(float(pose[k])), row))

    def data(sc: Scene | None) -> dict[str, list]:
        pts = _points(sc) if sc is not None else {t: np.zeros((0, 3)) for t in TRACES}
        xyz = [_coords(pts[t]) for t in TRACES]
        out = {"x": [c[0] for c in xyz], "y": [c[1] for c in xyz]}
        if not planar:
            out["z"] = [c[2] for c in xyz]
        return out

    styles = {"links": {"mode": "lines", "line": {"color": "#1f77b4", "width": 5}},
              "guides": {"mode": "lines", "line": {"color": "#8c8c8c", "width": 8}},
              "anchors": {"mode": "markers", "marker": {"symbol": "square-open" if not planar else "triangle-up", "color": "black", "size": 6}},
              **{k: {"mode": "markers", "marker": {"symbol": s, "color": "white", "size": 7, "line": {"color": "black", "width": 2}}}
                 for k, s in KIND_SYMBOLS.items()},
              "actuated": {"mode": "markers+text", "marker": {"symbol": "circle", "color": "#d62728", "size": 8},
                           "textposition": "top center", "textfont": {"color": "#d62728", "size": 11}},
              "cuts": {"mode": "markers", "marker": {"symbol": "circle-open", "color": "purple", "size": 12, "line": {"width": 3}}},
              "frame x": {"mode": "lines", "line": {"color": "red", "width": 6}},
              "frame y": {"mode": "lines", "line": {"color": "green", "width": 6}},
              "frame z": {"mode": "lines", "line": {"color": "blue", "width": 6}},
              "platform": {"mode": "lines", "line": {"color": "orange", "width": 4}}}
    if planar:
        styles["platform"] = {**styles["platform"], "fill": "toself", "fillcolor": "rgba(255,165,0,0.25)"}
    actuated_names = [n for _, _, act, n in base_scene.joints if act]
    labels = {"links": "links", "guides": "actuated guide", "anchors": "base anchors", "actuated": "actuated", "cuts": "cut joints (closure)",
              "frame x": "platform frame x", "frame y": "y", "frame z": "z", "platform": "platform"}
    base_data = data(base_scene)
    fig = go.Figure()
    for i, t in enumerate(TRACES):
        kwargs: dict[str, Any] = {"x": base_data["x"][i], "y": base_data["y"][i], "name": labels.get(t, t), "hoverinfo": "name", **styles[t]}
        if not planar:
            kwargs["z"] = base_data["z"][i]
        if t == "actuated":
            kwargs["text"] = actuated_names
        fig.add_trace(go.Scatter(**kwargs) if planar else go.Scatter3d(**kwargs))
    # one view box for every step: the drawing does not jump as a slider moves
    drawn = [s.scene for _, _, row in sliders for s in row if s.scene is not None] + [base_scene]
    corners = np.vstack([np.vstack([sc.centre - sc.half, sc.centre + sc.half]) for sc in drawn])
    lo, hi = corners.min(axis=0), corners.max(axis=0)
    half = float((hi - lo).max()) / 2
    mid = (hi + lo) / 2
    ranges = [[float(mid[k] - half), float(mid[k] + half)] for k in range(3)]
    slot = 84  # [px] of page height per slider
    plot_height = 560
    height = plot_height + slot * len(sliders) + 20
    top = 1 - plot_height / height  # the plot's lower edge in paper coordinates
    layout_sliders = []
    for m, (name, base_index, row) in enumerate(sliders):
        others = {f"sliders[{o}].active": sliders[o][1] for o in range(len(sliders)) if o != m}
        layout_sliders.append({
            "active": base_index, "currentvalue": {"prefix": f"{name} = ", "font": {"size": 12}},
            "x": 0.05, "len": 0.9, "y": top - m * slot / height, "yanchor": "top", "pad": {"t": 22, "b": 6},
            "steps": [{"label": s.label, "method": "update", "args": [data(s.scene), {"title.text": s.title, **others}]} for s in row]})
    note = f"{decl.name} at {pose_text}"
    if unmoved:
        note += f"<br><sup>no slider for {', '.join(unmoved)}: they do not move the drawing</sup>"
    if structural:
        note += f"<br><sup>no slider for {', '.join(structural)}: structural (another mechanism; show it with --set)</sup>"
    fig.update_layout(title={"text": note}, height=height, width=900, sliders=layout_sliders, template="plotly_white",
                      legend={"x": 1.0, "xanchor": "right", "y": 1.0}, margin={"t": 90})
    if planar:
        fig.update_layout(xaxis={"range": ranges[0], "title": f"{base_scene.plane_names[0]} [m]", "domain": [0, 1]},
                          yaxis={"range": ranges[1], "title": f"{base_scene.plane_names[1]} [m]", "scaleanchor": "x", "domain": [top + 0.02, 1]})
    else:
        fig.update_layout(scene={"xaxis": {"range": ranges[0], "title": "x [m]"}, "yaxis": {"range": ranges[1], "title": "y [m]"},
                                 "zaxis": {"range": ranges[2], "title": "z [m]"}, "aspectmode": "cube",
                                 "domain": {"y": [top + 0.02, 1]}})
    return fig

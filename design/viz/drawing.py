"""3-D drawing of a closed mechanism at a pose (matplotlib, PNG).

Generic over declarations: every joint is drawn at its *display point*, its origin, or,
for a revolute joint sitting on its parent's origin and not carrying a slider (spherical
mechanisms, where all axes meet at the centre), the point at ``scale`` along its axis. Links join the display point
of each joint to those of its children (great-circle arcs when both joints share one
origin, as the curved links of spherical mechanisms) and to the frames of its body
(closure frames, platform). Joints are marked by type (revolute circle, prismatic
square, universal diamond, spherical star); actuated joints are red and their prismatic
guides drawn; the cut joints of the loop closures are marked where they join the two
chains (a purple star for a cut spherical joint, a purple cross for a weld); joints that
share a display point (coaxial actuators) are spread along their axis and actuated ones
named, their labels beside the markers; the platform frame is drawn as x, y, z arrows
(red, green, blue) and the platform as the polygon of the joints that hold it (the tree's
leg and the closures'), in order around it, when they span an area; the legend sits
under the drawing. A planar mechanism (every joint axis along z, or a planar task) is
drawn in a top view. ``scene`` computes what is drawn; ``draw`` renders it as a PNG and
``pardesign.viz.html_drawing`` as an interactive page.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # noqa: E402

from pardesign.model.mechanism import Mechanism  # noqa: E402
from pardesign.viz.plots import save_figure  # noqa: E402

MARKERS = {"revolute": "o", "prismatic": "s", "universal": "D", "spherical": "*"}
CUT_MARKERS = {"point": ("*", "cut spherical joint (closure)"), "weld": ("P", "cut joint, weld (closure)")}
_SAME = 1e-9


def _is_planar(mech: Mechanism, rot: dict, record) -> bool:
    """A planar task, or every 1-DoF joint axis along world z (universal or spherical
    joints make a mechanism spatial)."""
    if mech.task.spec.in_plane:
        return True
    for j in record.joints:
        if j.kind not in ("revolute", "prismatic"):
            return False
        axis = rot[j.name] @ np.asarray(j.axes[0], dtype=float)
        if j.kind == "revolute" and abs(abs(axis[2]) - np.linalg.norm(axis)) > 1e-9:
            return False
        if j.kind == "prismatic" and abs(axis[2]) > 1e-9:
            return False
    return True


def _arc(a: np.ndarray, b: np.ndarray, centre: np.ndarray, n: int = 24) -> np.ndarray:
    u, v = a - centre, b - centre
    ru, rv = np.linalg.norm(u), np.linalg.norm(v)
    if ru < _SAME or rv < _SAME:
        return np.vstack([a, b])
    cosang = np.clip(u @ v / (ru * rv), -1, 1)
    ang = np.arccos(cosang)
    if ang < 1e-6:
        return np.vstack([a, b])
    t = np.linspace(0, 1, n)[:, None]
    dirs = (np.sin((1 - t) * ang) * u / ru + np.sin(t * ang) * v / rv) / np.sin(ang)
    return centre + dirs * ((1 - t) * ru + t * rv)


@dataclass
class Scene:
    """What a drawing shows, in world coordinates [m]: computed once from a closed
    configuration, rendered by ``draw`` (matplotlib, PNG) and by ``pardesign.viz.html_drawing``
    (an interactive page)."""

    planar: bool  # drawn in its plane (top view)
    links: list[np.ndarray] = field(default_factory=list)  # polylines (n x 3)
    guides: list[np.ndarray] = field(default_factory=list)  # prismatic guides of actuated sliders on the base
    anchors: list[np.ndarray] = field(default_factory=list)  # base anchors
    joints: list[tuple[np.ndarray, str, bool, str]] = field(default_factory=list)  # (point, kind, actuated, name)
    cuts: list[tuple[np.ndarray, str]] = field(default_factory=list)  # (point, closure kind)
    frame: list[tuple[np.ndarray, np.ndarray, str]] = field(default_factory=list)  # platform axes (start, tip, colour)
    platform: np.ndarray | None = None  # the platform polygon's corners, when they span an area
    centre: np.ndarray = field(default_factory=lambda: np.zeros(3))  # of the view box
    half: float = 1.0  # half side of the view box
    scale: float = 0.1  # [m] the mechanism's drawing scale (label offsets, arrow lengths)
    plane_names: tuple[str, str] = ("x", "y")  # axis names of a planar drawing


def scene(mech: Mechanism, q: np.ndarray) -> Scene:
    """The drawing of ``mech`` at configuration ``q`` (see the module docstring)."""
    pm = mech.model
    pm.update(q, jacobians=False)
    record = pm.record
    origin = {j.name: pm.data.oMi[pm.joints[j.name].pin_id].translation.copy() for j in record.joints}
    rot = {j.name: pm.data.oMi[pm.joints[j.name].pin_id].rotation.copy() for j in record.joints}
    pts = np.array(list(origin.values()))
    extent = float(np.ptp(pts, axis=0).max()) if len(pts) > 1 else 0.0
    scale = 0.35 * extent if extent > 1e-6 else float(mech.design.get("link_radius", 0.1))
    display: dict[str, np.ndarray] = {}
    slides = {j.parent for j in record.joints if j.kind == "prismatic"}
    for j in record.joints:
        parent_origin = origin.get(j.parent, np.zeros(3))
        if j.kind == "revolute" and j.name not in slides and np.linalg.norm(origin[j.name] - parent_origin) < _SAME:
            axis = rot[j.name] @ np.asarray(j.axes[0], dtype=float)
            display[j.name] = origin[j.name] + scale * axis / np.linalg.norm(axis)
        else:
            display[j.name] = origin[j.name]

    # a slider drawn where its moving end meets the next joint or a cut would hide it: mid-stroke instead
    ends = [origin[j.name] for j in record.joints] + [pm.data.oMf[pm.frame_ids[f]].translation for c in record.closures for f in (c.frame1,)]
    for j in record.joints:
        if j.kind == "prismatic" and j.parent in display:
            if sum(np.linalg.norm(e - origin[j.name]) < _SAME for e in ends) > 1:
                display[j.name] = (display[j.parent] + origin[j.name]) / 2
    # joints drawn at one point (coaxial actuators of a coaxial SPM): spread along their axes
    groups: dict[tuple, list] = {}
    for j in record.joints:
        groups.setdefault(tuple(np.round(display[j.name] / float(max(scale, 1e-9)), 6)), []).append(j)
    for members in groups.values():
        for k, j in enumerate(members[1:], start=1):
            axis = rot[j.name] @ np.asarray(j.axes[0], dtype=float) if j.axes else np.array([0.0, 0.0, 1.0])
            display[j.name] = display[j.name] + 0.2 * scale * k * axis / max(float(np.linalg.norm(axis)), 1e-12)

    sc = Scene(planar=_is_planar(mech, rot, record), scale=scale)
    for j in record.joints:
        start = display.get(j.parent)
        if start is None:  # attached to the base: draw the base anchor
            anchor = origin[j.name]
            if j.kind == "prismatic":
                base = pm.data.oMi[pm.joints[j.name].pin_id]
                axis = base.rotation @ np.asarray(j.axes[0], dtype=float)
                qj = q[pm.joints[j.name].idx_q]
                anchor = base.translation - qj * axis
                sc.guides.append(np.vstack([anchor, base.translation + 0.15 * extent * axis]))
            sc.anchors.append(np.asarray(anchor, dtype=float).copy())
            continue
        seg = _arc(start, display[j.name], origin[j.name]) if np.linalg.norm(origin[j.parent] - origin[j.name]) < _SAME else np.vstack([start, display[j.name]])
        sc.links.append(seg)
    closure_frames = {c.frame1 for c in record.closures} | {c.frame2 for c in record.closures}
    frame_points, all_frames = [], []
    platform_joint = next(f.joint for f in record.frames if f.name == record.platform_frame)
    for f in record.frames:
        fp = pm.data.oMf[pm.frame_ids[f.name]].translation.copy()
        if f.joint not in display:  # a frame of the base (an imported file's base link): a point, no link
            continue
        all_frames.append(fp)
        sc.links.append(np.vstack([display[f.joint], fp]))
        if f.name in closure_frames and f.name != record.platform_frame and f.joint == platform_joint:
            frame_points.append(fp)  # where another leg holds the platform
    for j in sorted(record.joints, key=lambda j: j.actuated):  # actuated drawn last, on top
        sc.joints.append((display[j.name], j.kind, bool(j.actuated), j.name))
    for c in record.closures:
        sc.cuts.append((pm.data.oMf[pm.frame_ids[c.frame1]].translation.copy(), c.kind))
    plat = pm.data.oMf[pm.platform_frame_id]
    length = 0.6 * scale
    for k, colour in enumerate(("r", "g", "b")):
        if sc.planar and k == 2:
            continue  # z points at the viewer
        sc.frame.append((plat.translation.copy(), plat.translation + length * plat.rotation[:, k], colour))
    # the platform: where its legs hold it, the tree's leg (its joint) and the closures' (their frames)
    held = origin.get(platform_joint)
    if held is not None and np.linalg.norm(held - plat.translation) < _SAME:  # a spherical mechanism: all at the centre
        held = display[platform_joint]
    corners = frame_points + ([held] if held is not None else [])
    if len(corners) >= 3:
        poly = np.vstack(corners)
        centred = poly - poly.mean(axis=0)
        if np.linalg.matrix_rank(centred, tol=1e-6 * max(extent, 1e-3)) >= 2:
            # corners in order around their centre, in their best-fit plane: a polygon, not a zig-zag
            _, _, vt = np.linalg.svd(centred)
            sc.platform = poly[np.argsort(np.arctan2(centred @ vt[1], centred @ vt[0]))]
    everything = np.vstack(list(display.values()) + all_frames + [plat.translation])
    sc.centre = (everything.max(axis=0) + everything.min(axis=0)) / 2
    sc.half = max(float(np.ptp(everything, axis=0).max()) / 2, scale) * 1.1
    # an imported file's plane: the model's x, y are the file's axes the task names (y, z for its y-z plane)
    if sc.planar and mech.task.kind in ("point", "planar"):
        sc.plane_names = (mech.task.names[0], mech.task.names[1])
    return sc


def draw(mech: Mechanism, q: np.ndarray, path: str | os.PathLike, title: str | None = None) -> Path:
    """A 3-D drawing of ``mech`` at configuration ``q`` written to ``path`` (PNG)."""
    sc = scene(mech, q)
    planar = sc.planar
    fig = plt.figure(figsize=(6.4, 6.0))
    ax: Any = fig.add_subplot() if planar else fig.add_subplot(projection="3d")  # 2-D or 3-D axes: one drawing code

    def P(points: np.ndarray) -> np.ndarray:  # the drawing's coordinates: x, y (top view) or x, y, z
        points = np.atleast_2d(points)
        return points[:, :2] if planar else points

    for guide in sc.guides:
        ax.plot(*P(guide).T, color="0.55", lw=3, alpha=0.7)
    for anchor in sc.anchors:
        ax.scatter(*P(anchor).T, color="k", marker="^", s=30)
    for seg in sc.links:
        ax.plot(*P(seg).T, color="tab:blue", lw=2.2)
    shade: dict[str, Any] = {} if planar else {"depthshade": False}
    for p, kind, actuated, name in sc.joints:
        face = "tab:red" if actuated else "white"
        size = 140 if kind == "spherical" else (90 if actuated else 55)
        ax.scatter(*P(p).T, marker=MARKERS[kind], s=size, facecolors=face, edgecolors="k", zorder=5, **shade)
        if actuated:
            # beside the marker, not on it: a marker is about a tenth of the scale wide
            ax.text(*P(p + np.array([0.16, 0.0, 0.0]) * sc.scale)[0], name, fontsize=7, color="tab:red", va="center")
    cut_kinds = set()
    for at, kind in sc.cuts:  # the cut joints, hollow: the joints beneath stay visible
        marker, _ = CUT_MARKERS.get(kind, ("X", "closure"))
        ax.scatter(*P(at).T, marker=marker, s=260, facecolors="none", edgecolors="tab:purple", linewidths=2, zorder=6, **shade)
        cut_kinds.add(kind)
    for start, tip, colour in sc.frame:
        ax.plot(*P(np.vstack([start, tip])).T, color=colour, lw=2.5)
    if sc.platform is not None:
        if planar:
            from matplotlib.patches import Polygon

            ax.add_patch(Polygon(P(sc.platform), closed=True, alpha=0.25, facecolor="tab:orange", edgecolor="tab:orange"))
        else:
            ax.add_collection3d(Poly3DCollection([sc.platform], alpha=0.25, facecolor="tab:orange", edgecolor="tab:orange"))
    centre, half = sc.centre, sc.half
    from matplotlib.ticker import MaxNLocator

    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    axes_ = [ax.xaxis, ax.yaxis]
    if planar:
        ax.set_aspect("equal")
        ax.grid(alpha=0.3)
        ax.set_xlabel(f"{sc.plane_names[0]} [m]")
        ax.set_ylabel(f"{sc.plane_names[1]} [m]")
    else:
        ax.set_zlim(centre[2] - half, centre[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x [m]", labelpad=10)
        ax.set_ylabel("y [m]", labelpad=10)
        ax.set_zlabel("z [m]", labelpad=10)
        axes_.append(ax.zaxis)
    for axis in axes_:  # few ticks: their labels never run into the axis labels
        axis.set_major_locator(MaxNLocator(4))
    used = {kind for _, kind, _, _ in sc.joints}
    handles = [plt.Line2D([], [], marker=m, ls="", color="k", markerfacecolor="white", label=k) for k, m in MARKERS.items() if k in used]
    handles.append(plt.Line2D([], [], marker="o", ls="", color="k", markerfacecolor="tab:red", label="actuated"))
    handles += [plt.Line2D([], [], marker=CUT_MARKERS[k][0], ls="", color="tab:purple", markerfacecolor="none", markersize=11,
                           markeredgewidth=2, label=("cut joint (closure)" if planar else CUT_MARKERS[k][1]))
                for k in sorted(cut_kinds) if k in CUT_MARKERS]
    handles.append(plt.Line2D([], [], color="r", lw=2.5, label="platform frame x, y" + ("" if planar else ", z (r, g, b)")))
    # under the drawing: a legend inside would hide links (the SPM's arcs reach every corner)
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.1 if planar else -0.03), ncol=3, fontsize=8, frameon=False)
    in_plane = mech.task.kind in ("point", "planar") and tuple(mech.task.names[:2]) != ("x", "y")
    ax.set_title((title or mech.name) + ((" (in its plane)" if in_plane else " (top view)") if planar else ""), fontsize=10)
    return save_figure(fig, path)

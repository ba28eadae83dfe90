"""Interactive HTML maps (``map --html``, ``optimize --html``), loaded in a real headless
browser (``tests/browser.py``): the page runs without an error, draws its heatmaps, and
hovering a cell shows what the stored map holds there."""

from __future__ import annotations

import re
import sys

import numpy as np
import pytest
import xarray as xr

import browser
from pardesign.model.kernel import REASONS
from pardesign.testing import run_main

pytest.importorskip("plotly")


def _figure(page) -> dict:
    """The figure a page draws (data, layout, frames), as written into it."""
    import json

    text = page.read_text()
    decoder = json.JSONDecoder()
    at = text.rindex("Plotly.newPlot(")
    at = text.index(",", at) + 1  # past the div's id
    parts = []
    for _ in range(2):  # data, layout
        while text[at] in " \n,":
            at += 1
        value, at = decoder.raw_decode(text, at)
        parts.append(value)
    frames: list = []
    if "Plotly.addFrames('pardesign-map', " in text:
        start = text.rindex("Plotly.addFrames('pardesign-map', ") + len("Plotly.addFrames('pardesign-map', ")
        frames = decoder.raw_decode(text, start)[0]
    return {"data": parts[0], "layout": parts[1], "frames": frames}


def _value(hover: str, label: str) -> float:
    m = re.search(rf"{re.escape(label)} = (\S+)", hover)
    assert m, f"{label!r} not in the hover text {hover!r}"
    return float("nan") if m.group(1) == "none" else float(m.group(1))


@pytest.fixture(scope="module")
def ankle_page(tmp_path_factory):
    """A workspace map of the ankle over a box wider than its prescribed one: some poses
    close only in another assembly mode."""
    d = tmp_path_factory.mktemp("html")
    res = run_main("map", "ankle_uprs", "--index", "gci", "inv_kappa_acceleration", "--counts", "8", "--workspace", "theta_x=-1.3:1.3",
                   "--workspace", "theta_y=-1.3:1.3", "--out", str(d / "ws.nc"), "--html", str(d / "ws.html"))
    assert res.returncode == 0, res.stderr
    assert "ws.html" in res.stdout
    with xr.open_dataset(d / "ws.nc") as ds:
        return d, ds.load()


def test_workspace_page_loads_and_its_hover_shows_every_index_and_the_reason_of_the_pose(ankle_page):
    d, ds = ankle_page
    codes = ds["reason"].transpose("theta_x", "theta_y").values
    bad = [tuple(int(k) for k in i) for i in np.argwhere(codes != 0)]
    good = [tuple(int(k) for k in i) for i in np.argwhere(codes == 0)][:2]
    assert bad, "the wide box was chosen to hold poses in another assembly mode"
    cells = bad[:2] + good
    # a heatmap's point is [row, column] = [theta_y cell, theta_x cell]
    report = browser.load(d / "ws.html", [(0, [j, i]) for i, j in cells] + [(1, [j, i]) for i, j in good[:1]])
    assert report["errors"] == []
    assert report["traces"][:2] == ["heatmap", "heatmap"] and report["heatmap_images"] == 2
    for (i, j), hover in zip(cells, report["hovers"]):
        assert _value(hover, "theta_x") == pytest.approx(np.degrees(ds["theta_x"].values[i]), abs=1e-3)
        assert _value(hover, "theta_y") == pytest.approx(np.degrees(ds["theta_y"].values[j]), abs=1e-3)
        assert f"reason = {REASONS[codes[i, j]]}" in hover
        for name in ("inv_kappa", "inv_kappa_acceleration"):
            stored = float(ds[name].transpose("theta_x", "theta_y").values[i, j])
            shown = _value(hover, name)
            assert (np.isnan(shown) and np.isnan(stored)) or shown == pytest.approx(stored, rel=1e-4)
    # the second panel hovers too, with the same cell's text
    assert report["hovers"][-1] == report["hovers"][len(bad[:2])]


def test_the_screenshot_shows_the_map(ankle_page, tmp_path):
    from matplotlib.image import imread

    d, _ = ankle_page
    image = imread(browser.screenshot(d / "ws.html", tmp_path / "shot.png"))
    colours = np.unique((image[..., :3] * 255).round().astype(int).reshape(-1, 3), axis=0)
    assert len(colours) > 40  # two colour-mapped panels, not a blank page


def test_a_map_of_three_coordinates_has_a_slider_over_the_third(tmp_path):
    res = run_main("map", "agile_eye", "--index", "gci", "--counts", "5", "--out", str(tmp_path / "w.nc"), "--html", str(tmp_path / "w.html"))
    assert res.returncode == 0, res.stderr
    report = browser.load(tmp_path / "w.html", [(0, [2, 2])])
    assert report["errors"] == [] and report["sliders"] == [5]
    with xr.open_dataset(tmp_path / "w.nc") as ds:
        # the page opens on the slice of the best pose (the one the command prints)
        v = ds["inv_kappa"].transpose("roll", "pitch", "yaw").values
        k = np.unravel_index(np.nanargmax(v), v.shape)[2]
        assert _value(report["hovers"][0], "yaw") == pytest.approx(np.degrees(ds["yaw"].values[k]), abs=1e-3)


def test_optimizer_page_says_why_a_design_is_blank(tmp_path):
    res = run_main("optimize", "puu3", "--objective", "inv_kappa", "--constraint", "stiffness_isotropy<=5", "--vary", "R=0.5:0.8",
                   "--vary", "phi=0.9:1.4", "--counts", "4", "--starts", "1", "--out", str(tmp_path / "o"), "--html")
    assert res.returncode == 0, res.stderr
    page = tmp_path / "o" / "optimum.html"
    # every cell of the 15 x 15 objective map
    report = browser.load(page, [(0, [j, i]) for i in range(15) for j in range(15)])
    assert report["errors"] == [] and "scatter" in report["traces"]  # the star and the optimum's cross
    # a hover at the optimum's cross shows the cross (its own test below), not the cell under it
    cells = [h for h in report["hovers"] if not h.startswith("optimum")]
    assert len(cells) >= 220
    blank = [h for h in cells if _value(h, "inv_kappa") != _value(h, "inv_kappa")]
    kept = [h for h in cells if h not in blank]
    assert blank and kept  # the constraint excludes part of this box (the figure's test of optimum.png finds it too)
    assert all("excluded = every constraint holds" in h for h in kept)
    assert all("excluded = violates stiffness_isotropy<=5" in h or "excluded = part of the workspace lost" in h for h in blank)


def test_html_without_plotly_names_the_install_and_a_wrong_suffix_is_refused(tmp_path, monkeypatch):
    res = run_main("map", "ankle_uprs", "--index", "gci", "--out", str(tmp_path / "m.nc"), "--html", str(tmp_path / "m.htm"))
    assert res.returncode == 2 and "--html" in res.stderr and "must end in .html" in res.stderr
    monkeypatch.setitem(sys.modules, "plotly", None)  # an import of plotly now fails, as where it is not installed
    res = run_main("map", "ankle_uprs", "--index", "gci", "--out", str(tmp_path / "m.nc"), "--html", str(tmp_path / "m.html"))
    assert res.returncode == 2 and "pip install 'parallel-design[html]'" in res.stderr, res.stderr
    assert not (tmp_path / "m.nc").exists()  # refused before the work
    res = run_main("optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--out", str(tmp_path / "o"), "--html")
    assert res.returncode == 2 and "plotly" in res.stderr and not (tmp_path / "o").exists()


def test_a_slider_keeps_one_colour_scale_and_the_page_has_a_title(tmp_path):
    res = run_main("map", "agile_eye", "--index", "gci", "--counts", "4", "--out", str(tmp_path / "w.nc"), "--html", str(tmp_path / "w.html"))
    assert res.returncode == 0, res.stderr
    fig = _figure(tmp_path / "w.html")
    with xr.open_dataset(tmp_path / "w.nc") as ds:
        lo, hi = float(ds["inv_kappa"].min()), float(ds["inv_kappa"].max())
    scales = {(f["data"][0]["zmin"], f["data"][0]["zmax"]) for f in fig["frames"]}
    assert len(fig["frames"]) == 4 and len(scales) == 1  # every slice on the whole map's scale
    assert list(scales)[0] == (pytest.approx(lo, rel=1e-12), pytest.approx(hi, rel=1e-12))
    assert "<title>agile_eye: workspace map</title>" in (tmp_path / "w.html").read_text()


def test_a_map_of_one_parameter_marks_its_best_at_its_value(tmp_path):
    res = run_main("map", "ankle_uprs", "--vary", "r=0.04:0.08:5", "--index", "gci", "--counts", "4", "--out", str(tmp_path / "d.nc"),
                   "--html", str(tmp_path / "d.html"))
    assert res.returncode == 0, res.stderr
    best = next(t for t in _figure(tmp_path / "d.html")["data"] if t.get("name") == "best")
    printed = re.search(r"best inv_kappa: r=([\d.e-]+), inv_kappa=([\d.e-]+)", res.stdout)
    assert best["x"] == [pytest.approx(float(printed.group(1)), rel=1e-5)] and best["y"] == [pytest.approx(float(printed.group(2)), rel=1e-5)]


def test_the_optimum_cross_hovers_with_the_optimum_not_a_cell(tmp_path):
    res = run_main("optimize", "agile_eye", "--objective", "gci", "--vary", "alpha1=1.2:1.9", "--vary", "alpha2=1.2:1.9", "--counts", "2",
                   "--starts", "1", "--out", str(tmp_path / "o"), "--html")
    assert res.returncode == 0, res.stderr
    cross = next(t for t in _figure(tmp_path / "o" / "optimum.html")["data"] if t.get("name") == "optimum")
    value = re.search(r"= ([\d.e-]+) after", res.stdout).group(1)
    design = re.search(r"design: alpha1=([\d.e-]+), alpha2=([\d.e-]+)", res.stdout)
    assert f"= {float(value):.6g}" in cross["hovertemplate"]
    assert f"alpha1={float(design.group(1)):.6g}" in cross["hovertemplate"]
    assert cross["x"] == [pytest.approx(np.degrees(float(design.group(1))), rel=1e-5)]  # drawn in degrees, where the optimum is

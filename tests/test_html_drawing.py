"""The interactive drawing (``show --out FILE.html``): each slider step draws the
configuration it names (checked against facts of the declarations: the five-bar's base
revolutes are ``d`` apart, the ankle foot's axes are Rot(x, theta_x) of the base's), a
step that cannot close says so, and every step runs in a real browser without an error."""

from __future__ import annotations

import math

import numpy as np
import pytest

import browser
from pardesign import mechanisms
from pardesign.model.mechanism import Mechanism
from pardesign.testing import run_main
from pardesign.viz.html_drawing import TRACES, drawing_figure

pytest.importorskip("plotly")


def _slider(fig, name: str) -> dict:
    return next(s for s in fig.layout.sliders if s.currentvalue.prefix == f"{name} = ")


def _trace_points(step, trace: str) -> np.ndarray:
    data = step.args[0]
    k = TRACES.index(trace)
    cols = [data["x"][k], data["y"][k]] + ([data["z"][k]] if "z" in data else [])
    return np.array([[np.nan if v is None else v for v in c] for c in cols], dtype=float).T


@pytest.fixture(scope="module")
def fivebar_figure():
    decl = mechanisms.get("fivebar")
    return drawing_figure(decl, decl.resolve_design({}), Mechanism(decl).home_pose(), steps=5)


def test_fivebar_slider_of_d_moves_the_base_revolutes_d_apart(fivebar_figure):
    slider = _slider(fivebar_figure, "d")
    assert len(slider.steps) >= 5 and slider.steps[slider.active].label == "0.2 m"  # opens at the default design
    drawn = 0
    values = sorted(set(np.linspace(0.05, 0.5, 5).tolist()) | {0.2})  # d's bounds, 5 steps, and the default
    assert len(values) == len(slider.steps)
    for d, step in zip(values, slider.steps):
        assert float(step.label.split()[0]) == pytest.approx(d, rel=5e-3)  # the label, to its 3 digits
        base = _trace_points(step, "actuated")
        if "does not close" in step.args[1]["title.text"]:
            assert base.size == 0  # nothing drawn where it does not close
            continue
        drawn += 1
        assert np.linalg.norm(base[0] - base[1]) == pytest.approx(d, rel=1e-12)
    assert drawn >= 3


def test_a_design_that_cannot_reach_the_pose_says_so(fivebar_figure):
    """The pose P = (0, 0.35) m is 0.364 m from each base revolute (0.1 m off centre): with
    l1 = 0.25 m, distal links of 0.1 m cannot reach it (0.35 < 0.364); the default 0.3 m can."""
    steps = {s.label: s for s in _slider(fivebar_figure, "l2").steps}
    assert "does not close" in steps["0.1 m"].args[1]["title.text"]
    assert _trace_points(steps["0.1 m"], "links").size == 0
    assert "does not close" not in steps["0.3 m"].args[1]["title.text"]


def test_ankle_pose_slider_turns_the_foot_frame_about_x():
    decl = mechanisms.get("ankle_uprs")
    fig = drawing_figure(decl, decl.resolve_design({}), Mechanism(decl).home_pose(), steps=5)
    slider = _slider(fig, "pose theta_x")
    assert fig.layout.title.text.endswith("they do not move the drawing</sup>") and "density" in fig.layout.title.text
    for step in slider.steps:
        theta = math.radians(float(step.label.split()[0]))
        frame_y = _trace_points(step, "frame y")
        axis = (frame_y[1] - frame_y[0]) / np.linalg.norm(frame_y[1] - frame_y[0])
        np.testing.assert_allclose(axis, [0.0, math.cos(theta), math.sin(theta)], atol=1e-9)  # Rot(x, theta) e_y


def test_drawing_page_runs_every_slider_step_in_the_browser(tmp_path):
    page = tmp_path / "ankle.html"
    res = run_main("show", "ankle_uprs", "--out", str(page), "--steps", "3")
    assert res.returncode == 0, res.stderr
    # every step of every slider, as dragging it would run it
    then = """async gd => {
      const sliders = gd.layout.sliders; let steps = 0;
      for (const s of sliders) for (const st of s.steps) { await Plotly.update(gd, st.args[0], st.args[1]); steps++; }
      return {steps: steps, sliders: sliders.length, title: gd.layout.title.text, traces: gd.data.length};
    }"""
    report = browser.load(page, then=then)
    assert report["errors"] == []
    assert report["then"]["sliders"] == 5  # r, L, guide_offset and the two pose angles; the masses move nothing
    assert report["then"]["traces"] == len(TRACES) and report["then"]["steps"] >= 15
    assert report["then"]["title"].startswith("pose theta_y = 45 deg")  # the last step of the last slider


def test_show_html_refuses_bad_steps_and_names_plotly_when_missing(tmp_path, monkeypatch):
    import sys

    res = run_main("show", "ankle_uprs", "--out", str(tmp_path / "a.html"), "--steps", "2")
    assert res.returncode == 2 and "--steps 2 must be in 3..41" in res.stderr
    res = run_main("show", "ankle_uprs", "--out", str(tmp_path / "a.svg"))
    assert res.returncode == 2 and ".png" in res.stderr and ".html" in res.stderr
    monkeypatch.setitem(sys.modules, "plotly", None)
    res = run_main("show", "ankle_uprs", "--out", str(tmp_path / "a.html"))
    assert res.returncode == 2 and "pip install 'parallel-design[html]'" in res.stderr and not (tmp_path / "a.html").exists()


def test_slider_values_hold_the_base_once_and_structural_parameters_are_named():
    from pardesign.viz.html_drawing import _steps

    assert _steps(0.2, 0.4, 0.3 + 1e-10, 3) == [0.2, 0.3 + 1e-10, 0.4]  # replaces the grid value it sits on
    assert _steps(0.2, 0.4, 0.25, 3) == pytest.approx([0.2, 0.25, 0.3, 0.4], abs=1e-15)  # added between two
    decl = mechanisms.get("spm_coaxial")
    fig = drawing_figure(decl, decl.resolve_design({}), Mechanism(decl).home_pose(), steps=3)
    assert "no slider for legs: structural" in fig.layout.title.text
    assert all(s.currentvalue.prefix != "legs = " for s in fig.layout.sliders)

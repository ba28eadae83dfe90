"""The decisions behind the figures: top views for planar mechanisms, log colour scales
for ranges of decades, panels in a grid, identical curves named together, the first map
coordinate horizontal."""

from __future__ import annotations

import matplotlib
import numpy as np
import pytest
import xarray as xr

import pardesign
from pardesign.kinematics import closure
from pardesign.viz import drawing, dynamics_plot, plots


@pytest.mark.parametrize("name, planar", [("rpr3", True), ("fivebar", True), ("ups3s", False), ("agile_eye", False), ("delta", False)])
def test_planar_mechanisms_get_a_top_view(name, planar):
    mech = pardesign.Mechanism(pardesign.load(name))
    pm = mech.model
    pm.update(closure.assemble(mech).q, jacobians=False)
    rot = {j.name: pm.data.oMi[pm.joints[j.name].pin_id].rotation.copy() for j in pm.record.joints}
    assert drawing._is_planar(mech, rot, pm.record) is planar


def test_colour_scale_is_logarithmic_only_over_decades():
    wide = xr.DataArray(np.array([[1e-4, 1e-2], [1.0, 3.0]]))
    narrow = xr.DataArray(np.array([[0.2, 0.3], [0.4, 0.5]]))
    signed = xr.DataArray(np.array([[-1.0, 1e-4], [1.0, 3.0]]))
    assert isinstance(plots._norm(wide), matplotlib.colors.LogNorm)
    assert plots._norm(narrow) is None and plots._norm(signed) is None


def test_identical_curves_are_grouped_and_different_ones_are_not():
    t = np.linspace(0, 1, 50)
    a = np.sin(t)
    values = np.column_stack([a, a * (1 + 1e-12), np.cos(t)])
    assert dynamics_plot._groups(values, ["P_A", "P_B", "P_C"]) == [[0, 1], [2]]


def _design_map(n_indices: int) -> xr.Dataset:
    names = [f"i{k}" for k in range(n_indices)]
    ds = xr.Dataset({n: (("r", "L"), np.random.default_rng(k).uniform(0.1, 0.9, (3, 4)), {"better": "higher"}) for k, n in enumerate(names)},
                    coords={"r": [0.04, 0.06, 0.08], "L": [0.08, 0.09, 0.1, 0.12]})
    ds["coverage"] = (("r", "L"), np.ones((3, 4)))
    ds.attrs.update({"kind": "design map", "indices": ", ".join(names), "mechanism": "test"})
    return ds


def test_seven_panels_wrap_into_three_rows_and_r_is_horizontal(tmp_path, monkeypatch):
    seen = {}
    real = plots.save_figure

    def keep(fig, path):
        seen["axes"] = [ax for ax in fig.axes if ax.get_visible() and ax.get_label() != "<colorbar>"]
        seen["size"] = fig.get_size_inches()
        return real(fig, path)

    monkeypatch.setattr(plots, "save_figure", keep)
    plots.plot_map(_design_map(7), tmp_path / "m.png")
    panels = [ax for ax in seen["axes"] if ax.get_title()]
    assert len(panels) == 7
    assert seen["size"][0] / seen["size"][1] < 1.5  # a 3 x 3 grid, not one row of 7
    assert all(ax.get_xlabel().startswith("r") and ax.get_ylabel().startswith("L") for ax in panels)


@pytest.mark.parametrize("name, radius, corners", [("rpr3", "platform_radius", 3), ("stewart", "rp", 6)])
def test_drawn_platform_is_the_polygon_of_the_joints_that_hold_it(name, radius, corners):
    """The platform is drawn through every joint that holds it, the tree's leg and the
    closures' alike, in order around it: the 3-RPR's three revolutes B_i and the
    Stewart's six S joints, each on the declared circle about the platform point."""
    from pardesign import mechanisms
    from pardesign.kinematics import closure
    from pardesign.model.mechanism import Mechanism
    from pardesign.viz.drawing import scene

    mech = Mechanism(mechanisms.get(name))
    x = mech.home_pose() + 0.3 * (np.array([hi for _, hi in mech.declaration.prescribed_workspace]) - mech.home_pose())
    sc = scene(mech, closure.inverse_kinematics(mech, x).q)
    assert sc.platform is not None and len(sc.platform) == corners
    centre = mech.model.data.oMf[mech.model.platform_frame_id].translation
    np.testing.assert_allclose(np.linalg.norm(sc.platform - centre, axis=1), mech.design[radius], rtol=1e-9)
    # in order around the centre: the turning angle of consecutive corners has one sign
    normal = mech.model.data.oMf[mech.model.platform_frame_id].rotation[:, 2]
    d = sc.platform - centre
    turns = [float(np.cross(d[k], d[(k + 1) % corners]) @ normal) for k in range(corners)]
    assert all(t > 0 for t in turns) or all(t < 0 for t in turns)

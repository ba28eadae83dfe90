"""Global indices: exact design gradients, quadrature weights, masks, compiled code."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.errors import InfeasibleDesignError
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import index_model
from pardesign.analysis.workspace import box_grid
from pardesign.testing import STIFFNESS_INDICES, declares_stiffness, random_design

INDICES = ["inv_kappa", "inv_kappa_frobenius", "inv_stiffness_isotropy", "min_force", "inv_kappa_acceleration", "inv_kappa_inertial"]


def _feasible_random_design(decl, rng, gi_factory):
    for _ in range(20):
        design = decl.resolve_design(random_design(decl, rng, 0.15))
        gi = gi_factory(design)
        try:
            if gi.evaluate(design).coverage == pytest.approx(1.0, abs=1e-12):
                return design, gi
        except InfeasibleDesignError:
            pass
    raise AssertionError("no random design with the whole workspace feasible")


def test_global_index_gradients_match_central_differences(name, rng):
    decl = mechanisms.get(name)
    if decl.task.dim == 1:
        pytest.skip(f"{name} has one task coordinate: every ratio index is 1 there, its gradient zero")
    grid = box_grid(decl, counts={2: 10, 3: 4}.get(decl.task.dim, 2))  # a six-coordinate box: 2^6 poses
    # the stiffness indices only where the declaration gives springs (a user's may not)
    indices = [i for i in INDICES if declares_stiffness(decl) or i not in STIFFNESS_INDICES]
    design, gi = _feasible_random_design(decl, rng, lambda d: GlobalIndex(index_model(decl, d), grid, indices, native=False))
    p = gi.model.parameter_vector(design)
    res = gi.evaluate_vector(p)
    fd = np.zeros_like(res.gradients)
    for k in range(p.size):
        h = 1e-6 * max(abs(p[k]), 1e-2)
        up, down = p.copy(), p.copy()
        up[k] += h
        down[k] -= h
        ru, rd = gi.evaluate_vector(up), gi.evaluate_vector(down)
        assert ru.coverage == rd.coverage == res.coverage  # same feasible set on both sides
        fd[:, k] = (ru.values - rd.values) / (2 * h)
    scale = np.abs(p)  # compare gradients in relative parameter units
    for i, index in enumerate(indices):
        g, f = res.gradients[i] * scale, fd[i] * scale
        assert np.linalg.norm(g) > 0, index
        assert np.linalg.norm(g - f) <= 1e-6 * np.linalg.norm(g), (index, g, f)


def test_compiled_code_equals_the_virtual_machine():
    decl = mechanisms.get("ankle_uprs")
    design = decl.resolve_design({"r": 0.05, "L": 0.11})
    model = index_model(decl, design)
    grid = box_grid(decl, counts=30)
    native = GlobalIndex(model, grid, ["inv_kappa", "inv_kappa_inertial"])
    vm = GlobalIndex(model, grid, ["inv_kappa", "inv_kappa_inertial"], native=False)
    a, b = native.evaluate(design), vm.evaluate(design)
    np.testing.assert_allclose(a.values, b.values, rtol=1e-12)
    np.testing.assert_allclose(a.gradients, b.gradients, rtol=1e-10, atol=1e-14)


def test_weights_are_the_haar_measure_for_three_angles_and_uniform_for_the_ankle():
    spm = mechanisms.get("agile_eye")
    grid = box_grid(spm, [(-math.pi, math.pi), (-math.pi / 2, math.pi / 2), (-math.pi, math.pi)], 40)
    assert grid.weights.sum() == pytest.approx(8 * math.pi**2, rel=1e-3)  # volume of SO(3), Haar
    pitch = grid.points[1]
    np.testing.assert_allclose(grid.weights / grid.weights.max(), np.cos(pitch) / np.cos(pitch).max(), rtol=1e-12)
    ankle = box_grid(mechanisms.get("ankle_uprs"), counts=8)
    np.testing.assert_allclose(ankle.weights, (math.pi / 2 / 8) ** 2, rtol=1e-12)


@pytest.mark.parametrize("native", [False, True])
def test_infeasible_poses_are_masked_not_averaged(native):
    """A design with part of the workspace unreachable or out of the slider stroke: the mean is the
    weighted mean over the feasible poses only, and the coverage says how much is lost (the
    assembly mode of each pose decided inside the compiled call, or on the virtual machine)."""
    decl = mechanisms.get("ankle_uprs")
    design = decl.resolve_design({"r": 0.1, "L": 0.05})
    model = index_model(decl, design)
    grid = box_grid(decl, counts=20)
    res = GlobalIndex(model, grid, ["inv_kappa"], native=native).evaluate(design)
    vals, reason = model.local_function(["inv_kappa"]).map(grid.size)(grid.points, model.parameter_vector(design))
    vals, reason = np.asarray(vals).ravel(), np.asarray(reason).ravel()
    # poses where det(d qa / dx) (central differences of the closed form) has the other sign
    # than at home are beyond a type-II singularity: another assembly mode, no weight
    def det_sign(x: np.ndarray) -> float:
        h = 1e-6
        J = np.column_stack([(np.asarray(decl.explicit_actuated_ik(list(x + h * e), design), dtype=float)
                              - np.asarray(decl.explicit_actuated_ik(list(x - h * e), design), dtype=float)) / (2 * h)
                             for e in np.eye(x.size)])
        return float(np.sign(np.linalg.det(J)))

    home = det_sign(np.asarray(decl.home_pose(design), dtype=float))
    other = np.array([reason[i] == 0 and det_sign(grid.points[:, i]) == -home for i in range(grid.size)])
    ok = (reason == 0) & ~other
    assert other.any() and 0 < ok.sum() < grid.size and {1, 2} <= set(np.unique(reason)) <= {0, 1, 2, 3}
    assert res.coverage == pytest.approx(grid.weights[ok].sum() / grid.weights.sum(), rel=1e-12)
    assert res.values[0] == pytest.approx(np.average(vals[ok], weights=grid.weights[ok]), rel=1e-12)


def test_a_workspace_with_no_feasible_pose_is_an_error():
    decl = mechanisms.get("puu3")
    design = decl.resolve_design()
    grid = box_grid(decl, [(-0.1, 0.1), (-0.1, 0.1), (-3.0, -2.9)], 3)
    gi = GlobalIndex(index_model(decl, design), grid, ["inv_kappa"], native=False)
    with pytest.raises(InfeasibleDesignError, match="no pose of the workspace is feasible"):
        gi.evaluate(design)

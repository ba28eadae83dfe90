"""The generic index path (loop closure of the twin over the grid, derivatives by the
implicit function theorem) against the closed-form path and the Pinocchio path, and the
closed form kept on the closure's branch."""

from __future__ import annotations

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import available_paths, index_model
from pardesign.analysis.maps import design_map, workspace_map
from pardesign.analysis.paths import choose_path, closed_form_disagreement
from pardesign.analysis.workspace import box_grid, numeric_feasibility
from pardesign.errors import IndexSetupError
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_mechanism, reduced

CHEAP = ["inv_kappa", "inv_kappa_frobenius", "manipulability", "inv_stiffness_isotropy", "stiffness_min"]
ISSUE_DESIGN = {"phi": 0.238, "q_home": 0.834, "R": 0.322, "r": 0.258, "L": 1.055}  # a valid 3-PUU off the old root


def _both(decl, design, names, counts=3):
    grid = box_grid(decl, counts=counts, design=design)
    out = []
    for path in ("closed-form", "generic"):
        gi = GlobalIndex(index_model(decl, design, path=path), grid, names, native=False)  # the VM: no compile time
        out.append(gi.evaluate(design))
    return out


def test_generic_values_and_design_gradients_equal_the_closed_forms(closed_form_name, rng):
    """On an even grid (no pose on a symmetry axis: there the closed-form eigenvalues of a
    double root are only sqrt(eps) accurate, on either path, see results/VALIDATION.md)."""
    decl = mechanisms.get(closed_form_name)
    for _ in range(1 if reduced() else 2):
        design = random_mechanism(decl, rng, 0.2).design
        closed_form, generic = _both(decl, design, CHEAP, counts=2)
        assert closed_form.coverage == pytest.approx(generic.coverage, abs=1e-12)
        np.testing.assert_allclose(generic.values, closed_form.values, rtol=1e-9)
        scale = np.abs(closed_form.gradients).max(axis=1, keepdims=True) + 1e-300
        assert np.all(np.abs(generic.gradients - closed_form.gradients) <= 1e-9 * scale)


@pytest.mark.parametrize("name", ["ankle_uprs", "ups3s"])
def test_generic_second_order_indices_equal_the_closed_forms(name, rng):
    """The acceleration and inertial-force indices need dJ/dx: second derivatives through
    the closure."""
    decl = mechanisms.get(name)
    design = random_mechanism(decl, rng, 0.2).design
    closed_form, generic = _both(decl, design, ["inv_kappa_acceleration", "inv_kappa_inertial"], counts=2)
    np.testing.assert_allclose(generic.values, closed_form.values, rtol=1e-9)
    np.testing.assert_allclose(generic.gradients, closed_form.gradients, rtol=1e-8, atol=1e-9 * np.abs(closed_form.gradients).max())


@pytest.mark.parametrize("name", ["agile_eye", "puu3"])
def test_generic_gradient_matches_central_differences_of_the_pinocchio_path(name):
    """The generic GCI's exact design gradient against central differences of the same
    workspace mean computed pose by pose by Pinocchio (numeric closure, SVD). An even grid
    keeps poses off the symmetry axes (double roots, see the test above)."""
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    grid = box_grid(decl, counts=2, design=design)
    gi = GlobalIndex(index_model(decl, design, path="generic"), grid, ["inv_kappa"], native=False)
    res = gi.evaluate(design)

    def numeric_mean(d):
        reasons, inv_kappa = numeric_feasibility(Mechanism(decl, d), grid)
        ok = reasons == 0
        assert ok.all()
        return float(np.sum(grid.weights * inv_kappa) / grid.weights.sum())

    assert res.values[0] == pytest.approx(numeric_mean(design), rel=1e-9)
    for k, prm in enumerate(gi.model.parameters):
        if prm.unit not in ("m", "rad"):
            continue
        h = 1e-6 * max(1.0, abs(design[prm.name]))
        if not prm.lower <= design[prm.name] - h or not design[prm.name] + h <= prm.upper:
            continue  # a default at its bound (the SPMs' link section): no central difference inside the box
        fd = (numeric_mean(dict(design, **{prm.name: design[prm.name] + h})) - numeric_mean(dict(design, **{prm.name: design[prm.name] - h}))) / (2 * h)
        assert res.gradients[0, k] == pytest.approx(fd, rel=1e-5, abs=1e-7), prm.name


def test_the_3puu_closed_form_stays_on_the_home_branch():
    """The design of the issue: the model's home sliders are at 0.834 m; the closed form
    took the other root (-0.265 m) and the fast map disagreed with --numeric on 52 of 64
    poses. Both now agree, pose by pose."""
    decl = mechanisms.get("puu3")
    design = decl.resolve_design(ISSUE_DESIGN)
    qa = decl.explicit_actuated_ik(list(decl.home_pose(design)), design)
    np.testing.assert_allclose(qa, [0.834] * 3, atol=1e-12)
    ds = workspace_map(decl, ["inv_kappa"], design, counts=4, numeric=True)
    assert ds.attrs["index_path"] == "closed-form"
    assert np.array_equal(ds["reason"].values, ds["reason_numeric"].values)


def test_random_3puu_designs_keep_the_closed_form_on_the_closures_branch(rng):
    decl = mechanisms.get("puu3")
    agree = 0
    for _ in range(10 if reduced() else 30):
        mech = random_mechanism(decl, rng, 0.9)
        grid = box_grid(decl, counts=2, design=mech.design)
        agree += closed_form_disagreement(decl, mech.design, grid.points.T) is None
    assert agree == (10 if reduced() else 30)


class _OtherRoot(type(mechanisms.get("puu3"))):
    """The 3-PUU with the root choice of the old closed form (always the smaller root)."""

    def explicit_actuated_ik(self, x, p):
        from pardesign.model import symbolic as sm

        P = sm.vec3(x[0], x[1], x[2])
        out = []
        for eta in (np.pi / 2, np.pi / 2 + 2 * np.pi / 3, np.pi / 2 + 4 * np.pi / 3):
            e, _, d = self.guide(p, eta)
            w = P + (p["r"] - p["R"]) * e
            b = sm.dot(w, d)
            out.append(b - sm.sqrt(b * b - sm.dot(w, w) + p["L"] ** 2))
        return out


def test_a_closed_form_on_another_branch_is_never_used_silently():
    decl = _OtherRoot()
    design = decl.resolve_design(ISSUE_DESIGN)
    path, note = choose_path(decl, None, design)
    assert path == "generic" and "another branch" in note
    with pytest.raises(IndexSetupError, match="another branch"):
        choose_path(decl, "closed-form", design)
    ds = workspace_map(decl, ["inv_kappa"], design, counts=4, numeric=True)
    assert ds.attrs["index_path"] == "generic" and "another branch" in ds.attrs["path_notes"]
    assert np.array_equal(ds["reason"].values, ds["reason_numeric"].values)


def test_a_declaration_without_a_closed_form_is_mapped_on_the_generic_path():
    from pardesign.testing import run_main

    namespace: dict = {}
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", readme.split("\n## Declaring a new mechanism\n", 1)[1], re.S).group(1)
    exec(compile(code, "README.md", "exec"), namespace)  # our own README, not user input
    decl = namespace["Pendulum2"]()
    assert available_paths(decl) == ("generic",)
    with pytest.raises(IndexSetupError, match="no closed-form"):
        index_model(decl, path="closed-form")
    ds = design_map(decl, [("a", np.array([0.2, 0.5]))], ["inv_kappa", "sigma_min"], bounds=[(-0.6, 0.6)], counts=5)
    # yaw = R1 exactly: J = 1 at every pose, so every index is 1 and every pose feasible
    np.testing.assert_allclose(ds["inv_kappa"].values, 1.0, rtol=1e-12)
    np.testing.assert_allclose(ds["sigma_min"].values, 1.0, rtol=1e-12)
    assert np.all(ds["coverage"].values == pytest.approx(1.0)) and np.all(ds["index_path"].values == 1)
    res = run_main("map", "ups3s", "--index", "gci", "--counts", "2", "--path", "nonsense", "--out", "x.nc")
    assert res.returncode == 2 and "invalid choice" in res.stderr


def test_the_twins_home_check_decides_as_the_closure_does(closed_form_name, rng):
    """The per-design branch check of maps and sweeps runs on the twin (declared home,
    closure residual, closed form) instead of a Pinocchio model and a closure; at random
    designs it decides exactly as the full check from the closure does."""
    from pardesign.analysis.paths import home_disagreement

    decl = mechanisms.get(closed_form_name)
    for _ in range(3 if reduced() else 8):
        design = random_mechanism(decl, rng, 0.9).design
        decided, found = home_disagreement(decl, design)
        assert decided
        # with the home pose given as a sample pose, the full check runs (model, closure)
        full = closed_form_disagreement(decl, design, [decl.home_pose(design)])
        assert (found is None) == (full is None), (design, found, full)


def test_the_twins_home_check_sees_another_branch_and_leaves_what_it_cannot_decide():
    from pardesign.analysis.paths import home_disagreement

    decl = _OtherRoot()
    design = decl.resolve_design(ISSUE_DESIGN)
    decided, found = home_disagreement(decl, design)
    full = closed_form_disagreement(decl, design, [decl.home_pose(design)])
    assert decided and found is not None and "another branch" in found and found == full
    # a home that does not close: left to the full check (which refuses it with the residual)
    assert home_disagreement(_UnclosedHome(), _UnclosedHome().resolve_design()) == (False, None)


class _UnclosedHome(type(mechanisms.get("agile_eye"))):
    """The Agile Eye with its home values of the first distal joints moved: its declared home does not close."""

    def build(self, b, p):
        from dataclasses import replace

        super().build(b, p)
        b.joints[:] = [replace(j, home=j.home + 0.1) if not j.actuated and j.kind == "revolute" else j for j in b.joints]

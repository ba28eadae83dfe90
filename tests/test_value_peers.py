"""The Agile Eye's GCI of the toolkit against two independent hand-written peers.

``benchmarks/peers/agile_eye_gci.c`` (built and loaded by ``agile_eye.py``) and
``benchmarks/peers/agile_eye_numpy.py`` compute the workspace mean of ``inv_kappa`` [-]
over a box grid without ``pardesign``; the toolkit's value is ``GlobalIndex`` on the
closed-form path. Same math, so they agree to rounding (1e-12 relative). One design lies
where poses are unreachable, singular and in the other assembly mode, so that the
exclusions are compared pose by pose as well.
"""

from __future__ import annotations

import importlib.util
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import IndexSettings, index_model
from pardesign.analysis.workspace import box_grid
from pardesign.model.kernel import Reason

PEERS = Path(__file__).parents[1] / "benchmarks" / "peers"  # not an installed package
REL = 1e-12  # same math: rounding only

DESIGNS = {
    "default": {},
    "alpha1=1.4": {"alpha1": 1.4},
    "alpha1=1.2,alpha2=1.9": {"alpha1": 1.2, "alpha2": 1.9},  # some poses in the other assembly mode
    "alpha1=0.92,alpha2=1.15": {"alpha1": 0.92, "alpha2": 1.15},  # unreachable, singular and other-mode poses
}


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"peer_{name}", PEERS / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


numpy_peer = _load("agile_eye_numpy")


@pytest.fixture(scope="module", params=["c_careful", "c_fast", "numpy"])
def peer(request):
    """``(design, points, weights) -> (gci, feasible share)`` of one peer."""
    if request.param == "numpy":
        return numpy_peer.gci_and_share
    if not (shutil.which("cc") or shutil.which("gcc")):
        pytest.skip("no C compiler")
    return _load("agile_eye").build(share=True, variant=request.param.removeprefix("c_"))


@pytest.fixture(scope="module")
def toolkit():
    """The declaration, the default workspace's 8^3 box grid and its compiled GlobalIndex
    (one model serves every design: alpha1, alpha2 are continuous parameters)."""
    decl = mechanisms.get("agile_eye")
    design = decl.resolve_design({})
    grid = box_grid(decl, counts=8, design=design)
    model = index_model(decl, design, path="closed-form")
    return decl, grid, model, GlobalIndex(model, grid, ["inv_kappa"], gradient=False)


def test_peer_constants_are_the_toolkit_defaults():
    settings = IndexSettings()
    c_source = (PEERS / "agile_eye_gci.c").read_text()
    for name, value in (("SINGULAR_TOLERANCE", settings.singular_tolerance), ("ROOT_FLOOR", settings.root_floor)):
        assert getattr(numpy_peer, name) == value
        assert float(re.search(rf"#define {name} (\S+)", c_source).group(1)) == value


@pytest.mark.parametrize("overrides", DESIGNS.values(), ids=DESIGNS.keys())
def test_peer_matches_toolkit_gci(toolkit, peer, overrides):
    decl, grid, model, gi = toolkit
    design = decl.resolve_design(overrides)
    expected = gi.evaluate(design)
    value, share = peer(design, grid.points, grid.weights)
    assert value == pytest.approx(expected.values[0], rel=REL)
    assert share == pytest.approx(expected.coverage, rel=REL)
    # the vector form (the toolkit's parameter order: alpha1, alpha2 first) gives the same
    assert peer(model.parameter_vector(design), grid.points, grid.weights) == (value, share)


def test_exclusions_are_exercised_and_match_pose_by_pose(toolkit):
    decl, grid, model, gi = toolkit
    design = decl.resolve_design(DESIGNS["alpha1=0.92,alpha2=1.15"])
    p = model.parameter_vector(design)
    _, reason = model.local_function(["inv_kappa"]).map(grid.size)(grid.points, p)
    reason = np.asarray(reason).ravel().astype(int)
    in_mode = gi.closed_form_modes.in_mode(grid.points, p, design)
    # every kind of exclusion happens on this grid
    assert np.any(reason == int(Reason.UNREACHABLE))
    assert np.any(reason == int(Reason.SINGULAR))
    assert np.any((reason == int(Reason.FEASIBLE)) & ~in_mode)
    toolkit_kept = (reason == int(Reason.FEASIBLE)) & in_mode
    assert 0 < toolkit_kept.sum() < grid.size

    inv_kappa, reachable, det = numpy_peer.pose_values(design["alpha1"], design["alpha2"], grid.points)
    home_sign = np.sign(numpy_peer.pose_values(design["alpha1"], design["alpha2"], np.zeros((3, 1)))[2][0])
    np.testing.assert_array_equal(reachable, reason != int(Reason.UNREACHABLE))
    np.testing.assert_array_equal(reachable & (inv_kappa < numpy_peer.SINGULAR_TOLERANCE), reason == int(Reason.SINGULAR))
    # the mode only where the pose is reachable: beyond, the toolkit differentiates its floored
    # square root (derivative 0) while the peer's Jacobian is that of the unmet constraint
    np.testing.assert_array_equal(~(det * home_sign < 0)[reachable], in_mode[reachable])


def test_bench_case_measures_the_toolkit_against_the_hand_c_loop():
    """``bench``'s peer case: both peers built, the toolkit's value and theirs equal to
    rounding, every time measured (a ratio, not a judgement of speed: a smoke-size grid)."""
    from pardesign.app import bench_cases

    if not (shutil.which("cc") or shutil.which("gcc")):
        pytest.skip("no C compiler")
    case = bench_cases.value_peers_case(min_poses=100, repeats=1)
    assert case["poses"] >= 100 and case["threads"] == 1
    assert case["max_relative_difference"] < REL
    assert case["ratio"] == pytest.approx(case["baseline_seconds"] / case["seconds"], rel=1e-12)
    assert set(case["peer_seconds"]) == {"c_fast", "c_careful", "numpy"} and min(case["peer_seconds"].values()) > 0


def test_bench_says_which_peer_it_could_not_build(monkeypatch, capsys):
    """Without a checkout (or a compiler) the peer case is a ``skipped`` line naming why,
    never a case with a made-up ratio; the other cases are measured as before."""
    from pardesign.app import bench_cases
    from pardesign.app.cli import main

    def no_peer(name):
        raise FileNotFoundError(f"no benchmarks/peers/{name}.py next to the package")

    monkeypatch.setattr(bench_cases, "_peer_module", no_peer)
    fixed = {"name": "fixed", "ratio": 2.0, "seconds": 1e-3, "baseline": "loop", "value": 0.5}
    for case in ("global_index_case", "closure_case", "stiffness_case", "optimization_case"):
        monkeypatch.setattr(bench_cases, case, lambda *a, case=case, **k: dict(fixed, name=case))
    doc = bench_cases.run(["agile_eye"], quick=True)
    assert [c["name"] for c in doc["cases"]] == ["global_index_case", "closure_case", "stiffness_case", "optimization_case"]
    assert doc["skipped"] == ["value_path_against_hand_c/agile_eye: no benchmarks/peers/agile_eye.py next to the package"]
    assert main(["bench", "--mechanism", "agile_eye", "--quick"]) == 0
    assert "skipped value_path_against_hand_c/agile_eye: no benchmarks/peers/agile_eye.py" in capsys.readouterr().out

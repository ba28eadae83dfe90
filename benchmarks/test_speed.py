"""pytest-benchmark suite (``pip install -e ".[bench]"``, then
``python -m pytest benchmarks --benchmark-only``): the same kernels as
``python optimize.py bench``, timed by pytest-benchmark for those who track them there.
Absolute times are machine-dependent; compare runs with ``--benchmark-compare``."""

from __future__ import annotations

import casadi as ca
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.analysis import stiffness
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import index_model
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.workspace import box_grid

pytest.importorskip("pytest_benchmark")


@pytest.fixture(scope="module")
def ankle():
    decl = mechanisms.get("ankle_uprs")
    return decl, decl.resolve_design()


def test_global_conditioning_with_gradient_10000_poses(benchmark, ankle):
    decl, design = ankle
    model = index_model(decl, design)
    gi = GlobalIndex(model, box_grid(decl, counts=100), ["inv_kappa"])
    p = model.parameter_vector(design)
    res = benchmark(gi.evaluate_vector, p)
    assert 0 < res.values[0] < 1


def test_pinocchio_closure_one_pose(benchmark, ankle):
    decl, design = ankle
    mech = Mechanism(decl, design)
    q0 = closure.inverse_kinematics(mech, [0.2, 0.1]).q
    res = benchmark(closure.inverse_kinematics, mech, [0.21, 0.1], q0)
    assert res.residual < 1e-10


def test_vjm_compliance_spm(benchmark):
    mech = Mechanism(mechanisms.get("spm_coaxial"))
    q = closure.inverse_kinematics(mech, mech.home_pose()).q
    C = benchmark(stiffness.vjm_compliance, mech, q)
    assert C.shape == (6, 6)


def test_index_model_local_function(benchmark, ankle):
    decl, design = ankle
    model = index_model(decl, design)
    f = model.local_function(["inv_kappa"])
    out = benchmark(f, ca.DM([0.1, 0.1]), ca.DM(model.parameter_vector(design)))
    assert float(out[0]) > 0

"""Every Jacobian against central finite differences of the kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.kinematics import velocity as kinematics
from pardesign.errors import SingularPoseError
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_closed, random_mechanism

H = 1e-6


def _fd_inverse(mech, res):
    cols = []
    for e in np.eye(mech.task.dim):
        qa = [closure.inverse_kinematics(mech, res.pose + s * H * e, q_start=res.q, tol=1e-13).q[mech.model.actuated_q] for s in (1, -1)]
        cols.append((qa[0] - qa[1]) / (2 * H))
    return np.column_stack(cols)


def _fd_forward(mech, res):
    qa0 = res.q[mech.model.actuated_q]
    cols = []
    for e in np.eye(len(qa0)):
        xs = [closure.forward_kinematics(mech, qa0 + s * H * e, q_start=res.q, tol=1e-13).pose for s in (1, -1)]
        cols.append((xs[0] - xs[1]) / (2 * H))
    return np.column_stack(cols)


def test_inverse_and_forward_jacobians_match_finite_differences(name, rng):
    decl = mechanisms.get(name)
    for _ in range(3):
        mech = random_mechanism(decl, rng)
        res = random_closed(mech, rng)
        va = kinematics.velocity_analysis(mech, res.q)
        assert np.abs(va.Jinv - _fd_inverse(mech, res)).max() < 1e-6 * max(1, np.abs(va.Jinv).max())
        assert np.abs(va.J - _fd_forward(mech, res)).max() < 1e-6 * max(1, np.abs(va.J).max())
        assert np.abs(va.J @ va.Jinv - np.eye(mech.task.dim)).max() < 1e-9


def test_redundantly_actuated_spm_jacobians(rng):
    mech = Mechanism(mechanisms.get("spm_coaxial"), {"legs": 5})
    res = random_closed(mech, rng)
    va = kinematics.velocity_analysis(mech, res.q)
    assert va.Jinv.shape == (5, 3) and va.J.shape == (3, 5)
    assert np.abs(va.Jinv - _fd_inverse(mech, res)).max() < 1e-6 * np.abs(va.Jinv).max()
    assert np.abs(va.J @ va.Jinv - np.eye(3)).max() < 1e-9


def test_ankle_jacobian_first_row_is_the_motor(rng):
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    va = kinematics.velocity_analysis(mech, random_closed(mech, rng).q)
    assert np.abs(va.J[0] - [1.0, 0.0]).max() < 1e-9  # theta_x = alpha


def test_platform_velocity_jacobian_is_consistent(name, rng):
    mech = Mechanism(mechanisms.get(name))
    res = random_closed(mech, rng)
    va = kinematics.velocity_analysis(mech, res.q)
    assert np.abs(va.platform_J - mech.task_rate_map(res.pose) @ va.J).max() < 1e-12


def test_singular_pose_raises_instead_of_a_pseudo_inverse():
    mech = Mechanism(mechanisms.get("spm_coaxial"))
    q = closure.inverse_kinematics(mech, [0.0, 0.0, 0.0]).q
    with pytest.raises(SingularPoseError, match="type-II"):
        kinematics.parallel_jacobian(mech, q)


def test_type2_measure_vanishes_when_approaching_a_singularity():
    mech = Mechanism(mechanisms.get("spm_coaxial"))
    sig = []
    for roll in (0.6, 0.3, 0.1, 0.03):
        va = kinematics.velocity_analysis(mech, closure.inverse_kinematics(mech, [roll, 0.0, 0.0]).q)
        sig.append(va.type2.sigma_min)
    assert all(a > b for a, b in zip(sig, sig[1:])) and sig[-1] < 0.05 * sig[0]

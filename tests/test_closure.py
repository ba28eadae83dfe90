"""Numeric loop closure: round trips, warm-started paths, and clear failures."""

from __future__ import annotations

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.errors import ClosureError, PoseError
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_closed


def test_inverse_then_forward_kinematics_round_trip(name, rng):
    mech = Mechanism(mechanisms.get(name))
    for _ in range(5):
        ik = random_closed(mech, rng)
        assert ik.residual < 1e-10 and ik.iterations > 0
        fk = closure.forward_kinematics(mech, ik.q[mech.model.actuated_q])
        assert fk.residual < 1e-10
        assert np.abs(fk.pose - ik.pose).max() < 1e-8


def test_forward_kinematics_warm_started_from_a_neighbour(name, rng):
    mech = Mechanism(mechanisms.get(name))
    ik = random_closed(mech, rng)
    qa = ik.q[mech.model.actuated_q] + 1e-3
    fk = closure.forward_kinematics(mech, qa, q_start=ik.q)
    assert np.abs(fk.q[mech.model.actuated_q] - qa).max() < 1e-14 and fk.residual < 1e-10


def test_a_warm_started_path_stays_on_one_assembly_branch(name):
    mech = Mechanism(mechanisms.get(name))
    x0 = mech.home_pose()
    direction = np.linspace(1.0, -0.5, mech.task.dim)
    span = 0.4 if mech.task.kind == "orientation" else 0.15
    poses = x0 + np.outer(np.linspace(0, 1, 41), direction * span)
    path = closure.inverse_kinematics_path(mech, poses)
    qs = np.array([r.q for r in path])
    steps = np.array([np.abs(mech.model.difference(a, b)).max() for a, b in zip(qs[:-1], qs[1:])])
    # joints move by small, even steps: no jump to another branch
    assert steps.max() < 0.1 and steps.max() < 4 * np.median(steps) + 1e-9
    # and the same poses solved independently by continuation from home agree
    for k in (10, 40):
        alone = closure.inverse_kinematics(mech, poses[k])
        assert np.abs(mech.model.difference(alone.q, qs[k])).max() < 1e-8


def test_unreachable_pose_raises_and_says_so():
    mech = Mechanism(mechanisms.get("puu3"))
    with pytest.raises(ClosureError, match=r"pose \[0, 0, -3\] of puu3 is not reachable") as e:
        closure.inverse_kinematics(mech, [0.0, 0.0, -3.0])
    assert e.value.reason == "unreachable" and e.value.residual > 1e-3


def test_pose_beyond_joint_limits_raises_naming_the_joints():
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    with pytest.raises(ClosureError, match="R_motor=") as e:
        closure.inverse_kinematics(mech, [1.5, 0.0])
    assert e.value.reason == "joint limit"


def test_not_converged_is_reported_not_returned():
    mech = Mechanism(mechanisms.get("ups3s"))
    q0 = closure.assemble(mech).q
    with pytest.raises(ClosureError) as e:
        closure.solve(mech, mech.model.integrate(q0, np.full(mech.model.nv, 0.3)), x_target=np.array([0.2, 0.1, 0.0]), max_iter=1)
    assert e.value.reason == "not converged" and e.value.iterations == 1


@pytest.mark.parametrize("pose", [[0.1], [0.1, 0.2, 0.3], [np.nan, 0.0], ["a", 0.0]])
def test_malformed_poses_are_rejected(pose):
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    with pytest.raises(PoseError, match="theta_x"):
        closure.inverse_kinematics(mech, pose)


def test_inputs_are_not_mutated(rng):
    mech = Mechanism(mechanisms.get("ups3s"))
    x = np.array([0.1, -0.1, 0.2])
    x_copy = x.copy()
    ik = closure.inverse_kinematics(mech, x)
    q_copy = ik.q.copy()
    closure.inverse_kinematics(mech, x + 0.01, q_start=ik.q)
    closure.forward_kinematics(mech, ik.q[mech.model.actuated_q] + 0.01, q_start=ik.q)
    assert np.array_equal(x, x_copy) and np.array_equal(ik.q, q_copy)


def test_rotation_vector_poses(rng):
    mech = Mechanism(mechanisms.get("ups3s"))
    w = np.array([0.1, -0.2, 0.15])
    x = mech.pose_from_rotvec(w)
    R = mech.model.platform_placement(closure.inverse_kinematics(mech, x).q).rotation
    from pardesign.model import symbolic as sm

    assert np.abs(sm.rot_to_rotvec(R) - w).max() < 1e-9
    ankle = Mechanism(mechanisms.get("ankle_uprs"))
    with pytest.raises(PoseError, match="not an orientation"):
        ankle.pose_from_rotvec([0.0, 0.0, 0.3])  # a yaw the 2-DOF ankle cannot take
    with pytest.raises(PoseError, match="translation mechanism"):
        Mechanism(mechanisms.get("puu3")).pose_from_rotvec([0.0, 0.0, 0.1])


def test_an_angle_turned_past_pi_is_the_same_configuration_not_a_limit():
    """The SPM's revolute joints have the declarations' default range -pi..pi, a whole
    turn: a closed configuration with a passive angle turned by 2 pi (as continuation over
    a grid can leave it) is the same configuration, with no limit violation on the numeric
    path nor in the generic index model's pose reason; the Delta's actuated arms, limited
    to +-pi/2, still report theirs."""
    import casadi as ca

    from pardesign.analysis.indices import index_model
    from pardesign.model.kernel import Reason

    for name, joint, shift, limited in (("spm_coaxial", "R2_mid", 2 * np.pi, False), ("delta", None, 2.0, True)):
        decl = mechanisms.get(name)
        mech = Mechanism(decl)
        q = mech.model.q_home.copy()
        model = index_model(decl, mech.design, path="generic")
        if joint is None:
            joint = next(j.name for j in mech.model.record.joints if j.actuated)
        q[mech.model.joints[joint].idx_q] += shift
        same_placement = np.abs(mech.model.closure_residual(q)).max() < 1e-9
        violations = closure.limit_violations(mech, q)
        x = np.asarray(decl.home_pose(mech.design), dtype=float)
        reason = int(ca.Function("r", model.pose_inputs, [model.reason])(x, model.parameter_vector(mech.design), q))
        if limited:
            assert violations and violations[0].startswith(joint) and reason == int(Reason.JOINT_LIMIT)
        else:
            assert same_placement and violations == [] and reason == int(Reason.FEASIBLE)

"""Closed-chain inverse dynamics: forward simulation, energy, symmetry, two formulations."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import scipy.linalg
import pinocchio as pin
import pytest

from pardesign import mechanisms
from pardesign.analysis import dynamics
from pardesign.analysis import trajectories
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.analysis.dynamics_twin import DynamicsTwin
from pardesign.errors import MechanismError
from pardesign.model.mechanism import Mechanism
from pardesign.analysis.trajectories import Trajectory
from pardesign.errors import TrajectoryError
from pardesign.io.trajectory_csv import from_csv
from pardesign.testing import pose_offset, random_closed, random_mechanism


def swing(mech: Mechanism, samples: int = 11, duration: float = 1.0) -> Trajectory:
    """A rest-to-rest motion from home: x = home + A (1 - cos(pi t / T)) / 2."""
    amp = pose_offset(mech)
    t = np.linspace(0, duration, samples)
    w = math.pi / duration
    c, s = np.cos(w * t)[:, None], np.sin(w * t)[:, None]
    return Trajectory("swing", t, mech.home_pose() + amp * (1 - c) / 2, amp * w * s / 2, amp * w * w * c / 2)


def give_massless_links_a_gram(mech: Mechanism) -> None:
    """pin.constraintDynamics factorises the joint-space inertia, which is singular when
    a joint carries no body (the welded copies of cut chains); 1 g and 1e-7 kg m^2 on
    such joints make it definite. Inverse and forward dynamics then use the same model."""
    pm = mech.model
    for i in range(1, pm.model.njoints):
        if pm.model.inertias[i].mass == 0:
            pm.model.inertias[i] = pin.Inertia(1e-3, np.zeros(3), 1e-7 * np.eye(3))
    pm.data = pm.model.createData()


def test_constraint_dynamics_reproduces_the_prescribed_accelerations(name):
    mech = Mechanism(mechanisms.get(name))
    give_massless_links_a_gram(mech)
    traj = swing(mech)
    res = dynamics.inverse_dynamics(mech, traj)
    for k in range(traj.size):
        a = dynamics.forward_accelerations(mech, res.motion.q[k], res.motion.v[k], res.tau[k])
        assert np.abs(a - res.motion.a[k]).max() <= 1e-8 * max(1.0, np.abs(res.motion.a[k]).max())


def test_twin_virtual_work_equals_pinocchio_rnea_with_multipliers(name, rng):
    decl = mechanisms.get(name)
    for _ in range(2):
        mech = random_mechanism(decl, rng, 0.2)
        traj = swing(mech, samples=5)
        res = dynamics.inverse_dynamics(mech, traj)
        dt = DynamicsTwin(CasadiTwin(decl, {p.name: mech.design[p.name] for p in decl.parameters if p.integer}))
        p = dt.twin.parameter_vector(mech.design)
        for k in range(traj.size):
            q = res.motion.q[k]
            v, a = dt.motion_function(q, traj.x[k], traj.xd[k], traj.xdd[k], p)
            assert np.abs(np.asarray(v).ravel() - res.motion.v[k]).max() <= 1e-9 * max(1, np.abs(res.motion.v[k]).max())
            assert np.abs(np.asarray(a).ravel() - res.motion.a[k]).max() <= 1e-7 * max(1, np.abs(res.motion.a[k]).max())
            tau = np.asarray(dt.actuator_force_function(q, traj.x[k], res.motion.v[k], res.motion.a[k], p)).ravel()
            assert np.abs(tau - res.tau[k]).max() <= 1e-9 * max(1e-3, np.abs(res.tau[k]).max())
            T, V = dt.energy_function(q, res.motion.v[k], p)
            assert float(T) == pytest.approx(res.kinetic[k], rel=1e-10, abs=1e-14)
            assert float(V) == pytest.approx(res.potential[k], rel=1e-10, abs=1e-12)


def test_actuator_power_equals_the_rate_of_mechanical_energy(name):
    """P = sum tau_i v_i (Pinocchio) against d(T+V)/dt from the twin's energy
    expressions differentiated along the motion (AD)."""
    decl = mechanisms.get(name)
    mech = Mechanism(decl)
    traj = swing(mech, samples=7)
    res = dynamics.inverse_dynamics(mech, traj)
    dt = DynamicsTwin(CasadiTwin(decl))
    T, V = dt.energy_expr
    E = T + V
    # dE/dt = dE/dq (tangent) v + dE/dv a
    dE = ca.mtimes(ca.mtimes(ca.jacobian(E, dt.twin.q), dt.twin.tangent_map), dt.v) + ca.mtimes(ca.jacobian(E, dt.v), dt.a)
    rate = ca.Function("dE", [dt.twin.q, dt.v, dt.a, dt.twin.p], [dE])
    p = dt.twin.parameter_vector(mech.design)
    scale = np.abs(res.power).sum(axis=1).max()
    for k in range(traj.size):
        m = res.motion
        assert float(rate(m.q[k], m.v[k], m.a[k], p)) == pytest.approx(res.power[k].sum(), abs=1e-8 * scale)


def test_work_over_staicus_rest_to_rest_motion_is_the_change_of_potential_energy():
    from scipy.integrate import simpson

    mech = Mechanism(mechanisms.get("ups3s"))
    traj = trajectories.builtin("staicu_general", "ups3s", 601)
    res = dynamics.inverse_dynamics(mech, traj)
    work = simpson(res.power.sum(axis=1), x=traj.t)
    assert abs(res.kinetic[0]) < 1e-14 and abs(res.kinetic[-1]) < 1e-12
    assert work == pytest.approx(res.potential[-1] - res.potential[0], abs=1e-6 * simpson(np.abs(res.power).sum(axis=1), x=traj.t))


def test_staicus_symmetry_observations():
    """About the vertical axis: three equal forces (a true 3-fold symmetry). About x:
    the pistons A and B move equally (OD = DG makes their lengths equal), but the legs
    are not mirror images, so their forces differ by a small, non-zero amount."""
    mech = Mechanism(mechanisms.get("ups3s"))
    rz = dynamics.inverse_dynamics(mech, trajectories.builtin("staicu_z", "ups3s", 31))
    assert np.ptp(rz.tau, axis=1).max() <= 1e-9 * np.abs(rz.tau).max()
    rx = dynamics.inverse_dynamics(mech, trajectories.builtin("staicu_x", "ups3s", 31))
    qa = rx.motion.q[:, mech.model.actuated_q]
    assert np.abs(qa[:, 0] - qa[:, 1]).max() < 1e-10
    rel = np.abs(rx.tau[:, 0] - rx.tau[:, 1]).max() / np.abs(rx.tau[:, :2]).max()
    assert 1e-5 < rel < 2e-3
    assert np.abs(rx.tau[:, 2] - rx.tau[:, 0]).max() > 0.1 * np.abs(rx.tau).max()


def test_csv_trajectory_round_trip_and_errors(tmp_path):
    decl = mechanisms.get("ankle_uprs")
    gait = trajectories.builtin("ankle_gait", "ankle_uprs", 401)
    path = tmp_path / "gait.csv"
    rows = ["t,theta_x,theta_y"] + [f"{t:.12g},{a:.12g},{b:.12g}" for t, (a, b) in zip(gait.t, gait.x)]
    path.write_text("\n".join(rows) + "\n")
    traj = from_csv(path, decl)
    inner = slice(20, -20)
    np.testing.assert_allclose(traj.xd[inner], gait.xd[inner], atol=1e-5)
    np.testing.assert_allclose(traj.xdd[inner], gait.xdd[inner], atol=1e-3)
    cases = {
        "t,theta_x\n0,0\n": "line 1",
        "t,theta_x,theta_y\n0,0,0\n0.1,0,x\n": "line 3",
        "t,theta_x,theta_y\n0,0,0\n0.1,0,0\n0.1,0,0\n": "does not increase",
        "t,theta_x,theta_y\n0,0,0\n0.1,0,0\n": "at least 4",
        "t,theta_x,theta_y\n0,0,0\n0.1,0\n": "line 3",
        "t,theta_x,theta_y\n0,0,nan\n": "line 2",
    }
    for text, message in cases.items():
        path.write_text(text)
        with pytest.raises(TrajectoryError, match=message):
            from_csv(path, decl)
    with pytest.raises(TrajectoryError, match="unknown trajectory"):
        trajectories.builtin("walk", "ankle_uprs")
    assert issubclass(TrajectoryError, MechanismError)


def test_dynamics_command(tmp_path):
    from pardesign.testing import run_main as run

    res = run("dynamics", "ups3s", "--trajectory", "staicu_z", "--samples", "31", "--out", str(tmp_path))
    assert res.returncode == 0, res.stderr
    text = (tmp_path / "ups3s_staicu_z.csv").read_text().splitlines()
    assert text[0].startswith("t [s],alpha1,alpha2,alpha3,force P_A [N]") and len(text) == 32
    assert (tmp_path / "ups3s_staicu_z.png").stat().st_size > 5000
    bad = tmp_path / "bad.csv"
    bad.write_text("t,alpha1,alpha2,alpha3\n0,0,0,0\n0.1,0,0,oops\n")
    res = run("dynamics", "ups3s", "--trajectory", str(bad), "--out", str(tmp_path))
    assert res.returncode == 2 and "line 3" in res.stderr and "Traceback" not in res.stderr


def test_redundant_five_leg_spm_gets_minimum_norm_forces_that_reproduce_the_motion():
    from pardesign.kinematics import velocity as kinematics

    decl = mechanisms.get("spm_coaxial")
    mech = Mechanism(decl, {"legs": 5})
    traj = swing(mech, samples=4)
    res = dynamics.inverse_dynamics(mech, traj)
    dt = DynamicsTwin(CasadiTwin(decl, {"legs": 5}))
    p = dt.twin.parameter_vector(mech.design)
    m = res.motion
    for k in range(traj.size):
        tau = np.asarray(dt.actuator_force_function(m.q[k], traj.x[k], m.v[k], m.a[k], p)).ravel()
        np.testing.assert_allclose(tau, res.tau[k], rtol=1e-8, atol=1e-10 * np.abs(res.tau[k]).max())
        # minimum norm: tau lies in the range of J^-1 (no component that produces no motion)
        Jinv = kinematics.velocity_analysis(mech, m.q[k]).Jinv
        c = np.linalg.lstsq(Jinv, res.tau[k], rcond=None)[0]
        assert np.abs(Jinv @ c - res.tau[k]).max() <= 1e-9 * np.abs(res.tau[k]).max()
    give_massless_links_a_gram(mech)
    res = dynamics.inverse_dynamics(mech, traj)
    for k in range(traj.size):
        a = dynamics.forward_accelerations(mech, res.motion.q[k], res.motion.v[k], res.tau[k])
        assert np.abs(a - res.motion.a[k]).max() <= 1e-8 * max(1.0, np.abs(res.motion.a[k]).max())


def test_ankle_simplified_model_is_within_the_papers_error_bound():
    """Section 3.2: the small-angle model stays within 0.05 % of the full closed-chain
    forces along the gait (the paper's claim), yet is a different model."""
    from pardesign.mechanisms.ankle_simplified import simplified_inverse_dynamics

    mech = Mechanism(mechanisms.get("ankle_uprs"))
    traj = trajectories.builtin("ankle_gait", "ankle_uprs", 121)
    full = dynamics.inverse_dynamics(mech, traj).tau
    simple = np.asarray(simplified_inverse_dynamics(mech.design).map(traj.size)(traj.x.T, traj.xd.T, traj.xdd.T)).T
    err = np.abs(simple - full).max(axis=0) / np.abs(full).max(axis=0)
    assert np.all(err < 5e-4) and np.all(err > 1e-7)
    with pytest.raises(MechanismError, match="guide_offset = 0"):
        simplified_inverse_dynamics({"guide_offset": 0.01})


def test_task_space_inertia_equals_the_twins_kane_mass_matrix_projected(name, rng):
    """Lambda = N_x^T M N_x from Pinocchio's CRBA against the twin: M = d(M a + h)/da of
    Kane's equations, N_x from the twin's closure Jacobians."""
    decl = mechanisms.get(name)
    mech = random_mechanism(decl, rng, 0.2)
    res = random_closed(mech, rng)
    Lam = dynamics.task_space_inertia(mech, res.q, res.pose)
    dt = DynamicsTwin(CasadiTwin(decl, {p.name: mech.design[p.name] for p in decl.parameters if p.integer}))
    M = ca.jacobian(dt.generalized_force_expr, dt.a)
    Nx = dt.task_velocity_map
    f = ca.Function("L", [dt.twin.q, dt.x, dt.v, dt.a, dt.twin.p], [ca.mtimes([Nx.T, M, Nx])])
    ref = np.asarray(f(res.q, res.pose, 0, 0, dt.twin.parameter_vector(mech.design)))
    assert np.abs(Lam - ref).max() <= 1e-9 * np.abs(ref).max()
    # the condition number of the inertia ellipsoid, from the twin's matrix by a symmetric
    # generalised eigensolver (Lambda u = lambda E^T E u)
    E = mech.task_rate_map(res.pose)
    lam = scipy.linalg.eigh(0.5 * (ref + ref.T), E.T @ E, eigvals_only=True)
    assert dynamics.inertia_condition(mech, res.q, res.pose) == pytest.approx(lam[-1] / lam[0], rel=1e-8)

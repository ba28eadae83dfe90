"""MuJoCo judges the closed-chain inverse dynamics (``pardesign.app.mujoco_judge``):
driven open loop by the computed actuator forces, MuJoCo's simulation of the exported
mechanism follows the prescribed platform motion; 10 % more force does not; and
MuJoCo's own inverse dynamics at sampled states gives the same forces."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pardesign.app import mujoco_judge
from pardesign.app.mujoco_judge import CASES, JudgeResult

# Open-loop tracking bounds [rad], the largest platform rotation error over the motion at
# the judge's time step (0.5 ms; closures: tc = 2 dt, d = 0.9999, RK4). The error is the
# closures' compliance (steady deflection r = (1-d)/d a_u (d tc)^2, measured 1.0e-9 to
# 1.4e-8 m) grown by the open-loop instability of the force-driven mechanisms (growth
# rates about 4 /s and 9 /s; by symmetry none for the vertical rotation staicu_z). r
# scales as dt^2 (measured x4.0 per doubling of dt) and the error with it (x3.6 to x6.8
# from 0.5 to 1 ms); halving dt at fixed tc changes the error by 1 to 2 %, so the
# integration is not the limit. Each bound is the error the same judge measures with
# the step doubled (1 ms), rounded up: a change that costs more accuracy than doubling
# the time step fails.
#   case             measured at 0.5 ms   at 1 ms     bound
#   staicu_z         2.46e-9              9.81e-9     1e-8
#   staicu_x         2.72e-6              1.16e-5     1.2e-5
#   staicu_general   2.58e-5              9.34e-5     1e-4
#   ankle_gait       8.42e-6              5.70e-5     6e-5
TRACKING_BOUND = {"staicu_z": 1e-8, "staicu_x": 1.2e-5, "staicu_general": 1e-4, "ankle_gait": 6e-5}

# A 10 % force error gives the platform an extra acceleration a at t = 0 (MuJoCo's
# forward dynamics: 0.09 to 0.11 rad/s^2 for the 3-UPS/S, 21 rad/s^2 for the ankle), so
# the perturbed error starts as a t^2/2 (checked below to 5 %; measured within 0.2 %)
# and passes 1e3 x the largest nominal bound (0.1 rad) after sqrt(0.2 / a) = 1.5 s or
# 0.1 s, inside the motions (3 s, 1.19 s). So the factor is at least 1e3 by physics;
# measured: 1.2e5 (staicu_general) to 1.6e8 (staicu_z).
MIN_FACTOR = 1e3

# MuJoCo's actuator forces from M qacc + bias, its moment arms and closure Jacobian,
# relative to each actuator's peak. Expected differences: the bounded masses' weight
# (1e-12 kg x 9.81 m/s^2 = 1e-11 N, i.e. 1e-11 of the ankle slider's 1.26 N and 2e-11 of
# the motor's 0.016 N m through its 3.5 cm lever) and the project's central-difference
# drift terms (1e-6 s step: ~1e-10 relative); so 1e-9. Measured: 2e-15 to 3e-14 (3-UPS/S),
# 1.3e-11 and 1.4e-11 (ankle; 2e-13 with the bounded masses zeroed: they are the rest).
ID_TOLERANCE = 1e-9


@pytest.fixture(scope="module")
def results() -> dict[tuple[str, str], JudgeResult]:
    return {case: mujoco_judge.judge(*case) for case in CASES}


@pytest.mark.parametrize("case", CASES, ids=[t for _, t in CASES])
def test_open_loop_simulation_with_the_computed_forces_tracks_the_prescribed_motion(results, case):
    r = results[case]
    assert r.error_unit == "rad"
    assert np.all(np.isfinite(r.error_nominal))
    assert r.error_nominal[0] < 1e-12  # the export configuration is the trajectory's first
    assert r.max_error_nominal <= TRACKING_BOUND[case[1]], (r.max_error_nominal, TRACKING_BOUND[case[1]])
    assert r.closure_violation < 1e-7  # [m or rad]: the closures stay closed (measured <= 1.4e-8)


@pytest.mark.parametrize("case", CASES, ids=[t for _, t in CASES])
def test_ten_percent_more_force_tracks_far_worse_as_physics_predicts(results, case):
    r = results[case]
    assert r.perturbation == pytest.approx(1.1)
    assert r.factor >= MIN_FACTOR, r.factor
    predicted = 0.5 * r.perturbed_acceleration * (r.t - r.t[0]) ** 2
    k = int(np.argmax(predicted >= 1e-3))  # early: well above the nominal error, still quadratic
    assert 0 < k < r.t.size // 3
    assert r.error_perturbed[k] == pytest.approx(predicted[k], rel=0.05)


@pytest.mark.parametrize("case", CASES, ids=[t for _, t in CASES])
def test_mujoco_inverse_dynamics_gives_the_same_actuator_forces(results, case):
    r = results[case]
    assert r.id_samples.size >= 30 and r.tau_mujoco.shape == r.tau_project.shape
    assert np.all(r.id_relative_error <= ID_TOLERANCE), dict(zip(r.actuators, r.id_relative_error))
    # the project's states are closed for MuJoCo too (its closure tolerance is 1e-10) and
    # its joint velocities give MuJoCo the prescribed platform velocity (the ball's local
    # angular velocity is Pinocchio's spherical v; |omega| <= 1 rad/s: 1e-12 is 1e4 x rounding)
    assert r.id_closure_residual < 1e-9
    assert r.id_velocity_residual < 1e-12


def test_the_export_keeps_the_models_masses_with_mujocos_bounds_beside_them(tmp_path):
    import mujoco

    from pardesign import mechanisms
    from pardesign.kinematics import closure
    from pardesign.model.mechanism import Mechanism

    mech = Mechanism(mechanisms.get("ankle_uprs"))
    q = closure.assemble(mech).q
    model = mujoco_judge.load_model(mech, q, tmp_path / "ankle.xml", 5e-4)
    text = (tmp_path / "ankle.xml").read_text()
    # the model's masses as they are (massless links at 0, listed), MuJoCo's lower bounds in <compiler>
    assert 'mass="0"' in text and f'boundmass="{mujoco_judge.BOUND_MASS!r}"' in text
    assert "R_fork" in text.split('name="pardesign.massless" data="')[1].split('"')[0].split(",")
    for name in ("R_fork", "U_bottom"):  # the massless links
        b = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        assert model.body_mass[b] == mujoco_judge.BOUND_MASS
        assert np.all(model.body_invweight0[b] == 0.0)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert np.allclose(model.eq_solref, [1e-3, 1.0]) and np.allclose(model.eq_solimp[:, :2], mujoco_judge.IMPEDANCE)


def test_write_figure_writes_the_png_and_the_json(results, tmp_path):
    summary = mujoco_judge.write_figure(tmp_path, results=results)
    png, doc = tmp_path / "mujoco_judge.png", tmp_path / "mujoco_judge.json"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(doc.read_text())
    assert set(summary) == {f"{m}/{t}" for m, t in CASES} and "provenance" in data
    entry = data["ankle_uprs/ankle_gait"]
    assert entry["max_tracking_error_nominal_rad"] == pytest.approx(results[("ankle_uprs", "ankle_gait")].max_error_nominal)
    assert entry["perturbed_over_nominal_factor"] >= MIN_FACTOR
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically: no temporaries left

"""Trajectory constraints and objectives of ``optimize`` (peak and RMS actuator forces,
peak power along a motion): their margins equal the Pinocchio dynamics, their design
derivatives equal central differences of it, a constrained optimum meets its bound by the
Pinocchio dynamics with the bound active, and a minimised trajectory objective beats a
grid of designs."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.analysis import trajectories
from pardesign.analysis.dynamics import inverse_dynamics
from pardesign.errors import OptimizationError
from pardesign.synthesis import optimization as opt
from pardesign.synthesis.trajectory_constraints import TrajectoryConstraint, TrajectoryObjective, TrajectorySpec
from pardesign.testing import run_main

SAMPLES = 41  # below the compile threshold (50): the CasADi VM, no compile time in the tests
VARY = [("r", 0.04, 0.08), ("L", 0.08, 0.12)]


def _problem(texts: list[str], counts: int = 4) -> opt.Problem:
    decl = mechanisms.get("ankle_uprs")
    gait = trajectories.builtin("ankle_gait", "ankle_uprs", SAMPLES)
    cons = [TrajectoryConstraint(TrajectorySpec.parse(t), gait) for t in texts]
    return opt.Problem(decl, "gci", VARY, counts=counts, trajectories=cons)


def _pinocchio(design: dict) -> tuple[np.ndarray, np.ndarray]:
    r = inverse_dynamics(pardesign.Mechanism(mechanisms.get("ankle_uprs"), design),
                         trajectories.builtin("ankle_gait", "ankle_uprs", SAMPLES))
    return r.tau, r.power


def _rows(fn, label: str) -> list[int]:
    """The rows of a family in an evaluation's margins (which hold every family but the
    design-level home-assembly conditions, listed after "reachable" in ``labels``)."""
    return [i - fn.n_roots for i, lab in enumerate(fn.labels) if lab == label]


def test_trajectory_margins_are_the_pinocchio_forces_and_powers():
    texts = ["peak_force[ankle_gait]<=2", "peak_power[ankle_gait,R_motor]<=0.5", "rms_force[ankle_gait,P_slider]<=1.5"]
    fn = opt.grid_functions(_problem(texts))
    zv = np.array([0.3, 0.6])
    e = fn.evaluate(zv)
    tau, power = _pinocchio(fn.design_of(zv))
    margins = {lab: e.margins[_rows(fn, lab)] for lab in set(fn.labels) if "[" in lab}
    for k, name in enumerate(["R_motor", "P_slider"]):
        m = margins[f"peak_force[ankle_gait]<=2 {name}"][:, :SAMPLES]
        np.testing.assert_allclose(m[0], 2 - tau[:, k], atol=1e-9 * np.abs(tau[:, k]).max())
        np.testing.assert_allclose(m[1], 2 + tau[:, k], atol=1e-9 * np.abs(tau[:, k]).max())
    m = margins["peak_power[ankle_gait,R_motor]<=0.5 R_motor"][:, :SAMPLES]
    np.testing.assert_allclose(m[0], 0.5 - power[:, 0], atol=1e-9 * np.abs(power[:, 0]).max())
    rms = margins["rms_force[ankle_gait,P_slider]<=1.5 P_slider"]
    assert rms[0, 0] == pytest.approx(1.5 - np.sqrt(np.mean(tau[:, 1] ** 2)), abs=1e-9)
    assert np.all(np.isinf(rms[0, 1:]))  # one design-level margin: the other columns are absent


def test_trajectory_margin_derivatives_match_central_differences_of_the_pinocchio_dynamics():
    fn = opt.grid_functions(_problem(["peak_force[ankle_gait]<=2"]))
    zv = np.array([0.4, 0.5])
    e = fn.evaluate(zv)
    d_motor = e.d_margins[_rows(fn, "peak_force[ankle_gait]<=2 R_motor")[0], :SAMPLES]  # d(2 - tau_motor) / dz
    for k in range(2):
        h = 1e-4  # in the scaled variable (4e-6 m of r, of L): the Pinocchio forces' rounding stays far below h
        up, down = zv.copy(), zv.copy()
        up[k] += h
        down[k] -= h
        fd = -(_pinocchio(fn.design_of(up))[0][:, 0] - _pinocchio(fn.design_of(down))[0][:, 0]) / (2 * h)
        np.testing.assert_allclose(d_motor[:, k], fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())


def test_a_peak_force_bound_is_met_by_the_pinocchio_dynamics_and_active():
    free = opt.solve(_problem([]), "multistart", starts=2)
    tau_free = _pinocchio(free.design)[0]
    limit = 0.95 * float(np.abs(tau_free[:, 1]).max())  # 5 % below the unconstrained optimum's slider peak
    bound = opt.solve(_problem([f"peak_force[ankle_gait,P_slider]<={limit}"]), "multistart", starts=2)
    assert bound.feasible and bound.status == "optimal", bound.violated
    assert any(a.startswith("peak_force") for a in bound.active)
    peak = float(np.abs(_pinocchio(bound.design)[0][:, 1]).max())
    assert peak <= limit * (1 + 1e-6) and peak >= limit * (1 - 1e-4)  # met, and binding
    assert bound.objective < free.objective
    checked = bound.numeric_check["trajectories"]
    assert list(checked.values())[0] == pytest.approx(peak, rel=1e-9)


@pytest.mark.parametrize("parse, text, message", [
    (TrajectorySpec.parse, "peak_force[ankle_gait]<=-1", "positive finite"),
    (TrajectorySpec.parse, "peak_torque[ankle_gait]<=1", "trajectory constraint 'peak_torque' unknown"),
    (TrajectorySpec.parse, "peak_force[ankle_gait]>=1", "must be KIND[TRAJECTORY]<=VALUE"),
    (TrajectoryObjective.parse, "peak_force[ankle_gait]<=2", "an objective has no bound"),
    (TrajectoryObjective.parse, "peak_torque[ankle_gait]", "unknown trajectory quantity"),
    (TrajectoryObjective.parse, "rms_force[]", "must be KIND[TRAJECTORY]"),
])
def test_malformed_trajectory_constraints_and_objectives_are_refused(parse, text, message):
    with pytest.raises(OptimizationError, match=message.replace("[", r"\[").replace("]", r"\]")):
        parse(text)


def test_cli_names_the_bad_actuator_and_trajectory(tmp_path, monkeypatch):
    """Refused before any trajectory function is built (compiling one took 20 s)."""
    from pardesign.synthesis import trajectory_constraints

    def never(*args, **kwargs):
        raise AssertionError("a trajectory function was built before the bad name was refused")

    monkeypatch.setattr(trajectory_constraints.TrajectoryFunctions, "__init__", never)
    base = ["optimize", "ankle_uprs", "--objective", "gci", "--vary", "r=0.04:0.08", "--counts", "3", "--out", str(tmp_path)]
    out = run_main(*base, "--constraint", "peak_force[ankle_gait,R_foot]<=1")
    assert out.returncode == 2 and "'R_foot' is not an actuated joint; allowed: R_motor, P_slider" in out.stderr
    out = run_main(*base, "--constraint", "peak_force[staicu_z]<=1")
    assert out.returncode == 2 and "is for ups3s, not ankle_uprs" in out.stderr


def test_constraints_on_equal_motions_share_one_function_with_the_powers_either_needs():
    """The CLI loads each constraint's trajectory on its own: equal motions given as two
    objects share one function, built with powers because one constraint needs them."""
    decl = mechanisms.get("ankle_uprs")
    cons = [TrajectoryConstraint(TrajectorySpec.parse(t), trajectories.builtin("ankle_gait", "ankle_uprs", SAMPLES))
            for t in ("peak_force[ankle_gait,P_slider]<=2", "peak_power[ankle_gait,P_slider]<=0.5")]
    fn = opt.grid_functions(opt.Problem(decl, "gci", VARY, counts=4, trajectories=cons))
    assert len(fn.trajectory_functions) == 1
    zv = np.array([0.3, 0.6])
    e = fn.evaluate(zv)
    power = _pinocchio(fn.design_of(zv))[1][:, 1]
    m = e.margins[_rows(fn, "peak_power[ankle_gait,P_slider]<=0.5 P_slider")][:, :SAMPLES]
    np.testing.assert_allclose(m[0], 0.5 - power, atol=1e-9 * np.abs(power).max())


def _objective_problem(text: str, constraints: list[str] = (), counts: int = 4) -> opt.Problem:
    decl = mechanisms.get("ankle_uprs")
    goal = TrajectoryObjective.parse(text).with_motion(trajectories.builtin("ankle_gait", "ankle_uprs", SAMPLES))
    return opt.Problem(decl, text, VARY, [opt.Constraint.parse(c) for c in constraints], counts=counts, trajectory_objective=goal)


def test_a_trajectory_objective_is_the_largest_pinocchio_value_with_its_derivative():
    """A trajectory objective's value is the largest |force| over the samples by the
    Pinocchio dynamics, and its derivative (of the sample that is largest) equals central
    differences of that Pinocchio peak where the largest sample does not change."""
    fn = opt.grid_functions(_objective_problem("peak_force[ankle_gait,R_motor]"))
    zv = np.array([0.4, 0.55])
    e = fn.evaluate(zv)
    tau = _pinocchio(fn.design_of(zv))[0][:, 0]
    assert e.means[0] == pytest.approx(np.abs(tau).max(), rel=1e-9)
    h = 1e-4  # in the scaled variable, as above: the Pinocchio forces' rounding stays far below h
    for k in range(2):
        moved = []
        for step in (-h, h):
            z = zv.copy()
            z[k] += step
            moved.append(np.abs(_pinocchio(fn.design_of(z))[0][:, 0]).max())
        assert e.d_means[0, k] == pytest.approx((moved[1] - moved[0]) / (2 * h), rel=1e-5)


def test_minimising_a_trajectory_objective_beats_every_design_of_a_grid():
    """The epigraph solve (minimise s with s >= |tau(t_k)| at every sample) under a
    per-pose conditioning constraint reaches a design at least as good as every feasible
    design of a 9 x 9 grid over the box, and clearly better than the box's centre; its
    value is the Pinocchio dynamics' peak."""
    problem = _objective_problem("peak_force[ankle_gait,R_motor]", ["inv_kappa>=0.2"])
    result = opt.solve(problem, "multistart", starts=2)
    assert result.feasible and result.status == "optimal", result.violated
    by_pinocchio = result.numeric_check["trajectories"]["objective peak_force[ankle_gait,R_motor]"]
    assert by_pinocchio == pytest.approx(result.objective, rel=1e-9)
    grid = opt.solve_grid(problem, points=9)
    # the peak torque is flat in L (it changes by 6e-7 of itself over the box, r at its
    # bound), and IPOPT may stop at its acceptable level (a dual infeasibility of 1e-6 in
    # the objective scaled to the start's value, over the unit box): that much is allowed
    assert grid.feasible and result.objective <= grid.objective * (1 + 1e-6)
    centre = opt.grid_functions(problem).mean(np.full(2, 0.5))
    assert result.objective < 0.95 * centre


@pytest.mark.parametrize("text, message", [
    ("peak_force[ankle_gait]", "the actuators are forces [N] and torques [N m]; name one"),
    ("peak_force[ankle_gait,R_foot]", "'R_foot' is not an actuated joint; allowed: R_motor, P_slider"),
])
def test_trajectory_objectives_without_a_meaning_are_refused(text, message):
    with pytest.raises(OptimizationError, match=message.replace("[", r"\[").replace("]", r"\]")):
        opt.grid_functions(_objective_problem(text))


def test_cli_minimises_a_trajectory_objective_and_writes_its_map(tmp_path):
    base = ["optimize", "ankle_uprs", "--vary", "r=0.04:0.08", "--vary", "L=0.08:0.12", "--counts", "3",
            "--trajectory-samples", str(SAMPLES), "--starts", "1", "--out", str(tmp_path)]
    out = run_main(*base, "--objective", "rms_force[ankle_gait,P_slider]")
    assert out.returncode == 0, out.stderr
    doc = json.loads((tmp_path / "optimum.json").read_text())
    assert doc["objective"] == "rms_force[ankle_gait,P_slider] (minimised)"
    assert doc["result"]["numeric_check"]["trajectories"]["objective rms_force[ankle_gait,P_slider]"] == pytest.approx(
        doc["result"]["objective"], rel=1e-9)
    assert (tmp_path / "optimum.png").stat().st_size > 0
    bad = run_main(*base, "--objective", "peak_force[ankle_gait]")
    assert bad.returncode == 2 and "name one: peak_force[ankle_gait,R_motor]" in bad.stderr and "Traceback" not in bad.stderr


def test_a_trajectory_objective_with_nothing_else_per_pose_on_the_generic_path():
    """The five-bar has no actuator strokes (its motors turn fully) and no closed form:
    with no pose constraint there is nothing per pose but the closure (this raised a
    CasADi dimension error before), and the minimised RMS torque is Pinocchio's."""
    decl = mechanisms.get("fivebar")
    t = np.linspace(0.0, 0.4, 9)
    motion = trajectories.from_samples("line", t, np.column_stack([0.1 + 0.1 * t, np.full_like(t, 0.3)]))
    goal = TrajectoryObjective.parse("rms_force[line]").with_motion(motion)
    problem = opt.Problem(decl, "rms_force[line]", [("l1", 0.2, 0.3)], counts=3, trajectory_objective=goal)
    result = opt.solve(problem, "ipopt")
    assert result.feasible, result.violated
    assert result.numeric_check["trajectories"]["objective rms_force[line]"] == pytest.approx(result.objective, rel=1e-9)


def test_a_pareto_study_chooses_its_levels_under_the_trajectory_constraints():
    """The second index's own optimum is found under the problem's trajectory constraints
    too, so every level of the front is reachable (its last level was the unconstrained
    GCI optimum, infeasible under the slider bound)."""
    decl = mechanisms.get("ankle_uprs")
    gait = trajectories.builtin("ankle_gait", "ankle_uprs", SAMPLES)
    goal = TrajectoryObjective.parse("peak_force[ankle_gait,R_motor]").with_motion(gait)
    cons = [TrajectoryConstraint(TrajectorySpec.parse("peak_force[ankle_gait,P_slider]<=1.25"), gait)]
    problem = opt.Problem(decl, str(goal), VARY, counts=3, trajectories=cons, trajectory_objective=goal)
    rows = opt.pareto_study(problem, "gci", 3)
    assert [r["feasible"] for r in rows] == [True, True, True]

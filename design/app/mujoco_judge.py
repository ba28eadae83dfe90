"""MuJoCo as an independent judge of the project's closed-chain inverse dynamics.

The project computes actuator forces along a task trajectory with Pinocchio
(``pardesign.analysis.dynamics``: tree RNEA plus loop-closure multipliers). MuJoCo has
its own rigid-body dynamics (a different algorithm, code base and constraint model),
so it can check those forces in two ways:

1. **Open-loop simulation.** The mechanism (default design) is exported with
   ``pardesign.io.mjcf.write_mjcf`` at the trajectory's first closed configuration, read
   back with ``mujoco.MjSpec.from_file``, started in the project's state (q, v) at
   t = 0 and driven by the project's actuator forces only (no feedback). The platform
   site's orientation (or position) is compared with the prescribed one at every sample.
   The same run with every force scaled by ``PERTURBATION`` (1.1, a 10 % error) must
   track much worse: the ratio of the two maximum errors is the *factor*.
2. **Inverse dynamics at sampled states.** At every ``ID_STRIDE``-th sample, MuJoCo's
   ``M(q) qacc + bias`` (``mj_inverse`` with constraints disabled), its actuator moment
   arms ``S`` and its equality-constraint Jacobian ``J`` (``efc_J``) give the actuator
   forces from ``S tau + J^T lambda = M qacc + bias``: projected on ``N = null(J)``
   (MuJoCo's, not the project's), ``N^T S tau = N^T (M qacc + bias)``. Those are
   compared with the project's forces, relative to each actuator's peak [-].

State mapping (``JointMap``). Hinge and slide ``qpos`` equal the project's ``q`` (the
export writes ``ref`` = the value at export); a universal joint is two hinges in one
body with the same two coordinates; a ball's ``qpos`` is the quaternion *relative to
the exported configuration* (``quat0^-1 quat``, MuJoCo order w x y z). Velocities: a
MuJoCo ball's ``qvel`` is the angular velocity in the child body's frame, and so is
Pinocchio's spherical ``v`` (both integrate ``q exp(v)``, right-multiplied); the
relative quaternion differs from the absolute one by a constant left factor, which
leaves that local velocity unchanged. So ``qvel`` and ``qacc`` are the project's ``v``
and ``a`` re-indexed, with no conversion.

Masses. The export writes massless links (e.g. the ankle's fork revolute and lower
universal joint) with mass 0 and ``diaginertia="0 0 0"``; MuJoCo refuses moving bodies
without mass, so the file's ``<compiler>`` carries ``boundmass = BOUND_MASS`` (1e-12 kg)
and ``boundinertia = BOUND_INERTIA`` (1e-14 kg m^2) (and the loaded spec gets them again,
for a file written before). Negligible: their weight, 1e-11 N,
dominates what they add (their accelerations here are below 10 m/s^2 and 30 rad/s^2),
about 1e-11 of the ankle slider's 1.26 N and, through the 3.5 cm lever, of the ankle
motor's 0.016 N m peak; the inverse-dynamics comparison measures 1.4e-11 (2e-13 with
the bounded masses zeroed again after compiling). The inertia bound is not smaller
because a pivot at MuJoCo's ``mjMINVAL`` (1e-15) is reported as a singular mass matrix.

MuJoCo scales each constraint's regulariser by the inverse inertia of its two bodies at
``qpos0`` (``body_invweight0``), which for a bounded body is about 1/1e-14: a weld on a
massless link is then almost infinitely soft (the ankle's pull-rod weld opens by
0.6 m or rad and the foot misses its motion by 0.3 rad). The bounded bodies' inverse
weights are therefore set to zero after compiling, so such a weld is as stiff as the
real body it holds (the exact diagonal, ``diagexact``, does not help: it is also about
1/1e-14 there).

Time step, integrator and constraint softness (chosen, not defaults):

- *Softness.* A MuJoCo equality is a spring-damper on the closure error ``r``: with
  impedance ``d`` (``solimp``) and time constant ``tc`` (``solref``, damping ratio 1),
  a constant load leaves ``r = (1 - d)/d * a_u / k``, ``k = 1/(d tc)^2``, ``a_u`` the
  unconstrained acceleration in the constraint (of the order of g). MuJoCo's defaults
  (d = 0.9 to 0.95, tc = 0.02 s) let the closures open by 4 to 8 mm and the platform
  miss the motion by 1.1 rad (ankle) and 2.5 rad (staicu_general). ``IMPEDANCE`` =
  0.9999 (MuJoCo's maximum) with ``tc = 2 dt`` (the smallest that MuJoCo's ``refsafe``
  allows) gives r ~ 1e-9 m (measured 1.0e-9 to 1.4e-8 m).
- *Time step.* So the softness falls as ``dt^2`` (measured: r x1/4 per halving of dt)
  while the cost grows as 1/dt. ``MAX_TIMESTEP`` = 0.5 ms (the step is the largest at
  most that dividing the sample spacing: 0.5 ms for Staicu's motions, 0.494 ms for the
  gait) keeps a simulation near 0.2 s. The tracking error follows the softness (x1/2 to
  x1/7 per halving of dt and tc between 2 and 0.25 ms); halving or quartering ``dt``
  alone (``tc`` fixed) changes it by 1 to 2 %, so it is the closures' compliance, not
  the integration.
- *Integrator.* RK4: it resolves the stiff closure spring (time constant 2 dt) over its
  four stages; the first-order Euler and implicitfast at the same step miss the motion
  by 1.5 to 2.5 rad. The actuator forces are the cubic spline through the project's
  samples, evaluated at each RK4 stage's time in a control callback (``mjcb_control``;
  MuJoCo would otherwise hold ``ctrl`` over a whole step, a first-order error).

The open-loop error also grows with the mechanism: force-driven, both are unstable. Two
runs whose initial velocities differ by 1e-8 rad/s are 4e-9 rad apart after 0.3 s and
1.5e-4 to 3.6e-3 rad apart after Staicu's 3 s (growth rate about 4 /s, that of an
inverted pendulum: the platform and legs stand above the centre joint), 3e-5 rad after
the 1.19 s gait (about 9 /s). So the compliance's early 1e-10 to 1e-8 rad grows to
1e-5; Staicu's rotation about the vertical excites no tilt, by symmetry, and stays at
2.5e-9 rad. The numbers are in ``results/mujoco_judge.json``.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402
from scipy.interpolate import CubicSpline  # noqa: E402

from pardesign import mechanisms  # noqa: E402
from pardesign.analysis import dynamics, trajectories  # noqa: E402
from pardesign.io.documents import write_json  # noqa: E402
from pardesign.io.mjcf import write_mjcf  # noqa: E402
from pardesign.model.mechanism import Mechanism  # noqa: E402
from pardesign.model.declaration import TaskSpace  # noqa: E402
from pardesign.analysis.mujoco_verdict import BOUND_INERTIA, BOUND_MASS, DAMPING_RATIO, PERTURBATION, JudgeResult  # noqa: E402
from pardesign.viz.judge_plot import plot_judge  # noqa: E402

CASES: tuple[tuple[str, str], ...] = (("ups3s", "staicu_z"), ("ups3s", "staicu_x"), ("ups3s", "staicu_general"),
                                      ("ankle_uprs", "ankle_gait"))
"""(mechanism, built-in trajectory) pairs judged by ``write_figure``."""
FIGURE_CASES: tuple[tuple[str, str], ...] = (("ups3s", "staicu_general"), ("ankle_uprs", "ankle_gait"))
"""The cases drawn in ``mujoco_judge.png``."""

SAMPLES = 301
"""Trajectory samples of the project's inverse dynamics (as ``pardesign dynamics``)."""
MAX_TIMESTEP = 5e-4  # [s]: the simulation step is the largest at most this dividing the sample spacing
IMPEDANCE = 0.9999  # [-]: solimp of the loop closures, MuJoCo's maximum (mjMAXIMP)
ID_STRIDE = 10  # every 10th sample is an inverse-dynamics check state


class JointMap:
    """The project's configuration / velocity to MuJoCo's ``qpos`` / ``qvel`` (module docstring)."""

    def __init__(self, mech: Mechanism, model: mujoco.MjModel, q_export: np.ndarray):
        pm = mech.model
        self.q_export = np.asarray(q_export, dtype=float).copy()
        self.nq, self.nv = int(model.nq), int(model.nv)
        self._joints: list[tuple[str, int, int, int]] = []  # kind, our idx_q, nq, MuJoCo qposadr
        self.v_index = np.zeros(pm.nv, dtype=int)  # MuJoCo dof of each of our velocity coordinates
        for j in pm.record.joints:
            ji = pm.joints[j.name]
            names = [f"{j.name}_1", f"{j.name}_2"] if j.kind == "universal" else [j.name]
            ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in names]
            if min(ids) < 0:
                raise KeyError(f"joint {j.name} is not in the MuJoCo model")
            qadr, vadr = int(model.jnt_qposadr[ids[0]]), int(model.jnt_dofadr[ids[0]])
            # a universal joint's two hinges are consecutive in one body (the export writes them so)
            assert all(int(model.jnt_qposadr[i]) == qadr + k and int(model.jnt_dofadr[i]) == vadr + k for k, i in enumerate(ids))
            self._joints.append((j.kind, ji.idx_q, ji.nq, qadr))
            self.v_index[ji.idx_v : ji.idx_v + ji.nv] = np.arange(vadr, vadr + ji.nv)

    def qpos(self, q: np.ndarray) -> np.ndarray:
        """MuJoCo's ``qpos`` of our configuration ``q``."""
        out = np.zeros(self.nq)
        for kind, iq, nq, qadr in self._joints:
            if kind == "spherical":  # Pinocchio: x y z w; relative to the exported orientation
                q0, q1 = self.q_export[iq : iq + 4], q[iq : iq + 4]
                rel = pin.Quaternion(q0[3], q0[0], q0[1], q0[2]).inverse() * pin.Quaternion(q1[3], q1[0], q1[1], q1[2])
                out[qadr : qadr + 4] = [rel.w, rel.x, rel.y, rel.z]
            else:
                out[qadr : qadr + nq] = q[iq : iq + nq]
        return out

    def qvel(self, v: np.ndarray) -> np.ndarray:
        """MuJoCo's ``qvel`` (or ``qacc``) of our velocity (or acceleration) ``v``: a re-indexing."""
        out = np.zeros(self.nv)
        out[self.v_index] = v
        return out


def time_step(spacing: float, max_step: float = MAX_TIMESTEP) -> tuple[float, int]:
    """The simulation step [s] (the largest at most ``max_step`` that divides the sample
    spacing, so the platform is read at the sample times) and the steps per sample."""
    substeps = max(1, math.ceil(spacing / max_step - 1e-9))
    return spacing / substeps, substeps


def load_model(mech: Mechanism, q: np.ndarray, path: str | Path, timestep: float, impedance: float = IMPEDANCE) -> mujoco.MjModel:
    """Export ``mech`` at the closed configuration ``q`` to ``path`` (MJCF) and compile
    it in MuJoCo with the judge's settings: bounded masses, RK4 at ``timestep`` [s],
    loop closures of impedance ``impedance`` and time constant 2 ``timestep``."""
    write_mjcf(mech, q, path)
    spec = mujoco.MjSpec.from_file(str(path))
    spec.compiler.boundmass = BOUND_MASS  # in the loaded spec only: the file stays exact
    spec.compiler.boundinertia = BOUND_INERTIA
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_RK4
    # a diverging (perturbed) run is shown as it is, not silently reset to qpos0
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    for eq in spec.equalities:  # the closures: stiffest that refsafe allows (tc = 2 dt), d constant
        eq.solref = [2 * timestep, DAMPING_RATIO]
        eq.solimp = [impedance, impedance, 1e-3, 0.5, 2.0]
    massless = {b.name for b in spec.bodies if b.name and b.mass == 0.0}
    model = spec.compile()
    for name in massless:  # their 1/mass would make every closure on them soft (module docstring)
        model.body_invweight0[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)] = 0.0
    return model


def _pose_error(mech: Mechanism, x_ref: np.ndarray, R: np.ndarray, p: np.ndarray) -> float:
    """Tracking error of a platform placement: the rotation angle from the prescribed
    orientation [rad] (orientation tasks), the distance [m] (translation, point), or the
    largest task-coordinate error (others)."""
    spec = mech.task.spec
    error = spec.placement_error(mech.target_rotation(x_ref) if spec.uses_rotation else None,
                                 mech.target_position(x_ref) if spec.uses_position else None, R, p)
    return float(np.abs(mech.pose_from_placement(R, p) - x_ref).max()) if error is None else error


def simulate(mech: Mechanism, model: mujoco.MjModel, jmap: JointMap, traj: trajectories.Trajectory,
             motion: dynamics.Motion, tau: np.ndarray, substeps: int, scale: float = 1.0) -> tuple[np.ndarray, np.ndarray, float]:
    """Open-loop run from the project's state at ``traj.t[0]`` with the actuator forces
    ``scale * tau`` (N x n_a [N, N m], a cubic spline in time): the simulated task
    coordinates (N x n), the tracking error at every sample (``_pose_error``) and the
    largest closure violation (MuJoCo's ``efc_pos`` of the equalities [m or rad])."""
    data = mujoco.MjData(model)
    data.time = float(traj.t[0])
    data.qpos[:] = jmap.qpos(motion.q[0])
    data.qvel[:] = jmap.qvel(motion.v[0])
    force = CubicSpline(traj.t, scale * tau, axis=0)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mech.model.record.platform_frame)

    def control(m: mujoco.MjModel, d: mujoco.MjData) -> None:
        d.ctrl[:] = force(d.time)  # called at every RK4 stage, at the stage's time

    x_sim, error = np.zeros_like(traj.x), np.zeros(traj.size)
    violation = 0.0
    previous = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(control)
    try:
        for k in range(traj.size):
            if k:
                for _ in range(substeps):
                    mujoco.mj_step(model, data)
            mujoco.mj_fwdPosition(model, data)  # the site and closures at the state reached, not at the last stage
            R, p = data.site_xmat[site].reshape(3, 3).copy(), data.site_xpos[site].copy()
            x_sim[k] = mech.pose_from_placement(R, p)
            error[k] = _pose_error(mech, traj.x[k], R, p)
            eq = data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
            if eq.any():
                violation = max(violation, float(np.abs(data.efc_pos[: data.nefc][eq]).max()))
    finally:
        mujoco.set_mjcb_control(previous)
    return x_sim, error, violation


def _site_rows(model: mujoco.MjModel, data: mujoco.MjData, site: int, task: TaskSpace) -> np.ndarray:
    """The task's motion rows (``TaskSpace.motion_jacobian``) of MuJoCo's velocity
    Jacobian of a site (linear; angular, world axes)."""
    jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jac_p, jac_r, site)
    return task.motion_jacobian(np.vstack([jac_p, jac_r]), data.site_xmat[site].reshape(3, 3))


def mujoco_actuator_forces(model: mujoco.MjModel, jmap: JointMap, q: np.ndarray, v: np.ndarray,
                           a: np.ndarray) -> tuple[np.ndarray, float]:
    """Actuator forces [N, N m] from MuJoCo's own dynamics at the state (q, v, a): the
    solution of ``N^T S tau = N^T (M qacc + bias)`` with MuJoCo's moment arms ``S``,
    equality Jacobian ``J`` and ``N = null(J)``; and MuJoCo's closure residual at ``q``
    (max |efc_pos| of the equalities [m or rad]: how well the exported loops close away
    from the export configuration)."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = jmap.qpos(q), jmap.qvel(v)
    mujoco.mj_forward(model, data)  # constraint Jacobian and moment arms at q
    eq = data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
    J = data.efc_J[: data.nefc * model.nv].reshape(data.nefc, model.nv)[eq]  # dense (nv < 60)
    residual = float(np.abs(data.efc_pos[: data.nefc][eq]).max()) if eq.any() else 0.0
    moments = np.zeros((model.nu, model.nv))
    mujoco.mju_sparse2dense(moments, data.actuator_moment, data.moment_rownnz, data.moment_rowadr, data.moment_colind)
    data.qacc[:] = jmap.qvel(a)
    flags = model.opt.disableflags
    model.opt.disableflags = flags | int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)  # M qacc + bias, no closure forces
    try:
        mujoco.mj_inverse(model, data)
        generalized = data.qfrc_inverse.copy()  # no springs or dampers: no passive force to add back
    finally:
        model.opt.disableflags = flags
    _, s, vt = np.linalg.svd(J)
    rank = int((s > 1e-9 * s[0]).sum()) if s.size else 0
    N = vt[rank:].T  # admissible motions of MuJoCo's closures (redundant rows included)
    tau = np.linalg.lstsq(N.T @ moments.T, N.T @ generalized, rcond=None)[0]
    return tau, residual


def platform_velocity_residual(mech: Mechanism, model: mujoco.MjModel, jmap: JointMap, q: np.ndarray, v: np.ndarray,
                               x: np.ndarray, xd: np.ndarray) -> float:
    """|MuJoCo's platform velocity from ``jmap.qvel(v)`` - E(x) x_dot| [rad/s or m/s]:
    checks the velocity mapping (a ball's local angular velocity) on the platform."""
    data = mujoco.MjData(model)
    data.qpos[:] = jmap.qpos(q)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)  # what mj_jacSite needs
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mech.model.record.platform_frame)
    rows = _site_rows(model, data, site, mech.task)
    return float(np.abs(rows @ jmap.qvel(v) - mech.task_rate_map(x) @ xd).max())


def initial_perturbed_acceleration(mech: Mechanism, model: mujoco.MjModel, jmap: JointMap, q: np.ndarray, v: np.ndarray,
                                   tau: np.ndarray, scale: float) -> float:
    """|platform acceleration with ``scale * tau`` - with ``tau``| at the state (q, v) by
    MuJoCo's forward dynamics [rad/s^2 or m/s^2]: the perturbed run's error starts as
    half of it times t^2."""
    data = mujoco.MjData(model)
    acc = []
    for s in (1.0, scale):
        data.qpos[:], data.qvel[:], data.ctrl[:] = jmap.qpos(q), jmap.qvel(v), s * tau
        mujoco.mj_forward(model, data)
        acc.append(data.qacc.copy())
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, mech.model.record.platform_frame)
    rows = _site_rows(model, data, site, mech.task)
    return float(np.linalg.norm(rows @ (acc[1] - acc[0])))  # same (q, v): the velocity-product terms cancel


def judge(mechanism: str, trajectory: str, samples: int = SAMPLES, max_timestep: float = MAX_TIMESTEP,
          perturbation: float = PERTURBATION, impedance: float = IMPEDANCE, work_dir: str | Path | None = None) -> JudgeResult:
    """Judge the project's inverse dynamics of ``mechanism`` (default design) along the
    built-in ``trajectory`` with MuJoCo (module docstring). The exported MJCF file is
    written to ``work_dir`` (a temporary directory by default)."""
    mech = Mechanism(mechanisms.get(mechanism))
    traj = trajectories.builtin(trajectory, mechanism, samples)
    res = dynamics.inverse_dynamics(mech, traj)
    spacing = float(traj.t[1] - traj.t[0])
    dt, substeps = time_step(spacing, max_timestep)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(work_dir or tmp) / f"{mechanism}_{trajectory}.xml"
        model = load_model(mech, res.motion.q[0], path, dt, impedance)
    jmap = JointMap(mech, model, res.motion.q[0])
    x_nom, e_nom, violation = simulate(mech, model, jmap, traj, res.motion, res.tau, substeps)
    x_per, e_per, _ = simulate(mech, model, jmap, traj, res.motion, res.tau, substeps, perturbation)
    check = np.arange(0, traj.size, ID_STRIDE)
    forces, residuals, velocity = [], [], 0.0
    for k in check:
        tau_k, r_k = mujoco_actuator_forces(model, jmap, res.motion.q[k], res.motion.v[k], res.motion.a[k])
        forces.append(tau_k)
        residuals.append(r_k)
        velocity = max(velocity, platform_velocity_residual(mech, model, jmap, res.motion.q[k], res.motion.v[k], traj.x[k], traj.xd[k]))
    kick = initial_perturbed_acceleration(mech, model, jmap, res.motion.q[0], res.motion.v[0], res.tau[0], perturbation)
    tau_mj = np.array(forces)
    peak = np.abs(res.tau).max(axis=0)
    rel = np.abs(tau_mj - res.tau[check]).max(axis=0) / np.where(peak > 0, peak, 1.0)
    error_unit = mech.task.spec.error_unit  # of _pose_error
    return JudgeResult(
        mechanism, trajectory, list(mech.task.names), list(mech.task.units), error_unit,
        traj.t.copy(), traj.x.copy(), x_nom, x_per, e_nom, e_per, dt, 2 * dt, impedance, violation,
        list(res.actuators), check, res.tau[check].copy(), tau_mj, rel, float(max(residuals)), velocity, kick, perturbation)


def write_figure(out: str | Path, reduced: bool = False, results: dict[tuple[str, str], JudgeResult] | None = None) -> dict[str, Any]:
    """Judge ``CASES`` (``FIGURE_CASES`` only when ``reduced``; or take the given
    ``results``, which must hold the figure cases) and write ``mujoco_judge.png`` (the
    figure cases) and ``mujoco_judge.json`` (all numbers) into the directory ``out``,
    atomically; returns the JSON summary."""
    out = Path(out)
    if results is None:
        results = {case: judge(*case) for case in (FIGURE_CASES if reduced else CASES)}
    plot_judge([results[c] for c in FIGURE_CASES], out / "mujoco_judge.png")
    summary: dict[str, Any] = {f"{m}/{t}": r.summary() for (m, t), r in results.items()}
    write_json(summary, out / "mujoco_judge.json")
    return summary


def main(argv: list[str] | None = None) -> int:
    """``python -m pardesign.app.mujoco_judge [OUT_DIR]``: write the figure and JSON (default ``results``)."""
    import sys

    args = sys.argv[1:] if argv is None else argv
    summary = write_figure(Path(args[0] if args else "results"))
    for case, s in summary.items():
        errors = ", ".join(f"{k} {v:.3g}" for k, v in s.items() if k.startswith("max_tracking_error"))
        print(f"{case}: {errors}, factor {s['perturbed_over_nominal_factor']:.3g}, "
              f"inverse dynamics (relative) {s['inverse_dynamics_check']['relative_error']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

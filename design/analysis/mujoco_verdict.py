"""MuJoCo's verdict on the project's inverse dynamics along one trajectory: the record
``pardesign.app.mujoco_judge`` fills and ``pardesign.viz.judge_plot`` draws (data only)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

BOUND_MASS = 1e-12  # [kg]: MuJoCo's lower bound on a moving body's mass (module docstring)
BOUND_INERTIA = 1e-14  # [kg m^2]: and on its principal inertias
DAMPING_RATIO = 1.0  # [-]: solref[1], critical damping of the closure spring
PERTURBATION = 1.1  # [-]: the force scale of the perturbed run


@dataclass
class JudgeResult:
    """MuJoCo's verdict on the project's inverse dynamics along one trajectory."""
    mechanism: str
    trajectory: str
    task_names: list[str]
    task_units: list[str]
    error_unit: str  # of the tracking errors: "rad" (orientation tasks), "m" (translation, point) or "task_units"
    t: np.ndarray  # N [s]
    x_prescribed: np.ndarray  # N x n [task units]
    x_nominal: np.ndarray  # N x n: MuJoCo with the project's forces
    x_perturbed: np.ndarray  # N x n: MuJoCo with the forces times ``perturbation``
    error_nominal: np.ndarray  # N [error_unit]
    error_perturbed: np.ndarray  # N [error_unit]
    timestep: float  # [s]
    time_constant: float  # [s]: solref[0] of the closures
    impedance: float  # [-]: solimp of the closures
    closure_violation: float  # largest |efc_pos| of the closures in the nominal run [m or rad]
    actuators: list[str]
    id_samples: np.ndarray  # sample indices of the inverse-dynamics check
    tau_project: np.ndarray  # S x n_a [N, N m]: the project's forces there
    tau_mujoco: np.ndarray  # S x n_a: MuJoCo's
    id_relative_error: np.ndarray  # n_a: max |tau_mujoco - tau_project| / peak |tau_project| [-]
    id_closure_residual: float  # MuJoCo's closure residual at the project's states [m or rad]
    id_velocity_residual: float  # |MuJoCo's platform velocity - E(x) x_dot| there [rad/s or m/s]
    perturbed_acceleration: float  # platform acceleration of the force perturbation at t0 [rad/s^2 or m/s^2]
    perturbation: float = PERTURBATION
    notes: list[str] = field(default_factory=list)

    @property
    def max_error_nominal(self) -> float:
        return float(np.max(self.error_nominal))

    @property
    def max_error_perturbed(self) -> float:
        return float(np.nanmax(self.error_perturbed)) if np.isfinite(self.error_perturbed).any() else math.inf

    @property
    def factor(self) -> float:
        """Largest perturbed error over largest nominal error [-]."""
        return self.max_error_perturbed / self.max_error_nominal

    def summary(self) -> dict[str, Any]:
        """The numbers of the verdict, for JSON."""
        u = self.error_unit
        return {
            "mechanism": self.mechanism, "trajectory": self.trajectory, "samples": int(self.t.size),
            "duration_s": float(self.t[-1] - self.t[0]),
            f"max_tracking_error_nominal_{u}": self.max_error_nominal,
            f"max_tracking_error_perturbed_{u}": self.max_error_perturbed,
            f"tracking_error_nominal_at_one_third_{u}": float(self.error_nominal[self.t.size // 3]),
            "perturbation_scale": self.perturbation, "perturbed_over_nominal_factor": self.factor,
            f"perturbed_initial_platform_acceleration_{u}_per_s2": self.perturbed_acceleration,
            "simulation": {"integrator": "RK4", "timestep_s": self.timestep, "closure_solref": [self.time_constant, DAMPING_RATIO],
                           "closure_impedance": self.impedance, "boundmass_kg": BOUND_MASS, "boundinertia_kg_m2": BOUND_INERTIA,
                           "max_closure_violation_m_or_rad": self.closure_violation},
            "inverse_dynamics_check": {"states": int(self.id_samples.size),
                                       "relative_error": dict(zip(self.actuators, map(float, self.id_relative_error))),
                                       "mujoco_closure_residual_at_project_states_m_or_rad": self.id_closure_residual,
                                       f"platform_velocity_residual_{u}_per_s": self.id_velocity_residual},
        }

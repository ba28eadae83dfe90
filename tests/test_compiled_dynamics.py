"""The compiled closed-chain inverse dynamics pipeline (``inverse_dynamics_function``:
closure from a guess, motion, virtual work), against the Pinocchio path."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.dynamics import inverse_dynamics
from pardesign.analysis.dynamics_twin import DynamicsTwin
from pardesign.analysis.trajectories import builtin
from pardesign.codegen import compiled
from pardesign.model.casadi_twin import twin_of
from pardesign.model.mechanism import Mechanism


@pytest.mark.parametrize("name, trajectory", [("ankle_uprs", "ankle_gait"), ("ups3s", "staicu_general"), ("puu3", "puu3_circle")])
def test_compiled_inverse_dynamics_from_a_nearby_designs_guess_equals_pinocchio(name, trajectory):
    """Closed from the configurations of a 1 %-different design (as an optimizer step),
    the compiled pipeline returns Pinocchio's actuator forces and a closed chain."""
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    traj = builtin(trajectory, name, 41)
    reference = inverse_dynamics(Mechanism(decl, design), traj)
    first_length = next(p.name for p in decl.parameters if p.unit == "m")
    guess = inverse_dynamics(Mechanism(decl, dict(design, **{first_length: design[first_length] * 1.01})), traj).motion.q
    dyn = DynamicsTwin(twin_of(decl))
    fn, native = compiled(dyn.inverse_dynamics_function.map(traj.size))
    tau, q, residual = fn(ca.DM(traj.x.T), ca.DM(traj.xd.T), ca.DM(traj.xdd.T), ca.DM(guess.T), ca.DM(dyn.twin.parameter_vector(design)))
    tau = np.asarray(tau).T
    assert np.asarray(residual).max() < 1e-9
    assert np.abs(tau - reference.tau).max() <= 1e-8 * np.abs(reference.tau).max()
    # the configurations it closed are Pinocchio's (same assembly branch)
    assert np.abs(np.asarray(q).T - reference.motion.q).max() < 1e-7

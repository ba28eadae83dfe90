"""Trajectory constraints and objectives of a design optimization: actuator forces along a motion.

``peak_force[TRAJ]<=F``, ``peak_force[TRAJ,ACTUATOR]<=F``, ``peak_power[...]<=P`` and
``rms_force[...]<=F``: the largest absolute actuator force or torque [N or N m], the
largest absolute actuator power [W] and the root mean square force over the samples of
the trajectory ``TRAJ`` (a built-in name or a CSV file), for every actuator or the one
named. Peaks are per-sample constraints (``|tau_j(t_k)| <= F`` at every sample, two
margins each), so they are smooth and screened like the workspace poses; an RMS is one
design-level margin per actuator.

The same quantities without a bound are objectives, minimised: ``peak_force[TRAJ]``,
``rms_force[TRAJ,ACTUATOR]``, ... (``TrajectoryObjective``): the largest of them over the
actuators named (all by default) and, for peaks, over the samples. The optimizer takes
that maximum in epigraph form (a bound ``s`` on every sample's value, ``s`` minimised),
so its objective stays smooth.

Forces come from the dynamics twin (``pardesign.analysis.dynamics_twin``: Kane's
equations on the CasADi twin, equal to Pinocchio's RNEA with closure multipliers) at
every sample, closed by the grid closure along the path (continued from home, then from
the last design's solution), one compiled call per design; their exact design
derivatives come from the implicit function theorem through the closure
(``IndexModel.d_dp`` of the generic path). ``numeric_check`` confirms a result with the
Pinocchio dynamics (``pardesign.analysis.dynamics.inverse_dynamics``).
"""

from __future__ import annotations

import hashlib
import math
import re
from dataclasses import dataclass, replace
from typing import Any, Mapping

import casadi as ca
import numpy as np

from pardesign.analysis.trajectories import Trajectory
from pardesign.errors import OptimizationError

KINDS = ("peak_force", "peak_power", "rms_force")
"""Trajectory constraint kinds."""

_QUANTITY = r"^\s*(?P<kind>[a-z_]+)\s*\[\s*(?P<traj>[^\],]+?)\s*(?:,\s*(?P<act>[^\]]+?)\s*)?\]\s*"
"""``KIND[TRAJECTORY]`` or ``KIND[TRAJECTORY,ACTUATOR]``, as a constraint and an objective write it."""
_SYNTAX = re.compile(_QUANTITY + r"<=\s*(?P<value>\S+)\s*$")
_OBJECTIVE_SYNTAX = re.compile(_QUANTITY + "$")


def _quantity(kind: str, trajectory: str, actuator: str | None) -> str:
    return f"{kind}[{trajectory}" + (f",{actuator}" if actuator else "") + "]"


@dataclass(frozen=True)
class TrajectorySpec:
    """A trajectory constraint as written: kind, trajectory name or CSV path, actuator (or
    None for every one), upper bound [N, N m or W]."""
    kind: str
    trajectory: str
    actuator: str | None
    limit: float

    @staticmethod
    def parse(text: str) -> "TrajectorySpec | None":
        """The spec of ``KIND[TRAJ(,ACTUATOR)]<=VALUE``; None if ``text`` is not of that form
        (a per-pose index constraint); ``OptimizationError`` if it is, but malformed."""
        m = _SYNTAX.match(text)
        if m is None:
            if "[" in text and any(text.strip().startswith(k) for k in KINDS):
                raise OptimizationError(f"constraint {text!r} must be KIND[TRAJECTORY]<=VALUE or "
                                        f"KIND[TRAJECTORY,ACTUATOR]<=VALUE with KIND one of {', '.join(KINDS)}")
            return None
        kind = m.group("kind")
        if kind not in KINDS:
            raise OptimizationError(f"constraint {text!r}: trajectory constraint {kind!r} unknown; allowed: {', '.join(KINDS)}")
        try:
            limit = float(m.group("value"))
        except ValueError:
            raise OptimizationError(f"constraint {text!r}: {m.group('value')!r} is not a number") from None
        if not (math.isfinite(limit) and limit > 0):
            raise OptimizationError(f"constraint {text!r}: the bound must be a positive finite number [N, N m or W]")
        return TrajectorySpec(kind, m.group("traj"), m.group("act"), limit)

    def __str__(self) -> str:
        return f"{_quantity(self.kind, self.trajectory, self.actuator)}<={self.limit:g}"


@dataclass(frozen=True)
class TrajectoryObjective:
    """A trajectory quantity to minimise: kind, trajectory name or CSV path, actuator (or
    None for the largest over every actuator), and the loaded motion (``with_motion``)."""
    kind: str
    trajectory: str
    actuator: str | None
    motion: Trajectory | None = None

    @staticmethod
    def parse(text: str) -> "TrajectoryObjective | None":
        """The objective ``KIND[TRAJ(,ACTUATOR)]``; None if ``text`` is not of that form (an
        index); ``OptimizationError`` if it is, but malformed or bounded."""
        stripped = text.strip()
        if not any(stripped.startswith(k + "[") or stripped.startswith(k + " [") for k in KINDS):
            if "[" in stripped:
                raise OptimizationError(f"objective {text!r}: unknown trajectory quantity; allowed: "
                                        f"{', '.join(k + '[TRAJECTORY]' for k in KINDS)} (or an index name)")
            return None
        if "<=" in stripped or ">=" in stripped:
            raise OptimizationError(f"objective {text!r}: an objective has no bound (it is minimised); "
                                    "a bounded trajectory quantity is a --constraint")
        m = _OBJECTIVE_SYNTAX.match(stripped)
        if m is None:
            raise OptimizationError(f"objective {text!r} must be KIND[TRAJECTORY] or KIND[TRAJECTORY,ACTUATOR] "
                                    f"with KIND one of {', '.join(KINDS)}")
        return TrajectoryObjective(m.group("kind"), m.group("traj"), m.group("act"))

    def with_motion(self, motion: Trajectory) -> "TrajectoryObjective":
        return replace(self, motion=motion)

    def __str__(self) -> str:
        return _quantity(self.kind, self.trajectory, self.actuator)


def trajectory_key(traj: Trajectory) -> str:
    """What identifies a motion by value (two constraints on one named trajectory share it)."""
    digest = hashlib.sha256(np.ascontiguousarray(np.column_stack([traj.t, traj.x])).tobytes()).hexdigest()[:16]
    return f"{traj.name}/{traj.size}/{digest}"


@dataclass(frozen=True)
class TrajectoryConstraint:
    """A parsed spec with its loaded trajectory."""
    spec: TrajectorySpec
    trajectory: Trajectory


class TrajectoryFunctions:
    """The forces and powers of every actuator at every sample of one trajectory, with
    their design derivatives, as one compiled call (after the closure along the path)."""

    def __init__(self, model: Any, trajectory: Trajectory, native: bool, power: bool = True):
        from pardesign.analysis.dynamics_twin import DynamicsTwin
        from pardesign.codegen import mapped_call
        from pardesign.kinematics.grid_closure import GridClosure

        twin = model.twin
        n = model.n
        xd, xdd = ca.SX.sym("xd", n), ca.SX.sym("xdd", n)
        dyn = DynamicsTwin(twin)
        v, _, tau = dyn.sample_function(twin.q, model.x, xd, xdd, twin.p)
        act_v = [twin.idx_v[j.name] for j in model.actuated]
        # powers only when a constraint needs them: every output row costs a reverse sweep of the gradient
        outs = ca.vertcat(tau, *[tau[i] * v[k] for i, k in enumerate(act_v)]) if power else tau
        per_sample = ca.Function("trajectory_sample", [model.x, xd, xdd, twin.p, twin.q], [outs, model.d_dp(outs)], {"cse": True})
        size = trajectory.size
        self.function, _ = mapped_call(per_sample, f"trajectory_{twin.declaration.name}", size, [3], native=native)
        self.closure = GridClosure(twin, size, native=native)
        self.trajectory = trajectory
        self.actuators = [j.name for j in model.actuated]
        self.na = len(self.actuators)

    def evaluate(self, declaration: Any, design: Mapping[str, float], p: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(values, derivatives, closed)``: forces then (if built with them) powers
        (na or 2 na x N), their design derivatives (rows x N x parameters), and which
        samples closed."""
        traj = self.trajectory
        points = traj.x.T
        q, reason = self.closure.solve_design(points, (traj.size,), declaration, design)
        closed = reason == 0
        outs, jac = self.function(points, traj.xd.T, traj.xdd.T, p, q)
        return outs, jac.reshape(outs.shape[0], traj.size, p.size), closed

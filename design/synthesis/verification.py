"""The numeric check of an optimum: the Pinocchio path on a coarse workspace grid (passive
joint limits and constraint singularities the closed form does not see) and along the
trajectories of the trajectory constraints and objective."""

from __future__ import annotations

from typing import Any

import numpy as np

from pardesign.analysis.workspace import box_grid
from pardesign.kinematics import modes
from pardesign.synthesis.trajectory_constraints import trajectory_key
from pardesign.synthesis.problem import Problem, Result




def numeric_check(problem: Problem, result: Result, counts: int = 5) -> Result:
    """Check the final design with the Pinocchio path on a coarse grid of the workspace:
    numeric closure, passive joint limits, type-I/II singularity measures (what the
    closed-form fast path of the optimizer does not see, e.g. the 3-PUU's constraint
    singularities). A pose that fails makes the result infeasible."""
    from pardesign.errors import InfeasibleDesignError
    from pardesign.analysis.indices import REASONS
    from pardesign.model.mechanism import Mechanism
    from pardesign.analysis.workspace import numeric_feasibility

    decl = problem.declaration
    try:
        mech = Mechanism(decl, result.design)
    except InfeasibleDesignError as exc:
        result.feasible, result.status = False, "infeasible"
        result.violated.append(f"numeric check: {exc}")
        result.numeric_check = {"error": str(exc)}
        return result
    grid = box_grid(decl, counts=counts, design=result.design)
    measures: dict = {}
    asked = None  # an asked mode: its reference and its home at the result, continued from the base design
    if problem.mode is not None:
        from pardesign.errors import ModeChangeError
        from pardesign.kinematics.mode_homes import ModeHomes

        homes = ModeHomes(decl, problem.base_design, problem.mode)
        try:
            asked = (homes.reference, homes.at(result.design))
        except (ModeChangeError, InfeasibleDesignError) as exc:
            result.feasible, result.status = False, "infeasible"
            result.violated.append(f"numeric check: {exc}")
            result.numeric_check = {"error": str(exc), "assembly_mode": homes.text}
            return result
    reasons, _ = numeric_feasibility(mech, grid, problem.settings.singular_tolerance, problem.settings.characteristic_length, measures,
                                     asked)
    counts_by_reason = {REASONS[k]: int(np.sum(reasons == k)) for k in range(len(REASONS)) if np.any(reasons == k)}
    result.numeric_check = {
        "poses": grid.size, "reasons": counts_by_reason,
        "min_type1_inverse_condition": float(np.nanmin(measures["type1_inverse_condition"])),
        "min_type2_inverse_condition": float(np.nanmin(measures["type2_inverse_condition"])),
    }
    # the index path's reasons at the same poses: where they differ from Pinocchio's the
    # optimum's indices and the numeric check disagree (counted, never averaged)
    differ, kinds = path_disagreements(problem, result.design, grid, reasons)
    result.numeric_check["path_disagreements"] = differ
    result.numeric_check["path_disagreement_kinds"] = kinds
    result.numeric_check["assembly_mode"] = asked[0].text if asked is not None else modes.reference_mode(mech).text
    bad = {k: v for k, v in counts_by_reason.items() if k != "feasible"}
    if bad:
        result.feasible, result.status = False, "infeasible"
        result.violated.append("numeric check: " + ", ".join(f"{v} of {grid.size} poses {k}" for k, v in bad.items()))
    if problem.trajectories or problem.trajectory_objective is not None:
        result.numeric_check["trajectories"] = _numeric_trajectory_check(problem, mech, result)
    from pardesign.analysis.paths import closed_form_disagreement, sample_poses

    if problem.path != "closed-form":
        return result  # the generic path ran on the closure itself
    # the optimizer ran on the closed form: it must be the closure's branch at the optimum
    off_branch = closed_form_disagreement(decl, result.design, sample_poses(grid.points))
    result.numeric_check["closed_form_agrees"] = off_branch is None
    if off_branch:
        result.feasible, result.status = False, "infeasible"
        result.violated.append(f"numeric check: {off_branch}")
    return result


def path_disagreements(problem: Problem, design: dict, grid: Any, numeric_reasons: np.ndarray) -> tuple[int, str]:
    """How many poses of ``grid`` the problem's index path gives another reason than the
    Pinocchio path (``numeric_reasons``), and which pairs of reasons."""
    import collections

    from pardesign.analysis.indices import REASONS
    from pardesign.analysis.maps import workspace_map

    ds = workspace_map(problem.declaration, ["inv_kappa"], design, grid.bounds, list(grid.shape), problem.settings,
                       path=problem.path, mode=problem.mode)
    fast = ds["reason"].values.ravel()
    differ = fast != numeric_reasons
    pairs = collections.Counter((REASONS[a], REASONS[b]) for a, b in zip(fast[differ], numeric_reasons[differ]))
    text = "; ".join(f"{ds.attrs['index_path']} {a}, Pinocchio {b}: {n}" for (a, b), n in sorted(pairs.items())) or "none"
    return int(differ.sum()), text


TRAJECTORY_CHECK_TOL = 1e-6
"""Relative excess over a trajectory bound that the numeric check tolerates (IPOPT's
constraint tolerance and the twin's closure tolerance are far below it)."""


def _numeric_trajectory_check(problem: Problem, mech: Any, result: Result) -> dict[str, float]:
    """Each trajectory constraint's value at the result by the Pinocchio dynamics (RNEA
    and closure multipliers along the motion); an excess makes the result infeasible."""
    from pardesign.analysis.dynamics import inverse_dynamics
    from pardesign.errors import MechanismError

    out: dict[str, float] = {}
    runs: dict[str, Any] = {}  # one Pinocchio run per motion, however many constraints use it
    goal = problem.trajectory_objective
    if goal is not None:  # the objective's value by Pinocchio (its largest over the actuators named)
        key = trajectory_key(goal.motion)
        try:
            runs[key] = inverse_dynamics(mech, goal.motion)
            r = runs[key]
            out[f"objective {goal}"] = max(_pinocchio_value(goal.kind, r, k) for k, name in enumerate(r.actuators)
                                            if goal.actuator in (None, name))
        except MechanismError as exc:
            result.feasible, result.status = False, "infeasible"
            result.violated.append(f"numeric check: objective {goal}: {exc}")
    for c in problem.trajectories:
        spec, key = c.spec, trajectory_key(c.trajectory)
        try:
            if key not in runs:
                runs[key] = inverse_dynamics(mech, c.trajectory)
            r = runs[key]
        except MechanismError as exc:
            result.feasible, result.status = False, "infeasible"
            result.violated.append(f"numeric check: {spec}: {exc}")
            continue
        for k, name in enumerate(r.actuators):
            if spec.actuator not in (None, name):
                continue
            value = _pinocchio_value(spec.kind, r, k)
            out[f"{spec} {name}"] = value
            if value > spec.limit * (1 + TRAJECTORY_CHECK_TOL):
                result.feasible, result.status = False, "infeasible"
                result.violated.append(f"numeric check: {spec} {name} = {value:.6g} (Pinocchio dynamics)")
    return out


def _pinocchio_value(kind: str, run: Any, k: int) -> float:
    """A trajectory quantity of actuator ``k`` from a Pinocchio inverse-dynamics run."""
    series = run.power[:, k] if kind == "peak_power" else run.tau[:, k]
    return float(np.sqrt(np.mean(series ** 2))) if kind == "rms_force" else float(np.abs(series).max())

"""``dynamics``: closed-chain inverse dynamics along a trajectory (CSV and a figure)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from pardesign.app import smoke
from pardesign.app.common import add_mechanism_arguments, declaration, output_directory, parse_sets, trajectory_help
from pardesign.errors import UsageError
from pardesign.model.mechanism import Mechanism



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p, pose=False)
    p.add_argument("--trajectory", required=True, metavar="NAME|FILE.csv", help=trajectory_help())
    p.add_argument("--samples", type=int, default=None, help="samples of a built-in trajectory (default 301; a CSV file has its own)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing, in an existing directory)")


def run_dynamics(args: argparse.Namespace) -> dict[str, Any]:
    from pardesign.analysis import dynamics, trajectories
    from pardesign.io.dynamics_csv import write_csv
    from pardesign.io.trajectory_csv import from_csv
    from pardesign.viz.dynamics_plot import plot_dynamics

    if args.samples is not None and args.trajectory.endswith(".csv"):
        raise UsageError(f"--samples {args.samples} applies to built-in trajectories; the file {args.trajectory!r} has its own samples")
    samples = 301 if args.samples is None else args.samples
    if not 4 <= samples <= trajectories.MAX_SAMPLES:  # before any work: a run's length is bounded
        raise UsageError(f"--samples {samples} must be in 4..{trajectories.MAX_SAMPLES}")
    if not args.trajectory.endswith(".csv"):  # a file's samples are the user's data, never thinned
        samples = smoke.cap("--samples", samples, smoke.TRAJECTORY_SAMPLES)
    decl = declaration(args)
    mech = Mechanism(decl, parse_sets(args.set))
    if args.trajectory.endswith(".csv"):
        traj = from_csv(args.trajectory, decl)
    else:
        traj = trajectories.builtin(args.trajectory, decl.trajectory_owner(), samples)
    out = output_directory(args.out)
    result = dynamics.inverse_dynamics(mech, traj)
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{decl.name}_{traj.name}"
    write_csv(result, traj, list(decl.task.names), out / f"{stem}.csv",
              {"mechanism": decl.name, "design": mech.design, "trajectory": args.trajectory, "samples": traj.size})
    plot_dynamics(result, traj, f"{decl.name}: {traj.name}", out / f"{stem}.png")
    singular = result.singular_samples()
    assert result.equilibrium_residual is not None and result.actuation_condition is not None
    scale = max(float(np.abs(result.tau).max()), 1e-300)
    return {
        "singular_samples": [float(traj.t[k]) for k in singular],
        "min_actuation_condition": float(result.actuation_condition.min()),
        "max_equilibrium_residual": float(result.equilibrium_residual.max()),
        "relative_equilibrium_residual": float(result.equilibrium_residual.max() / scale),
        "csv": str(out / f"{stem}.csv"), "figure": str(out / f"{stem}.png"), "samples": traj.size,
        "ranges": {f"{n} [{u}]": [float(result.tau[:, i].min()), float(result.tau[:, i].max())]
                   for i, (n, u) in enumerate(zip(result.actuators, result.units))},
    }


EQUILIBRIUM_TOLERANCE = 1e-8
"""Relative equilibrium residual (to the largest force) above which the forces are said
not to balance the motion exactly (e.g. the 4-leg coaxial SPM, which cannot move)."""


def run(args: argparse.Namespace) -> int:
    import sys

    from pardesign.analysis.dynamics import SINGULAR_ACTUATION

    summary = run_dynamics(args)
    print(f"wrote {summary['csv']} and {summary['figure']} ({summary['samples']} samples)")
    if summary["singular_samples"]:
        times = summary["singular_samples"]
        print(f"warning: {len(times)} of {summary['samples']} samples at or near a type-II singularity (actuation inverse "
              f"condition below {SINGULAR_ACTUATION:g}, least {summary['min_actuation_condition']:.2g}; first at t = {times[0]:.6g} s): "
              "the forces there are not reliable ('singular' column of the CSV)", file=sys.stderr)
    if summary["relative_equilibrium_residual"] > EQUILIBRIUM_TOLERANCE:
        print(f"warning: the actuator forces leave an equilibrium residual up to {summary['max_equilibrium_residual']:.3g} "
              f"({summary['relative_equilibrium_residual']:.2g} of the largest force): the actuators cannot balance this "
              "motion exactly ('equilibrium residual' column)", file=sys.stderr)
    for k, (lo, hi) in summary["ranges"].items():
        print(f"  {k}: {lo:.6g} to {hi:.6g}")
    return 0

"""The ``dynamics`` command's CSV: one row per sample of a trajectory, and its provenance
in ``NAME.provenance.json`` next to it (the CSV stays plain: a header row, then numbers)."""

from __future__ import annotations

import csv
import os
from pathlib import Path

from pardesign.analysis.dynamics import InverseDynamics, reaction_labels
from pardesign.analysis.trajectories import Trajectory
from pardesign.io.atomic import atomic_output
from pardesign.io.documents import write_json
from pardesign.provenance import provenance


def write_csv(result: InverseDynamics, traj: Trajectory, task_names: list[str], path: str | os.PathLike,
              context: dict | None = None) -> None:
    """One row per sample: t, task coordinates, actuator forces, powers, energies, the
    closure reactions, the actuation's inverse condition number, the equilibrium residual
    and a 0/1 flag of a sample at a type-II singularity; written to a temporary file and renamed. ``context`` (the design,
    the trajectory) goes into the provenance file."""
    path = Path(path)
    assert result.actuation_condition is not None and result.equilibrium_residual is not None
    conditioning, residual = result.actuation_condition, result.equilibrium_residual
    singular = set(result.singular_samples().tolist())
    header = ["t [s]"] + list(task_names)
    header += [f"force {n} [{u}]" for n, u in zip(result.actuators, result.units)]
    header += [f"power {n} [W]" for n in result.actuators] + ["kinetic energy [J]", "potential energy [J]"]
    header += reaction_labels(result.closures)
    header += ["actuation inverse condition", "equilibrium residual [N or N m]", "singular"]
    with atomic_output(path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for k in range(traj.size):
            w.writerow([f"{v:.10g}" for v in [traj.t[k], *traj.x[k], *result.tau[k], *result.power[k], result.kinetic[k],
                                               result.potential[k], *result.multipliers[k], conditioning[k], residual[k]]]
                       + [str(int(k in singular))])
    write_json({"provenance": provenance(csv=path.name, **(context or {}))}, path.with_suffix(".provenance.json"))

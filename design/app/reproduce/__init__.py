"""Regenerate the maps, tables and pictures of ``results/`` (``python optimize.py reproduce``).

Each task writes its xarray store(s), PNG figure(s) and a JSON summary of the numbers
that ``results/VALIDATION.md`` compares with the source papers:

- ``ankle``: the velocity, acceleration and inertial-force global indices of the UP+R+S
  ankle over r = 4-8 cm, L = 8-12 cm (the paper's section 3.4) on its prescribed
  workspace theta_x, theta_y in [-pi/4, pi/4];
- ``puu3``: the stiffness map of the 3-PUU (Fig. 6: slope 72 deg, |OV0| = 0.9 m, i.e.
  R = 0.9 m / tan 72 deg), its isotropy (Cn) map, and the low- versus high-slope
  comparison of its Table 2;
- ``spm``: the coaxial SPM's workspace and singularity maps for 3, 4 and 5 legs;
- ``singularities``: type-I and type-II measures (Pinocchio path) on a workspace section
  of each of the four source mechanisms;
- ``dynamics``: inverse dynamics along the ankle's gait, Staicu's three motions and the
  3-PUU circle (CSV, plots), the ankle's forces and component velocities against its
  paper, and its small-angle simplified model against the full closed-chain model
  (relative error and speed ratio, both compiled);
- ``stiffness``: the coaxial SPM's deflections under W = [30, 30, 30 N, 0, 0, 0] for 3, 4
  and 5 legs (VJM and MSA), the 3-PUU stiffness model of its paper against the VJM, the
  ankle's principal stiffnesses, and the convex actuator-stiffness allocations;
- ``optimization``: optimal designs of the four source mechanisms for their papers'
  objectives (multistart IPOPT), compared with the papers' designs, and the ankle's Pareto
  front of conditioning against its smallest principal stiffness;
- ``show``: a drawing of every mechanism;
- ``six_dof``: the Gough-Stewart platform's workspace slices, design map and constrained
  optimum against an independent screw model, and the 6-RUS hexapod's maps;
- ``reduced_pose``: the 5-UPS/UPU platform's 3T2R workspace slices and design map against
  an independent model of its legs, spine and tool axis;
- ``certify``: certified workspaces (pavings) on both paths: the ankle's box with a type-II
  curve between grid points, the five-bar's workspace and a box its type-II curve crosses.

One module per task (study) here; ``compare`` compares two runs.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable

from pardesign.app.reproduce import ankle, certified, dynamics, forces, generic, mujoco, optimization, puu3, show, reduced_pose, singularities, six_dof, spm, stiffness
from pardesign.app.reproduce.compare import TIMING_KEYS, compare_summaries
from pardesign.app.reproduce.optimization import OPTIMIZATIONS
from pardesign.app.reproduce.stiffness import PAPER_WRENCH, spm_link_section

TASKS: dict[str, Callable[..., dict]] = {"ankle": ankle.ankle, "puu3": puu3.puu3, "spm": spm.spm,
                                         "singularities": singularities.singularities, "dynamics": dynamics.dynamics_results,
                                         "stiffness": stiffness.stiffness_results, "optimization": optimization.optimization_results,
                                         "show": show.show, "generic": generic.generic, "mujoco": mujoco.mujoco, "forces": forces.forces,
                                         "six_dof": six_dof.six_dof, "reduced_pose": reduced_pose.reduced_pose,
                                         "certify": certified.certified}
"""Task name -> the function that writes its results into a directory and returns its summary."""


def run(out: Path, only: list[str] | None = None, reduced: bool = False) -> dict[str, Any]:
    out.mkdir(parents=True, exist_ok=True)
    return {name: TASKS[name](out, reduced) for name in (only or list(TASKS))}


__all__ = ["OPTIMIZATIONS", "PAPER_WRENCH", "TASKS", "TIMING_KEYS", "compare_summaries", "run", "spm_link_section"]

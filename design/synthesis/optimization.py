"""Design optimization: gradient-based (IPOPT), multistart, and a grid search baseline.

Problem: choose a subset of continuous design parameters within bounds to maximise (or
minimise, by the index's ``better``) the workspace mean of a local index over the
prescribed workspace, subject to, at **every** pose of the workspace grid:

- reachability: every square-root argument of the closed-form inverse kinematics >= 0;
- the declared home configuration exists (its square-root arguments >= 0: the numeric
  path starts every closure there);
- actuator strokes: every actuated coordinate inside its declared range, by at least
  ``stroke_margin``;
- user constraints ``INDEX>=VALUE`` / ``INDEX<=VALUE`` on local indices (e.g.
  ``sigma_min>=0.1`` or ``inv_kappa>=0.05``: a singularity margin).

With every pose feasible the mean has no mask, so the objective and the constraints are
smooth CasADi expressions of the design (closure inside), with exact derivatives: IPOPT
(limited-memory Hessian) gets exact gradients and constraint Jacobians. Variables are
scaled to [0, 1]. The result records the optimum, the index values, the active
constraints, the solver status and the number of index evaluations; a design that
violates a constraint at the end is reported as infeasible with the violated constraints,
never as an optimum. ``solve`` then checks the design with the Pinocchio path on a coarse
workspace grid (passive joint limits and constraint singularities, which the closed-form
path does not see) and reports a failure there as infeasible too.

Trajectory constraints (``peak_force[TRAJ]<=F`` ...) add per-sample families along a
motion; a trajectory objective (``peak_force[TRAJ,ACTUATOR]`` ...) replaces the mean by the
largest value along the motion, minimised in epigraph form (``screened_solve``).
"""


from pardesign.synthesis.grid_functions import GridFunctions, ScaledProblem, grid_functions
from pardesign.synthesis.nlp import ScreenedNLP
from pardesign.synthesis.objective_map import EXCLUDED_BY_REACH, optimum_map
from pardesign.synthesis.pareto import pareto_front, pareto_study
from pardesign.synthesis.problem import MAX_STROKE_MARGIN, PASSIVE_LIMITS, Constraint, Problem, Result
from pardesign.synthesis.screening import SCREEN_MARGIN, SCREEN_PER_FAMILY, SCREEN_ROUNDS, SUCCESS
from pardesign.synthesis.solvers import solve, solve_grid, solve_ipopt, solve_multistart
from pardesign.synthesis.verification import TRAJECTORY_CHECK_TOL, numeric_check

__all__ = ["Constraint", "EXCLUDED_BY_REACH", "GridFunctions", "MAX_STROKE_MARGIN", "PASSIVE_LIMITS", "Problem", "Result",
           "SCREEN_MARGIN", "SCREEN_PER_FAMILY", "SCREEN_ROUNDS", "SUCCESS", "ScaledProblem", "ScreenedNLP",
           "TRAJECTORY_CHECK_TOL", "grid_functions", "numeric_check", "optimum_map", "pareto_front", "pareto_study",
           "solve", "solve_grid", "solve_ipopt", "solve_multistart"]

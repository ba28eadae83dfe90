"""Pareto fronts of two indices: the objective's optimum under levels of the second index."""

from __future__ import annotations

from typing import Sequence

import casadi as ca
import numpy as np

from pardesign.analysis.indices import LOCAL_INDICES, resolve_index
from pardesign.synthesis.grid_functions import grid_functions
from pardesign.synthesis.problem import Problem, Result
from pardesign.synthesis.screening import SUCCESS
from pardesign.synthesis.solvers import result_at, screened_solve, solve_ipopt




def pareto_front(problem: Problem, second: str, levels: Sequence[float] | np.ndarray) -> list[Result]:
    """Epsilon-constraint Pareto front: the problem's objective optimised with the mean of
    ``second`` held at or beyond each level (in its own ``better`` direction); either path."""
    second = resolve_index(second)
    sense2 = 1.0 if LOCAL_INDICES[second].better == "higher" else -1.0
    fn = grid_functions(problem, [second])
    out = []
    z0 = np.full(len(problem.vary), 0.5)
    for level in levels:
        bounds = [(level, ca.inf) if sense2 > 0 else (-ca.inf, level)]
        zv, status, counts = screened_solve(fn, z0, 200, bounds)
        r = result_at(fn, "pareto", "optimal" if status in SUCCESS else status, zv, counts["evaluations"], counts["gradients"], counts["iterations"])
        r.screening_rounds = counts["rounds"]
        m2 = float(fn.evaluate(zv).means[1])
        r.index_values[f"mean {second}"] = m2
        if not (sense2 * (m2 - level) >= -1e-7 * max(1, abs(level))) or status not in SUCCESS:
            r.feasible, r.status = False, "infeasible" if status in SUCCESS else status
            r.violated.append(f"mean {second} {'>=' if sense2 > 0 else '<='} {level:g}")
        out.append(r)
        if r.feasible:
            z0 = zv
    return out


def pareto_study(problem: Problem, second: str, n: int) -> list[dict]:
    """Pareto front between the problem's objective and the mean of ``second``: levels
    from the value of ``second`` at the first objective's optimum to its own optimum."""
    first_opt = solve_ipopt(problem)
    other = Problem(problem.declaration, second, problem.vary, problem.constraints, problem.base, problem.counts, problem.settings,
                    problem.stroke_margin, problem.path, trajectories=problem.trajectories,
                    mode=problem.mode)  # every constraint of the problem, in its mode
    second_opt = solve_ipopt(other)
    fn_other = grid_functions(other)
    z_first = problem.box.unit(first_opt.design)
    levels = np.linspace(float(fn_other.mean(z_first)), second_opt.objective, n)
    front = pareto_front(problem, other.objective, levels)
    rows = [{"level": float(lv), **r.index_values, "feasible": r.feasible, "design": {k: r.design[k] for k, _, _ in problem.vary}}
            for lv, r in zip(levels, front)]
    return rows

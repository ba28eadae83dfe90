"""Solvers of a design problem: IPOPT with constraint screening, multistart, a grid search
baseline, and ``solve`` (which then checks the optimum on the Pinocchio path)."""

from __future__ import annotations

import math
from typing import Any, Callable, Sequence

import casadi as ca
import numpy as np

from pardesign.errors import OptimizationError
from pardesign.synthesis.grid_functions import GridFunctions, grid_functions
from pardesign.synthesis.nlp import ScreenedNLP
from pardesign.synthesis.problem import Problem, Result
from pardesign.synthesis.screening import SCREEN_ROUNDS, SUCCESS, finite_abs_max
from pardesign.synthesis.verification import numeric_check




def result_at(fn: GridFunctions, method: str, status: str, zv: np.ndarray, evals: int, grads: int, iters: int, starts: int = 1) -> Result:
    mins, active, violated = fn.assess(zv)
    for k, (name, lo, hi) in enumerate(fn.problem.vary):
        if zv[k] <= 1e-7:
            active.append(f"{name} at its lower bound {lo:g}")
        elif zv[k] >= 1 - 1e-7:
            active.append(f"{name} at its upper bound {hi:g}")
    objective = float(fn.mean(zv))
    feasible = not violated and math.isfinite(objective) and all(math.isfinite(v) for v in mins.values())
    return Result(
        method=method, status=status if feasible else "infeasible", feasible=feasible, design=fn.design_of(zv),
        objective=objective, index_values={fn.problem.objective_label: objective}, min_margins=mins,
        active=active, violated=violated, evaluations=evals, gradient_evaluations=grads, iterations=iters, starts=starts,
    )


def screened_solve(fn: GridFunctions, z0: np.ndarray, max_iter: int,
                    mean_bounds: Sequence[tuple[float, float]] = ()) -> tuple[np.ndarray, str, dict[str, int]]:
    """IPOPT with constraint screening: solve on the poses near violation, check the whole
    grid at the solution, add its violators and the poses now near violation, solve
    again from there; until the whole grid is met (or ``SCREEN_ROUNDS``). ``mean_bounds``:
    (lower, upper) on the extra means, in order. Returns the scaled design, IPOPT's status
    of the last solve and the counts."""
    sense = fn.problem.sense
    counts = {"evaluations": 0, "gradients": 0, "iterations": 0, "rounds": 0}
    selected = fn.screen(z0)
    zv, status = np.asarray(z0, dtype=float), "not solved"
    # a trajectory objective: minimise s with s >= every value (the epigraph of their maximum), from s at the start's maximum
    bound = float(fn.mean(zv)) if fn.epigraph else math.nan
    selected_epigraph = fn.screen_epigraph(zv, bound) if fn.epigraph and math.isfinite(bound) else None
    if fn.epigraph and selected_epigraph is None:  # the start's motion does not close: start the bound anywhere
        bound = 0.0
        selected_epigraph = np.zeros_like(fn.evaluate(zv).epigraph, dtype=bool)
    unit = abs(bound) if fn.epigraph and abs(bound) > 0 else 1.0  # the epigraph bound in units of the start's value
    opts: dict[str, Any] = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-8,
                            # no relaxation of g >= 0: an active stroke must not end a hair (1e-8) outside its
                            # range, where the numeric check (exact joint limits) would call the design infeasible
                            "ipopt.bound_relax_factor": 0.0,
                            "ipopt.max_iter": max_iter, "ipopt.hessian_approximation": "limited-memory"}
    for _ in range(SCREEN_ROUNDS):
        nlp_f = ScreenedNLP(fn, selected, selected_epigraph, unit)
        x = ca.MX.sym("x", nlp_f.nx)
        means, g = nlp_f(x)
        lbg = [0.0] * nlp_f.ng + [lo for lo, _ in mean_bounds]
        ubg = [ca.inf] * nlp_f.ng + [hi for _, hi in mean_bounds]
        g_all = ca.vertcat(g, means[1:]) if fn.n_means > 1 else g
        f = x[fn.nz] if fn.epigraph else -sense * means[0]
        solver = ca.nlpsol("design", "ipopt", {"x": x, "f": f, "g": g_all}, opts)
        x0 = np.concatenate([zv, [bound / unit]]) if fn.epigraph else zv
        lbx = [0.0] * fn.nz + ([-ca.inf] if fn.epigraph else [])
        ubx = [1.0] * fn.nz + ([ca.inf] if fn.epigraph else [])
        sol = solver(x0=x0, lbx=ca.DM(lbx), ubx=ca.DM(ubx), lbg=ca.DM(lbg), ubg=ca.DM(ubg))
        st = solver.stats()
        counts["evaluations"] += int(st.get("n_call_nlp_f", 0))
        counts["gradients"] += int(st.get("n_call_nlp_grad_f", 0))
        counts["iterations"] += int(st.get("iter_count", 0))
        counts["rounds"] += 1
        status = str(st["return_status"])
        xs = np.asarray(sol["x"]).ravel()
        zv = np.clip(xs[: fn.nz], 0, 1)
        if not np.all(np.isfinite(zv)):
            return np.clip(np.nan_to_num(zv, nan=0.5), 0, 1), status, counts
        e = fn.evaluate(zv)
        M = e.margins
        scale = np.maximum(finite_abs_max(M), 1.0)
        missing = (M < -1e-7 * scale) & ~selected
        missing_epigraph = None
        if fn.epigraph:
            assert e.epigraph is not None and selected_epigraph is not None
            bound = float(xs[fn.nz]) * unit
            E = bound - e.epigraph
            missing_epigraph = (E < -1e-7 * np.maximum(finite_abs_max(E), 1.0)) & ~selected_epigraph
        if not missing.any() and (missing_epigraph is None or not missing_epigraph.any()):
            break  # every margin of the grid (and every value of the objective) that IPOPT did not see is met
        selected = selected | missing | fn.screen(zv)
        if missing_epigraph is not None:
            assert selected_epigraph is not None
            top = fn.mean(zv)
            bound = top if math.isfinite(top) else bound  # the next solve starts feasible
            selected_epigraph = selected_epigraph | missing_epigraph | fn.screen_epigraph(zv, bound)
    return zv, status, counts


def solve_ipopt(problem: Problem, z0: np.ndarray | None = None, fn: GridFunctions | None = None, max_iter: int = 200) -> Result:
    """IPOPT from ``z0`` (scaled variables, default the middle of the box) with exact
    gradients and constraint screening (``screened_solve``); at the returned design the
    whole grid is checked (``Result.violated``)."""
    fn = fn or grid_functions(problem)
    k = len(problem.vary)
    z0 = np.full(k, 0.5) if z0 is None else np.asarray(z0, dtype=float)
    zv, status, counts = screened_solve(fn, z0, max_iter)
    result = result_at(fn, "ipopt", "optimal" if status in SUCCESS else status, zv, counts["evaluations"], counts["gradients"], counts["iterations"])
    result.screening_rounds = counts["rounds"]
    return result  # status: "optimal", "infeasible" (a violated constraint) or IPOPT's failure


def solve_multistart(problem: Problem, starts: int = 8, seed: int = 0, report: Callable[[str], None] | None = None) -> Result:
    """IPOPT from the middle of the box and ``starts - 1`` seeded random starts: the best
    feasible result of a start that succeeded. A start fails if IPOPT does not succeed or
    its objective or a margin is not finite; failed starts are reported
    (``Result.start_reports``) and never chosen. ``report`` receives one line per start
    as it ends (progress of a long run)."""
    fn = grid_functions(problem)
    rng = np.random.default_rng(seed)
    k = len(problem.vary)
    z_starts = np.vstack([np.full((1, k), 0.5), rng.uniform(0, 1, (starts - 1, k))])
    best: Result | None = None
    evals = grads = iters = 0
    reports = []
    for number, z0 in enumerate(z_starts, start=1):
        r = solve_ipopt(problem, z0, fn)
        evals, grads, iters = evals + r.evaluations, grads + r.gradient_evaluations, iters + r.iterations
        failed = r.status not in ("optimal", "infeasible") or not math.isfinite(r.objective) \
            or not all(math.isfinite(v) for v in r.min_margins.values())
        if report is not None:
            where = ", ".join(f"{n}={r.design[n]:.4g}" for n, _, _ in problem.vary)
            report(f"start {number}/{starts}: {'failed (' + r.status + ')' if failed else r.status}, "
                   f"{problem.objective_label} {r.objective:.6g} at {where} ({r.evaluations} evaluations, "
                   f"{r.iterations} iterations{'' if r.feasible or failed else '; infeasible'})")
        reports.append({"start": dict(zip(problem.box.names, problem.box.values(z0).tolist())),
                        "status": r.status, "feasible": r.feasible and not failed, "failed": failed,
                        "objective": r.objective if math.isfinite(r.objective) else None,
                        "design": {n: r.design[n] for n, _, _ in problem.vary}})
        if failed:
            continue
        if best is None or (r.feasible and not best.feasible) or (r.feasible == best.feasible and problem.sense * r.objective > problem.sense * best.objective):
            best = r
    if best is None:  # every start failed: report the middle start, never as feasible
        best = result_at(fn, "multistart", "every start failed", np.full(k, 0.5), 0, 0, 0)
        best.feasible, best.status = False, "every start failed"
    best.method, best.evaluations, best.gradient_evaluations, best.iterations, best.starts = "multistart", evals, grads, iters, starts
    best.start_reports = reports
    return best


def solve_grid(problem: Problem, points: int = 11, fn: GridFunctions | None = None) -> Result:
    """The best feasible design of a full grid (``points`` per varied parameter; values
    only: a grid search needs no derivatives)."""
    fn = fn or GridFunctions(problem, gradient=False)
    axes = [np.linspace(0, 1, points)] * len(problem.vary)
    mesh = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(problem.vary))
    best_z, best_val = None, -math.inf
    for zv in mesh:
        mean, g = fn.mean_and_margins(zv)
        if not (g.min() >= 0 and math.isfinite(mean)):
            continue
        v = problem.sense * float(mean)
        if v > best_val:
            best_z, best_val = zv, v
    if best_z is None:
        r = result_at(fn, "grid", "infeasible", mesh[len(mesh) // 2], len(mesh), 0, 0)
        r.feasible, r.status = False, "infeasible"
        return r
    return result_at(fn, "grid", "optimal", best_z, len(mesh), 0, 0)

def solve(problem: Problem, method: str = "ipopt", check: bool = True, report: Callable[[str], None] | None = None,
          **kwargs) -> Result:
    """Solve with ``method``, then (``check``) verify the design with the numeric path;
    ``report`` receives a line per start and per phase (progress)."""
    if method == "ipopt":
        result = solve_ipopt(problem)
    elif method == "multistart":
        kwargs["report"] = report
        result = solve_multistart(problem, **kwargs)
    elif method == "grid":
        result = solve_grid(problem, **kwargs)
    else:
        raise OptimizationError(f"method {method!r} must be ipopt, multistart or grid")
    if check and result.feasible:
        if report is not None:
            report("checking the optimum on the Pinocchio path")
        return numeric_check(problem, result)
    return result

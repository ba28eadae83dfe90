"""``optimize``: the optimal design over chosen parameters (IPOPT, multistart, or a grid)."""

from __future__ import annotations

import argparse
import math
import sys
from typing import Any, Sequence

from pardesign.app import smoke
from pardesign.app.common import (COUNTS_HELP, add_mechanism_argument, check_vary_against_set, check_work, default_counts, index_help, non_negative_int, run_declaration,
                                  output_directory, parse_sets)
from pardesign.errors import UsageError

MAX_STARTS = 1000
"""Most multistart starts in one run."""



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_argument(p)
    p.add_argument("--objective", required=True, metavar="INDEX",
                   help=index_help("local index whose workspace mean is optimised, or a trajectory quantity to minimise: "
                                   "peak_force[TRAJ], peak_power[TRAJ] or rms_force[TRAJ] (optionally [TRAJ,ACTUATOR]; "
                                   "the largest over the actuators), TRAJ a built-in trajectory or a CSV file"))
    p.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI", help="design variable and bounds; repeatable")
    p.add_argument("--constraint", action="append", metavar="INDEX>=VALUE|passive_limits|KIND[TRAJ(,ACTUATOR)]<=VALUE",
                   help="at every pose of the workspace (type2_measure and passive_limits: generic path), or along a "
                   "motion: peak_force, peak_power or rms_force [N, N m or W] over a built-in trajectory or a CSV file, "
                   "for every actuator or the one named (e.g. peak_force[ankle_gait,P_slider]<=1.3); repeatable")
    p.add_argument("--trajectory-samples", type=int, default=301, metavar="N",
                   help="samples of a built-in trajectory in a trajectory constraint (default 301)")
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p.add_argument("--method", choices=["multistart", "ipopt", "grid"], default="multistart",
                   help="multistart (default: IPOPT from the box centre and seeded random starts), ipopt (one start), grid")
    p.add_argument("--counts", type=int, default=None, help="workspace grid cells per coordinate " + COUNTS_HELP.format(n=20))
    p.add_argument("--workspace", action="append", metavar="COORD=LO:HI", help="task box (default: the prescribed workspace)")
    p.add_argument("--characteristic-length", type=float, default=None, metavar="L",
                   help="[m] homogenising length (default: the mechanism's)")
    p.add_argument("--stroke-margin", type=float, default=0.0, metavar="D", help="keep actuators D [m or rad] inside their strokes")
    p.add_argument("--starts", type=int, default=4, help="multistart: number of starts, the first at the box centre (default 4)")
    p.add_argument("--seed", type=non_negative_int, default=0, help="multistart: random seed, a non-negative integer (default 0)")
    p.add_argument("--grid-points", type=int, default=11, help="grid: points per variable (default 11)")
    p.add_argument("--pareto", metavar="INDEX:N", help="also an epsilon-constraint Pareto front against INDEX with N levels")
    p.add_argument("--path", choices=["closed-form", "generic"], default=None,
                   help="index path (default: the closed form where it exists, agrees with the closure and suffices)")
    p.add_argument("--mode", default=None, metavar="SIGNATURE",
                   help="keep this assembly mode (as 'modes' lists them) instead of the base design's home's (generic path; "
                   "each design's home continued from the base design's)")
    p.add_argument("--strict", action="store_true",
                   help="exit with status 4 when the numeric check's Pinocchio path and the index path give a pose different reasons")
    p.add_argument("--html", action="store_true",
                   help="also optimum.html: the objective map as an interactive page (hover: design, objective, coverage, "
                   "the constraint that excludes it; needs plotly: the [html] extra)")
    p.add_argument("--certify", action="store_true",
                   help="certify the optimum over the whole workspace (interval analysis, the [certify] extra); if it is not "
                        "certified, find the certified design nearest to it toward the base design")
    p.add_argument("--certify-precision", type=float, default=0.02, metavar="P",
                   help="--certify: bisect boxes down to this share of each side of the workspace (default 0.02)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing, in an existing directory)")


def parse_bounds(items: Sequence[str]) -> list[tuple[str, float, float]]:
    """``--vary NAME=LO:HI`` items."""
    out = []
    for item in items:
        name, _, rng = item.partition("=")
        parts = rng.split(":")
        try:
            if len(parts) != 2:
                raise ValueError
            out.append((name.strip(), float(parts[0]), float(parts[1])))
        except ValueError:
            raise UsageError(f"--vary {item!r} must be NAME=LO:HI") from None
    return out


def _motion(decl: Any, name: str, samples: int) -> Any:
    """A trajectory of ``decl``: a built-in name, or a CSV file of task coordinates over time."""
    from pardesign.analysis import trajectories
    from pardesign.io.trajectory_csv import from_csv

    return from_csv(name, decl) if name.endswith(".csv") else trajectories.builtin(name, decl.trajectory_owner(), samples)


def _objective(decl: Any, text: str, samples: int) -> Any:
    """The trajectory objective ``text`` with its motion loaded, or None for an index."""
    from pardesign.synthesis.trajectory_constraints import TrajectoryObjective

    goal = TrajectoryObjective.parse(text)
    return None if goal is None else goal.with_motion(_motion(decl, goal.trajectory, samples))


def _constraints(decl: Any, texts: list[str], samples: int) -> tuple[list[Any], list[Any]]:
    """Per-pose index constraints and trajectory constraints (their motions loaded: a
    built-in name of the mechanism, or a CSV file of task coordinates over time)."""
    from pardesign.synthesis import optimization as opt
    from pardesign.synthesis.trajectory_constraints import TrajectoryConstraint, TrajectorySpec

    poses, motions = [], []
    for text in texts:
        spec = TrajectorySpec.parse(text)
        if spec is None:
            poses.append(opt.Constraint.parse(text))
            continue
        motions.append(TrajectoryConstraint(spec, _motion(decl, spec.trajectory, samples)))
    return poses, motions


def _check_samples(samples: int) -> None:
    from pardesign.analysis.trajectories import MAX_SAMPLES

    if not 4 <= samples <= MAX_SAMPLES:
        raise UsageError(f"--trajectory-samples {samples} must be in 4..{MAX_SAMPLES}")


def _progress_line(line: str) -> None:
    """Progress of a long solve: one line per start and phase on standard error (the
    results go to standard output)."""
    print(f"  {line}", file=sys.stderr, flush=True)


def run_optimize(args: argparse.Namespace) -> dict[str, Any]:
    from pardesign.analysis.indices import resolve_index
    from pardesign.io.documents import write_json
    from pardesign.provenance import provenance
    from pardesign.synthesis import optimization as opt
    from pardesign.viz.optimization_plots import plot_optimum, plot_pareto

    decl = run_declaration(args)
    out = output_directory(args.out)
    if args.html:
        from pardesign.viz.html_maps import require_plotly

        require_plotly()
    if args.counts is None:
        args.counts = default_counts(decl, 20)
    for flag, value, lo, hi in (("--counts", args.counts, 2, 200), ("--starts", args.starts, 1, MAX_STARTS), ("--grid-points", args.grid_points, 2, 1000)):
        if not lo <= value <= hi:
            raise UsageError(f"{flag} {value} must be in {lo}..{hi}")
    pareto = None
    if args.pareto:  # checked before the work
        second, _, n = args.pareto.partition(":")
        try:
            levels_n = int(n)
        except ValueError:
            raise UsageError(f"--pareto {args.pareto!r} must be INDEX:N with N an integer in 2..50") from None
        if not 2 <= levels_n <= 50:
            raise UsageError(f"--pareto {args.pareto!r}: N = {levels_n} must be in 2..50")
        levels_n = smoke.cap("--pareto levels", levels_n, smoke.PARETO_LEVELS)
        pareto = (resolve_index(second), levels_n)
        index_objective = "[" not in args.objective  # a trajectory objective is never an index
        if index_objective and pareto[0] == resolve_index(args.objective):
            raise UsageError(f"--pareto {args.pareto!r}: the front trades the objective against another index, not against itself")
    if args.certify:  # before the work: the extra, the precision, what certify covers
        from pardesign.analysis.intervals import require_codac

        require_codac()
        if not (math.isfinite(args.certify_precision) and 0 < args.certify_precision <= 0.5):
            raise UsageError(f"--certify-precision {args.certify_precision!r} must be a share of the box's sides in (0, 0.5]")
        if args.mode is not None:
            raise UsageError("--certify keeps the declared home's assembly mode; it cannot be combined with --mode")
    vary = parse_bounds(args.vary)
    sets = parse_sets(args.set)
    check_vary_against_set([n for n, _, _ in vary], sets)
    check_work(decl, args.counts, args.grid_points ** len(vary) if args.method == "grid" else args.starts)
    samples = args.trajectory_samples
    _check_samples(samples)
    # after the checks: a smoke run refuses what a full one does
    args.counts = smoke.cap_counts(args.counts)
    if args.method == "multistart":
        args.starts = smoke.cap("--starts", args.starts, smoke.STARTS)
    if args.method == "grid":
        args.grid_points = smoke.cap("--grid-points", args.grid_points, smoke.DESIGNS)
    samples = smoke.cap("--trajectory-samples", samples, smoke.TRAJECTORY_SAMPLES)
    pose_constraints, motion_constraints = _constraints(decl, args.constraint or [], samples)
    goal = _objective(decl, args.objective, samples)
    problem = opt.Problem(decl, args.objective, vary, pose_constraints, sets, args.counts, stroke_margin=args.stroke_margin,
                          path=args.path, trajectories=motion_constraints, trajectory_objective=goal, mode=args.mode)
    if args.certify:
        from pardesign.analysis.certify import check_certifiable

        check_certifiable(decl, problem.base_design, problem.stroke_margin, problem.settings, problem.path)
    kwargs = {"starts": args.starts, "seed": args.seed} if args.method == "multistart" else ({"points": args.grid_points} if args.method == "grid" else {})
    report = _progress_line  # from the first start on: a problem refused while it is built prints its one line only
    result = opt.solve(problem, args.method, report=report, **kwargs)
    strokes = any(k.startswith("stroke ") for k in result.min_margins)  # full-turn actuators have none
    doc: dict[str, Any] = {
        "mechanism": decl.name, "objective": f"{problem.objective_label} ({'maximised' if problem.sense > 0 else 'minimised'})",
        "vary": [{"name": n, "lower": lo, "upper": hi} for n, lo, hi in problem.vary],
        "constraints": [str(c) for c in problem.constraints] + [str(c.spec) for c in problem.trajectories]
        + ["every pose reachable"] + ([f"actuator strokes (margin {problem.stroke_margin:g})"] if strokes else []),
        "workspace_counts": problem.counts, "index_path": problem.path, "result": result.as_dict(),
        "provenance": provenance(base_design=problem.base_design, workspace={n: list(b) for n, b in zip(decl.task.names, decl.prescribed_workspace)},
                                 workspace_counts=problem.counts)}
    front = None
    if pareto is not None:
        second, levels_n = pareto
        report(f"computing the Pareto front against {second} ({levels_n} levels)")
        front = (second, opt.pareto_study(problem, second, levels_n))
        doc["pareto"] = front[1]
    if args.certify:
        from pardesign.synthesis.certified import certify_optimum

        doc["certificate"] = certify_optimum(problem, result, args.certify_precision, report=report)
    report("mapping the objective around the optimum for optimum.png")
    objective_map = opt.optimum_map(problem, result)
    page = None
    if args.html:
        from pardesign.viz.html_maps import map_figure, write_html

        design = ", ".join(f"{n}={result.design[n]:.6g}" for n, _, _ in problem.vary)
        others = [f"{n}={result.design[n]:.6g}" for n, _, _ in problem.vary[2:]]
        status = "" if result.feasible else "INFEASIBLE (no design meets every constraint); "
        page = map_figure(objective_map, f"{decl.name}: {doc['objective']}", mark=dict(result.design),
                          cut_text=status + "around the optimum" + (f", {', '.join(others)} held there" if others else "")
                          + "; blank: excluded (hover says why)",
                          mark_text=f"{design}<br>{problem.objective_label} = {result.objective:.6g} ({result.status})",
                          mark_value=float(result.objective))
    # every result computed first, then written: a run stopped while computing leaves the earlier files as they were
    out.mkdir(parents=True, exist_ok=True)
    if front is not None:
        plot_pareto(problem, front[0], front[1], out / "pareto.png")
    plot_optimum(problem, result, objective_map, out / "optimum.png")
    if page is not None:
        write_html(page, out / "optimum.html")
    write_json(doc, out / "optimum.json")
    return doc


def run(args: argparse.Namespace) -> int:
    doc = run_optimize(args)
    r = doc["result"]
    print(f"{r['method']}: {r['status']}; {doc['objective']} = {r['objective']:.6g} after {r['evaluations']} index evaluations")
    print("  design: " + ", ".join(f"{n['name']}={r['design'][n['name']]:.6g}" for n in doc["vary"]))
    if r["active"]:
        print("  active: " + "; ".join(r["active"]))
    if r["violated"]:
        print("  VIOLATED: " + "; ".join(r["violated"]))
    if r["method"] == "ipopt":
        print("  warning: one IPOPT start finds a local optimum only; the default --method multistart tries several")
    if r["status"] not in ("optimal", "infeasible"):
        print(f"  warning: the solver did not succeed ({r['status']}); the design meets the constraints but is not a verified optimum")
    failed = [s for s in r.get("start_reports", []) if s["failed"]]
    if failed:
        print(f"  {len(failed)} of {r['starts']} starts failed (listed in optimum.json) and were not considered")
    check = r.get("numeric_check") or {}
    if check.get("path_disagreements"):
        print(f"  the index path and the Pinocchio path disagree at {check['path_disagreements']} of {check['poses']} poses of the "
              f"numeric check ({check['path_disagreement_kinds']})")
    cert = doc.get("certificate")
    if cert is not None:
        shares = cert["optimum"]["volume_shares"]
        if cert["optimum_certified"]:
            print(f"  certified: every box of the workspace proved ({cert['path']} path, precision {cert['precision']:g})")
        else:
            print(f"  NOT certified: proved {shares['proved']:.2%}, violated {shares['violated']:.2%}, undecided "
                  f"{shares['undecided']:.2%} of the workspace")
            print(f"  {cert['message']}")
            if cert["design"] is not None:
                vary = [n["name"] for n in doc["vary"]]
                print("  certified design: " + ", ".join(f"{n}={cert['design'][n]:.6g}" for n in vary)
                      + (f"; {doc['objective']} = {cert['objective']:.6g}" if cert.get("objective") is not None else "")
                      + ("" if cert["meets_constraints"] else "; VIOLATES " + "; ".join(cert["violated"])))
    print(f"  wrote {args.out}/optimum.json and optimum.png" + (" and pareto.png" if "pareto" in doc else "")
          + (" and optimum.html" if args.html else ""))
    if not r["feasible"]:
        return 3
    return 4 if args.strict and check.get("path_disagreements") else 0

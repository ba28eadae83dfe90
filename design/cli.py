"""Command line: ``python optimize.py {list, analyze, map, show, dynamics, stiffness, optimize, sweep, reproduce, bench} ...``.

Bad input exits with status 2 and one line on standard error naming the bad value and
what is allowed; no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any, Sequence

import numpy as np

import mechanisms
from design import closure, kinematics
from design import symbolic as sm
from design.errors import MechanismError, PoseError
from design.mechanism import Mechanism


class UsageError(Exception):
    """A command-line usage mistake (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage block
        raise UsageError(f"{self.prog}: {message}")


def _parse_sets(items: Sequence[str] | None) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set {item!r} must be NAME=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def _parse_numbers(text: str, what: str) -> list[float]:
    try:
        return [float(t) for t in text.split(",") if t.strip() != ""]
    except ValueError:
        raise PoseError(f"{what} {text!r} must be comma-separated numbers") from None


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _matrix(A: np.ndarray | None) -> list[list[float]] | None:
    return None if A is None else [[float(v) for v in row] for row in A]


def describe(name: str) -> dict[str, Any]:
    decl = mechanisms.get(name)
    return {
        "name": decl.name,
        "summary": decl.summary,
        "source": decl.source,
        "expected_mobility": decl.expected_mobility,
        "task": {
            "names": list(decl.task.names),
            "units": list(decl.task.units),
            "kind": decl.task.kind,
            "convention": decl.task.convention,
        },
        "parameters": [
            {"name": p.name, "default": p.default, "lower": p.lower, "upper": p.upper, "unit": p.unit, "doc": p.doc, "integer": p.integer}
            for p in decl.parameters
        ],
    }


def analyze(name: str, sets: dict[str, str], pose: list[float] | None, rotvec: list[float] | None) -> dict[str, Any]:
    """Close the mechanism at a pose and report its kinematic analysis as a dict."""
    mech = Mechanism(mechanisms.get(name), sets)
    if pose is not None and rotvec is not None:
        raise UsageError("give either --pose or --rotvec, not both")
    x = mech.home_pose() if pose is None and rotvec is None else (mech.pose_from_rotvec(rotvec) if rotvec is not None else mech.check_pose(pose))
    res = closure.inverse_kinematics(mech, x)
    va = kinematics.velocity_analysis(mech, res.q)
    kg = kinematics.kutzbach_grubler(mech.model.record)
    pm = mech.model
    M = pm.platform_placement(res.q)
    passive = {}
    for jn in pm.passive_joints:
        ji = pm.joints[jn]
        passive[jn] = [float(v) for v in res.q[ji.idx_q : ji.idx_q + ji.nq]]
    return {
        "mechanism": name,
        "design": mech.design,
        "pose": {n: float(v) for n, v in zip(mech.task.names, x)},
        "pose_units": dict(zip(mech.task.names, mech.task.units)),
        "actuated": {jn: float(res.q[pm.joints[jn].idx_q]) for jn in pm.actuated_joints},
        "passive": passive,
        "residual": res.residual,
        "iterations": res.iterations,
        "mobility": va.mobility,
        "expected_mobility": mech.declaration.expected_mobility,
        "redundancy": va.redundancy,
        "kutzbach_grubler": {
            "links": kg.links, "joints": kg.joints, "freedoms": kg.freedoms,
            "classic": kg.mobility, "with_redundancy": kg.mobility + va.redundancy,
        },
        "jacobian": _matrix(va.J),
        "inverse_jacobian": _matrix(va.Jinv),
        "platform_velocity_jacobian": _matrix(va.platform_J),
        "condition_number": _finite(va.condition_number),
        "singularity": {"singular": va.singular, "type_I": va.type1.as_dict(), "type_II": va.type2.as_dict()},
        "platform": {
            "rotation": _matrix(M.rotation),
            "translation": [float(v) for v in M.translation],
            "rotvec": [float(v) for v in sm.rot_to_rotvec(M.rotation)],
        },
    }


def _print_analysis(a: dict[str, Any]) -> None:
    print(f"{a['mechanism']} at pose " + ", ".join(f"{k}={v:.6g} [{a['pose_units'][k]}]" for k, v in a["pose"].items()))
    print("  actuated: " + ", ".join(f"{k}={v:.6g}" for k, v in a["actuated"].items()))
    print(f"  closure residual {a['residual']:.2e} after {a['iterations']} iterations")
    kg = a["kutzbach_grubler"]
    print(f"  mobility {a['mobility']} (expected {a['expected_mobility']}), redundant constraints {a['redundancy']}, "
          f"Kutzbach-Grubler {kg['classic']} + {a['redundancy']} = {kg['with_redundancy']}")
    s = a["singularity"]
    print(f"  type-I  sigma_min {s['type_I']['sigma_min']:.4g} (inverse condition {s['type_I']['inverse_condition']:.3g})"
          + ("  SINGULAR" if s["type_I"]["singular"] else ""))
    print(f"  type-II sigma_min {s['type_II']['sigma_min']:.4g} (inverse condition {s['type_II']['inverse_condition']:.3g})"
          + ("  SINGULAR" if s["type_II"]["singular"] else ""))
    if a["jacobian"] is None:
        print("  J is not defined at this singular pose")
    else:
        print(f"  J (task rates = J x actuated rates), condition number {a['condition_number']:.6g}:")
        for row in a["jacobian"]:
            print("    [" + ", ".join(f"{v: .6g}" for v in row) + "]")


def _emit(result: dict[str, Any], as_json: bool, printer) -> int:
    """Print a command's result as one JSON document or as text."""
    if as_json:
        print(json.dumps(result, indent=2))
    else:
        printer(result)
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="optimize.py", description="Optimal design of closed-chain (parallel) mechanisms.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    p_list = sub.add_parser("list", help="mechanisms, their design parameters and task coordinates")
    p_list.add_argument("--json", action="store_true", help="one JSON document")
    p_an = sub.add_parser("analyze", help="loop closure, mobility, Jacobian and singularities at a pose")
    p_an.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_an.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p_an.add_argument("--pose", metavar="V1,V2,...", help="task coordinates (default: home pose)")
    p_an.add_argument("--rotvec", metavar="X,Y,Z", help="platform rotation vector [rad] (orientation mechanisms)")
    p_an.add_argument("--json", action="store_true", help="one JSON object")

    p_map = sub.add_parser("map", help="design map (global indices over design parameters) or workspace map (local indices)")
    p_map.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_map.add_argument("--vary", action="append", metavar="NAME=LO:HI:N", help="design parameter grid; none: a workspace map")
    p_map.add_argument("--index", nargs="+", required=True, metavar="NAME", help="local index names (design maps show their workspace means)")
    p_map.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p_map.add_argument("--workspace", action="append", metavar="COORD=LO:HI", help="task box (default: the prescribed workspace)")
    p_map.add_argument("--counts", default=None, metavar="N[,N...]", help="task grid cells per coordinate (default 20 design map, 40 workspace map)")
    p_map.add_argument("--characteristic-length", type=float, default=None, metavar="L", help="[m] homogenising length")
    p_map.add_argument("--numeric", action="store_true", help="workspace map: add the Pinocchio path's reasons and type-I/II measures")
    p_map.add_argument("--out", required=True, metavar="FILE.zarr|FILE.nc", help="xarray store to write")
    p_map.add_argument("--png", default=None, metavar="FILE.png", help="figure (default: next to --out)")

    p_show = sub.add_parser("show", help="3-D drawing of the mechanism at a pose")
    p_show.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_show.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p_show.add_argument("--pose", metavar="V1,V2,...", help="task coordinates (default: home pose)")
    p_show.add_argument("--out", required=True, metavar="FILE.png", help="PNG file to write")

    p_dyn = sub.add_parser("dynamics", help="closed-chain inverse dynamics along a trajectory: CSV and plots")
    p_dyn.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_dyn.add_argument("--trajectory", required=True, metavar="NAME|FILE.csv", help="built-in trajectory or a CSV file 't,<task names>'")
    p_dyn.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p_dyn.add_argument("--samples", type=int, default=301, help="samples of a built-in trajectory (default 301)")
    p_dyn.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")

    p_st = sub.add_parser("stiffness", help="Cartesian stiffness at a pose: principal stiffnesses, deflection under a wrench")
    p_st.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_st.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p_st.add_argument("--pose", metavar="V1,V2,...", help="task coordinates (default: home pose)")
    p_st.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ", help="platform wrench [N, N m] (world axes, at the platform origin)")
    p_st.add_argument("--method", choices=["vjm", "msa"], default="vjm", help="virtual joint method or matrix structural analysis")
    p_st.add_argument("--rigid-links", action="store_true", help="actuator springs only (rigid links)")
    p_st.add_argument("--json", action="store_true", help="one JSON object")

    p_opt = sub.add_parser("optimize", help="optimal design: IPOPT with exact gradients, multistart, or a grid search")
    p_opt.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_opt.add_argument("--objective", required=True, metavar="INDEX", help="local index whose workspace mean is optimised")
    p_opt.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI", help="design variable and bounds; repeatable")
    p_opt.add_argument("--constraint", action="append", metavar="INDEX>=VALUE", help="at every pose of the workspace; repeatable")
    p_opt.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p_opt.add_argument("--method", choices=["ipopt", "grid", "multistart"], default="ipopt")
    p_opt.add_argument("--counts", type=int, default=20, help="workspace grid cells per coordinate (default 20)")
    p_opt.add_argument("--stroke-margin", type=float, default=0.0, metavar="D", help="keep actuators D [m or rad] inside their strokes")
    p_opt.add_argument("--starts", type=int, default=8, help="multistart: number of starts (default 8)")
    p_opt.add_argument("--seed", type=int, default=0, help="multistart: random seed (default 0)")
    p_opt.add_argument("--grid-points", type=int, default=11, help="grid: points per variable (default 11)")
    p_opt.add_argument("--pareto", metavar="INDEX:N", help="also an epsilon-constraint Pareto front against INDEX with N levels")
    p_opt.add_argument("--out", required=True, metavar="DIR", help="output directory (created if missing)")

    p_sw = sub.add_parser("sweep", help="N-D design sweep on Dask into a chunked Zarr store (resumable)")
    p_sw.add_argument("mechanism", help=f"one of: {', '.join(mechanisms.names())}")
    p_sw.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI:N", help="design grid axis; repeatable")
    p_sw.add_argument("--index", nargs="+", required=True, metavar="NAME", help="local indices (their workspace means)")
    p_sw.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p_sw.add_argument("--counts", type=int, default=20, help="workspace grid cells per coordinate (default 20)")
    p_sw.add_argument("--chunk", type=int, default=1, help="designs of the first axis per task/chunk (default 1)")
    p_sw.add_argument("--workers", type=int, default=2, help="local cluster workers (default 2)")
    p_sw.add_argument("--threads", action="store_true", help="local cluster of threads in this process instead of processes")
    p_sw.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing dask.distributed scheduler")
    p_sw.add_argument("--out", required=True, metavar="STORE.zarr", help="Zarr store (resumed if it holds the same sweep)")

    p_rep = sub.add_parser("reproduce", help="regenerate the maps, tables and pictures of results/")
    p_rep.add_argument("--only", nargs="+", choices=["ankle", "puu3", "spm", "singularities", "dynamics", "stiffness", "optimization", "show"], help="some tasks only")
    p_rep.add_argument("--out", default="results", metavar="DIR", help="output directory (default results)")
    p_rep.add_argument("--reduced", action="store_true", help="coarse grids (for tests)")

    p_bench = sub.add_parser("bench", help="speed benchmarks as ratios against an in-run baseline")
    p_bench.add_argument("--mechanism", nargs="+", default=None, help="mechanisms (default: the default mechanism)")
    p_bench.add_argument("--quick", action="store_true", help="fewer repeats and a smaller baseline")
    p_bench.add_argument("--json", default=None, metavar="FILE", help="write the JSON document here")
    p_bench.add_argument("--compare", default=None, metavar="OLD.json", help="exit 1 on a regression against an earlier document")
    p_bench.add_argument("--sweep", action="store_true", help="add the Dask throughput case (1 against 2 workers)")
    return parser


def _task_bounds(decl, items: Sequence[str] | None) -> list[tuple[float, float]] | None:
    if not items:
        return None
    bounds = dict(zip(decl.task.names, decl.prescribed_workspace))
    for item in items:
        name, _, rng = item.partition("=")
        name = name.strip()
        if name not in decl.task.names:
            raise UsageError(f"--workspace {item!r}: unknown task coordinate {name!r}; allowed: {', '.join(decl.task.names)}")
        if rng.count(":") != 1:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        values = _parse_numbers(rng.replace(":", ","), f"--workspace {name}")
        if len(values) != 2:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        bounds[name] = (values[0], values[1])
    return [bounds[n] for n in decl.task.names]


def _counts(text: str | None, default: int) -> int | list[int]:
    if text is None:
        return default
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise UsageError(f"--counts {text!r} must be integers separated by commas") from None
    if min(values) < 1 or max(values) > 2000:
        raise UsageError(f"--counts {text!r}: each count must be in 1..2000")
    return values[0] if len(values) == 1 else values


def run_map(args) -> dict[str, Any]:
    from design.indices import IndexSettings
    from design.maps import (
        best_point,
        design_map,
        parse_vary,
        workspace_map,
        write_store,
    )
    from design.plots import plot_map

    decl = mechanisms.get(args.mechanism)
    out = Path(args.out)
    if out.suffix not in (".zarr", ".nc"):
        raise UsageError(f"--out {args.out!r} must end in .zarr or .nc")
    png = Path(args.png) if args.png else out.with_suffix(".png")
    if png.suffix != ".png":
        raise UsageError(f"--png {args.png!r} must end in .png")
    settings = IndexSettings(characteristic_length=args.characteristic_length)
    bounds = _task_bounds(decl, args.workspace)
    sets = _parse_sets(args.set)
    if args.vary and args.numeric:
        raise UsageError("--numeric applies to workspace maps (without --vary)")
    if args.vary:
        vary = [parse_vary(v, decl) for v in args.vary]
        if len({n for n, _ in vary}) != len(vary):
            raise UsageError("each design parameter may be varied once")
        ds = design_map(decl, vary, args.index, sets, bounds, _counts(args.counts, 20), settings, progress=True)
    else:
        ds = workspace_map(decl, args.index, sets, bounds, _counts(args.counts, 40), settings, numeric=args.numeric)
    write_store(ds, out)
    plot_map(ds, png)
    names = [n.strip() for n in ds.attrs["indices"].split(",")]
    return {"store": str(out), "figure": str(png), "kind": ds.attrs["kind"], "best": {n: best_point(ds, n) for n in names}}


def run_dynamics(args) -> dict[str, Any]:
    from design import dynamics, trajectories

    decl = mechanisms.get(args.mechanism)
    mech = Mechanism(decl, _parse_sets(args.set))
    if args.trajectory.endswith(".csv"):
        traj = trajectories.from_csv(args.trajectory, decl)
    else:
        traj = trajectories.builtin(args.trajectory, decl.name, args.samples)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {args.out!r} is not a directory")
    result = dynamics.inverse_dynamics(mech, traj)
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{decl.name}_{traj.name}"
    dynamics.write_csv(result, traj, list(decl.task.names), out / f"{stem}.csv")
    dynamics.plot(result, traj, f"{decl.name}: {traj.name}", out / f"{stem}.png")
    return {
        "csv": str(out / f"{stem}.csv"), "figure": str(out / f"{stem}.png"), "samples": traj.size,
        "ranges": {f"{n} [{u}]": [float(result.tau[:, i].min()), float(result.tau[:, i].max())]
                   for i, (n, u) in enumerate(zip(result.actuators, result.units))},
    }


def run_stiffness(args) -> dict[str, Any]:
    from design import stiffness

    mech = Mechanism(mechanisms.get(args.mechanism), _parse_sets(args.set))
    x = mech.home_pose() if args.pose is None else mech.check_pose(_parse_numbers(args.pose, "--pose"))
    res = closure.inverse_kinematics(mech, x)
    method = stiffness.vjm_compliance if args.method == "vjm" else stiffness.msa_compliance
    C = method(mech, res.q, args.rigid_links)
    rep = stiffness.principal_stiffnesses(C)
    out: dict[str, Any] = {
        "mechanism": mech.name, "design": mech.design, "pose": {n: float(v) for n, v in zip(mech.task.names, x)},
        "method": args.method, "rigid_links": args.rigid_links,
        "compliance": _matrix(C), "compliance_units": "rows/cols (force [N], moment [N m]) -> (translation [m], rotation [rad]); world axes",
        "principal_stiffness": {
            "translational_N_per_m": [_finite(v) for v in rep.translational],
            "translational_directions": _matrix(rep.translational_directions.T),
            "rotational_N_m_per_rad": [_finite(v) for v in rep.rotational],
            "rotational_directions": _matrix(rep.rotational_directions.T),
        },
    }
    if args.wrench is not None:
        w = np.asarray(_parse_numbers(args.wrench, "--wrench"))
        if w.size != 6 or not np.all(np.isfinite(w)):
            raise UsageError(f"--wrench {args.wrench!r} must be six finite numbers FX,FY,FZ,MX,MY,MZ [N, N m]")
        d = C @ w
        out["wrench"] = w.tolist()
        out["deflection"] = {"translation_m": d[:3].tolist(), "rotation_rad": d[3:].tolist(),
                             "translation_norm_m": float(np.linalg.norm(d[:3])), "rotation_norm_rad": float(np.linalg.norm(d[3:]))}
    return out


def _print_stiffness(s: dict[str, Any]) -> None:
    print(f"{s['mechanism']} at " + ", ".join(f"{k}={v:.6g}" for k, v in s["pose"].items()) + f" ({s['method'].upper()}"
          + (", rigid links)" if s["rigid_links"] else ", flexible links)"))
    ps = s["principal_stiffness"]
    fmt = lambda v: "rigid" if v is None else f"{v:.4g}"  # noqa: E731
    print("  principal translational stiffness [N/m]: " + ", ".join(fmt(v) for v in ps["translational_N_per_m"]))
    print("  principal rotational stiffness [N m/rad]: " + ", ".join(fmt(v) for v in ps["rotational_N_m_per_rad"]))
    if "deflection" in s:
        d = s["deflection"]
        print(f"  deflection under {s['wrench']}: translation {[f'{v:.4g}' for v in d['translation_m']]} m, "
              f"rotation {[f'{v:.4g}' for v in d['rotation_rad']]} rad")


def _parse_bounds(items: Sequence[str]) -> list[tuple[str, float, float]]:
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


def run_optimize(args) -> dict[str, Any]:
    from design import optimization as opt

    decl = mechanisms.get(args.mechanism)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {args.out!r} is not a directory")
    if not 2 <= args.counts <= 200 or args.starts < 1 or not 2 <= args.grid_points <= 1000:
        raise UsageError("--counts must be in 2..200, --starts >= 1, --grid-points in 2..1000")
    problem = opt.Problem(decl, args.objective, _parse_bounds(args.vary), [opt.Constraint.parse(c) for c in args.constraint or []],
                          _parse_sets(args.set), args.counts, stroke_margin=args.stroke_margin)
    kwargs = {"starts": args.starts, "seed": args.seed} if args.method == "multistart" else ({"points": args.grid_points} if args.method == "grid" else {})
    result = opt.solve(problem, args.method, **kwargs)
    out.mkdir(parents=True, exist_ok=True)
    doc = {"mechanism": decl.name, "objective": f"mean {problem.objective} ({'maximised' if problem.sense > 0 else 'minimised'})",
           "vary": [{"name": n, "lower": lo, "upper": hi} for n, lo, hi in problem.vary],
           "constraints": [str(c) for c in problem.constraints] + ["every pose reachable", f"actuator strokes (margin {problem.stroke_margin:g})"],
           "workspace_counts": problem.counts, "result": result.as_dict()}
    if args.pareto:
        name, _, n = args.pareto.partition(":")
        try:
            levels_n = int(n)
        except ValueError:
            raise UsageError(f"--pareto {args.pareto!r} must be INDEX:N") from None
        doc["pareto"] = _pareto(problem, name, levels_n, out)
    _write_json(doc, out / "optimum.json")
    _plot_optimum(problem, result, out / "optimum.png")
    return doc


def _pareto(problem, second: str, n: int, out: Path) -> list[dict]:
    from design import optimization as opt

    if not 2 <= n <= 50:
        raise UsageError("--pareto N must be in 2..50")
    return opt.pareto_study(problem, second, n, out / "pareto.png")


def _plot_optimum(problem, result, path: Path) -> None:
    from design import optimization as opt

    opt.plot_optimum(problem, result, path)


def _write_json(doc: dict, path: Path) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(doc, indent=2, default=float) + "\n")
    tmp.replace(path)


def run_bench(args) -> int:
    from design import benchmark

    for name in args.mechanism or []:
        mechanisms.get(name)
    old = None
    if args.compare:
        try:
            old = json.loads(Path(args.compare).read_text())
        except (OSError, ValueError) as exc:
            raise UsageError(f"--compare {args.compare!r}: cannot read a benchmark document ({exc})") from None
    doc = benchmark.run(args.mechanism, args.quick, args.sweep)
    for case in doc["cases"]:
        how = "compiled" if case["native"] else "CasADi VM"
        if "baseline_seconds_per_pose" in case:
            print(f"{case['name']}: {case['poses']} poses, {case['seconds'] * 1e3:.3f} ms ({how}); Pinocchio loop "
                  f"{case['baseline_seconds_per_pose'] * 1e3:.3f} ms/pose = {case['baseline_seconds_full_grid']:.2f} s for the grid; ratio {case['ratio']:.0f}")
        elif "samples" in case:
            print(f"{case['name']}: {case['samples']} samples, {case['seconds'] * 1e3:.3f} ms ({how}); Pinocchio loop "
                  f"{case['baseline_seconds']:.3f} s; ratio {case['ratio']:.0f}; max relative difference {case['max_relative_difference']:.1e}")
        else:
            print(f"{case['name']}: {case['seconds'] * 1e3:.3f} ms against {case['baseline']}: ratio {case['ratio']:.3g}")
    if args.json:
        path = Path(args.json)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_text(json.dumps(doc, indent=2) + "\n")
        tmp.replace(path)
    if old is not None:
        problems = benchmark.compare(old, doc)
        for p in problems:
            print(f"REGRESSION {p}", file=sys.stderr)
        if problems:
            return 1
        print(f"no regression against {args.compare}")
    return 0


def run_show(args) -> dict[str, Any]:
    from design.drawing import draw

    out = Path(args.out)
    if out.suffix != ".png":
        raise UsageError(f"--out {args.out!r} must end in .png")
    mech = Mechanism(mechanisms.get(args.mechanism), _parse_sets(args.set))
    x = mech.home_pose() if args.pose is None else mech.check_pose(_parse_numbers(args.pose, "--pose"))
    res = closure.inverse_kinematics(mech, x)
    label = ", ".join(f"{n}={v:.3g}" for n, v in zip(mech.task.names, x))
    draw(mech, res.q, out, title=f"{mech.name} at {label}")
    return {"figure": str(out)}


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        if args.command == "list":
            docs = [describe(n) for n in mechanisms.names()]
            if args.json:
                print(json.dumps(docs, indent=2))
            else:
                for d in docs:
                    print(f"{d['name']}: {d['summary']} (mobility {d['expected_mobility']}; source {d['source']})")
                    t = d["task"]
                    print(f"  task ({t['kind']}): " + ", ".join(f"{n} [{u}]" for n, u in zip(t["names"], t["units"])) + f"; {t['convention']}")
                    for p in d["parameters"]:
                        print(f"  {p['name']:>16} = {p['default']:<10.6g} in [{p['lower']:g}, {p['upper']:g}] [{p['unit']}]  {p['doc']}")
            return 0
        if args.command == "analyze":
            pose = _parse_numbers(args.pose, "--pose") if args.pose is not None else None
            rotvec = _parse_numbers(args.rotvec, "--rotvec") if args.rotvec is not None else None
            return _emit(analyze(args.mechanism, _parse_sets(args.set), pose, rotvec), args.json, _print_analysis)
        if args.command == "map":
            summary = run_map(args)
            print(f"wrote {summary['store']} and {summary['figure']} ({summary['kind']})")
            for n, b in summary["best"].items():
                print(f"  best {n}: " + ("none feasible" if b is None else ", ".join(f"{k}={v:.6g}" for k, v in b.items())))
            return 0
        if args.command == "show":
            print(f"wrote {run_show(args)['figure']}")
            return 0
        if args.command == "dynamics":
            summary = run_dynamics(args)
            print(f"wrote {summary['csv']} and {summary['figure']} ({summary['samples']} samples)")
            for k, (lo, hi) in summary["ranges"].items():
                print(f"  {k}: {lo:.6g} to {hi:.6g}")
            return 0
        if args.command == "stiffness":
            return _emit(run_stiffness(args), args.json, _print_stiffness)
        if args.command == "optimize":
            doc = run_optimize(args)
            r = doc["result"]
            print(f"{r['method']}: {r['status']}; {doc['objective']} = {r['objective']:.6g} after {r['evaluations']} index evaluations")
            print("  design: " + ", ".join(f"{n['name']}={r['design'][n['name']]:.6g}" for n in doc["vary"]))
            if r["active"]:
                print("  active: " + "; ".join(r["active"]))
            if r["violated"]:
                print("  VIOLATED: " + "; ".join(r["violated"]))
            print(f"  wrote {args.out}/optimum.json and optimum.png")
            return 0 if r["feasible"] else 3
        if args.command == "sweep":
            from design.maps import parse_vary
            from design.sweeps import run_sweep

            decl = mechanisms.get(args.mechanism)
            vary = [parse_vary(v, decl) for v in args.vary]
            if not 2 <= args.counts <= 500:
                raise UsageError("--counts must be in 2..500")
            summary = run_sweep(decl.name, vary, args.index, args.out, _parse_sets(args.set), args.counts, args.chunk,
                                args.workers, args.scheduler, processes=not args.threads, progress=True)
            print(f"wrote {summary['store']}: {summary['chunks']} chunks, {summary['computed']} computed, "
                  f"{summary['resumed_from']} already done; {summary['designs']} designs")
            return 0
        if args.command == "reproduce":
            from design import reproduce

            out = Path(args.out)
            if out.exists() and not out.is_dir():
                raise UsageError(f"--out {args.out!r} is not a directory")
            summary = reproduce.run(out, args.only, args.reduced)
            print(json.dumps(summary, indent=2, default=float))
            return 0
        if args.command == "bench":
            return run_bench(args)
    except (MechanismError, UsageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a command that stopped reading
        return 0
    return 2

"""``stiffness``: the Cartesian compliance at a pose, principal stiffnesses, deflection."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from pardesign.app.common import add_mechanism_arguments, emit, finite, matrix, mechanism_at, parse_numbers, pose_of
from pardesign.errors import UsageError
from pardesign.kinematics import closure

NAME = "stiffness"
HELP = "Cartesian stiffness at a pose: principal stiffnesses, deflection under a wrench"


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ", help="platform wrench [N, N m] (world axes, at the platform origin)")
    p.add_argument("--method", choices=["vjm", "msa"], default="vjm", help="virtual joint method or matrix structural analysis")
    p.add_argument("--rigid-links", action="store_true", help="actuator springs only (rigid links)")
    p.add_argument("--json", action="store_true", help="one JSON object")


def run_stiffness(args: argparse.Namespace) -> dict[str, Any]:
    from pardesign.analysis import stiffness

    mech = mechanism_at(args)
    x = pose_of(mech, args.pose)
    res = closure.inverse_kinematics(mech, x)
    method = stiffness.vjm_compliance if args.method == "vjm" else stiffness.msa_compliance
    C = method(mech, res.q, args.rigid_links)
    rep = stiffness.principal_stiffnesses(C, mech.task.kind, mech.task.dim)
    out: dict[str, Any] = {
        "mechanism": mech.name, "design": mech.design, "pose": {n: float(v) for n, v in zip(mech.task.names, x)},
        "method": args.method, "rigid_links": args.rigid_links,
        "compliance": matrix(C), "compliance_units": "rows/cols (force [N], moment [N m]) -> (translation [m], rotation [rad]); world axes",
        "principal_stiffness": {
            "translational_N_per_m": [finite(v) for v in rep.translational],
            "translational_directions": matrix(rep.translational_directions.T),
            "rotational_N_m_per_rad": [finite(v) for v in rep.rotational],
            "rotational_directions": matrix(rep.rotational_directions.T),
            "task_kind": mech.task.kind,
            "held_by_the_legs": rep.held,
        },
    }
    if args.wrench is not None:
        w = np.asarray(parse_numbers(args.wrench, "--wrench"))
        if w.size != 6 or not np.all(np.isfinite(w)):
            raise UsageError(f"--wrench {args.wrench!r} must be six finite numbers FX,FY,FZ,MX,MY,MZ [N, N m]")
        d = C @ w
        out["wrench"] = w.tolist()
        out["deflection"] = {"translation_m": d[:3].tolist(), "rotation_rad": d[3:].tolist(),
                             "translation_norm_m": float(np.linalg.norm(d[:3])), "rotation_norm_rad": float(np.linalg.norm(d[3:]))}
    return out


def print_stiffness(s: dict[str, Any]) -> None:
    print(f"{s['mechanism']} at " + ", ".join(f"{k}={v:.6g}" for k, v in s["pose"].items()) + f" ({s['method'].upper()}"
          + (", rigid links)" if s["rigid_links"] else ", flexible links)"))
    ps = s["principal_stiffness"]

    def fmt(v: float | None) -> str:
        return "rigid" if v is None else f"{v:.4g}"

    kind, held = ps["task_kind"], ps["held_by_the_legs"]
    where = {"planar": " in the plane (x, y)", "point": " of the task point"}.get(kind, "")
    about = " about z" if kind == "planar" else ""
    for block, unit, values in (("translational", "N/m", ps["translational_N_per_m"]), ("rotational", "N m/rad", ps["rotational_N_m_per_rad"])):
        if values:  # a planar model has nothing out of its plane; a point task no rotation
            note = " (held by the legs; not a task coordinate)" if block == held else ""
            print(f"  principal {block} stiffness{where if block == 'translational' else about} [{unit}]{note}: "
                  + ", ".join(fmt(v) for v in values))
    if "deflection" in s:
        d = s["deflection"]
        print(f"  deflection under {s['wrench']}: translation {[f'{v:.4g}' for v in d['translation_m']]} m, "
              f"rotation {[f'{v:.4g}' for v in d['rotation_rad']]} rad")


def run(args: argparse.Namespace) -> int:
    return emit(run_stiffness(args), args.json, print_stiffness)

"""Command line: ``python optimize.py {list, analyze} ...``.

Bad input exits with status 2 and one line on standard error naming the bad value and
what is allowed; no traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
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
    return parser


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
            result = analyze(args.mechanism, _parse_sets(args.set), pose, rotvec)
            if args.json:
                print(json.dumps(result, indent=2))
            else:
                _print_analysis(result)
            return 0
    except (MechanismError, UsageError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a command that stopped reading
        return 0
    return 2

"""``modes``: the assembly and working modes found at a pose, with their signatures."""

from __future__ import annotations

import argparse
from typing import Any

from pardesign.app.common import add_mechanism_arguments, declaration, emit, parse_numbers, parse_sets
from pardesign.errors import UsageError
from pardesign.model.declaration import MechanismDeclaration


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--starts", type=int, default=None, metavar="N", help="random starts of the search (default 64, at most 10000)")
    p.add_argument("--json", action="store_true", help="one JSON object")


MAX_STARTS = 10_000


def modes_at(decl: MechanismDeclaration, sets: dict[str, str], pose: list[float] | None, rotvec: list[float] | None,
             starts: int | None = None) -> dict[str, Any]:
    """The modes found at a pose (default: home) as a JSON-ready dict."""
    from pardesign.kinematics import modes
    from pardesign.model.mechanism import Mechanism

    if pose is not None and rotvec is not None:
        raise UsageError("give either --pose or --rotvec, not both")
    starts = modes.MODE_STARTS if starts is None else starts
    if not 1 <= starts <= MAX_STARTS:
        raise UsageError(f"--starts {starts} must be between 1 and {MAX_STARTS}")
    mech = Mechanism(decl, sets)
    x = mech.pose_from_rotvec(rotvec) if rotvec is not None else (mech.home_pose() if pose is None else mech.check_pose(pose))
    ref = modes.reference_mode(mech)
    found = modes.find_modes(mech, x, ref, starts)
    pm = mech.model
    return {
        "mechanism": decl.name, "design": mech.design,
        "pose": {n: float(v) for n, v in zip(mech.task.names, x)},
        "home_signature": ref.text, "signs": ref.structure.describe(), "starts": starts,
        "configurations": [{
            "signature": ref.structure.format(f.signs), "home_mode": bool(modes.agrees(f.signs[None, :], ref.signs)[0]),
            "reached_from_home": f.home,
            "actuated": {jn: float(f.q[pm.joints[jn].idx_q]) for jn in pm.actuated_joints},
            "type1_inverse_condition": f.type1_inverse_condition, "type2_inverse_condition": f.type2_inverse_condition,
            "joint_limits_violated": list(f.limits),
        } for f in found],
    }


def print_modes(a: dict[str, Any]) -> None:
    print(f"{a['mechanism']} at pose " + ", ".join(f"{k}={v:.6g}" for k, v in a["pose"].items())
          + f": {len(a['configurations'])} closed configurations from {a['starts']} random starts and home (a search, not a proof)")
    print(f"  home assembly mode {a['home_signature']}; signs: " + "; ".join(a["signs"]))
    for c in a["configurations"]:
        marks = (["home's mode"] if c["home_mode"] else []) + (["reached from home"] if c["reached_from_home"] else [])
        marks += [f"violates {', '.join(c['joint_limits_violated'])}"] if c["joint_limits_violated"] else []
        print(f"  {c['signature']:>10}  actuated " + ", ".join(f"{k}={v:.6g}" for k, v in c["actuated"].items())
              + f"; type-I {c['type1_inverse_condition']:.3g}, type-II {c['type2_inverse_condition']:.3g}"
              + (f"  ({'; '.join(marks)})" if marks else ""))


def run(args: argparse.Namespace) -> int:
    pose = parse_numbers(args.pose, "--pose") if args.pose is not None else None
    rotvec = parse_numbers(args.rotvec, "--rotvec") if args.rotvec is not None else None
    return emit(modes_at(declaration(args), parse_sets(args.set), pose, rotvec, args.starts), args.json, print_modes)

"""``analyze``: close the mechanism at a pose; mobility, parallel Jacobian, singularities."""

from __future__ import annotations

import argparse
from typing import Any

from pardesign.app.common import add_mechanism_arguments, emit, finite, matrix, parse_numbers, parse_sets, run_declaration
from pardesign.errors import SignatureError, UsageError
from pardesign.kinematics import closure, modes
from pardesign.kinematics import velocity as kinematics
from pardesign.model import symbolic as sm
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--mode", default=None, metavar="SIGNATURE",
                   help="close the pose in this assembly mode (as 'modes' lists them, e.g. +-/+) instead of the home's")
    p.add_argument("--characteristic-length", type=float, default=None, metavar="L",
                   help="[m] homogenising length of the condition number (default: the mechanism's)")
    p.add_argument("--json", action="store_true", help="one JSON object")


def analyze(decl: MechanismDeclaration, sets: dict[str, str], pose: list[float] | None, rotvec: list[float] | None,
            mode: str | None = None) -> dict[str, Any]:
    """Close the mechanism at a pose and report its kinematic analysis as a dict (in the
    home's assembly mode, or in ``mode``: a signature)."""
    mech = Mechanism(decl, sets)
    if pose is not None and rotvec is not None:
        raise UsageError("give either --pose or --rotvec, not both")
    if rotvec is not None:
        x = mech.pose_from_rotvec(rotvec)
    else:
        x = mech.home_pose() if pose is None else mech.check_pose(pose)
    home = modes.reference_mode(mech)
    if mode is None:
        res = closure.inverse_kinematics(mech, x)
    else:  # from a configuration in that mode at the home pose, by continuation
        wanted = home.structure.parse(mode)
        start = modes.configuration_in_mode(mech, home, wanted)
        res = closure.inverse_kinematics(mech, x, q_start=start, x_start=mech.home_pose())
        if not modes.agrees(modes.signature(mech, home.structure, res.q)[None, :], wanted)[0]:
            raise SignatureError(f"pose {list(map(float, x))} of {decl.name} is not reached in mode {mode} from its configuration "
                                 "at the home pose (the path crosses a singularity)")
    va = kinematics.velocity_analysis(mech, res.q)
    signs = modes.signature(mech, home.structure, res.q)
    kg = kinematics.kutzbach_grubler(mech.model.record)
    pm = mech.model
    M = pm.platform_placement(res.q)
    kappa = _index_kappa(mech, x, res.q) if not va.singular else None
    passive = {}
    for jn in pm.passive_joints:
        ji = pm.joints[jn]
        passive[jn] = [float(v) for v in res.q[ji.idx_q : ji.idx_q + ji.nq]]
    return {
        "mechanism": decl.name,
        "import_notes": list(getattr(decl, "import_notes", ())),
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
        "jacobian": matrix(va.J),
        "inverse_jacobian": matrix(va.Jinv),
        "platform_velocity_jacobian": matrix(va.platform_J),
        "condition_number": None if kappa is None else finite(kappa),
        "condition_number_definition": "the kappa index: homogenised, with the task's physical-velocity metric (invariant)",
        "coordinate_condition_number": finite(va.condition_number),
        "singularity": {"singular": va.singular, "type_I": va.type1.as_dict(), "type_II": va.type2.as_dict()},
        "assembly_mode": {"signature": home.structure.format(signs), "home_signature": home.text,
                          "in_home_mode": bool(modes.agrees(signs, home.signs)[0]), "signs": home.structure.describe(),
                          "requested": mode},
        "platform": {
            "rotation": matrix(M.rotation),
            "translation": [float(v) for v in M.translation],
            "rotvec": [float(v) for v in sm.rot_to_rotvec(M.rotation)],
        },
    }


def _index_kappa(mech: Mechanism, x, q) -> float:
    """The ``kappa`` index at the closed pose (the generic path at ``q``: one definition
    with the maps and the optimizer)."""
    import numpy as np

    from pardesign.analysis.indices import index_model

    model = index_model(mech.declaration, mech.design, path="generic")
    values, _ = model.local_function(["kappa"])(np.asarray(x, dtype=float), model.parameter_vector(mech.design), np.asarray(q, dtype=float))
    return float(np.asarray(values).ravel()[0])


def print_analysis(a: dict[str, Any]) -> None:
    for note in a.get("import_notes", []):
        print(f"  import: {note}")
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
    m = a["assembly_mode"]
    if m["requested"] is not None:
        print(f"  assembly mode {m['signature']} ({'; '.join(m['signs'])}): as asked with --mode (the home's is {m['home_signature']})")
    else:
        print(f"  assembly mode {m['signature']} ({'; '.join(m['signs'])})" + ("" if m["in_home_mode"] else
              f": NOT the home's mode {m['home_signature']} (the path from home crossed a singularity)"))
    if a["jacobian"] is None:
        print("  J is not defined at this singular pose")
    else:
        if a["condition_number"] is not None:
            print(f"  condition number {a['condition_number']:.6g} (the kappa index: homogenised, physical velocities)")
        cond = a["coordinate_condition_number"]  # None (infinite) at a type-I singularity, where J stays defined
        cond_text = f"{cond:.6g}" if cond is not None else "infinite: type-I singular, J loses rank"
        print(f"  J (task rates = J x actuated rates), in task coordinates (condition number {cond_text}):")
        for row in a["jacobian"]:
            print("    [" + ", ".join(f"{v: .6g}" for v in row) + "]")


def run(args: argparse.Namespace) -> int:
    pose = parse_numbers(args.pose, "--pose") if args.pose is not None else None
    rotvec = parse_numbers(args.rotvec, "--rotvec") if args.rotvec is not None else None
    return emit(analyze(run_declaration(args), parse_sets(args.set), pose, rotvec, args.mode), args.json, print_analysis)

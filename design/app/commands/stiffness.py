"""``stiffness``: the Cartesian compliance at a pose, principal stiffnesses, deflection."""

from __future__ import annotations

import argparse
import dataclasses
import math
from typing import Any

import numpy as np

from pardesign.app.common import add_mechanism_arguments, emit, finite, matrix, mechanism_at, parse_numbers, pose_of
from pardesign.errors import UsageError
from pardesign.kinematics import closure
from pardesign.model.mechanism import Mechanism

MAX_WRENCH = 1e9
"""Largest wrench component accepted [N or N m]: far beyond any load a linear model serves."""



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--wrench", metavar="FX,FY,FZ,MX,MY,MZ", help="platform wrench [N, N m] (world axes, at the platform origin)")
    p.add_argument("--method", choices=["vjm", "msa"], default="vjm", help="virtual joint method or matrix structural analysis")
    p.add_argument("--rigid-links", action="store_true", help="actuator springs only (rigid links)")
    p.add_argument("--actuator-stiffness", metavar="K[,K...]",
                   help="actuator springs [N/m or N m/rad]: one for all actuators or one per actuator (default: the declaration's)")
    p.add_argument("--json", action="store_true", help="one JSON object")


def run_stiffness(args: argparse.Namespace) -> dict[str, Any]:
    from pardesign.analysis import stiffness

    mech = mechanism_at(args)
    if args.actuator_stiffness is not None:
        springs_given = tuple(parse_numbers(args.actuator_stiffness, "--actuator-stiffness"))
        if not springs_given or not all(math.isfinite(k) and k > 0 for k in springs_given):
            raise UsageError(f"--actuator-stiffness {args.actuator_stiffness!r} must be positive finite numbers [N/m or N m/rad]")
        if not all(SPRING_RANGE[0] <= k <= SPRING_RANGE[1] for k in springs_given):  # beyond, the matrices over- or underflow
            raise UsageError(f"--actuator-stiffness {args.actuator_stiffness!r}: each spring must be in "
                             f"{SPRING_RANGE[0]:g}..{SPRING_RANGE[1]:g} [N/m or N m/rad]")
        # the declaration with other springs: another value, with its own cache keys
        mech = Mechanism(dataclasses.replace(mech.declaration, actuator_stiffness=springs_given), mech.design)
    x = pose_of(mech, args.pose, args.rotvec)
    res = closure.inverse_kinematics(mech, x)
    method = stiffness.vjm_compliance if args.method == "vjm" else stiffness.msa_compliance
    C = method(mech, res.q, args.rigid_links)
    rep = stiffness.principal_stiffnesses(C, mech.task)
    from pardesign.model.kernel import actuator_stiffnesses

    actuators = [(j, mech.model.joints[j].kind) for j in mech.model.actuated_joints]
    springs = actuator_stiffnesses(mech.declaration, len(actuators))
    links = stiffness.elastic_links(mech, args.rigid_links)
    out: dict[str, Any] = {
        "mechanism": mech.name, "design": mech.design, "pose": {n: float(v) for n, v in zip(mech.task.names, x)},
        "method": args.method, "rigid_links": args.rigid_links,
        "model": {
            "actuator_stiffness": [{"joint": j, "stiffness": finite(k), "units": "N/m" if kind == "prismatic" else "N m/rad"}
                                   for (j, kind), k in zip(actuators, springs)],
            "flexible_links": [{"joint": link.joint, "tip": link.tip, "kind": link.kind, "area_m2": link.section.area,
                                "Iy_m4": link.section.Iy, "Iz_m4": link.section.Iz, "J_m4": link.section.J,
                                "E_Pa": link.material.E, "nu": link.material.nu} for link in links],
        },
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
        if np.abs(w).max() > MAX_WRENCH:
            raise UsageError(f"--wrench {args.wrench!r}: each component must be within +-{MAX_WRENCH:g} [N, N m] "
                             "(a linear elastic model says nothing beyond)")
        with np.errstate(over="ignore", invalid="ignore"):
            d = C @ w
        if not np.all(np.isfinite(d)):
            raise UsageError(f"--wrench {args.wrench!r} gives a deflection beyond floating point (overflow); give a smaller wrench")
        out["wrench"] = w.tolist()
        out["deflection"] = {"translation_m": d[:3].tolist(), "rotation_rad": d[3:].tolist(),
                             "translation_norm_m": float(np.linalg.norm(d[:3])), "rotation_norm_rad": float(np.linalg.norm(d[3:]))}
    return out


def print_stiffness(s: dict[str, Any]) -> None:
    print(f"{s['mechanism']} at " + ", ".join(f"{k}={v:.6g}" for k, v in s["pose"].items()) + f" ({s['method'].upper()}"
          + (", rigid links)" if s["rigid_links"] else ", flexible links)"))
    ps = s["principal_stiffness"]
    model = s["model"]
    print("  actuator springs: " + ", ".join(f"{a['joint']} {'rigid' if a['stiffness'] is None else format(a['stiffness'], '.4g')} {a['units']}"
                                           for a in model["actuator_stiffness"]))
    if model["flexible_links"]:
        print(f"  flexible links ({len(model['flexible_links'])}): " + "; ".join(
            f"{link['joint']} ({link['kind']}, A {link['area_m2']:.3g} m^2, E {link['E_Pa']:.3g} Pa)" for link in model["flexible_links"]))
    elif not s["rigid_links"]:
        print("  flexible links: none declared (rigid links)")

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
        def vector(values: list[float]) -> str:
            return "(" + ", ".join(f"{v:.4g}" for v in values) + ")"

        print(f"  deflection under the wrench {vector(s['wrench'])} [N, N m]: translation {vector(d['translation_m'])} m "
              f"(norm {d['translation_norm_m']:.4g} m), rotation {vector(d['rotation_rad'])} rad (norm {d['rotation_norm_rad']:.4g} rad)")


SPRING_RANGE = (1e-6, 1e15)
"""Actuator springs the command takes [N/m or N m/rad]: from a hair spring to a rigid steel
block, with the stiffness and compliance matrices still finite."""


def run(args: argparse.Namespace) -> int:
    return emit(run_stiffness(args), args.json, print_stiffness)

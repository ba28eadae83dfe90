"""``export``: the mechanism as a simulator model file (MJCF) at a closed configuration."""

from __future__ import annotations

import argparse
from pathlib import Path

from pardesign.app.common import add_mechanism_arguments, mechanism_at, output_file, pose_of
from pardesign.errors import UsageError
from pardesign.kinematics import closure



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--format", choices=["mjcf"], default="mjcf", help="file format (mjcf: MuJoCo's XML, read by Pinocchio too)")
    p.add_argument("--out", required=True, metavar="FILE.xml", help="file to write")


def run(args: argparse.Namespace) -> int:
    from pardesign.io.mjcf import write_mjcf

    if Path(args.out).suffix != ".xml":
        raise UsageError(f"--out {args.out!r} must end in .xml")
    output_file(args.out)
    mech = mechanism_at(args)
    x = pose_of(mech, args.pose, args.rotvec)
    res = closure.inverse_kinematics(mech, x)
    write_mjcf(mech, res.q, args.out)
    print(f"wrote {args.out} ({mech.name} at " + ", ".join(f"{n}={v:.4g} {u}" for n, v, u in zip(mech.task.names, x, mech.task.units)) + ")")
    return 0

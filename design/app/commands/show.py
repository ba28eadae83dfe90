"""``show``: a 3-D drawing of the mechanism at a pose."""

from __future__ import annotations

import argparse
from pathlib import Path

from pardesign.app.common import add_mechanism_arguments, mechanism_at, output_file, pose_of
from pardesign.errors import UsageError
from pardesign.kinematics import closure



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE.png", help="PNG file to write")


def run(args: argparse.Namespace) -> int:
    from pardesign.viz.drawing import draw

    out = Path(args.out)
    if out.suffix != ".png":
        raise UsageError(f"--out {args.out!r} must end in .png")
    output_file(args.out)
    mech = mechanism_at(args)
    x = pose_of(mech, args.pose, args.rotvec)
    res = closure.inverse_kinematics(mech, x)
    label = ", ".join(f"{n}={v:.3g} {u}" for n, v, u in zip(mech.task.names, x, mech.task.units))
    draw(mech, res.q, out, title=f"{mech.name} at {label}")
    print(f"wrote {out}")
    return 0

"""``show``: a 3-D drawing of the mechanism at a pose."""

from __future__ import annotations

import argparse
from pathlib import Path

from pardesign.app.common import add_mechanism_arguments, mechanism_at, output_file, pose_of
from pardesign.errors import UsageError
from pardesign.kinematics import closure



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_arguments(p)
    p.add_argument("--out", required=True, metavar="FILE.png|FILE.html",
                   help="PNG drawing, or an interactive page with a slider for each design parameter and task coordinate "
                   "(.html; needs plotly: the [html] extra)")
    p.add_argument("--steps", type=int, default=None, metavar="N",
                   help="interactive page: N values per slider over the parameter's bounds or the coordinate's workspace, plus "
                   "the base value when it falls between two (3..41, default 9)")


def run(args: argparse.Namespace) -> int:
    from pardesign.viz.drawing import draw

    out = Path(args.out)
    if out.suffix not in (".png", ".html"):
        raise UsageError(f"--out {args.out!r} must end in .png (a drawing) or .html (an interactive page)")
    if args.steps is not None and out.suffix != ".html":
        raise UsageError(f"--steps {args.steps} applies to an interactive page (--out FILE.html), not to {args.out!r}")
    steps = 9 if args.steps is None else args.steps
    if not 3 <= steps <= 41:
        raise UsageError(f"--steps {steps} must be in 3..41")
    if out.suffix == ".html":
        from pardesign.viz.html_maps import require_plotly

        require_plotly("--out FILE.html")
    output_file(args.out)
    mech = mechanism_at(args)
    x = pose_of(mech, args.pose, args.rotvec)
    res = closure.inverse_kinematics(mech, x)
    if out.suffix == ".html":
        from pardesign.viz.html_drawing import drawing_figure
        from pardesign.viz.html_maps import write_html

        write_html(drawing_figure(mech.declaration, dict(mech.design), x, steps), out)
        print(f"wrote {out}")
        return 0
    label = ", ".join(f"{n}={v:.3g} {u}" for n, v, u in zip(mech.task.names, x, mech.task.units))
    draw(mech, res.q, out, title=f"{mech.name} at {label}")
    print(f"wrote {out}")
    return 0

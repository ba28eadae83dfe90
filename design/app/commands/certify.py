"""``certify``: a certified workspace of one design (interval analysis over sub-boxes; see
``pardesign.analysis.certify``): ``certificate.json`` and ``paving.png`` in ``--out``."""

from __future__ import annotations

import argparse
import math

from pardesign.app.common import add_mechanism_argument, output_directory, parse_sets, run_declaration
from pardesign.errors import UsageError


def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_argument(p)
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p.add_argument("--workspace", action="append", metavar="COORD=LO:HI", help="task box (default: the prescribed workspace)")
    p.add_argument("--characteristic-length", type=float, default=None, metavar="L",
                   help="[m] homogenising length of inv_kappa (default: the mechanism's)")
    p.add_argument("--margin", type=float, default=0.0, metavar="D",
                   help="keep every actuated coordinate D [m or rad] inside its stroke (default 0)")
    p.add_argument("--precision", type=float, default=0.01, metavar="P",
                   help="bisect undecided boxes down to this share of each side of the box (default 0.01)")
    p.add_argument("--max-boxes", type=int, default=None, metavar="N",
                   help="evaluate at most N boxes (default 20000); what is still open then is undecided")
    p.add_argument("--path", choices=("closed-form", "generic"), default=None,
                   help="closed-form (interval extension of the declaration's closed form) or generic (the closure "
                        "equations, Krawczyk's test); default: the closed form where the mechanism has one")
    p.add_argument("--out", required=True, metavar="DIR", help="directory for certificate.json and paving.png")


def run(args: argparse.Namespace) -> int:
    from pardesign.analysis.certify import MAX_BOXES, certify
    from pardesign.analysis.intervals import require_codac
    from pardesign.io.atomic import temporary_sibling
    from pardesign.io.documents import write_json
    from pardesign.provenance import provenance
    from pardesign.viz.paving_plot import plot_paving

    require_codac()  # before any work: says how to install it
    if not (math.isfinite(args.precision) and 0 < args.precision <= 0.5):
        raise UsageError(f"--precision {args.precision!r} must be a share of the box's sides in (0, 0.5]")
    if not math.isfinite(args.margin) or args.margin < 0:
        raise UsageError(f"--margin {args.margin!r} must be a non-negative number [m or rad]")
    if args.max_boxes is not None and not 1 <= args.max_boxes <= 10_000_000:
        raise UsageError(f"--max-boxes {args.max_boxes} must be in 1..10000000")
    out = output_directory(args.out)
    decl = run_declaration(args)
    paving = certify(decl, parse_sets(args.set), None, args.margin, args.precision,
                     max_boxes=args.max_boxes if args.max_boxes is not None else MAX_BOXES, path=args.path)
    summary = paving.summary()
    out.mkdir(parents=True, exist_ok=True)
    png = out / "paving.png"
    staged = temporary_sibling(png)
    try:  # the figure staged, the JSON written, then the figure renamed: a failure leaves the earlier pair
        plot_paving(paving, staged)
        write_json({**summary, "provenance": provenance(design=paving.design)}, out / "certificate.json")
        staged.replace(png)
    finally:
        staged.unlink(missing_ok=True)
    shares = summary["volume_shares"]
    print(f"wrote {out / 'certificate.json'} and {png}")
    print(f"  {decl.name} ({paving.path} path): proved {shares['proved']:.2%}, violated {shares['violated']:.2%}, undecided "
          f"{shares['undecided']:.2%} of the box ({sum(summary['boxes'].values())} boxes, {summary['evaluations']} "
          f"evaluated, {summary['seconds']:.2f} s)")
    if summary["violated_by"]:
        print("  violated: " + ", ".join(f"{r} ({n} boxes)" for r, n in summary["violated_by"].items()))
    b = summary["bounds_proved"]
    if b:
        print("  proved bounds: " + ", ".join(f"{k} >= {v:.4g}" for k, v in b.items() if v is not None))
    if summary["undecided_by"]:
        print("  undecided: " + ", ".join(f"{r} ({n} boxes)" for r, n in summary["undecided_by"].items()))
    if summary["smallest_undecided_box"] is not None:
        print(f"  undecided boxes down to {summary['smallest_undecided_box']:.3g} of the box's sides")
    if summary["work_bound_reached"]:
        print("warning: the work bound was reached: the boxes still open are undecided")
    return 0

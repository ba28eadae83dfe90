"""``reproduce``: regenerate the maps, tables and pictures of ``results/``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pardesign.app import smoke
from pardesign.app.common import output_directory
from pardesign.errors import UsageError
from pardesign.io.documents import dumps

TASKS = ["ankle", "puu3", "spm", "singularities", "dynamics", "stiffness", "optimization", "show", "generic", "mujoco", "forces", "six_dof", "reduced_pose", "certify"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", nargs="+", choices=TASKS, help="some tasks only")
    p.add_argument("--out", default="results", metavar="DIR", help="output directory (default results)")
    p.add_argument("--reduced", action="store_true", help="coarse grids (for tests)")
    p.add_argument("--compare", default=None, metavar="OLD_DIR", help="then compare the JSON summaries with an earlier run's; exit 1 on a difference")
    p.add_argument("--rel-tol", type=float, default=1e-6, help="relative tolerance of --compare (default 1e-6)")


def run(args: argparse.Namespace) -> int:
    from pardesign.app import reproduce

    out = output_directory(args.out)
    if args.compare is not None and not Path(args.compare).is_dir():
        raise UsageError(f"--compare {args.compare!r} is not a directory of an earlier reproduce run")
    summary = reproduce.run(out, args.only, args.reduced or smoke.active())
    print(dumps(summary), end="")
    if args.compare is None:
        return 0
    problems = reproduce.compare_summaries(Path(args.compare), out, args.rel_tol)
    for p in problems:
        print(f"DIFFERENT {p}", file=sys.stderr)
    print(f"{len(problems)} differences against {args.compare} (relative tolerance {args.rel_tol:g})", file=sys.stderr)
    return 1 if problems else 0

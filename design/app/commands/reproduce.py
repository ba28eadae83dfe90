"""``reproduce``: regenerate the maps, tables and pictures of ``results/``."""

from __future__ import annotations

import argparse
import json

from pardesign.app.common import output_directory

NAME = "reproduce"
HELP = "regenerate the maps, tables and pictures of results/"
TASKS = ["ankle", "puu3", "spm", "singularities", "dynamics", "stiffness", "optimization", "show"]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--only", nargs="+", choices=TASKS, help="some tasks only")
    p.add_argument("--out", default="results", metavar="DIR", help="output directory (default results)")
    p.add_argument("--reduced", action="store_true", help="coarse grids (for tests)")


def run(args: argparse.Namespace) -> int:
    from pardesign.app import reproduce

    summary = reproduce.run(output_directory(args.out), args.only, args.reduced)
    print(json.dumps(summary, indent=2, default=float))
    return 0

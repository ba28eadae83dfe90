"""Smoke runs: ``PARDESIGN_SMOKE=1`` runs any command on the smallest work that still
goes through all of it.

The test suite runs the README's commands this way, so that every documented command is
executed as written without paying for full grids: at most ``CELLS`` grid cells per task
coordinate and ``DESIGNS`` designs per varied parameter, one optimizer start, short
trajectories, two Pareto levels, ``bench --quick`` and ``reproduce --reduced``. The run
says so on standard error, naming each change: its numbers are not results.
"""

from __future__ import annotations

import argparse
import os
import sys

SMOKE_ENV = "PARDESIGN_SMOKE"
CELLS = 4  # [-] task grid cells per coordinate, at most (even: a symmetric box's centre, often an isotropic pose where inv_kappa has a kink, stays off the grid)
DESIGNS = 3  # [-] designs per varied parameter of a design grid, at most
TRAJECTORY_SAMPLES = 31  # [-] samples of a built-in trajectory, at most
PARETO_LEVELS = 2  # [-] levels of a Pareto front, at most


def active() -> bool:
    """True when ``PARDESIGN_SMOKE=1``."""
    return os.environ.get(SMOKE_ENV, "") == "1"


def _at_most(text: str, cap: int) -> str:
    """``N[,N...]`` with each integer at most ``cap``; text that is not such a list is left
    for the command to refuse with its own message."""
    try:
        return ",".join(str(min(int(t), cap)) for t in text.split(","))
    except ValueError:
        return text


def _vary_at_most(item: str, cap: int) -> str:
    """``NAME=LO:HI:N`` with N at most ``cap`` (``NAME=LO:HI``, a bound pair, unchanged)."""
    head, sep, n = item.rpartition(":")
    if not sep or head.count(":") != 1:
        return item
    return f"{head}:{_at_most(n, cap)}"


def shrink(args: argparse.Namespace) -> list[str]:
    """Shrink the work of the parsed command ``args`` in place; the changes made, as
    ``--option VALUE`` items (none when ``PARDESIGN_SMOKE`` is not 1)."""
    if not active():
        return []
    changes: list[str] = []

    def change(option: str, old: object, new: object, shown: str | None = None) -> None:
        if new != old:
            setattr(args, option.lstrip("-").replace("-", "_"), new)
            changes.append(shown or f"{option} {new}")

    if hasattr(args, "counts"):
        old = args.counts
        if isinstance(old, int):
            change("--counts", old, min(old, CELLS))
        elif old is None:
            change("--counts", old, CELLS if args.command in ("optimize", "sweep") else str(CELLS))
        else:
            change("--counts", old, _at_most(old, CELLS))
    if getattr(args, "vary", None) and args.command in ("map", "sweep"):
        shorter = [_vary_at_most(v, DESIGNS) for v in args.vary]
        change("--vary", args.vary, shorter, ", ".join(f"--vary {v}" for v, old in zip(shorter, args.vary) if v != old))
    if hasattr(args, "starts"):
        change("--starts", args.starts, min(args.starts, 1))
    if hasattr(args, "grid_points"):
        change("--grid-points", args.grid_points, min(args.grid_points, DESIGNS))
    if hasattr(args, "trajectory_samples"):
        change("--trajectory-samples", args.trajectory_samples, min(args.trajectory_samples, TRAJECTORY_SAMPLES))
    if getattr(args, "command", None) == "dynamics" and not str(args.trajectory).endswith(".csv"):
        change("--samples", args.samples, TRAJECTORY_SAMPLES if args.samples is None else min(args.samples, TRAJECTORY_SAMPLES))
    if getattr(args, "pareto", None):
        index, sep, n = args.pareto.partition(":")
        change("--pareto", args.pareto, f"{index}:{_at_most(n, PARETO_LEVELS)}" if sep else args.pareto)
    if hasattr(args, "quick"):
        change("--quick", args.quick, True, "--quick")
        changes.append("grids of about 100 poses, one repeat")
    if hasattr(args, "reduced"):
        change("--reduced", args.reduced, True, "--reduced")
    return changes


def announce(changes: list[str]) -> None:
    """One line on standard error: this is a smoke run, and what it changed."""
    if active():
        what = ", ".join(changes) if changes else "nothing to shrink"
        print(f"warning: {SMOKE_ENV}=1: a smoke run ({what}); its numbers are not results", file=sys.stderr, flush=True)

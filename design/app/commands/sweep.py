"""``sweep``: an N-D design sweep on Dask into a chunked, resumable Zarr store."""

from __future__ import annotations

import argparse
import math

from pardesign.app import smoke
from pardesign.app.common import (COUNTS_HELP, add_mechanism_argument, check_vary_against_set, check_work, default_counts, index_help,
                                  output_file, parse_sets, run_declaration)
from pardesign.errors import UsageError
from pardesign.viz.progress import progress_bar



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_argument(p)
    p.add_argument("--vary", action="append", required=True, metavar="NAME=LO:HI:N", help="design grid axis; repeatable")
    p.add_argument("--index", nargs="+", required=True, metavar="NAME", help=index_help("local indices (their workspace means)"))
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p.add_argument("--counts", type=int, default=None, help="workspace grid cells per coordinate " + COUNTS_HELP.format(n=20))
    p.add_argument("--workspace", action="append", metavar="COORD=LO:HI", help="task box (default: the prescribed workspace)")
    p.add_argument("--characteristic-length", type=float, default=None, metavar="L",
                   help="[m] homogenising length (default: the mechanism's)")
    p.add_argument("--chunk", type=int, default=1, help="designs of the first axis per task/chunk (default 1)")
    p.add_argument("--workers", type=int, default=2, help="local cluster workers (default 2)")
    p.add_argument("--threads", action="store_true", help="local cluster of threads in this process instead of processes")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="an existing dask.distributed scheduler")
    p.add_argument("--path", choices=["closed-form", "generic"], default=None,
                   help="index path (default: the closed form where it exists and agrees with the closure, else generic)")
    p.add_argument("--mode", default=None, metavar="SIGNATURE",
                   help="keep this assembly mode (as 'modes' lists them) instead of the base design's home's (generic path; "
                   "each design's home continued from the nearest one)")
    p.add_argument("--out", required=True, metavar="STORE.zarr", help="Zarr store (resumed if it holds the same sweep)")


def run(args: argparse.Namespace) -> int:
    from pardesign.analysis.maps import parse_vary
    from pardesign.synthesis.sweeps import run_sweep

    decl = run_declaration(args)
    vary = [parse_vary(v, decl) for v in args.vary]
    if args.counts is None:
        args.counts = default_counts(decl, 20)
    if not 2 <= args.counts <= 500:
        raise UsageError("--counts must be in 2..500")
    check_vary_against_set([n for n, _ in vary], parse_sets(args.set))
    check_work(decl, args.counts, math.prod(len(v) for _, v in vary))
    vary, args.counts = smoke.cap_axes(vary), smoke.cap_counts(args.counts)
    output_file(args.out, "--out", directory_store=True)
    summary = run_sweep(decl, vary, args.index, args.out, parse_sets(args.set), args.counts, args.chunk,
                        args.workers, args.scheduler, processes=not args.threads, progress=progress_bar, path=args.path,
                        mode=args.mode)
    failed = summary["failed_verification"]
    print(f"wrote {summary['store']}: {summary['chunks']} chunks, {summary['computed']} computed, "
          f"{summary['resumed_from']} already done; {summary['designs']} designs"
          + (f"; {failed} chunk{'s' if failed != 1 else ''} marked done failed verification (damaged, missing or "
             f"without a checksum) and {'were' if failed != 1 else 'was'} computed again" if failed else ""))
    return 0

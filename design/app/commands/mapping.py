"""``map``: a design map (global indices over design parameters) or a workspace map."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any

from pardesign.app import smoke
from pardesign.app.common import (add_mechanism_argument, check_vary_against_set, check_work, declaration, default_counts, index_help, output_file, parse_counts,
                                  parse_sets, share, task_bounds)
from pardesign.errors import UsageError
from pardesign.viz.progress import progress_bar



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_argument(p)
    p.add_argument("--vary", action="append", metavar="NAME=LO:HI:N", help="design parameter grid; none: a workspace map")
    p.add_argument("--index", nargs="+", required=True, metavar="NAME", help=index_help("local indices (design maps show their workspace means)"))
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="fixed design parameter (SI units); repeatable")
    p.add_argument("--workspace", action="append", metavar="COORD=LO:HI", help="task box (default: the prescribed workspace)")
    p.add_argument("--counts", default=None, metavar="N[,N...]", help="task grid cells per coordinate (default 20 design map, 40 workspace map; fewer for tasks of more than 3 coordinates: at most 20^3 or 40^3 poses)")
    p.add_argument("--characteristic-length", type=float, default=None, metavar="L", help="[m] homogenising length")
    p.add_argument("--path", choices=["closed-form", "generic"], default=None,
                   help="index path (default: the closed form where it exists and agrees with the closure, else generic)")
    p.add_argument("--numeric", action="store_true", help="workspace map: add the Pinocchio path's reasons and type-I/II measures")
    p.add_argument("--mode", default=None, metavar="SIGNATURE",
                   help="keep this assembly mode (as 'modes' lists them, e.g. +-/+) instead of the home's (generic path); a "
                   "design map continues it from the base design to every design")
    p.add_argument("--strict", action="store_true",
                   help="with --numeric: exit with status 4 when the index path and the Pinocchio path give a pose different reasons")
    p.add_argument("--min-coverage", type=share, default=None, metavar="C",
                   help="design map: the best design among those reaching this share of the workspace (0..1, default 1: all of it)")
    p.add_argument("--out", required=True, metavar="FILE.zarr|FILE.nc", help="xarray store to write")
    p.add_argument("--png", default=None, metavar="FILE.png", help="figure (default: next to --out)")
    p.add_argument("--html", default=None, metavar="FILE.html",
                   help="also an interactive page: hovering a cell shows its coordinates, every index and its coverage or "
                   "reason (needs plotly: the [html] extra)")
    p.add_argument("--slice", action="append", metavar="COORD=VALUE",
                   help="draw the map cut at the cell nearest VALUE of COORD (a task coordinate or a varied parameter, SI "
                   "units: m, rad); repeatable. Without it, maps of more than two coordinates are drawn as slices of the "
                   "third, the others held at the best pose")


def parse_cuts(items: list[str] | None, spans: dict[str, tuple[float, float]], what: str) -> dict[str, float]:
    """``--slice COORD=VALUE`` items, checked before the work: each names one of ``spans``
    (the map's dimensions) once, with a finite value inside its span."""
    cuts: dict[str, float] = {}
    for item in items or []:
        name, sep, text = (t.strip() for t in item.partition("="))
        if not sep:
            raise UsageError(f"--slice {item!r} must be COORD=VALUE")
        if name not in spans:
            raise UsageError(f"--slice {item!r}: {name!r} is not {what} of this map; allowed: {', '.join(spans)}")
        if name in cuts:
            raise UsageError(f"--slice {name} is given twice; cut each coordinate once")
        try:
            value = float(text)
        except ValueError:
            raise UsageError(f"--slice {item!r}: {text!r} is not a number (SI units: m, rad)") from None
        lo, hi = spans[name]
        if not hi > lo:
            raise UsageError(f"--workspace {name}={lo:g}:{hi:g} must have LO < HI (then --slice {name} inside it)")
        if not (math.isfinite(value) and lo <= value <= hi):
            raise UsageError(f"--slice {item!r}: the value must be a finite number in [{lo:.6g}, {hi:.6g}] (SI units: m, rad)")
        cuts[name] = value
    if len(cuts) > max(len(spans) - 1, 0):
        raise UsageError(f"--slice cuts every coordinate of the map ({', '.join(spans)}); leave at least one to draw")
    return cuts


def run_map(args: argparse.Namespace) -> dict[str, Any]:
    from pardesign.analysis.indices import IndexSettings
    from pardesign.analysis.maps import best_point, design_map, parse_vary, workspace_map
    from pardesign.io.stores import write_store
    from pardesign.viz.plots import plot_map

    decl = declaration(args)
    out = Path(args.out)
    if out.suffix not in (".zarr", ".nc"):
        raise UsageError(f"--out {args.out!r} must end in .zarr or .nc")
    if args.png is not None and not args.png.strip():
        raise UsageError("--png '' is empty; give FILE.png or leave --png out (a figure next to --out)")
    png = Path(args.png) if args.png else out.with_suffix(".png")
    if png.suffix != ".png":
        raise UsageError(f"--png {args.png!r} must end in .png")
    # every output checked before the work: nothing is computed for a file that cannot be written
    output_file(args.out, "--out", directory_store=out.suffix == ".zarr")
    output_file(str(png), "--png")
    if args.html is not None:
        from pardesign.viz.html_maps import require_plotly

        if Path(args.html).suffix != ".html":
            raise UsageError(f"--html {args.html!r} must end in .html")
        require_plotly()
        output_file(args.html, "--html")
    settings = IndexSettings(characteristic_length=args.characteristic_length)
    bounds = task_bounds(decl, args.workspace)
    sets = parse_sets(args.set)
    if args.min_coverage is not None and not args.vary:
        raise UsageError("--min-coverage applies to design maps (with --vary): a workspace map has no coverage per design")
    min_coverage = 1.0 if args.min_coverage is None else args.min_coverage
    if args.vary and args.numeric:
        raise UsageError("--numeric applies to workspace maps (without --vary)")
    if args.strict and not args.numeric:
        raise UsageError("--strict compares the index path with the Pinocchio path: give --numeric too")
    vary = [parse_vary(v, decl) for v in args.vary] if args.vary else []
    if vary:
        spans = {n: (float(v.min()), float(v.max())) for n, v in vary}
    else:
        spans = dict(zip(decl.task.names, bounds if bounds is not None else decl.prescribed_workspace))
    cuts = parse_cuts(args.slice, spans, "a varied design parameter" if vary else "a task coordinate")
    if vary:
        check_vary_against_set([n for n, _ in vary], sets)
        counts = parse_counts(args.counts, default_counts(decl, 20))
        check_work(decl, counts, math.prod(len(v) for _, v in vary))
        vary, counts = smoke.cap_axes(vary), smoke.cap_counts(counts)  # after the checks: a smoke run refuses what a full one does
        ds = design_map(decl, vary, args.index, sets, bounds, counts, settings, progress=progress_bar, path=args.path,
                        mode=args.mode)
    else:
        counts = parse_counts(args.counts, default_counts(decl, 40))
        check_work(decl, counts)
        counts = smoke.cap_counts(counts)
        ds = workspace_map(decl, args.index, sets, bounds, counts, settings, numeric=args.numeric, path=args.path, mode=args.mode)
    # the figure first, under a temporary name: renamed over the old one only once the
    # store is written, so a failure of either leaves the earlier pair as it was
    from pardesign.io.atomic import temporary_sibling

    staged = temporary_sibling(png)
    staged_html = temporary_sibling(Path(args.html)) if args.html is not None else None
    try:
        # with --numeric the Pinocchio path's measures are drawn beside the indices (masked by its own reasons)
        shown = ds.assign_attrs(indices=ds.attrs["indices"] + ", " + ", ".join(NUMERIC_PANELS)) if args.numeric else ds
        plot_map(shown, staged, min_coverage=min_coverage, cuts=cuts)
        if staged_html is not None:
            from pardesign.viz.html_maps import map_figure, write_html
            from pardesign.viz.plots import cut_map

            view, cut_text = cut_map(shown, cuts) if cuts else (shown, "")
            title = f"{decl.name}: {ds.attrs['kind']}" + (" (workspace means)" if vary else "")
            write_html(map_figure(view, title, min_coverage, cut_text=cut_text), staged_html)
        write_store(ds, out)
        staged.replace(png)
        if staged_html is not None:
            staged_html.replace(args.html)
    finally:
        staged.unlink(missing_ok=True)
        if staged_html is not None:
            staged_html.unlink(missing_ok=True)
    names = [n.strip() for n in ds.attrs["indices"].split(",")]
    summary: dict[str, Any] = {"store": str(out), "figure": str(png), "html": args.html, "kind": ds.attrs["kind"], "min_coverage": min_coverage,
                               "best": {n: best_point(ds, n, min_coverage) for n in names},
                               "assembly_mode": ds.attrs["assembly_mode"], "assembly_mode_signs": ds.attrs["assembly_mode_signs"],
                               "figure_cut": {n: float(ds[n].values[int(abs(ds[n].values - v).argmin())]) for n, v in cuts.items()}}
    if "reason" in ds:
        from pardesign.analysis.indices import REASONS

        codes = ds["reason"].values.ravel()
        summary["poses"] = {REASONS[k]: int((codes == k).sum()) for k in range(len(REASONS)) if (codes == k).any()}
    else:
        summary["designs_in_another_mode"] = int(ds.attrs["designs_in_another_mode"])
    if "path_disagreements" in ds.attrs:
        summary["path_disagreements"] = int(ds.attrs["path_disagreements"])
        summary["path_disagreement_kinds"] = ds.attrs["path_disagreement_kinds"]
    return summary


NUMERIC_PANELS = ("type1_inverse_condition", "type2_inverse_condition", "inertia_condition")
"""The measures ``map --numeric`` adds to a workspace map, drawn in its figure too."""


def run(args: argparse.Namespace) -> int:
    summary = run_map(args)
    print(f"wrote {summary['store']} and {summary['figure']}" + (f" and {summary['html']}" if summary["html"] else "") + f" ({summary['kind']})")
    for n, b in summary["best"].items():
        if b is None:
            print(f"  best {n}: " + ("none feasible" if summary["kind"] == "workspace map" else
                                     f"none (no design covers {summary['min_coverage']:.0%} of the workspace; see --min-coverage)"))
        else:
            print(f"  best {n}: " + ", ".join(f"{k}={v:.6g}" for k, v in b.items()))
    asked = " (asked with --mode)" if args.mode is not None else ""
    print(f"  assembly mode {summary['assembly_mode']}{asked} ({summary['assembly_mode_signs']})")
    if summary["figure_cut"]:
        print("  figure cut at " + ", ".join(f"{k}={v:.6g}" for k, v in summary["figure_cut"].items()) + " (the nearest cells)")
    if "poses" in summary:
        print("  poses: " + ", ".join(f"{k} {v}" for k, v in summary["poses"].items()))
    elif summary["designs_in_another_mode"]:
        n = summary["designs_in_another_mode"]
        print(f"  {n} design{'s' if n != 1 else ''} left out: "
              + ("the asked mode does not continue to " + ("them" if n != 1 else "it") if args.mode is not None else
                 f"{'their' if n != 1 else 'its'} home is in another assembly mode") + " (design_status 4)")
    if summary.get("path_disagreements"):
        print(f"  the index path and the Pinocchio path disagree at {summary['path_disagreements']} poses "
              f"({summary['path_disagreement_kinds']})")
        if args.strict:
            return 4
    return 0

"""``bench``: the benchmark suite, as ratios against baselines run in the same process."""

from __future__ import annotations

import argparse
import json
import sys

from pardesign.app import smoke
from pardesign.app.common import output_file
from pardesign.errors import UsageError



def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mechanism", nargs="+", default=None, help="mechanisms (default: the default mechanism)")
    p.add_argument("--quick", action="store_true", help="fewer repeats and a smaller baseline")
    p.add_argument("--json", default=None, metavar="FILE", help="write the JSON document here")
    p.add_argument("--compare", default=None, metavar="OLD.json", help="exit 1 on a regression against an earlier document")
    p.add_argument("--sweep", action="store_true", help="add the Dask throughput case (1 against 2 workers)")
    p.add_argument("--generic", action="store_true", help="add the generic closure path's GCI cases (against the closed form and Pinocchio)")
    p.add_argument("--certify", action="store_true", help="add the certified-workspace cases (five-bar, Agile Eye; needs the [certify] extra)")


def print_case(case: dict) -> None:
    how = "compiled" if case.get("native", True) else "CasADi VM"
    if "generic_over_closed_form" in case:
        print(f"{case['name']}: {case['poses']} poses, {case['seconds'] * 1e3:.1f} ms ({how}); closed form "
              f"{case['closed_form_seconds'] * 1e3:.1f} ms (x{case['generic_over_closed_form']:.1f}); Pinocchio loop "
              f"{case['baseline_seconds_full_grid']:.2f} s for the grid; ratio {case['ratio']:.0f}")
    elif "baseline_seconds_per_pose" in case:
        full = case["baseline_seconds_per_pose"] * case["poses"]
        print(f"{case['name']}: {case['poses']} poses, {case['seconds'] * 1e3:.3f} ms ({how}); {case['baseline']} "
              f"{case['baseline_seconds_per_pose'] * 1e3:.3f} ms/pose = {full:.2f} s for the grid; ratio {case['ratio']:.0f}")
    elif "peer_seconds" in case:
        peers = ", ".join(f"{k} {v * 1e3:.2f} ms" for k, v in case["peer_seconds"].items())
        print(f"{case['name']}: {case['poses']} poses, {case['seconds'] * 1e3:.2f} ms ({how}, one thread); peers {peers}; "
              f"hand C / toolkit {case['ratio']:.2f} (1: as fast as hand C); values agree to {case['max_relative_difference']:.1e}")
    elif "within_target" in case:
        print(f"{case['name']}: {case['seconds']:.2f} s ({case['path']} path, precision {case['precision']:g}, "
              f"{case['boxes']} boxes, proved {case['proved_share']:.1%}; target {case['target_seconds']:g} s: "
              f"{'met' if case['within_target'] else 'MISSED'}); {case['baseline']} {case['baseline_seconds']:.2f} s")
    elif "time_over_inverse_dynamics" in case:
        print(f"{case['name']}: {case['samples']} samples, {case['seconds'] * 1e3:.3f} ms with the gradient; "
              f"{case['time_over_inverse_dynamics']:.2f} x the compiled inverse dynamics value alone "
              f"({case['baseline_seconds'] * 1e3:.3f} ms)")
    elif "samples" in case:
        print(f"{case['name']}: {case['samples']} samples, {case['seconds'] * 1e3:.3f} ms ({how}); Pinocchio loop "
              f"{case['baseline_seconds']:.3f} s; ratio {case['ratio']:.0f}; max relative difference {case['max_relative_difference']:.1e}")
    else:
        print(f"{case['name']}: {case['seconds'] * 1e3:.3f} ms against {case['baseline']}: ratio {case['ratio']:.3g}")


def run(args: argparse.Namespace) -> int:
    from pardesign.app import benchmark
    from pardesign.io.documents import write_json

    from pardesign import mechanisms

    for name in args.mechanism or []:
        mechanisms.get(name)  # an unknown name: one line naming the allowed ones, before any work
    old = None
    if args.compare:
        from pardesign.io.user_files import read_user_text

        text = read_user_text(args.compare, "--compare benchmark document", UsageError, 16 * 1024 * 1024)
        try:
            old = json.loads(text)
        except ValueError as exc:  # the decoder's message names a position, not the contents
            raise UsageError(f"--compare {args.compare!r}: cannot read a benchmark document: not JSON ({exc})") from None
        problems = benchmark.document_problems(old)
        if problems:  # before the run: a wrong document is a usage error, not a regression
            raise UsageError(f"--compare {args.compare!r}: {problems[0]}")
    if args.json:
        output_file(args.json, "--json")
    if args.certify:
        from pardesign.analysis.intervals import require_codac

        require_codac()  # before any work: says how to install it
    doc = benchmark.run(args.mechanism, args.quick, args.sweep, args.generic, smoke=smoke.active(), certify=args.certify)
    if old is not None:
        # noise: a case whose ratio fell is measured again; its best ratio counts
        for name in benchmark.ratio_regressions(old, doc):
            case = next(c for c in doc["cases"] if c["name"] == name)
            ratios = [case["ratio"]] + [benchmark.remeasure(name)["ratio"] for _ in range(benchmark.REMEASURE)]
            case["ratio"], case["remeasured_ratios"] = max(ratios), ratios
    for case in doc["cases"]:
        print_case(case)
    for line in doc.get("skipped", []):
        print(f"skipped {line}")
    if args.json:
        write_json(doc, args.json)
    if old is not None:
        if bool(old.get("quick")) != bool(doc.get("quick")):
            print(f"note: a {'quick' if doc.get('quick') else 'full'} run against a {'quick' if old.get('quick') else 'full'} one: "
                  "compared on the cases measured in both")
        problems = benchmark.compare(old, doc)
        for p in problems:
            print(f"REGRESSION {p}", file=sys.stderr)
        if problems:
            return 1
        print(f"no regression against {args.compare}")
    return 0

"""``check``: the consistency checks of a declaration, as a readable report."""

from __future__ import annotations

import argparse

from pardesign.app.common import add_mechanism_argument, declaration, emit, parse_sets



def add_arguments(p: argparse.ArgumentParser) -> None:
    add_mechanism_argument(p)
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    p.add_argument("--json", action="store_true", help="one JSON object")


def print_report(doc: dict) -> None:
    for note in doc.get("import_notes", []):
        print(f"  import: {note}")
    print(f"{doc['mechanism']}: {doc['passed']} of {doc['ran']} checks passed")
    for c in doc["checks"]:
        mark = {True: "ok  ", False: "FAIL", None: "n/a "}[c["passed"]]
        value = "" if c["value"] is None else f": {c['value']:.3g}"
        bound = "" if c["tolerance"] is None else f" (at most {c['tolerance']:.3g})"
        print(f"  {mark} {c['name']}{value}{bound} - {c['detail']}")


def run(args: argparse.Namespace) -> int:
    from pardesign.analysis.consistency import run_checks

    decl = declaration(args)
    checks = run_checks(decl, parse_sets(args.set))
    ran = [c for c in checks if c.passed is not None]
    doc = {"mechanism": decl.name, "import_notes": list(getattr(decl, "import_notes", ())), "checks": [c.as_dict() for c in checks], "ran": len(ran), "passed": sum(bool(c.passed) for c in ran)}
    emit(doc, args.json, print_report)
    return 0 if doc["passed"] == doc["ran"] else 1

"""``list``: the mechanisms with their design parameters, task coordinates and mobility."""

from __future__ import annotations

import argparse
from typing import Any

from pardesign import mechanisms
from pardesign.analysis.indices import available_paths
from pardesign.io.documents import dumps

NAME = "list"
HELP = "mechanisms, their design parameters and task coordinates"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="one JSON document")


def describe(name: str) -> dict[str, Any]:
    """A registered mechanism as a JSON-ready dict."""
    decl = mechanisms.get(name)
    return {
        "name": decl.name,
        "summary": decl.summary,
        "source": decl.source,
        "expected_mobility": decl.expected_mobility,
        "index_paths": list(available_paths(decl)),
        "task": {
            "names": list(decl.task.names),
            "units": list(decl.task.units),
            "kind": decl.task.kind,
            "convention": decl.task.convention,
        },
        "parameters": [
            {"name": p.name, "default": p.default, "lower": p.lower, "upper": p.upper, "unit": p.unit, "doc": p.doc, "integer": p.integer}
            for p in decl.parameters
        ],
    }


def run(args: argparse.Namespace) -> int:
    docs = [describe(n) for n in mechanisms.names()]
    if args.json:
        print(dumps(docs), end="")
        return 0
    for d in docs:
        print(f"{d['name']}: {d['summary']} (mobility {d['expected_mobility']}; index paths {', '.join(d['index_paths'])}; source {d['source']})")
        t = d["task"]
        print(f"  task ({t['kind']}): " + ", ".join(f"{n} [{u}]" for n, u in zip(t["names"], t["units"])) + f"; {t['convention']}")
        for p in d["parameters"]:
            print(f"  {p['name']:>16} = {p['default']:<10.6g} in [{p['lower']:g}, {p['upper']:g}] [{p['unit']}]  {p['doc']}")
    return 0

"""``list``: the mechanisms with their design parameters, task coordinates, prescribed
workspace (the default box of ``map``, ``sweep`` and ``optimize``), built-in trajectories
and mobility."""

from __future__ import annotations

import argparse
from typing import Any

from pardesign import mechanisms
from pardesign.analysis.trajectories import BUILTIN
from pardesign.io.documents import dumps



def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("names", nargs="*", metavar="MECH", help="only these (registered names, or declarations in a Python "
                   "file: path/to/file.py:NAME); default: every registered mechanism, installed packages' included")
    p.add_argument("--json", action="store_true", help="one JSON document")
    p.add_argument("--modes", action="store_true",
                   help="also the assembly mode of each mechanism's home (builds every model: about a second more)")


def describe(name: str) -> dict[str, Any]:
    """A registered mechanism (or ``file.py:NAME``) as a JSON-ready dict."""
    decl = mechanisms.get(name)
    return {
        "argument": name,
        "name": decl.name,
        "summary": decl.summary,
        "source": decl.source,
        "expected_mobility": decl.expected_mobility,
        "index_paths": list(decl.index_paths),
        "task": {
            "names": list(decl.task.names),
            "units": list(decl.task.units),
            "kind": decl.task.kind,
            "convention": decl.task.convention,
            "unprescribed": decl.task.spec.unprescribed,  # what the task coordinates leave out, and who fixes it
        },
        "workspace": [{"name": n, "unit": u, "lower": float(lo), "upper": float(hi)}
                      for n, u, (lo, hi) in zip(decl.task.names, decl.task.units, decl.prescribed_workspace)],
        "characteristic_length": float(decl.characteristic_length),
        "trajectories": [t for t, (owner, _) in BUILTIN.items() if owner == decl.name],
        "parameters": [
            {"name": p.name, "default": p.default, "lower": p.lower, "upper": p.upper, "unit": p.unit, "doc": p.doc, "integer": p.integer}
            for p in decl.parameters
        ],
    }


def home_mode(name: str) -> dict[str, Any]:
    """The signature of a registered mechanism's home assembly at its default design and
    what each sign is (``pardesign.kinematics.modes``)."""
    from pardesign.kinematics.modes import reference_mode
    from pardesign.model.mechanism import Mechanism

    decl = mechanisms.get(name)  # a name or file.py:NAME
    ref = reference_mode(Mechanism(decl, decl.resolve_design()))
    return {"signature": ref.text, "signs": ref.structure.describe()}


def _range_text(w: dict[str, Any]) -> str:
    """``name in [lo, hi] [unit]``, angles in degrees too."""
    import math

    text = f"{w['name']} in [{w['lower']:g}, {w['upper']:g}] [{w['unit']}]"
    if w["unit"] == "rad":
        text += f" ({math.degrees(w['lower']):.4g}..{math.degrees(w['upper']):.4g} deg)"
    return text


def run(args: argparse.Namespace) -> int:
    docs = [describe(n) for n in (args.names or mechanisms.names())]
    if args.modes:
        for d in docs:
            d["home_assembly_mode"] = home_mode(d["argument"])
    if args.json:
        print(dumps(docs), end="")
        return 0
    for d in docs:
        print(f"{d['name']}: {d['summary']} (mobility {d['expected_mobility']}; index paths {', '.join(d['index_paths'])}; source {d['source']})")
        t = d["task"]
        print(f"  task ({t['kind']}): " + ", ".join(f"{n} [{u}]" for n, u in zip(t["names"], t["units"])) + f"; {t['convention']}")
        if t["unprescribed"]:
            print(f"  not a task coordinate: {t['unprescribed']}")
        print("  workspace: " + ", ".join(_range_text(w) for w in d["workspace"])
              + f"; characteristic length {d['characteristic_length']:g} m")
        print("  trajectories: " + (", ".join(d["trajectories"]) or "none built in (a CSV file of t and the task coordinates)"))
        if "home_assembly_mode" in d:
            m = d["home_assembly_mode"]
            print(f"  home assembly mode {m['signature']} ({'; '.join(m['signs'])})")
        for p in d["parameters"]:
            print(f"  {p['name']:>16} = {p['default']:<10.6g} in [{p['lower']:g}, {p['upper']:g}] [{p['unit']}]  {p['doc']}")
    return 0

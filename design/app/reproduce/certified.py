"""Certified workspaces (``certify``) on both paths.

A task of ``reproduce`` (``pardesign.app.reproduce``): the ankle's box whose type-II curve
passes between the points of a 10 x 10 map (closed form), the five-bar's prescribed
workspace and a box its type-II curve crosses (generic path), each a paving figure and its
summary in ``certify.json``. Needs the ``[certify]`` extra (codac); without it the task
is skipped and its summary says how to install it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from pardesign import mechanisms
from pardesign.errors import IndexSetupError
from pardesign.io.documents import write_json

KEYS = ("path", "box", "precision", "boxes", "volume_shares", "violated_by", "undecided_by", "bounds_proved", "evaluations", "seconds")


def ankle_crossing() -> float:
    """theta_y [rad] where the ankle's det(dqa/dx) changes sign at theta_x = 0 (bisection
    of the closed form's numeric value)."""
    from pardesign.analysis.certify import BoxTest
    from pardesign.analysis.indices import IndexSettings

    decl = mechanisms.get("ankle_uprs")
    test = BoxTest(decl, decl.resolve_design(), 0.0, IndexSettings().with_length(decl))

    def det(ty: float) -> float:
        return float(test.numeric([0.0, ty], test.p)[2])

    lo, hi = -1.5, -1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.sign(det(mid)) == np.sign(det(lo)) else (lo, mid)
    return 0.5 * (lo + hi)


def certified(out: Path, reduced: bool = False) -> dict[str, Any]:
    """The pavings of the module docstring: ``certify_*.png`` and ``certify.json``."""
    from pardesign.analysis.intervals import require_codac

    try:
        require_codac()
    except IndexSetupError as exc:
        skipped: dict[str, Any] = {"skipped": str(exc)}
        write_json(skipped, out / "certify.json")
        return skipped
    from pardesign.analysis.certify import certify
    from pardesign.viz.paving_plot import plot_paving

    t = ankle_crossing()
    cases = {
        "ankle_hidden_singularity": ("ankle_uprs", [(-0.2, 0.2), (t - 0.0125, t + 0.4875)], 0.02 if reduced else 0.01),
        "fivebar": ("fivebar", None, 0.05 if reduced else 0.01),
        "fivebar_type2": ("fivebar", [(-0.05, 0.05), (0.12, 0.2)], 0.04 if reduced else 0.02),
    }
    summary: dict[str, Any] = {"ankle_type2_crossing_at_theta_x_0": t}
    for key, (name, box, precision) in cases.items():
        paving = certify(mechanisms.get(name), None, box, precision=precision)
        plot_paving(paving, out / f"certify_{key}.png")
        s = paving.summary()
        summary[key] = {"mechanism": name, **{k: s[k] for k in KEYS if k in s}}
    write_json(summary, out / "certify.json")
    return summary

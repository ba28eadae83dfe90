"""``optimize --certify``: the optimum certified over the problem's whole workspace
(``pardesign.analysis.certify``: every sub-box proved, on the problem's index path, with
its stroke margin), and, where it is not, the certified design nearest to it on the
straight segment from the optimum to the base design (the declared design, its varied
parameters clipped into their bounds), found by bisection of the segment.

A design is **certified** when every box of its paving is proved: reachable, inside its
strokes (and, on the generic path, every joint limit) by the margin, in the home's
assembly mode and away from singularities (``inv_kappa`` at least the maps' tolerance) at
every pose of the workspace, not only at grid points. The user's index constraints are
not part of the certificate; the design found is evaluated on the problem's grid for them
and for the objective, and the report says whether it meets them.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from pardesign.analysis.certify import MAX_BOXES, PROVED, UNDECIDED, VIOLATED, certify
from pardesign.synthesis.problem import Problem, Result

BISECTIONS = 6
"""Bisections of the segment from the optimum to the base design: the certified design
found is within 1/64 of the segment of the nearest one along it."""


def _certificate(problem: Problem, design: Mapping[str, float], precision: float, max_boxes: int) -> dict[str, Any]:
    paving = certify(problem.declaration, design, None, problem.stroke_margin, precision, problem.settings,
                     max_boxes, problem.path)
    s = paving.summary()
    boxes = s["boxes"]
    return {"certified": boxes[VIOLATED] == 0 and boxes[UNDECIDED] == 0 and boxes[PROVED] > 0,
            "volume_shares": s["volume_shares"], "boxes": boxes, "violated_by": s["violated_by"],
            "undecided_by": s["undecided_by"], "bounds_proved": s["bounds_proved"], "seconds": s["seconds"]}


def _on_segment(problem: Problem, start: Mapping[str, float], end: Mapping[str, float], t: float) -> dict[str, float]:
    design = dict(start)
    for name, _, _ in problem.vary:
        design[name] = float(start[name] + t * (end[name] - start[name]))
    return design


def certify_optimum(problem: Problem, result: Result, precision: float = 0.02, max_boxes: int = MAX_BOXES,
                    report: Any = None) -> dict[str, Any]:
    """The certificate of ``result``'s design and, if it is not certified, the certified
    design nearest to it toward the base design (module docstring), as a JSON-ready dict."""
    say = report or (lambda line: None)
    path = problem.path or "closed-form"
    optimum = dict(result.design)
    say(f"certifying the optimum over the workspace ({path} path, precision {precision:g})")
    first = _certificate(problem, optimum, precision, max_boxes)
    doc: dict[str, Any] = {"path": path, "precision": precision, "optimum": first, "optimum_certified": first["certified"]}
    if first["certified"]:
        doc["design"] = optimum
        return doc
    base = dict(problem.base_design)
    for name, lo, hi in problem.vary:
        base[name] = float(np.clip(base[name], lo, hi))
    say("the optimum is not certified; certifying the base design")
    far = _certificate(problem, base, precision, max_boxes)
    if not far["certified"]:
        doc.update(design=None, base_design=base, base=far,
                   message="no certified design was found: neither the optimum nor the base design is certified")
        return doc
    lo, hi, found = 0.0, 1.0, far
    for _ in range(BISECTIONS):
        mid = 0.5 * (lo + hi)
        say(f"certifying the design at {mid:.3f} of the way from the optimum to the base design")
        c = _certificate(problem, _on_segment(problem, optimum, base, mid), precision, max_boxes)
        if c["certified"]:
            hi, found = mid, c
        else:
            lo = mid
    design = _on_segment(problem, optimum, base, hi)
    from pardesign.synthesis.grid_functions import grid_functions

    functions = grid_functions(problem)
    zv = functions.box.unit(design)
    mins, _, violated = functions.assess(zv)
    doc.update(design=design, fraction_of_segment=hi, certificate=found, base_design=base,
               objective=float(functions.mean(zv)) if problem.trajectory_objective is None else None,
               meets_constraints=not violated, violated=violated,
               message=f"the optimum is not certified; the certified design nearest to it on the segment to the base "
                       f"design is {hi:.3f} of the way")
    return doc

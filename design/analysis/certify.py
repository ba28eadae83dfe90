"""Certified workspace of one design: a paving of the task box into sub-boxes, each proved,
violated or undecided over every pose in it, not at sample points (interval analysis).

On the closed-form path every property a map checks at a pose is an expression of the pose
and the design that the index path compiles; ``pardesign.analysis.intervals`` evaluates
the same expressions over a box, giving intervals that contain their values at every pose
of it. A box is

- **proved** when at every pose of it: the closed form's square-root arguments are
  positive (reachable; the arguments' smallest lower bound is reported), every actuated
  coordinate lies inside its stroke by ``margin``, ``det(dqa/dx)`` keeps the sign it has
  at the design's home (the home's assembly mode, and no type-II singularity: the
  smallest ``|det|`` is the bound proved) and ``inv_kappa`` is at least the singular
  tolerance of the maps (no type-I singularity by the maps' own measure);
- **violated** when one property fails at every pose of it (named: ``unreachable``,
  ``stroke J``, ``other assembly mode``, ``singular``);
- **undecided** otherwise, once bisection (along its widest side relative to the box)
  has brought it to ``precision`` of the box's sides, or the work bound is reached.

Volumes are shares of the box in task coordinates (Lebesgue measure of the coordinates).
The generic path (closure equations as contractors) is not covered yet: a mechanism
without a closed form is refused by name.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.analysis.indices import IndexSettings, available_paths, index_model
from pardesign.analysis.intervals import IntervalFunction, require_codac, rounding_for_codac
from pardesign.analysis.workspace import box_grid
from pardesign.errors import IndexSetupError, WorkspaceError
from pardesign.model.declaration import MechanismDeclaration, require_declaration

PROVED, VIOLATED, UNDECIDED = "proved", "violated", "undecided"
MAX_BOXES = 20_000
"""Boxes evaluated by default at most in one certification (the bound of its work, about
two minutes for a three-coordinate task): what is still open then stays undecided, and the
summary says so."""
MAX_MARGIN = 1000.0
"""Largest stroke margin [m or rad] accepted."""


@dataclass
class Paving:
    """The certificate of one design over a task box."""

    mechanism: str
    design: dict[str, float]
    names: tuple[str, ...]
    units: tuple[str, ...]
    bounds: tuple[tuple[float, float], ...]
    margin: float
    precision: float
    lows: np.ndarray  # boxes x dim
    highs: np.ndarray
    status: list[str]
    reasons: list[str]  # violated: the property; undecided: what stayed open
    bounds_proved: dict[str, float | None]
    evaluations: int
    seconds: float
    work_bound_reached: bool
    notes: list[str] = field(default_factory=list)

    def shares(self) -> dict[str, float]:
        """The share of the box's volume in each class."""
        widths = np.array([hi - lo for lo, hi in self.bounds])
        vol = np.prod((self.highs - self.lows) / widths, axis=1)
        return {s: float(vol[[k for k, v in enumerate(self.status) if v == s]].sum()) for s in (PROVED, VIOLATED, UNDECIDED)}

    def summary(self) -> dict[str, Any]:
        """A JSON-ready summary (no per-box data)."""
        counts = {s: self.status.count(s) for s in (PROVED, VIOLATED, UNDECIDED)}
        widths = np.array([hi - lo for lo, hi in self.bounds])
        undecided = [k for k, s in enumerate(self.status) if s == UNDECIDED]
        smallest = float(np.min(np.max((self.highs[undecided] - self.lows[undecided]) / widths, axis=1))) if undecided else None
        violated: dict[str, int] = {}
        for s, r in zip(self.status, self.reasons):
            if s == VIOLATED:
                violated[r] = violated.get(r, 0) + 1
        return {"mechanism": self.mechanism, "design": self.design,
                "box": {n: list(b) for n, b in zip(self.names, self.bounds)},
                "units": dict(zip(self.names, self.units)), "margin": self.margin, "precision": self.precision,
                "boxes": counts, "volume_shares": self.shares(), "violated_by": violated,
                "bounds_proved": self.bounds_proved, "smallest_undecided_box": smallest,
                "evaluations": self.evaluations, "seconds": self.seconds,
                "work_bound_reached": self.work_bound_reached, "notes": self.notes}


class BoxTest:
    """The properties of the module docstring over one box, from one interval evaluation."""

    def __init__(self, declaration: MechanismDeclaration, design: Mapping[str, float], margin: float,
                 settings: IndexSettings):
        model = index_model(declaration, design, settings, "closed-form")
        self.actuated = [j for j in model.actuated if not j.turns_fully]
        index = [model.actuated.index(j) for j in self.actuated]
        det = model.branch_determinant
        if det is None:
            raise IndexSetupError(f"certify needs as many actuators as task coordinates; {declaration.name} has "
                                  f"{len(model.actuated)} for {model.n}")
        lower = [ca.SX(j.lower) for j in self.actuated]
        upper = [ca.SX(j.upper) for j in self.actuated]
        if model.n > 3:
            raise IndexSetupError(f"certify covers tasks of up to three coordinates; {declaration.name}'s has {model.n}")
        inv_kappa = model.local("inv_kappa")
        # a sharper lower bound of inv_kappa = sigma_min/sigma_max of the homogenised inverse
        # Jacobian K: sigma_min >= |det K| / sigma_max^(n-1) and sigma_max <= |K|_F, so
        # inv_kappa >= |det K| / |K|_F^n (the natural extension of the singular values widens fast)
        K = model.K
        outs = [ca.vertcat(*[model.qa[i] for i in index]) if index else ca.SX(0, 1),
                ca.vertcat(*model.roots) if model.roots else ca.SX(0, 1),
                det, inv_kappa, ca.vertcat(*lower) if lower else ca.SX(0, 1), ca.vertcat(*upper) if upper else ca.SX(0, 1),
                ca.det(K), ca.vec(K)]
        self.n = model.n
        f = ca.Function("certify_box", [model.x, model.p], outs)
        self.numeric = f
        self.intervals = IntervalFunction(f)
        self.p = [float(v) for v in np.asarray(model.parameter_vector(design)).ravel()]
        home = np.asarray(declaration.home_pose(design), dtype=float)
        self.home_sign = float(np.sign(float(f(home, self.p)[2])))
        if self.home_sign == 0:
            raise IndexSetupError(f"{declaration.name}: the home pose is type-II singular (det(dqa/dx) = 0): no assembly mode to keep")
        self.margin = margin
        self.tolerance = settings.singular_tolerance

    def __call__(self, lows: np.ndarray, highs: np.ndarray) -> tuple[str, str, dict[str, float]]:
        """``(status, reason, bounds)`` of the box (``bounds``: what it proves, if proved)."""
        with rounding_for_codac():  # outward bounds need upward rounding; the caller's mode is put back
            return self._test(lows, highs)

    def _test(self, lows: np.ndarray, highs: np.ndarray) -> tuple[str, str, dict[str, float]]:
        I = self.intervals.codac.Interval
        qa, roots, det, ik, lower, upper, det_K, K = self.intervals([I(float(a), float(b)) for a, b in zip(lows, highs)], self.p)
        frobenius = float(np.sqrt(sum(k.mag() ** 2 for k in K)))
        ik_lower = max(ik[0].lb(), det_K[0].mig() / frobenius ** self.n if frobenius > 0 else 0.0)
        # violated: a property fails at every pose
        for r in roots:
            if r.ub() <= 0:
                return VIOLATED, "unreachable", {}
        for j, q, lo, hi in zip(self.actuated, qa, lower, upper):
            if q.ub() < lo.lb() + self.margin or q.lb() > hi.ub() - self.margin:
                return VIOLATED, f"stroke {j.name}", {}
        d = det[0]
        if (d.ub() < 0 and self.home_sign > 0) or (d.lb() > 0 and self.home_sign < 0):
            return VIOLATED, "other assembly mode", {}
        if ik[0].ub() < self.tolerance:
            return VIOLATED, "singular", {}
        # proved: every property holds at every pose
        open_: list[str] = []
        if not all(r.lb() > 0 for r in roots):
            open_.append("reach")
        if not all(q.lb() >= lo.ub() + self.margin and q.ub() <= hi.lb() - self.margin
                   for q, lo, hi in zip(qa, lower, upper)):
            open_.append("strokes")
        if not (d.lb() > 0 if self.home_sign > 0 else d.ub() < 0):
            open_.append("assembly mode (det(dqa/dx) may vanish)")
        if not ik_lower >= self.tolerance:
            open_.append("inv_kappa")
        if open_:
            return UNDECIDED, ", ".join(open_), {}
        stroke_margin = min((min(q.lb() - lo.ub(), hi.lb() - q.ub()) for q, lo, hi in zip(qa, lower, upper)), default=np.inf)
        return PROVED, "", {"min_abs_det": min(abs(d.lb()), abs(d.ub())), "min_root": min((r.lb() for r in roots), default=np.inf),
                            "min_inv_kappa": ik_lower, "min_stroke_margin": stroke_margin}


def _keep(lows: list, highs: list, status: list, reasons: list, lo: np.ndarray, hi: np.ndarray, s: str, why: str) -> None:
    lows.append(lo)
    highs.append(hi)
    status.append(s)
    reasons.append(why)


def certify(declaration: MechanismDeclaration, design: Mapping[str, Any] | None = None,
            bounds: Sequence[tuple[float, float]] | None = None, margin: float = 0.0, precision: float = 0.01,
            settings: IndexSettings | None = None, max_boxes: int = MAX_BOXES) -> Paving:
    """The certificate of ``design`` over ``bounds`` (default: the prescribed workspace):
    the paving of the module docstring, to ``precision`` (a share of each side, in
    (0, 0.5]), with the strokes kept ``margin`` [m or rad] inside."""
    require_codac()
    declaration = require_declaration(declaration, "certify")
    if "closed-form" not in available_paths(declaration):
        raise IndexSetupError(f"certify covers the closed-form path; {declaration.name} has the generic path only "
                              "(the closure equations as contractors are not written yet)")
    if not (isinstance(precision, (int, float)) and 0 < precision <= 0.5):
        raise WorkspaceError(f"precision {precision!r} must be a share of the box's sides in (0, 0.5]")
    if not (isinstance(margin, (int, float)) and np.isfinite(margin) and 0 <= margin <= MAX_MARGIN):
        raise WorkspaceError(f"margin {margin!r} must be a number in 0..{MAX_MARGIN:g} [m or rad]")
    if not (isinstance(max_boxes, int) and max_boxes >= 1):
        raise WorkspaceError(f"max_boxes {max_boxes!r} must be a positive integer")
    settings = (settings or IndexSettings()).with_length(declaration)
    design = declaration.resolve_design(design)
    grid = box_grid(declaration, bounds, 1, design)  # the box checked as every map checks it
    box = tuple((float(lo), float(hi)) for lo, hi in grid.bounds)
    widths = np.array([hi - lo for lo, hi in box])
    test = BoxTest(declaration, design, float(margin), settings)
    started = time.perf_counter()
    queue = deque([(np.array([lo for lo, _ in box]), np.array([hi for _, hi in box]))])
    lows: list[np.ndarray] = []
    highs: list[np.ndarray] = []
    status: list[str] = []
    reasons: list[str] = []
    proved: dict[str, float] = {}
    evaluations = 0
    while queue:
        lo, hi = queue.popleft()
        if evaluations >= max_boxes:
            _keep(lows, highs, status, reasons, lo, hi, UNDECIDED, "work bound reached")
            continue
        evaluations += 1
        s, why, found = test(lo, hi)
        relative = (hi - lo) / widths
        if s == UNDECIDED and relative.max() > precision:
            k = int(np.argmax(relative))
            mid = 0.5 * (lo[k] + hi[k])
            left_hi, right_lo = hi.copy(), lo.copy()
            left_hi[k], right_lo[k] = mid, mid
            queue.append((lo, left_hi))
            queue.append((right_lo, hi))
            continue
        _keep(lows, highs, status, reasons, lo, hi, s, why)
        for key, value in found.items():
            proved[key] = min(proved.get(key, np.inf), float(value))
    notes = ["volumes are shares of the box in task coordinates",
             "proved: reachable, strokes inside by the margin, det(dqa/dx) of the home's sign, inv_kappa >= "
             f"{settings.singular_tolerance:g}, at every pose of the box"]
    return Paving(declaration.name, dict(design), tuple(grid.names), tuple(grid.units), box, float(margin), float(precision),
                  np.array(lows), np.array(highs), status, reasons,
                  {k: (v if np.isfinite(v) else None) for k, v in proved.items()}, evaluations,
                  time.perf_counter() - started, any(r == "work bound reached" for r in reasons), notes)

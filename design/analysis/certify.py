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

``inv_kappa``'s lower bound over a box is the larger of its natural interval extension and
``|det K| / sqrt(det M tr(M^-1 K^T K)^n)`` (``K = D dqa/dx``, ``M`` the task metric): with
``nu`` the eigenvalues of ``M^-1 K^T K``, ``inv_kappa^2 = nu_min / nu_max >= prod nu / nu_max^n``
and ``nu_max <= tr`` (``certify_closure.inv_kappa_lower_bound``, shared by both paths).

Volumes are shares of the box in task coordinates (Lebesgue measure of the coordinates).
Mechanisms without a closed form (and ``path="generic"``) are certified on the closure
equations themselves: ``pardesign.analysis.certify_closure``.
"""

from __future__ import annotations

import math
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np

from pardesign.analysis.indices import IndexSettings, available_paths, index_model
from pardesign.analysis.certify_closure import (ClosureBoxTest, Verdict, interval_det_sign, inv_kappa_inverse_bound,
                                                inv_kappa_lower_bound)
from pardesign.analysis.intervals import IntervalFunction, require_codac, rounding_for_codac
from pardesign.analysis.workspace import box_grid
from pardesign.errors import IndexSetupError, WorkspaceError
from pardesign.model.declaration import MechanismDeclaration, require_declaration

PROVED, VIOLATED, UNDECIDED = "proved", "violated", "undecided"
MAX_BOXES = 20_000
"""Boxes evaluated by default at most in one certification (the bound of its work, about
two minutes for a three-coordinate task): what is still open then stays undecided, and the
summary says so."""
COFACTOR_SIZE = 3
"""Task coordinates at most for which the closed form's determinants are taken by cofactors
(and inv_kappa's natural extension is evaluated); beyond, from preconditioned interval
matrices."""
MAX_MARGIN = 1000.0
"""Largest stroke margin [m or rad] accepted."""


@dataclass
class Paving:
    """The certificate of one design over a task box."""

    mechanism: str
    path: str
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
        undecided_by: dict[str, int] = {}
        for s, r in zip(self.status, self.reasons):
            if s == UNDECIDED:
                undecided_by[r] = undecided_by.get(r, 0) + 1
        return {"mechanism": self.mechanism, "path": self.path, "design": self.design,
                "box": {n: list(b) for n, b in zip(self.names, self.bounds)},
                "units": dict(zip(self.names, self.units)), "margin": self.margin, "precision": self.precision,
                "boxes": counts, "volume_shares": self.shares(), "violated_by": violated, "undecided_by": undecided_by,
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
        # a sharper lower bound of inv_kappa (the module docstring; the natural extension of
        # the eigenvalues widens fast): |det K|, det M and tr(M^-1 K^T K) over the box. Beyond
        # three coordinates the cofactor determinants and the eigenvalues grow too large for
        # intervals: det K and det M come from the preconditioned interval matrices instead
        # (``certify_closure.interval_det_sign``), and inv_kappa from the bound alone.
        K = model.K
        self.n = model.n
        small = model.n <= COFACTOR_SIZE
        none = ca.SX(0, 1)
        outs = [ca.vertcat(*[model.qa[i] for i in index]) if index else none,
                ca.vertcat(*model.roots) if model.roots else none,
                det if small else none, model.local("inv_kappa") if small else none,
                ca.vertcat(*lower) if lower else none, ca.vertcat(*upper) if upper else none,
                ca.det(K) if small else none, ca.det(model.M) if small else ca.vec(ca.densify(model.M)),
                ca.vec(ca.densify(K)), ca.vec(ca.densify(model.Minv)), ca.vec(ca.densify(model.M))]
        f = ca.Function("certify_box", [model.x, model.p], outs)
        self.numeric = f
        self.intervals = IntervalFunction(f)
        self.p = [float(v) for v in np.asarray(model.parameter_vector(design)).ravel()]
        home = np.asarray(declaration.home_pose(design), dtype=float)
        self.home_sign = float(np.sign(float(ca.Function("home_det", [model.x, model.p], [det])(home, self.p))))
        if self.home_sign == 0:
            raise IndexSetupError(f"{declaration.name}: the home pose is type-II singular (det(dqa/dx) = 0): no assembly mode to keep")
        self.D = [float(v) for v in np.diag(np.asarray(model.D))]
        self.margin = margin
        self.tolerance = settings.singular_tolerance

    def __call__(self, lows: np.ndarray, highs: np.ndarray, hint: Any = None) -> Verdict:
        """The box's verdict (``bounds``: what it proves, if proved; ``hint`` is unused:
        the closed form needs no starting configuration)."""
        with rounding_for_codac():  # outward bounds need upward rounding; the caller's mode is put back
            return Verdict(*self._test(lows, highs))

    def _test(self, lows: np.ndarray, highs: np.ndarray) -> tuple[str, str, dict[str, float]]:
        I = self.intervals.codac.Interval
        codac = self.intervals.codac
        qa, roots, det, ik, lower, upper, det_K, det_M, K, Minv, M = self.intervals(
            [I(float(a), float(b)) for a, b in zip(lows, highs)], self.p)
        n = self.n
        if n > COFACTOR_SIZE:  # det(dqa/dx) from K = D dqa/dx (D positive): the preconditioned sign and bounds
            matrix = codac.IntervalMatrix([[K[a + n * j] for j in range(n)] for a in range(n)])
            sign, low, high = interval_det_sign(codac, matrix)
            scale = float(np.prod(self.D))
            det = [I(-math.inf, math.inf) if sign == 0 else (I(low, high) if sign > 0 else I(-high, -low)) / I(scale)]
            det_K = [I(low, high) if sign else I(0.0, math.inf)]
            det_M = [I(0.0, interval_det_sign(codac, codac.IntervalMatrix([[det_M[i + n * j] for j in range(n)]
                                                                           for i in range(n)]))[2])]
            ik = [I(0.0, math.inf)]
        Minv_mag = np.array([[Minv[i + n * j].mag() for j in range(n)] for i in range(n)])
        bound = inv_kappa_lower_bound(codac, det_K[0].mig(), det_M[0].mag(),
                                      np.array([[K[a + n * j].mag() for j in range(n)] for a in range(n)]), Minv_mag)
        Kmat = codac.IntervalMatrix([[K[a + n * j] for j in range(n)] for a in range(n)])
        ik_lower = max(ik[0].lb(), bound, inv_kappa_inverse_bound(
            codac, Kmat, np.array([[M[i + n * j].mag() for j in range(n)] for i in range(n)]), Minv_mag))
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


def check_certifiable(declaration: MechanismDeclaration, design: Mapping[str, Any], margin: float,
                      settings: IndexSettings | None, path: str | None) -> None:
    """Raise ``IndexSetupError`` (naming why) where ``certify`` cannot certify this
    declaration on ``path``: what ``optimize --certify`` checks before its work."""
    require_codac()
    paths = available_paths(declaration)
    path = path or paths[0]
    if path not in paths:
        raise IndexSetupError(f"certify path {path!r} is not available for {declaration.name}; allowed: {', '.join(paths)}")
    settings = (settings or IndexSettings()).with_length(declaration)
    (BoxTest if path == "closed-form" else ClosureBoxTest)(declaration, declaration.resolve_design(design), float(margin), settings)


def _halves(lo: np.ndarray, hi: np.ndarray, sides: Sequence[int]) -> list[tuple[np.ndarray, np.ndarray]]:
    """The 2^len(sides) boxes of ``[lo, hi]`` halved along each of ``sides``."""
    parts = [(lo, hi)]
    for k in sides:
        mid = 0.5 * (lo[k] + hi[k])
        halved = []
        for a, b in parts:
            left_hi, right_lo = b.copy(), a.copy()
            left_hi[k], right_lo[k] = mid, mid
            halved += [(a, left_hi), (right_lo, b)]
        parts = halved
    return parts


def _keep(lows: list, highs: list, status: list, reasons: list, lo: np.ndarray, hi: np.ndarray, s: str, why: str) -> None:
    lows.append(lo)
    highs.append(hi)
    status.append(s)
    reasons.append(why)


def certify(declaration: MechanismDeclaration, design: Mapping[str, Any] | None = None,
            bounds: Sequence[tuple[float, float]] | None = None, margin: float = 0.0, precision: float = 0.01,
            settings: IndexSettings | None = None, max_boxes: int = MAX_BOXES, path: str | None = None) -> Paving:
    """The certificate of ``design`` over ``bounds`` (default: the prescribed workspace):
    the paving of the module docstring, to ``precision`` (a share of each side, in
    (0, 0.5]), with the strokes kept ``margin`` [m or rad] inside, on ``path`` (default:
    the closed form where the declaration has one, else the closure:
    ``pardesign.analysis.certify_closure``)."""
    require_codac()
    declaration = require_declaration(declaration, "certify")
    paths = available_paths(declaration)
    path = path or paths[0]
    if path not in paths:
        raise IndexSetupError(f"certify path {path!r} is not available for {declaration.name}; allowed: {', '.join(paths)}")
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
    test: BoxTest | ClosureBoxTest = (BoxTest if path == "closed-form" else ClosureBoxTest)(declaration, design, float(margin), settings)
    started = time.perf_counter()
    queue: deque = deque([(np.array([lo for lo, _ in box]), np.array([hi for _, hi in box]), None)])
    lows: list[np.ndarray] = []
    highs: list[np.ndarray] = []
    status: list[str] = []
    reasons: list[str] = []
    proved: dict[str, float] = {}
    evaluations = 0
    while queue:
        lo, hi, hint = queue.popleft()
        if evaluations >= max_boxes:
            _keep(lows, highs, status, reasons, lo, hi, UNDECIDED, "work bound reached")
            continue
        evaluations += 1
        verdict = test(lo, hi, hint)
        relative = (hi - lo) / widths
        if verdict.status == UNDECIDED and not verdict.final and relative.max() > precision:
            sides = [k for k in range(len(lo)) if relative[k] > precision] if verdict.split_all else [int(np.argmax(relative))]
            for part in _halves(lo, hi, sides):
                queue.append((*part, verdict.hint))
            continue
        _keep(lows, highs, status, reasons, lo, hi, verdict.status, verdict.reason)
        for key, value in verdict.bounds.items():
            proved[key] = min(proved.get(key, np.inf), float(value))
    notes = ["volumes are shares of the box in task coordinates"]
    if path == "closed-form":
        notes.append("proved: reachable, strokes inside by the margin, det(dqa/dx) of the home's sign, inv_kappa >= "
                     f"{settings.singular_tolerance:g}, at every pose of the box (passive joint limits are not seen)")
    else:
        notes.append("proved: the closure has exactly one solution near the one continued from home (Krawczyk), in the "
                     "home's mode signature with every block's determinant away from zero, every limited joint inside by "
                     f"the margin, inv_kappa >= {settings.singular_tolerance:g}, at every pose of the box; undecided "
                     "boxes name what stayed open (another solution elsewhere in joint space is not searched)")
    return Paving(declaration.name, path, dict(design), tuple(grid.names), tuple(grid.units), box, float(margin), float(precision),
                  np.array(lows), np.array(highs), status, reasons,
                  {k: (v if np.isfinite(v) else None) for k, v in proved.items()}, evaluations,
                  time.perf_counter() - started, any(r == "work bound reached" for r in reasons), notes)

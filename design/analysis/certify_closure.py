"""The generic path of ``certify``: a box of poses proved on the closure equations
themselves (parametric Krawczyk), for mechanisms with or without a closed form.

With ``g(q, x) = 0`` the closure and task residual of the twin (the rows the index path
uses; rows that are zero whatever the joints are dropped, and what is left must be square:
one equation per joint coordinate) and a box ``X`` of poses:

1. a closed configuration ``q~`` at the box's centre ``x~`` is continued from the
   parent box's (Newton on the twin in steps of at most ``STEP``; at the first box,
   Pinocchio's closure continued from the home), and ``C`` is the inverse of
   ``dg/dq (q~, x~)``;
2. **Krawczyk's test**: with ``Q = q~ + [-r, r]`` (``r`` grown from the spread of
   ``C g(q~, X)``) and ``K = q~ - C g(q~, X) + (I - C dg/dq (Q, X)) (Q - q~)``, if ``K`` lies in
   the interior of ``Q`` then for every pose ``x`` of ``X`` the closure has exactly one
   solution ``q(x)`` in ``Q``, and it lies in ``K`` (Krawczyk 1969, in its parametric form:
   ``K(Q, x)`` is inside ``K(Q, X)``; Neumaier, *Interval methods for systems of
   equations*, 1990, section 5.1);
3. over ``K x X``: every block of the mode signature (``pardesign.kinematics.modes``:
   the same block matrices the maps read, with the home's reduction) has a determinant
   of the home's sign, bounded away from zero (so no type-I or type-II singularity, and
   the home's working and assembly modes); every limited joint coordinate (actuated
   strokes and passive limits) is inside its bounds by ``margin``; and ``inv_kappa`` is at
   least the maps' singular tolerance, from an enclosure of ``dqa/dx = -(dg/dq)^-1 dg/dx``.

A block's sign comes from its preconditioned form: with ``P`` the inverse of the midpoint
matrix of the interval block ``B`` and ``rho = |I - P B|_inf < 1``, every matrix of ``B`` has
the sign of ``det P`` and ``|det| >= (1 - rho)^k / |det P|`` (the eigenvalues of ``P B`` lie
within ``rho`` of 1; ``interval_det_sign``). ``inv_kappa >= |det K| / (sqrt(det M) tr(M^-1 K^T K)^(n/2))``
with ``K = D dqa/dx`` and ``M`` the task metric (``nu_min >= prod nu / nu_max^(n-1)``,
``nu_max <= tr``; ``nu`` the eigenvalues of ``M^-1 K^T K``, whose ratio's root is inv_kappa).

What the generic path proves is about the solution continued from the home: a box
where it leaves the home's mode, a limit or the closure's reach is **undecided**, not
violated (another solution, elsewhere in joint space, is not searched), with the reason
named, and it is not bisected further when the proved branch itself shows the failure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import casadi as ca
import numpy as np

from pardesign.analysis.indices import IndexSettings, index_model
from pardesign.analysis.intervals import box_function, require_codac, rounding_for_codac
from pardesign.errors import ClosureError, IndexSetupError
from pardesign.model.declaration import MechanismDeclaration

STEP = 0.05
"""Largest continuation step of the centre configurations, in task coordinates [m or rad]
(the Pinocchio closure's own step)."""
NEWTON_ITERATIONS = 30
NEWTON_TOLERANCE = 1e-12
PREDICTOR_RESIDUAL = 1e-4
"""Largest closure residual [m or rad] at the predicted centre configuration that one Newton
step finishes (quadratic convergence: below 1e-8 after it)."""
CENTRED = True
"""Whether the closure's Jacobian over a box is intersected with its mean-value form
(codac's centred evaluation): about three times the cost of an evaluation, but so much
sharper that the five-bar's workspace takes 1,389 evaluations instead of 2,469, and less
time (measured)."""
CRAMER_SIZE = 4
"""Joint coordinates at most for which ``det(dqa/dx)`` is also bounded by Cramer's rule
(cofactor determinants of ``dg/dq``: 24 terms at 4, growing factorially)."""
INFLATIONS = 6
"""Attempts of Krawczyk's test per box, each with ``Q`` widened to the last ``K``."""


UNREACHED = "unreached"
"""The hint of a box whose centre did not close: its halves start from home again, and a
half whose centre does not close either is not bisected further (the generic path does
not prove a region unreachable; it stays undecided)."""


@dataclass
class Verdict:
    """One box's outcome: status, reason, what it proves, the centre configuration for
    its children, whether bisecting it can change the outcome (not ``final``), and whether
    to halve every side still wider than the precision at once (``split_all``: what a box
    too wide for the test needs, without testing the halves in between) instead of the
    widest."""

    status: str
    reason: str
    bounds: dict[str, float]
    hint: Any = None
    final: bool = False
    split_all: bool = False


def _point_det(codac: Any, P: np.ndarray) -> Any:
    """An interval containing the determinant of the point matrix ``P`` (Gaussian
    elimination in interval arithmetic, pivots chosen by their midpoints)."""
    I = codac.Interval
    k = P.shape[0]
    A = [[I(float(P[i, j])) for j in range(k)] for i in range(k)]
    if k <= 3:
        return _cofactor_det(A)
    det = I(1.0)
    for col in range(k):
        pivot = max(range(col, k), key=lambda r: abs(A[r][col].mid()))
        if pivot != col:
            A[col], A[pivot] = A[pivot], A[col]
            det = -det
        if A[col][col].contains(0.0):
            return I(-math.inf, math.inf)
        det = det * A[col][col]
        for r in range(col + 1, k):
            factor = A[r][col] / A[col][col]
            A[r] = [A[r][j] - factor * A[col][j] for j in range(k)]
    return det


def preconditioned(codac: Any, A: Any) -> tuple[np.ndarray, Any, float] | None:
    """``(C, E, rho)`` of a square interval matrix ``A`` (codac): ``C`` the inverse of its
    midpoint, ``E = I - C A`` and ``rho >= |E|_inf`` (upward rounding), or None where the
    midpoint is singular or ``rho >= 1``. With ``rho < 1`` every matrix of ``A`` is
    invertible: the common step of the determinant signs, the inverse's magnitudes and
    the enclosure of ``dq/dx``."""
    k = A.rows()
    mid = np.array([[A(i, j).mid() for j in range(k)] for i in range(k)])
    try:
        C = np.linalg.inv(mid)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(C)):
        return None
    E = codac.IntervalMatrix.eye(k, k) - codac.Matrix(C.tolist()) * A
    rho = max(sum(E(i, j).mag() for j in range(k)) for i in range(k))  # upward rounding: an upper bound
    return (C, E, rho) if rho < 1 else None


def interval_det_sign(codac: Any, B: Any) -> tuple[float, float, float]:
    """``(sign, lower bound, upper bound of |det|)`` of every matrix of the interval
    matrix ``B`` (codac), or ``(0, 0, inf)`` where its preconditioned form does not prove it
    non-singular:
    with ``P`` near ``B_m^-1`` and ``rho = |I - P B|_inf < 1``, ``det(P B)`` lies in
    ``[(1 - rho)^k, (1 + rho)^k]`` (its eigenvalues are within ``rho`` of 1), so
    ``det B = det(P B) / det P`` has the sign of ``det P`` and ``(1 - rho)^k / |det P| <= |det B| <=
    (1 + rho)^k / |det P|``."""
    k = B.rows()
    if k <= 2:  # the determinant's own interval first: sharp enough on small blocks, and cheap
        d = B(0, 0) if k == 1 else B(0, 0) * B(1, 1) - B(0, 1) * B(1, 0)
        if d.lb() > 0 or d.ub() < 0:
            return (1.0 if d.lb() > 0 else -1.0), float(d.mig()), float(d.mag())
    found = preconditioned(codac, B)
    if found is None:
        return 0.0, 0.0, math.inf
    P, _, rho = found
    I = codac.Interval
    det_P = _point_det(codac, P)
    if det_P.contains(0.0) or det_P.is_unbounded():
        return 0.0, 0.0, math.inf
    low = codac.pow(I(1.0) - I(rho), k) / I(det_P.mag())
    high = codac.pow(I(1.0) + I(rho), k) / I(det_P.mig())
    return (1.0 if det_P.lb() > 0 else -1.0), float(low.lb()), float(high.ub())


class ClosureBoxTest:
    """The properties of the module docstring over one box, from the closure (module
    docstring)."""

    def __init__(self, declaration: MechanismDeclaration, design: Mapping[str, float], margin: float,
                 settings: IndexSettings):
        from pardesign.kinematics import closure, modes
        from pardesign.kinematics.symbolic_closure import task_residual
        from pardesign.model.mechanism import Mechanism

        self.codac = require_codac()
        model = index_model(declaration, design, settings, "generic")
        twin = model.twin
        if twin.nq != twin.nv:
            raise IndexSetupError(f"certify's generic path covers joints with one coordinate per degree of freedom; "
                                  f"{declaration.name} has spherical joints (quaternions)")
        if model.na != model.n:
            raise IndexSetupError(f"certify needs as many actuators as task coordinates; {declaration.name} has "
                                  f"{model.na} for {model.n}")
        if model.n > 3:
            raise IndexSetupError(f"certify covers tasks of up to three coordinates; {declaration.name}'s has {model.n}")
        x, q, p = model.x, twin.q, twin.p
        g = ca.vertcat(twin.residual_expr, task_residual(twin, q, x))
        kept = [k for k in range(g.shape[0]) if ca.depends_on(g[k], q)]
        dropped = [k for k in range(g.shape[0]) if k not in kept]
        if any(not g[k].is_zero() for k in dropped):
            raise IndexSetupError(f"{declaration.name}: a closure or task equation does not depend on the joints and is not "
                                  "zero; the generic certificate needs every equation to involve them")
        if len(kept) != twin.nq:
            raise IndexSetupError(f"certify's generic path needs as many closure and task equations as joint coordinates; "
                                  f"{declaration.name} has {len(kept)} for {twin.nq} (an over-constrained closure)")
        g = g[kept]
        G = ca.densify(ca.jacobian(g, q))
        gx = ca.densify(ca.jacobian(g, x))
        self.mech = Mechanism(declaration, design)
        reference = modes.reference_mode(self.mech)
        self.home_signs = np.asarray(reference.signs, dtype=float)
        if np.any(self.home_signs == 0):
            raise IndexSetupError(f"{declaration.name}: the home configuration is singular (its mode "
                                  f"{reference.text} has an undefined sign): no mode to keep")
        blocks = [ca.densify(b) for b in reference.structure.block_matrices(modes.mode_matrix_expr(twin, x))]
        self.block_kinds = [kind for kind, _ in reference.structure.blocks]
        self.block_sizes = [b.shape[0] for b in blocks]
        self.limited = []  # (name, index in q, lower, upper)
        for j in self.mech.model.record.joints:
            if j.limited_coordinates:
                for k in range(j.limited_coordinates):
                    self.limited.append((j.name, twin.idx_q[j.name] + k, float(j.lower), float(j.upper)))
        self.actuated_q = [twin.idx_q[j.name] for j in model.actuated]
        self.D = np.diag(np.asarray(model.D)).astype(float)
        self.n, self.m = model.n, twin.nq
        self.p = [float(v) for v in np.asarray(model.parameter_vector(design)).ravel()]
        self.numeric = ca.Function("closure_newton", [q, x, p], [g, G, gx])
        fixed = {2: self.p}  # the design: constants of the interval functions, whose variable is (q, x)
        self.residual = box_function(ca.Function("closure_residual", [q, x, p], [g]), fixed)
        self.jacobian = box_function(ca.Function("closure_jacobian", [q, x, p], [G]), fixed)
        self.properties = box_function(ca.Function(
            "closure_properties", [q, x, p], [ca.vec(gx), ca.vertcat(*[ca.vec(b) for b in blocks]),
                                              ca.vec(ca.densify(model.Minv)), ca.det(model.M)]), fixed)
        self.cramer = None
        if twin.nq <= CRAMER_SIZE:
            # det(dqa/dx) = +-det N / det(dg/dq), N: dg/dq with the actuated columns replaced by
            # dg/dx's (Cramer): its centred form does not suffer the cancellation of det K
            # near a type-II singularity, as the entries of an enclosure of K do
            N = ca.SX(G)
            for a, i in enumerate(twin.idx_q[j.name] for j in model.actuated):
                N[:, i] = gx[:, a]
            self.cramer = box_function(ca.Function("closure_cramer", [q, x, p], [ca.vertcat(ca.det(N), ca.det(G))]), fixed)
        self.margin = margin
        self.tolerance = settings.singular_tolerance
        self._closure = closure
        self.declaration = declaration

    # ---- centre configurations ------------------------------------------------------
    def _linearised(self, q: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(residual, (dg/dq)^-1, dq/dx)`` at ``(q, x)``, or None where dg/dq is singular."""
        r, G, gx = (np.asarray(v, dtype=float) for v in self.numeric(q, x, self.p))
        try:
            C = np.linalg.inv(G)
        except np.linalg.LinAlgError:
            return None
        return (r.ravel(), C, -C @ gx) if np.all(np.isfinite(C)) else None

    def _newton(self, q: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        for _ in range(NEWTON_ITERATIONS):
            lin = self._linearised(q, x)
            if lin is None:
                return None
            r, C, dq_dx = lin
            if np.max(np.abs(r)) < NEWTON_TOLERANCE:
                return q, C, dq_dx
            q = q - C @ r
            if not np.all(np.isfinite(q)):
                return None
        return None

    def centre(self, x: np.ndarray, hint: tuple[np.ndarray, np.ndarray, np.ndarray] | None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(q, (dg/dq)^-1, dq/dx)`` near a closed configuration at pose ``x``: from
        ``hint`` (a pose, its configuration and dq/dx) by the linear predictor and one
        Newton step when the pose is within ``STEP`` (the test needs no exact zero: the
        residual at the centre is part of Krawczyk's operator), else continued in steps of
        at most ``STEP`` to convergence; without a hint, Pinocchio's closure from home."""
        if hint is None:
            try:
                q = np.asarray(self._closure.inverse_kinematics(self.mech, x, check_limits=False).q, dtype=float)
            except ClosureError:
                return None
            return self._newton(q, x)
        x0, q0, dq_dx0 = hint
        if float(np.max(np.abs(x - x0))) <= STEP:
            q = q0 + dq_dx0 @ (x - x0)
            lin = self._linearised(q, x)
            if lin is not None and np.max(np.abs(lin[0])) < PREDICTOR_RESIDUAL:
                r, C, dq_dx = lin
                return q - C @ r, C, dq_dx
        steps = max(1, int(math.ceil(float(np.max(np.abs(x - x0))) / STEP)))
        q, found = q0, None
        for k in range(1, steps + 1):
            found = self._newton(q, x0 + (x - x0) * k / steps)
            if found is None:
                return None
            q = found[0]
        return found

    # ---- the test -----------------------------------------------------------------
    def __call__(self, lows: np.ndarray, highs: np.ndarray, hint: Any = None) -> Verdict:
        x_mid = 0.5 * (lows + highs)
        found = self.centre(x_mid, None if hint is UNREACHED else hint)
        if found is None:  # bisected once more from home; twice unreached, the region is left (not searched)
            return Verdict("undecided", "no closure found at the centre", {}, hint=UNREACHED, final=hint is UNREACHED)
        q_mid, C, dq_dx = found
        with rounding_for_codac():  # outward bounds need upward rounding; the caller's mode is put back
            verdict = self._test(lows, highs, q_mid, C)
        verdict.hint = (x_mid, q_mid, dq_dx)
        return verdict

    def _matrix(self, values: list[Any], rows: int, cols: int) -> Any:
        """A codac IntervalMatrix from column-major entries."""
        return self.codac.IntervalMatrix([[values[i + rows * j] for j in range(cols)] for i in range(rows)])

    def _jacobian(self, box: Any) -> Any:
        """``dg/dq`` over ``box`` (q, x): a codac IntervalMatrix."""
        if self.jacobian.as_matrix is not None:
            return self.jacobian.matrix(box, CENTRED)
        return self._matrix(self.jacobian(box, CENTRED)[0], self.m, self.m)

    def _krawczyk(self, X: list[Any], qt: np.ndarray, C: np.ndarray) -> tuple[Any, Any] | None:
        """``(K, dg/dq over K x X)``: the enclosure of the unique solution, or None (``C``:
        an approximate inverse of dg/dq near the centre)."""
        c = self.codac
        I, m = c.Interval, self.m
        Cm = c.Matrix(C.tolist())
        a = Cm * c.IntervalVector(self.residual(c.IntervalVector([I(float(v)) for v in qt] + X))[0])
        qv = c.IntervalVector([I(float(v)) for v in qt])
        r = np.array([a[i].mag() for i in range(m)]) * 2 + 1e-12 * (1 + np.abs(qt))
        for _ in range(INFLATIONS):
            Q = c.IntervalVector([I(float(v - w), float(v + w)) for v, w in zip(qt, r)])
            Gq = self._jacobian(c.IntervalVector(list(Q) + X))
            K = qv - a + (c.IntervalMatrix.eye(m, m) - Cm * Gq) * (Q - qv)
            if K.is_strict_interior_subset(Q):
                return K, Gq  # dg/dq over Q x X contains it over K x X
            r = np.maximum(r * 2, np.array([(K[i] - qv[i]).mag() for i in range(m)]) * 1.5)
        return None

    def _test(self, lows: np.ndarray, highs: np.ndarray, q_mid: np.ndarray, C: np.ndarray) -> Verdict:
        c = self.codac
        I, m, n = c.Interval, self.m, self.n
        X = [I(float(a), float(b)) for a, b in zip(lows, highs)]
        found = self._krawczyk(X, q_mid, C)
        if found is None:  # the box is too wide for the closure's linearisation: split every side at once
            return Verdict("undecided", "closure not proved (Krawczyk)", {}, split_all=True)
        Q, Gq = found
        # limits over the proved solutions' enclosure
        limit_margin = math.inf
        for name, i, lo, hi in self.limited:
            if Q[i].ub() < lo + self.margin or Q[i].lb() > hi - self.margin:
                return Verdict("undecided", f"the branch continued from home leaves the limits of {name}", {}, final=True)
            limit_margin = min(limit_margin, Q[i].lb() - lo, hi - Q[i].ub())
        open_: list[str] = []
        if limit_margin < self.margin:
            open_.append("limits")
        gx, B, Minv, detM = self.properties(c.IntervalVector(list(Q) + X), CENTRED)
        # mode blocks
        det_bounds = {"working": math.inf, "assembly": math.inf}
        start = 0
        for kind, k, home in zip(self.block_kinds, self.block_sizes, self.home_signs):
            Bk = self._matrix(B[start:start + k * k], k, k)
            start += k * k
            sign, low, _ = interval_det_sign(c, Bk)
            if sign == -home:
                return Verdict("undecided", f"the branch continued from home is in another {kind} mode", {}, final=True)
            if sign == 0:
                open_.append(f"{kind} mode (a determinant may vanish)")
                break
            det_bounds[kind] = min(det_bounds[kind], low)
        ik = self._inv_kappa_bound(Gq, self._matrix(gx, m, n), Minv, detM[0], Q, X)
        if not ik >= self.tolerance:
            open_.append("inv_kappa")
        if open_:
            return Verdict("undecided", ", ".join(dict.fromkeys(open_)), {})
        bounds = {"min_inv_kappa": ik, "min_limit_margin": limit_margin}
        bounds.update({f"min_abs_det_{kind}": v for kind, v in det_bounds.items() if math.isfinite(v)})
        return Verdict("proved", "", bounds)

    def _inv_kappa_bound(self, Gq: Any, gx: Any, Minv: list[Any], detM: Any, Q: Any, X: list[Any]) -> float:
        """A lower bound of inv_kappa over the box, 0 where none is found: ``dq/dx`` (``Z``,
        the solution of ``dg/dq Z = -dg/dx``) enclosed by the linear Krawczyk iteration
        ``Z <- -C dg/dx + (I - C dg/dq) Z`` from ``|Z_j| <= |C dg/dx_j| / (1 - rho)``, then
        ``|det K|`` by cofactors and ``tr(M^-1 K^T K)`` from magnitudes (module docstring)."""
        c = self.codac
        I, m, n = c.Interval, self.m, self.n
        found = preconditioned(c, Gq)
        if found is None:
            return 0.0
        C, E, rho = found
        Cg = c.Matrix(C.tolist()) * gx
        Z = c.IntervalMatrix([[I(-1.0, 1.0) * (I(max(Cg(r, j).mag() for r in range(m))) / (I(1.0) - I(rho))) for j in range(n)]
                              for _ in range(m)])
        for _ in range(2):
            Z = -Cg + E * Z  # contains the true Z whenever the previous Z does
        K = [[I(float(self.D[a])) * Z(i, j) for j in range(n)] for a, i in enumerate(self.actuated_q)]
        det_low = _cofactor_det(K).mig()
        if self.cramer is not None:
            det_N, det_G = self.cramer(c.IntervalVector(list(Q) + X), True)[0]
            if det_G.mig() > 0:
                det_low = max(det_low, (I(det_N.mig()) / I(det_G.mag()) * I(float(abs(np.prod(self.D))))).lb())
        Kmag = np.array([[k.mag() for k in row] for row in K])
        Minv_mag = np.array([[Minv[i + n * j].mag() for j in range(n)] for i in range(n)])
        return inv_kappa_lower_bound(c, det_low, detM.mag(), Kmag, Minv_mag)


def _cofactor_det(A: list[list[Any]]) -> Any:
    """The determinant of an n x n interval matrix (rows of codac Intervals, n <= 3) by
    its cofactors."""
    n = len(A)
    if n == 1:
        return A[0][0]
    if n == 2:
        return A[0][0] * A[1][1] - A[0][1] * A[1][0]
    return (A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0])
            + A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]))


def inv_kappa_lower_bound(codac: Any, det_K_low: float, det_M_high: float, K_mag: np.ndarray, Minv_mag: np.ndarray) -> float:
    """A lower bound of ``inv_kappa`` (the root of ``nu_min / nu_max``, ``nu`` the eigenvalues
    of ``M^-1 K^T K``, n x n) from a lower bound of ``|det K|``, an upper bound of ``det M`` and
    entrywise upper bounds of ``|K|`` and ``|M^-1|``: ``inv_kappa >= |det K| / sqrt(det M t^n)``
    with ``t >= tr(M^-1 K^T K)`` the smaller of ``sum |M^-1|_ij (|K|^T |K|)_ij`` and
    ``|M^-1|_inf |K|_F^2`` (Gershgorin: ``lambda_max(M^-1) <= |M^-1|_inf``). Both paths of
    ``certify`` use it; in upward rounding every sum and product here is an upper bound."""
    I = codac.Interval
    n = K_mag.shape[1]
    if not (np.all(np.isfinite(K_mag)) and np.all(np.isfinite(Minv_mag))):
        return 0.0
    KtK = K_mag.T @ K_mag
    t = min(float(np.sum(Minv_mag * KtK)), float(np.max(np.sum(Minv_mag, axis=1))) * float(np.sum(K_mag * K_mag)))
    if not (det_K_low > 0 and math.isfinite(t) and t > 0 and math.isfinite(det_M_high)):
        return 0.0
    low = (I(det_K_low) / codac.sqrt(I(det_M_high) * codac.pow(I(t), n))).lb()
    return float(low) if math.isfinite(low) and low > 0 else 0.0


def inverse_magnitude(codac: Any, A: Any) -> np.ndarray | None:
    """Entrywise upper bounds of ``|B^-1|`` over every matrix ``B`` of the square interval
    matrix ``A`` (codac), or None: with ``C`` the midpoint's inverse and
    ``rho = |I - C A|_inf < 1``, ``B^-1 = (I - E)^-1 C`` and each row of ``(I - E)^-1 - I`` has a
    sum of magnitudes at most ``rho / (1 - rho)``."""
    I = codac.Interval
    found = preconditioned(codac, A)
    if found is None:
        return None
    C, _, rho = found
    delta = (I(rho) / (I(1.0) - I(rho))).ub()
    return np.abs(C) + delta * np.abs(C).max(axis=0)[None, :]  # upward rounding: upper bounds


def inv_kappa_inverse_bound(codac: Any, K: Any, M_mag: np.ndarray, Minv_mag: np.ndarray) -> float:
    """A lower bound of ``inv_kappa`` from ``sigma_max(A) <= |A|_F`` and ``sigma_min(A) >=
    1 / |A^-1|_F`` with ``A = K L^-T`` (``M = L L^T``): ``inv_kappa >= 1 / sqrt(t t')``, ``t >=
    tr(M^-1 K^T K)`` and ``t' >= tr(K^-T M K^-1)`` from entrywise magnitudes (``K``: a square
    interval matrix). It loses at most a factor n against inv_kappa (the determinant bound
    ``inv_kappa_lower_bound`` can lose n^(n/2)), at the price of an enclosure of ``K^-1``."""
    Kinv = inverse_magnitude(codac, K)
    if Kinv is None or not (np.all(np.isfinite(M_mag)) and np.all(np.isfinite(Minv_mag))):
        return 0.0
    n = K.rows()
    Kmag = np.array([[K(i, j).mag() for j in range(n)] for i in range(n)])
    t = float(np.sum(Minv_mag * (Kmag.T @ Kmag)))
    t_inverse = float(np.sum(M_mag * (Kinv @ Kinv.T)))
    if not (math.isfinite(t) and math.isfinite(t_inverse) and t > 0 and t_inverse > 0):
        return 0.0
    I = codac.Interval
    low = (I(1.0) / codac.sqrt(I(t) * I(t_inverse))).lb()
    return float(low) if math.isfinite(low) and low > 0 else 0.0

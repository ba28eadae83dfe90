"""Eigenvalues of small matrices, as CasADi expressions: closed forms up to 3x3, a fixed
number of Jacobi sweeps beyond (the six-coordinate pose task).

The performance indices need the eigenvalues of ``B = M^-1 G`` (``M`` and ``G``
symmetric positive definite, n = 2 or 3): B is similar to a symmetric positive definite
matrix, so its eigenvalues are real and positive, and they follow from the similarity
invariants ``tr B``, ``tr B^2`` and ``det B`` alone (no symmetry of B is needed):

- n = 2: ``mu = tr/2 -+ sqrt(tr^2/4 - det)``;
- n = 3: the trigonometric solution of the characteristic cubic (Smith 1961):
  ``q = tr/3``, ``s^2 = tr((B - qI)^2)/6``, ``d = det(B - qI)``,
  ``mu_k = q + 2 s cos((acos(d / (2 s^3)) + 2 pi k) / 3)``, the arc cosine evaluated as
  ``atan2(sqrt(4 s^6 - d^2), d)`` to stay accurate near a double root.

Both are exact. At a repeated eigenvalue (isotropy) the eigenvalues stay correct (the
square-root arguments are floored at ``FLOOR`` relative to their scale) but, as for any eigenvalue at a multiplicity, they are not
differentiable there.

Beyond 3x3 (``product_eigenvalues``, ``symmetric_eigenvalues``): a product ``P Q`` of a
symmetric positive definite ``P = L L^T`` and a symmetric ``Q`` has the eigenvalues of the
symmetric ``L^T Q L``, which ``JACOBI_SWEEPS`` cyclic Jacobi sweeps diagonalise (Golub and
Van Loan, Matrix Computations, sec. 8.5: the rotation of Rutishauser's formulas, zeroing one
off-diagonal entry; cyclic Jacobi converges quadratically, repeated eigenvalues included). A
rotation whose entry is already negligible is skipped through ``if_else`` (no 0/0 in the
value or its derivative), and the diagonal is sorted by a network of ``fmin``/``fmax``.
Six sweeps reach the eigenvalues of 6x6 matrices of condition 2e4 to 2e-12 relative
(``tests/test_spectra.py``).
"""

from __future__ import annotations

import math

import casadi as ca

FLOOR = 1e-24  # relative floor of squared spreads (keeps derivatives finite at isotropy)
JACOBI_SWEEPS = 6  # cyclic sweeps of the Jacobi method (6x6: converged to rounding)
NEGLIGIBLE = 1e-18  # an off-diagonal entry below this times its diagonal entries is not rotated away


def eigenvalues(B: ca.SX) -> list[ca.SX]:
    """Eigenvalues of a 2x2 or 3x3 matrix similar to a symmetric one, ascending (larger:
    ``product_eigenvalues``)."""
    n = B.shape[0]
    if B.shape != (n, n) or n not in (1, 2, 3):
        raise ValueError(f"closed-form eigenvalues need a 1x1, 2x2 or 3x3 matrix, got {B.shape}")
    if n == 1:
        return [B[0, 0]]
    tr = ca.trace(B)
    if n == 2:
        half = tr / 2
        gap = (B[0, 0] - B[1, 1]) / 2
        # tr^2/4 - det written without the cancellation of the two terms
        spread = ca.sqrt(ca.fmax(gap * gap + B[0, 1] * B[1, 0], FLOOR * half * half))
        return [half - spread, half + spread]
    q = tr / 3
    C = B - q * ca.SX.eye(3)
    s2 = ca.trace(ca.mtimes(C, C)) / 6
    s = ca.sqrt(ca.fmax(s2, FLOOR * q * q))
    d = ca.det(C)
    s3 = s * s * s
    # acos(d / (2 s^3)) as atan2(sqrt(4 s^6 - d^2), d): accurate near a double root, and
    # with a floored square root (finite derivatives at the root itself)
    phi = ca.atan2(ca.sqrt(ca.fmax(4 * s3 * s3 - d * d, FLOOR * s3 * s3)), d) / 3
    largest = q + 2 * s * ca.cos(phi)
    smallest = q + 2 * s * ca.cos(phi + 2 * math.pi / 3)
    return [smallest, 3 * q - largest - smallest, largest]


def product_eigenvalues(P: ca.SX, Q: ca.SX) -> list[ca.SX]:
    """Ascending eigenvalues of ``P Q`` with ``P`` symmetric positive definite and ``Q``
    symmetric: the closed forms up to 3x3, else those of ``L^T Q L`` (``P = L L^T``)."""
    if P.shape[0] <= 3:
        return eigenvalues(ca.mtimes(P, Q))
    from pardesign.model.kernel import cholesky

    L = ca.blockcat(cholesky(P))
    return symmetric_eigenvalues(ca.mtimes([L.T, Q, L]))


def symmetric_eigenvalues(S: ca.SX) -> list[ca.SX]:
    """Ascending eigenvalues of a symmetric matrix (its upper triangle is read)."""
    n = S.shape[0]
    if n <= 3:
        return eigenvalues(S)
    a = [[S[min(i, j), max(i, j)] for j in range(n)] for i in range(n)]
    for _ in range(JACOBI_SWEEPS):
        for p in range(n - 1):
            for q in range(p + 1, n):
                _rotate(a, p, q)
    return _sorted([a[i][i] for i in range(n)])


def _rotate(a: list[list[ca.SX]], p: int, q: int) -> None:
    """One Jacobi rotation in the (p, q) plane that zeroes ``a[p][q]`` (in place)."""
    apq, app, aqq = a[p][q], a[p][p], a[q][q]
    rotate = ca.fabs(apq) > 1e-300 + NEGLIGIBLE * (ca.fabs(app) + ca.fabs(aqq))
    theta = (aqq - app) / (2 * ca.if_else(rotate, apq, 1.0))
    # the smaller root of t^2 + 2 theta t - 1 = 0 (|angle| <= pi/4; theta = 0 turns by pi/4),
    # one smooth branch per sign: dt/dtheta = -1 at theta = 0 (through |theta| it would read 0)
    root = ca.sqrt(theta * theta + 1)
    t = ca.if_else(rotate, ca.if_else(theta >= 0, 1 / (theta + root), 1 / (theta - root)), 0.0)
    c = 1 / ca.sqrt(t * t + 1)
    s = t * c
    for k in range(len(a)):
        if k not in (p, q):
            akp, akq = a[k][p], a[k][q]
            a[k][p] = a[p][k] = c * akp - s * akq
            a[k][q] = a[q][k] = s * akp + c * akq
    a[p][p] = app - t * apq
    a[q][q] = aqq + t * apq
    a[p][q] = a[q][p] = ca.SX(0)


def _sorted(values: list[ca.SX]) -> list[ca.SX]:
    """``values`` ascending, by odd-even transposition (n rounds of compare-exchange)."""
    v = list(values)
    for r in range(len(v)):
        for i in range(r % 2, len(v) - 1, 2):
            v[i], v[i + 1] = ca.fmin(v[i], v[i + 1]), ca.fmax(v[i], v[i + 1])
    return v

"""Closed-form eigenvalues of small matrices, as CasADi expressions.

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
"""

from __future__ import annotations

import math

import casadi as ca

FLOOR = 1e-24  # relative floor of squared spreads (keeps derivatives finite at isotropy)


def eigenvalues(B: ca.SX) -> list[ca.SX]:
    """Eigenvalues of a 2x2 or 3x3 matrix similar to a symmetric one, ascending."""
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

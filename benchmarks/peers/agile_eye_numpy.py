"""Global conditioning index of the Agile Eye, vectorised in numpy: an independent peer.

Hand-written from the definitions (it does not import ``pardesign``), to check the
toolkit's compiled CasADi value ``GlobalIndex(model, grid, ["inv_kappa"])`` and to time it.
The same computation in C is ``agile_eye_gci.c`` (``agile_eye.py`` builds and loads it).

Geometry (Gosselin and Hamel's Agile Eye, all joint axes through the centre O, unit
vectors, world frame): proximal (actuated) axes u_i along x, z, y; distal axes at the home
orientation R = I v0_i along y, x, z, so u_i . v0_i = 0; the intermediate axis
w0_i = cos(alpha1) u_i + cos(alpha2) v0_i + sqrt(1 - cos^2 alpha1 - cos^2 alpha2) u_i x v0_i
(angle alpha1 to u_i, alpha2 to v0_i, on the side of u_i x v0_i: the working mode).

Per pose x = (roll, pitch, yaw) [rad]:
- platform rotation R = Rot(z, yaw) Rot(y, pitch) Rot(x, roll), v_i = R v0_i;
- inverse kinematics: w_i(theta) = w0_i turned about u_i by theta_i [rad] with
  w_i . v_i = cos(alpha2), i.e. A cos(theta) + B sin(theta) + C = 0, whose root
  continuous with theta = 0 at home is t = tan(theta/2) = (A + C) / (-B - s sqrt(D)),
  D = B^2 + A^2 - C^2, s = sign of B at home; the pose is unreachable unless D > 0 for
  every leg (D is floored at ``ROOT_FLOOR`` inside the root, as the toolkit does);
- Jacobian: differentiating w_i . v_i = cos(alpha2) gives theta_dot = G omega with row
  i of G = (w_i x v_i)^T / ((u_i x w_i) . v_i) [rad/rad], omega the platform's angular
  velocity [rad/s] (world axes); omega = E(x) x_dot, so dtheta/dx = G E;
- the toolkit conditions E J with J = (G E)^-1 (actuators revolute: no characteristic
  length enters), i.e. G^-1, whose condition number is that of G: inv_kappa =
  sigma_min(G) / sigma_max(G) = sqrt(mu_min / mu_max), mu the eigenvalues of G^T G;
- exclusions (weight 0): unreachable, inv_kappa < ``SINGULAR_TOLERANCE`` (singular), and
  the other assembly mode: det(dtheta/dx) = det(G) cos(pitch) of the sign opposite to
  its sign at the home pose x = 0 (a zero or NaN determinant is kept).

GCI = sum_k w_k m_k inv_kappa_k / sum_k w_k m_k, m_k the mask; the feasible share is
sum_k w_k m_k / sum_k w_k. Only the value, no gradient.
"""

from __future__ import annotations

import numpy as np

SINGULAR_TOLERANCE = 1e-3  # inv_kappa below this is singular (the toolkit's IndexSettings default) [-]
ROOT_FLOOR = 1e-12  # floor of the inverse kinematics' square-root argument (IndexSettings.root_floor) [-]
# Leg i: proximal axis u_i and home distal axis v0_i (rows), world frame [unit vectors]
U = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
V0 = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def home_intermediate_axes(alpha1: float, alpha2: float) -> np.ndarray:
    """w0_i (rows) [unit vectors] for link angles alpha1, alpha2 [rad]."""
    c1, c2 = np.cos(alpha1), np.cos(alpha2)
    side = 1.0 - c1 * c1 - c2 * c2
    if not side > 0:
        raise ValueError(f"alpha1={alpha1}, alpha2={alpha2} [rad]: cos^2 alpha1 + cos^2 alpha2 >= 1, no leg can be built")
    return c1 * U + c2 * V0 + np.sqrt(side) * np.cross(U, V0)


def rotations(points: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) for each column of ``points`` (3 x n) [rad]: n x 3 x 3."""
    cr, cp, cy = np.cos(points)
    sr, sp, sy = np.sin(points)
    R = np.empty((points.shape[1], 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[:, 1, 0], R[:, 1, 1], R[:, 1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[:, 2, 0], R[:, 2, 1], R[:, 2, 2] = -sp, cp * sr, cp * cr
    return R


def pose_values(alpha1: float, alpha2: float, points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pose: inv_kappa [-], reachable (bool) and det(dtheta/dx) [rad^3/rad^3]."""
    points = np.asarray(points, dtype=float)
    w0 = home_intermediate_axes(alpha1, alpha2)
    uxw0 = np.cross(U, w0)  # the direction w_i moves in as theta_i grows, at theta_i = 0
    s_home = np.sign(np.einsum("ij,ij->i", uxw0, V0))  # sign of B at home: picks the home root
    uw = np.einsum("ij,ij->i", U, w0)  # = cos(alpha1)
    v = np.einsum("nab,ib->nia", rotations(points), V0)  # n x leg x 3
    uv = np.einsum("ij,nij->ni", U, v)
    a = np.einsum("ij,nij->ni", w0, v) - uw * uv
    b = np.einsum("ij,nij->ni", uxw0, v)
    c = uw * uv - np.cos(alpha2)
    disc = b * b - (c - a) * (a + c)
    reachable = np.all(disc > 0, axis=1)
    t = (a + c) / (-b - s_home * np.sqrt(np.maximum(disc, ROOT_FLOOR)))
    theta = 2 * np.arctan(t)  # [rad]
    ct, st = np.cos(theta)[..., None], np.sin(theta)[..., None]
    w = ct * w0 + st * uxw0 + (1 - ct) * (uw[:, None] * U)  # Rodrigues about u_i
    G = np.cross(w, v) / np.einsum("nij,nij->ni", np.cross(U, w), v)[..., None]  # rows: dtheta_i / d omega
    mu = np.linalg.eigvalsh(np.einsum("nki,nkj->nij", G, G))  # ascending eigenvalues of G^T G
    inv_kappa = np.sqrt(np.maximum(mu[:, 0], 0) / mu[:, 2])
    det = np.linalg.det(G) * np.cos(points[1])  # det(G E), det E = cos(pitch) for these angles
    return inv_kappa, reachable, det


def gci_and_share(design, points: np.ndarray, weights: np.ndarray) -> tuple[float, float]:
    """(GCI [-], feasible share of the weight [-]) for ``design`` (a dict with alpha1,
    alpha2 [rad], or a vector whose first two entries are those, as the toolkit's parameter
    vector) over ``points`` (3 x n: roll, pitch, yaw [rad]) with quadrature ``weights``
    (n). GCI is NaN if no pose is feasible."""
    alpha1, alpha2 = (design["alpha1"], design["alpha2"]) if hasattr(design, "keys") else tuple(design)[:2]
    inv_kappa, reachable, det = pose_values(float(alpha1), float(alpha2), points)
    home_det = pose_values(float(alpha1), float(alpha2), np.zeros((3, 1)))[2][0]
    home_sign = np.sign(home_det) if np.isfinite(home_det) else 0.0  # 0: every pose kept
    in_mode = ~(det * home_sign < 0)
    mask = reachable & (inv_kappa >= SINGULAR_TOLERANCE) & in_mode
    weights = np.asarray(weights, dtype=float)
    den = weights[mask].sum()
    share = den / weights.sum()
    return (float(np.dot(weights[mask], inv_kappa[mask]) / den) if den > 0 else float("nan")), float(share)


def gci(design, points: np.ndarray, weights: np.ndarray) -> float:
    """The GCI [-] alone (see ``gci_and_share``)."""
    return gci_and_share(design, points, weights)[0]

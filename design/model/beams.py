"""Link compliance from beam theory: straight beams and circular curved beams.

Conventions: a cantilever clamped at its root and loaded at its tip by a wrench
``w = (f, m)`` (force [N], then moment [N m]) in the **tip frame**; the tip displacement
``d = (delta, theta)`` (translation [m], rotation [rad]) in the same frame is ``d = C w``.
Tip frame: x along the beam's tangent at the tip (pointing away from the root), y and z
the section's principal axes (for an arc: y towards the centre, z along the arc's axis).

Strain energy (Castigliano): ``U = 1/2 int_0^s [N^2/EA + V_y^2/(k G A) + V_z^2/(k G A) +
T^2/(G J) + M_y^2/(E I_y) + M_z^2/(E I_z)] ds`` with the section resultants of the tip
wrench; ``C = d^2 U / dw^2 = int B(s)^T D B(s) ds``. Shear terms are dropped for
Euler-Bernoulli beams (``shear_factor=None``) and kept with factor k for Timoshenko.

- Straight beam of length L: the textbook closed forms (``straight_compliance``).
- Circular arc of radius R and angle alpha (``arc_compliance``): every entry of B(phi) is
  a combination of 1, cos(phi), sin(phi), so C = R sum_kl B_k^T D B_l G_kl with the
  closed-form integrals G_kl = int_0^alpha b_k b_l dphi of those three functions (the
  paper's section 3.1 derivation, done without its damaged coefficients).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Material:
    """An isotropic elastic material: Young's modulus ``E`` and shear modulus ``G`` [Pa]."""
    E: float  # Young's modulus [Pa]
    nu: float  # Poisson ratio

    @property
    def G(self) -> float:
        return self.E / (2 * (1 + self.nu))


@dataclass(frozen=True)
class Section:
    """A beam cross-section: area [m^2], second moments ``Iy``, ``Iz`` and torsion constant ``J`` [m^4], optional shear factor (Timoshenko)."""
    area: float  # [m^2]
    Iy: float  # second moment about the section's y axis [m^4]
    Iz: float  # about z [m^4]
    J: float  # torsion constant [m^4]
    shear_factor: float | None = None  # Timoshenko shear factor k; None: Euler-Bernoulli

    @staticmethod
    def rectangle(width: float, height: float, shear_factor: float | None = None) -> "Section":
        """width along y, height along z; torsion constant of a rectangle (Roark)."""
        a, b = max(width, height), min(width, height)
        J = a * b**3 * (1 / 3 - 0.21 * b / a * (1 - b**4 / (12 * a**4)))
        return Section(width * height, width * height**3 / 12, height * width**3 / 12, J, shear_factor)

    @staticmethod
    def circle(diameter: float, shear_factor: float | None = None) -> "Section":
        """A solid round section of ``diameter`` [m]."""
        r = diameter / 2
        I = math.pi * r**4 / 4
        return Section(math.pi * r * r, I, I, 2 * I, shear_factor)


def _D(section: Section, material: Material) -> np.ndarray:
    E, G = material.E, material.G
    k = section.shear_factor
    shear = 0.0 if k is None else 1 / (k * G * section.area)
    return np.diag([1 / (E * section.area), shear, shear, 1 / (G * section.J), 1 / (E * section.Iy), 1 / (E * section.Iz)])


def straight_compliance(length: float, section: Section, material: Material) -> np.ndarray:
    """6x6 tip compliance of a straight cantilever along x."""
    L, E, G = length, material.E, material.G
    EIy, EIz = E * section.Iy, E * section.Iz
    shear = 0.0 if section.shear_factor is None else L / (section.shear_factor * G * section.area)
    C = np.zeros((6, 6))
    C[0, 0] = L / (E * section.area)
    C[1, 1] = L**3 / (3 * EIz) + shear
    C[2, 2] = L**3 / (3 * EIy) + shear
    C[3, 3] = L / (G * section.J)
    C[4, 4] = L / EIy
    C[5, 5] = L / EIz
    C[1, 5] = C[5, 1] = L**2 / (2 * EIz)  # f_y -> theta_z, m_z -> delta_y
    C[2, 4] = C[4, 2] = -(L**2) / (2 * EIy)  # f_z -> theta_y, m_y -> delta_z
    return C


def _arc_frames(phi: float) -> np.ndarray:
    """Columns: tangent, towards the centre, arc axis, at angle phi (root at phi = 0)."""
    c, s = math.cos(phi), math.sin(phi)
    return np.array([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 1.0]])


def _arc_point(R: float, phi: float) -> np.ndarray:
    return R * np.array([math.cos(phi), math.sin(phi), 0.0])


def _arc_resultants(R: float, alpha: float, phi: float) -> np.ndarray:
    """B(phi): section resultants (N, V_y, V_z, T, M_y, M_z) in the section frame per
    unit tip wrench (f, m) in the tip frame."""
    Ft, Fs = _arc_frames(alpha), _arc_frames(phi)
    arm = _arc_point(R, alpha) - _arc_point(R, phi)
    skew = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]], [-arm[1], arm[0], 0]])
    B = np.zeros((6, 6))
    B[:3, :3] = Fs.T @ Ft  # the force, in section axes
    B[3:, :3] = Fs.T @ skew @ Ft  # its moment about the section: arm x f
    B[3:, 3:] = Fs.T @ Ft  # the tip moment
    return B


def arc_compliance(radius: float, angle: float, section: Section, material: Material) -> np.ndarray:
    """6x6 tip compliance of a circular cantilever arc (closed form, module docstring)."""
    if not (radius > 0 and 0 < angle < 2 * math.pi):
        raise ValueError(f"arc radius {radius} must be > 0 and angle {angle} in (0, 2 pi)")
    a = angle
    # B(phi) = B0 + B1 cos(phi) + B2 sin(phi): solve from three angles (exact: B is in that span)
    samples = (0.0, a / 2, a)
    basis = np.array([[1.0, math.cos(p), math.sin(p)] for p in samples])
    values = np.array([_arc_resultants(radius, a, p) for p in samples])  # 3 x 6 x 6
    coeffs = np.linalg.solve(basis, values.reshape(3, 36)).reshape(3, 6, 6)
    s, c = math.sin(a), math.cos(a)
    G = np.array([  # int_0^a b_k b_l dphi for b = (1, cos, sin)
        [a, s, 1 - c],
        [s, (a + s * c) / 2, s * s / 2],
        [1 - c, s * s / 2, (a - s * c) / 2],
    ])
    D = _D(section, material)
    C = sum(G[k, l] * coeffs[k].T @ D @ coeffs[l] for k in range(3) for l in range(3))
    return radius * (C + C.T) / 2


def arc_tip_frame(radius: float, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Tip position and tip frame (columns) of the arc in its own frame (root at (R,0,0))."""
    return _arc_point(radius, angle), _arc_frames(angle)


def chain_compliance(points: np.ndarray, frames: list[np.ndarray], section: Section, material: Material) -> np.ndarray:
    """Tip compliance of a chain of straight elements through ``points`` (k+1 x 3), each
    element's section axes given by ``frames`` (columns: along, y, z), expressed in the
    last element's frame: the finite-element approximation of a curved beam."""
    C = np.zeros((6, 6))
    tip = points[-1]
    F_tip = frames[-1]
    for i in range(len(points) - 1):
        L = float(np.linalg.norm(points[i + 1] - points[i]))
        Ce = straight_compliance(L, section, material)
        F = frames[i]
        # element tip wrench from the global tip wrench (tip frame): transport to the element end
        arm = tip - points[i + 1]
        skew = np.array([[0, -arm[2], arm[1]], [arm[2], 0, -arm[0]], [-arm[1], arm[0], 0]])
        T = np.zeros((6, 6))
        T[:3, :3] = F.T @ F_tip
        T[3:, :3] = F.T @ skew @ F_tip
        T[3:, 3:] = F.T @ F_tip
        C += T.T @ Ce @ T  # the element's deformation carried rigidly to the tip
    return C

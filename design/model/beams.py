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

Symbolic counterparts (``*_expr``) take floats or CasADi ``SX`` scalars for the geometry
(length, radius, arc angle) and the section dimensions (``Section.circle_expr``,
``Section.rectangle_expr``) and return a CasADi 6x6 when any input is symbolic, else the
numpy array of the numeric function (equal to round-off). They use no numpy linear
algebra on symbols: for the arc, with psi = alpha - phi (the angle from the section to the
tip), the section frame seen from the tip frame is the rotation Rz(psi) and the lever arm is
R (sin psi, 1 - cos psi, 0), so B = P0 + P1 cos psi + P2 sin psi with constant P_k, and
expanding cos psi, sin psi in phi gives B0 = P0, B1 = cos(alpha) P1 + sin(alpha) P2,
B2 = sin(alpha) P1 - cos(alpha) P2 with no division. Round-off (as in ``arc_compliance``):
the G_kl combinations cancel for small angles (bending compliances are O(alpha^3) from
O(alpha) terms), relative error ~ eps / alpha^2; the axial entries also carry the bending
terms of size R^3 alpha / EI, relative error ~ eps (R / r)^2 with r = sqrt(I / A) the radius
of gyration (e.g. 2e-6 for R / r = 1e5). For very flat arcs use ``straight_compliance_expr``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from pardesign.model import symbolic as sm
from pardesign.model.symbolic import ca  # imported at first use
from pardesign.model.symbolic import Matrix, Scalar, Vector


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
    # float, or a CasADi expression when built by the ``*_expr`` constructors (design variables)
    area: Scalar  # [m^2]
    Iy: Scalar  # second moment about the section's y axis [m^4]
    Iz: Scalar  # about z [m^4]
    J: Scalar  # torsion constant [m^4]
    shear_factor: float | None = None  # Timoshenko shear factor k; None: Euler-Bernoulli

    @staticmethod
    def rectangle(width: float, height: float, shear_factor: float | None = None) -> "Section":
        """width along y, height along z; torsion constant of a rectangle (Roark)."""
        return Section.rectangle_expr(width, height, shear_factor, "width" if width >= height else "height")

    @staticmethod
    def circle(diameter: float, shear_factor: float | None = None) -> "Section":
        """A solid round section of ``diameter`` [m]."""
        return Section.circle_expr(diameter, shear_factor)

    @staticmethod
    def rectangle_expr(width: Scalar, height: Scalar, shear_factor: float | None = None,
                       larger: Literal["width", "height"] = "width") -> "Section":
        """``rectangle`` for float or CasADi ``width`` (along y) and ``height`` (along z) [m].

        Roark's torsion constant needs the larger side ``a`` and the smaller ``b``; instead
        of ``max``/``min`` (a kink of dJ at the square, where the formula is not symmetric)
        the caller states which side is the larger one: ``larger="width"`` (default) assumes
        width >= height, ``larger="height"`` the reverse. Equal to ``rectangle`` when the
        assumption holds (a numeric violation raises ``ValueError``; for symbols it is the
        optimiser's constraint to keep, the formula overestimates J beyond it)."""
        a, b = (width, height) if larger == "width" else (height, width)
        if not sm.is_symbolic(a, b) and a < b:
            raise ValueError(f"rectangle_expr(larger={larger!r}) needs the {larger} >= the other side, got {width} x {height}")
        J = a * b**3 * (1 / 3 - 0.21 * b / a * (1 - b**4 / (12 * a**4)))  # same expression as ``rectangle``
        return Section(width * height, width * height**3 / 12, height * width**3 / 12, J, shear_factor)

    @staticmethod
    def circle_expr(diameter: Scalar, shear_factor: float | None = None) -> "Section":
        """``circle`` for a float or CasADi ``diameter`` [m] (same expressions)."""
        r = diameter / 2
        I = math.pi * r**4 / 4
        return Section(math.pi * r * r, I, I, 2 * I, shear_factor)

    def is_symbolic(self) -> bool:
        """True if any of the section's constants is a CasADi expression."""
        return sm.is_symbolic(self.area, self.Iy, self.Iz, self.J)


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
    C: np.ndarray = sum((G[k, l] * coeffs[k].T @ D @ coeffs[l] for k in range(3) for l in range(3)), np.zeros((6, 6)))
    return radius * (C + C.T) / 2


def arc_tip_frame(radius: float, angle: float) -> tuple[np.ndarray, np.ndarray]:
    """Tip position and tip frame (columns) of the arc in its own frame (root at (R,0,0))."""
    return _arc_point(radius, angle), _arc_frames(angle)


# --- symbolic counterparts (floats or CasADi SX) ------------------------------------------


def _matrix(rows: list[list[Scalar]], symbolic: bool) -> Matrix:
    """A matrix from nested lists of scalars: CasADi when ``symbolic`` (so that numeric
    pieces join symbolic ones in one backend), else a float numpy array."""
    if symbolic:
        return ca.vertcat(*[ca.horzcat(*r) for r in rows])
    return np.array(rows, dtype=float)


def _D_diag(section: Section, material: Material) -> list[Scalar]:
    """Diagonal of ``_D`` (the section flexibilities, per unit length) as scalars."""
    E, G = material.E, material.G
    k = section.shear_factor
    shear = 0.0 if k is None else 1 / (k * G * section.area)
    return [1 / (E * section.area), shear, shear, 1 / (G * section.J), 1 / (E * section.Iy), 1 / (E * section.Iz)]


def _any_symbolic(section: Section, material: Material, *args: Scalar) -> bool:
    return sm.is_symbolic(*args, section.area, section.Iy, section.Iz, section.J, material.E, material.nu)


def straight_compliance_expr(length: Scalar, section: Section, material: Material) -> Matrix:
    """``straight_compliance`` for a float or CasADi ``length`` [m] and section: a CasADi
    6x6 if anything is symbolic, else the numpy array (the same expressions, so equal)."""
    L, E, G = length, material.E, material.G
    EIy, EIz = E * section.Iy, E * section.Iz
    shear = 0.0 if section.shear_factor is None else L / (section.shear_factor * G * section.area)
    C: list[list[Scalar]] = [[0.0] * 6 for _ in range(6)]
    C[0][0] = L / (E * section.area)
    C[1][1] = L**3 / (3 * EIz) + shear
    C[2][2] = L**3 / (3 * EIy) + shear
    C[3][3] = L / (G * section.J)
    C[4][4] = L / EIy
    C[5][5] = L / EIz
    C[1][5] = C[5][1] = L**2 / (2 * EIz)  # f_y -> theta_z, m_z -> delta_y
    C[2][4] = C[4][2] = -(L**2) / (2 * EIy)  # f_z -> theta_y, m_y -> delta_z
    return _matrix(C, _any_symbolic(section, material, length))


def _arc_basis(R: Scalar, ca_: Scalar, sa_: Scalar) -> tuple[list[list[Scalar]], ...]:
    """B0, B1, B2 of B(phi) = B0 + B1 cos phi + B2 sin phi, analytically.

    With psi = alpha - phi: section-from-tip rotation Rz(psi) = [[c, -s, 0], [s, c, 0],
    [0, 0, 1]] (c = cos psi, s = sin psi) on the force and on the moment, and the moment of
    the force skew(r) Rz(psi) with r = R (s, 1 - c, 0) in section axes, which is
    [[0, 0, R(1 - c)], [0, 0, -R s], [R(1 - c), R s, 0]]. So B = P0 + P1 c + P2 s, and
    c = cos(alpha) cos phi + sin(alpha) sin phi, s = sin(alpha) cos phi - cos(alpha) sin phi.
    """
    P = [[[0.0] * 6 for _ in range(6)] for _ in range(3)]  # coefficients of 1, cos psi, sin psi
    for o in (0, 3):  # the rotation Rz(psi), on the force block and on the moment block
        P[1][o][o] = P[1][o + 1][o + 1] = 1.0
        P[2][o][o + 1], P[2][o + 1][o] = -1.0, 1.0
        P[0][o + 2][o + 2] = 1.0
    # moment of the tip force about the section: skew(r) Rz(psi)
    P[0][3][2], P[1][3][2] = R, -R
    P[2][4][2] = -R
    P[0][5][0], P[1][5][0] = R, -R
    P[2][5][1] = R
    B0 = P[0]
    B1 = [[ca_ * P[1][i][j] + sa_ * P[2][i][j] for j in range(6)] for i in range(6)]
    B2 = [[sa_ * P[1][i][j] - ca_ * P[2][i][j] for j in range(6)] for i in range(6)]
    return B0, B1, B2


def arc_compliance_expr(radius: Scalar, angle: Scalar, section: Section, material: Material) -> Matrix:
    """``arc_compliance`` for float or CasADi ``radius`` [m], ``angle`` [rad] and section:
    C = R sum_kl G_kl B_k^T D B_l with B_k derived analytically (``_arc_basis``), no solve
    and no division by a function of the angle. Valid for radius > 0 and angle in
    (0, 2 pi) (checked for numeric inputs only; for symbols it is the caller's bound)."""
    if not sm.is_symbolic(radius) and not radius > 0:
        raise ValueError(f"arc radius {radius} must be > 0")
    if not sm.is_symbolic(angle) and not 0 < angle < 2 * math.pi:
        raise ValueError(f"arc radius {radius}: the angle {angle} must be in (0, 2 pi)")
    symbolic = _any_symbolic(section, material, radius, angle)
    a = angle
    s, c = sm.sin(a), sm.cos(a)
    B = [_matrix(b, symbolic) for b in _arc_basis(radius, c, s)]
    G = [  # int_0^a b_k b_l dphi for b = (1, cos, sin)
        [a, s, 1 - c],
        [s, (a + s * c) / 2, s * s / 2],
        [1 - c, s * s / 2, (a - s * c) / 2],
    ]
    d = _D_diag(section, material)
    D = ca.diag(ca.vertcat(*d)) if symbolic else np.diag(np.array(d, dtype=float))
    DB = [sm.matmul(D, B[l]) for l in range(3)]
    C = sum((G[k][l] * sm.matmul(B[k].T, DB[l]) for k in range(3) for l in range(3)), start=0 * DB[0])
    return radius * (C + C.T) / 2  # exact symmetry (G is symmetric): removes round-off only


def arc_tip_frame_expr(radius: Scalar, angle: Scalar) -> tuple[Vector, Matrix]:
    """``arc_tip_frame`` for float or CasADi ``radius`` [m] and ``angle`` [rad]: the tip
    position (3-vector) and the tip frame (columns: tangent, towards the centre, axis)."""
    c, s = sm.cos(angle), sm.sin(angle)
    point = sm.vec3(radius * c, radius * s, 0.0)
    frame = sm.matrix3([[-s, -c, 0.0], [c, -s, 0.0], [0.0, 0.0, 1.0]])
    if sm.is_symbolic(radius) and not sm.is_symbolic(angle):
        frame = ca.SX(frame)  # one backend for the pair when the radius is the symbol
    return point, frame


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

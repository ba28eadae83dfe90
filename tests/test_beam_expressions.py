"""Symbolic (CasADi SX) beam compliances: agreement with the numpy functions, derivatives
against finite differences, and closed forms derived by hand (not by the code).

Entry scale: a compliance is positive semidefinite, so |C_ij| <= sqrt(C_ii C_jj); errors are
measured entry by entry against that scale (the entries span ~10 decades: axial L/EA vs
bending L^3/EI), which a max-norm relative error would hide.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from pardesign.model import beams

STEEL = beams.Material(2.1e11, 0.3)
RNG = np.random.default_rng(20240611)
SHEAR_FACTORS = (None, 0.85)


def _scale(C: np.ndarray) -> np.ndarray:
    d = np.abs(np.diag(C))
    return np.sqrt(np.outer(d, d))


def _entry_error(A: np.ndarray, B: np.ndarray) -> float:
    return float((np.abs(A - B) / _scale(B)).max())


def _sym(*names: str) -> list[ca.SX]:
    return [ca.SX.sym(n) for n in names]


def _cases(n: int = 4) -> list[dict[str, float]]:
    """Random designs: lengths/radii 5-30 cm, arc angles 0.3-6 rad, sides 4-15 mm with
    width > height (the ``rectangle_expr`` default), diameters 4-15 mm."""
    out = []
    for _ in range(n):
        w, h = sorted(RNG.uniform(0.004, 0.015, 2), reverse=True)
        out.append(dict(L=RNG.uniform(0.05, 0.3), R=RNG.uniform(0.05, 0.2), a=RNG.uniform(0.3, 2 * math.pi - 0.3),
                        w=float(w), h=float(h), d=RNG.uniform(0.004, 0.015)))
    return out


CASES = _cases()


# (1) the expressions, evaluated through a casadi.Function, equal the numpy functions ----


@pytest.mark.parametrize("k", SHEAR_FACTORS)
def test_expressions_evaluate_to_the_numpy_functions(k):
    L, R, a, w, h, d = _sym("L", "R", "a", "w", "h", "d")
    rect, circ = beams.Section.rectangle_expr(w, h, k), beams.Section.circle_expr(d, k)
    f = ca.Function("f", [L, R, a, w, h, d], [beams.straight_compliance_expr(L, rect, STEEL), beams.straight_compliance_expr(L, circ, STEEL),
                                              beams.arc_compliance_expr(R, a, rect, STEEL), beams.arc_compliance_expr(R, a, circ, STEEL),
                                              *beams.arc_tip_frame_expr(R, a)])
    worst = 0.0
    for c in CASES:
        out = [np.array(o) for o in f(c["L"], c["R"], c["a"], c["w"], c["h"], c["d"])]
        r_num, c_num = beams.Section.rectangle(c["w"], c["h"], k), beams.Section.circle(c["d"], k)
        ref = [beams.straight_compliance(c["L"], r_num, STEEL), beams.straight_compliance(c["L"], c_num, STEEL),
               beams.arc_compliance(c["R"], c["a"], r_num, STEEL), beams.arc_compliance(c["R"], c["a"], c_num, STEEL)]
        for got, want in zip(out[:4], ref):
            worst = max(worst, _entry_error(got, want))
        p, F = beams.arc_tip_frame(c["R"], c["a"])
        np.testing.assert_allclose(out[4].ravel(), p, rtol=0, atol=1e-15 * c["R"])
        np.testing.assert_allclose(out[5], F, rtol=0, atol=1e-15)
    assert worst < 1e-12, worst


def test_float_inputs_give_numpy_arrays_equal_to_the_numpy_functions():
    c = CASES[0]
    rect = beams.Section.rectangle_expr(c["w"], c["h"], 0.85)
    assert rect == beams.Section.rectangle(c["w"], c["h"], 0.85)  # same expressions: bitwise equal
    assert beams.Section.circle_expr(c["d"]) == beams.Section.circle(c["d"])
    C = beams.arc_compliance_expr(c["R"], c["a"], rect, STEEL)
    assert isinstance(C, np.ndarray) and C.shape == (6, 6)
    assert _entry_error(C, beams.arc_compliance(c["R"], c["a"], rect, STEEL)) < 1e-12
    S = beams.straight_compliance_expr(c["L"], rect, STEEL)
    assert isinstance(S, np.ndarray) and np.array_equal(S, beams.straight_compliance(c["L"], rect, STEEL))


def test_mixed_numeric_and_symbolic_inputs_give_casadi_equal_to_the_numeric_functions():
    a = ca.SX.sym("a")
    section = beams.Section.circle(0.01)
    C = beams.arc_compliance_expr(0.1, a, section, STEEL)  # only the angle symbolic
    assert isinstance(C, ca.SX) and C.shape == (6, 6)
    at = ca.Function("C", [a], [C])
    for angle in (0.3, 1.2, 2.5):  # substituted, the expression is the numeric compliance
        assert _entry_error(np.array(at(angle)), beams.arc_compliance(0.1, angle, section, STEEL)) < 1e-12
    R = ca.SX.sym("R")
    p, F = beams.arc_tip_frame_expr(R, 1.0)
    tip = ca.Function("tip", [R], [p, F])
    for radius in (0.05, 0.2):
        p_num, F_num = beams.arc_tip_frame(radius, 1.0)
        p_sym, F_sym = (np.array(v) for v in tip(radius))
        np.testing.assert_allclose(p_sym.ravel(), p_num, rtol=0, atol=1e-15 * radius)
        np.testing.assert_allclose(F_sym, F_num, rtol=0, atol=1e-15)


# (2) derivatives (casadi jacobian) against central differences of the numpy functions --


def _numeric(kind: str, k: float | None, x: np.ndarray) -> np.ndarray:
    if kind == "straight_rect":
        return beams.straight_compliance(x[0], beams.Section.rectangle(x[1], x[2], k), STEEL)
    if kind == "straight_circ":
        return beams.straight_compliance(x[0], beams.Section.circle(x[1], k), STEEL)
    if kind == "arc_rect":
        return beams.arc_compliance(x[0], x[1], beams.Section.rectangle(x[2], x[3], k), STEEL)
    return beams.arc_compliance(x[0], x[1], beams.Section.circle(x[2], k), STEEL)


def _symbolic(kind: str, k: float | None) -> tuple[ca.SX, ca.SX]:
    if kind == "straight_rect":
        L, w, h = _sym("L", "w", "h")
        return ca.vertcat(L, w, h), beams.straight_compliance_expr(L, beams.Section.rectangle_expr(w, h, k), STEEL)
    if kind == "straight_circ":
        L, d = _sym("L", "d")
        return ca.vertcat(L, d), beams.straight_compliance_expr(L, beams.Section.circle_expr(d, k), STEEL)
    if kind == "arc_rect":
        R, a, w, h = _sym("R", "a", "w", "h")
        return ca.vertcat(R, a, w, h), beams.arc_compliance_expr(R, a, beams.Section.rectangle_expr(w, h, k), STEEL)
    R, a, d = _sym("R", "a", "d")
    return ca.vertcat(R, a, d), beams.arc_compliance_expr(R, a, beams.Section.circle_expr(d, k), STEEL)


def _point(kind: str, c: dict[str, float]) -> np.ndarray:
    keys = {"straight_rect": "Lwh", "straight_circ": "Ld", "arc_rect": "Rawh", "arc_circ": "Rad"}[kind]
    return np.array([c[q] for q in keys])


@pytest.mark.parametrize("k", SHEAR_FACTORS)
@pytest.mark.parametrize("kind", ["straight_rect", "straight_circ", "arc_rect", "arc_circ"])
def test_jacobians_match_central_differences(kind, k):
    """Central differences with relative step 1e-5: truncation ~1e-10, round-off ~
    eps * cond / 1e-5 ~ 1e-10 of the entry scale. Tolerance: 1e-6 relative to each
    derivative, plus 1e-8 of sqrt(C_ii C_jj) / |x_j| for derivatives that vanish."""
    x, C = _symbolic(kind, k)
    jac = ca.Function("j", [x], [ca.jacobian(ca.vec(C), x)])  # vec: column-major, as order="F"
    worst = 0.0
    for c in CASES:
        x0 = _point(kind, c)
        J = np.array(jac(x0))
        scale = _scale(_numeric(kind, k, x0)).ravel(order="F")
        for j in range(len(x0)):
            step = 1e-5 * x0[j]
            xp, xm = x0.copy(), x0.copy()
            xp[j] += step
            xm[j] -= step
            fd = (_numeric(kind, k, xp) - _numeric(kind, k, xm)).ravel(order="F") / (2 * step)
            err = np.abs(J[:, j] - fd) / (np.abs(fd) + 1e-2 * scale / abs(x0[j]))
            worst = max(worst, float(err.max()))
    assert worst < 1e-6, worst


# (3) closed forms derived by hand -------------------------------------------------------


def test_straight_beam_textbook_bending_and_coupling():
    """Cantilever, tip force P along y (bending about z, I_z = h w^3 / 12 for width w along
    y): delta = P L^3 / (3 E I_z), theta_z = P L^2 / (2 E I_z); d delta / dL = L^2 / (E I_z)."""
    L, w, h = _sym("L", "w", "h")
    C = beams.straight_compliance_expr(L, beams.Section.rectangle_expr(w, h), STEEL)
    f = ca.Function("f", [L, w, h], [C[1, 1], C[1, 5], C[2, 2], ca.jacobian(C[1, 1], L)])
    Lv, wv, hv = 0.25, 0.012, 0.006
    Iz, Iy, E = hv * wv**3 / 12, wv * hv**3 / 12, STEEL.E
    c11, c15, c22, dc11 = (float(v) for v in f(Lv, wv, hv))
    assert c11 == pytest.approx(Lv**3 / (3 * E * Iz), rel=1e-12)
    assert c15 == pytest.approx(Lv**2 / (2 * E * Iz), rel=1e-12)
    assert c22 == pytest.approx(Lv**3 / (3 * E * Iy), rel=1e-12)
    assert dc11 == pytest.approx(Lv**2 / (E * Iz), rel=1e-12)


def test_square_torsion_constant_matches_the_exact_value():
    """Saint-Venant's exact torsion constant of a square of side a is 0.1406 a^4
    (Timoshenko & Goodier); Roark's formula at b = a gives (1/3 - 0.21 * 11/12) a^4
    = 0.14083 a^4, within 0.2 %."""
    a = ca.SX.sym("a")
    J = float(ca.Function("J", [a], [beams.Section.rectangle_expr(a, a).J])(0.01))
    assert J == pytest.approx(0.1406e-8, rel=2e-3)


def test_small_arc_tends_to_the_straight_beam_of_the_same_length():
    """An arc of length L = R alpha, alpha -> 0, tends to the straight beam of length L,
    to first order in alpha. The largest first-order terms (by hand, bending about z, psi
    from the tip): a tangential tip force bends the arc with M = R (1 - cos psi) ~ R psi^2 / 2,
    so C_01 = R^3 / EI int_0^alpha (1 - cos) sin dpsi ~ L^3 alpha / (8 EI) and C_05 ~ L^2 alpha
    / (6 EI), which are (sqrt(3) / 8) lam alpha and lam alpha / 6 of the entry scale
    sqrt(C_ii C_jj), lam = L sqrt(A / I_z) the slenderness (~104 here). Tolerance: every
    entry within 0.3 lam alpha of the straight beam, the error first order (shrinks 8-12x
    for alpha / 10), and C_01 equal to L^3 alpha / (8 EI) to 1e-3 (its relative corrections:
    alpha^2 / 6 from the curvature, -4 / lam^2 = -3.7e-4 from the axial term). Round-off of
    the closed form (eps (R / r_gyration)^2 ~ 3e-6 at alpha = 1e-3) is far below."""
    R, a = _sym("R", "a")
    section = beams.Section.rectangle(0.01, 0.006)
    f = ca.Function("f", [R, a], [beams.arc_compliance_expr(R, a, section, STEEL)])
    L = 0.3
    lam = L * math.sqrt(section.area / section.Iz)
    EI = STEEL.E * section.Iz
    straight = beams.straight_compliance(L, section, STEEL)
    errors = []
    for alpha in (1e-2, 1e-3):
        C = np.array(f(L / alpha, alpha))
        errors.append(_entry_error(C, straight))
        assert errors[-1] < 0.3 * lam * alpha, (alpha, errors[-1], lam)
        assert C[0, 1] == pytest.approx(L**3 * alpha / (8 * EI), rel=1e-3)
    assert 8 < errors[0] / errors[1] < 12, errors


def test_semicircle_matches_castigliano():
    """Semicircle (alpha = pi), radius R, clamped at phi = 0, tip at phi = pi; section at phi
    with tangent t = (-sin, cos, 0), towards the centre n = (-cos, -sin, 0); tip frame
    x = t(pi) = -Y, y = n(pi) = +X (along the diameter), z = Z. Lever arm section -> tip
    r = R(-1 - cos phi, -sin phi, 0). By hand (resultant per unit tip load, ds = R dphi):
      tip force +X (tip y): N = -sin, V_y = -cos, M_z = R sin  ->
        C_11 = R [pi/2 /EA + pi/2 /kGA + R^2 pi/2 /EI]
      tip force -Y (tip x): N = -cos, V_y = sin, M_z = R (1 + cos)  ->
        C_00 = R [pi/2 /EA + pi/2 /kGA + R^2 (3 pi / 2) /EI]   (int (1+cos)^2 = 3 pi / 2)
        C_01 = R [int sin cos /EA - int sin cos /kGA + R^2 int sin (1 + cos) /EI] = 2 R^3 / EI
      tip moment about z: M_z = 1  -> C_15 = R^2 int sin /EI = 2 R^2 / EI, C_55 = pi R / EI
      tip force Z: V_z = 1, torsion T = m.t = R (1 + cos), bending about n: M_y = -R sin ->
        C_22 = R [pi /kGA + R^2 (3 pi / 2) /GJ + R^2 pi/2 /EI]
    (the classical 3 pi P R^3 / (2 E I) and pi P R^3 / (2 E I) plus axial and shear terms)."""
    Rs, ds = _sym("R", "d")
    k = 0.85
    f = ca.Function("f", [Rs, ds], [beams.arc_compliance_expr(Rs, math.pi, beams.Section.circle_expr(ds, k), STEEL)])
    R, d = 0.12, 0.01
    C = np.array(f(R, d))
    A, I = math.pi * d**2 / 4, math.pi * d**4 / 64
    EA, kGA, EI, GJ = STEEL.E * A, k * STEEL.G * A, STEEL.E * I, STEEL.G * 2 * I
    pi = math.pi
    assert C[1, 1] == pytest.approx(R * (pi / 2 / EA + pi / 2 / kGA + R**2 * pi / 2 / EI), rel=1e-12)
    assert C[0, 0] == pytest.approx(R * (pi / 2 / EA + pi / 2 / kGA + R**2 * 3 * pi / 2 / EI), rel=1e-12)
    assert C[0, 1] == pytest.approx(2 * R**3 / EI, rel=1e-12)
    assert C[1, 5] == pytest.approx(2 * R**2 / EI, rel=1e-12)
    assert C[5, 5] == pytest.approx(pi * R / EI, rel=1e-12)
    assert C[2, 2] == pytest.approx(R * (pi / kGA + R**2 * 3 * pi / 2 / GJ + R**2 * pi / 2 / EI), rel=1e-12)


def test_numeric_violations_of_the_stated_assumptions_are_refused():
    with pytest.raises(ValueError, match="larger='width'"):
        beams.Section.rectangle_expr(0.005, 0.01)
    tall = beams.Section.rectangle_expr(0.005, 0.01, larger="height")
    assert tall == beams.Section.rectangle(0.005, 0.01)
    with pytest.raises(ValueError, match=r"in \(0, 2 pi\)"):
        beams.arc_compliance_expr(0.1, 2 * math.pi, beams.Section.circle(0.01), STEEL)
    with pytest.raises(ValueError, match="must be > 0"):
        beams.arc_compliance_expr(-0.1, 1.0, beams.Section.circle(0.01), STEEL)

"""Beam compliance: closed forms, the textbook quarter circle, and finite-element chains."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pardesign.model import beams

STEEL = beams.Material(2.1e11, 0.3)
SQUARE = beams.Section.rectangle(0.01, 0.01)


def _arc_chain(R: float, alpha: float, n: int) -> np.ndarray:
    """Tip compliance of n straight elements on the chords of the arc (in the arc's tip
    frame: tangent, towards the centre, axis)."""
    phis = np.linspace(0, alpha, n + 1)
    pts = np.array([[R * math.cos(p), R * math.sin(p), 0.0] for p in phis])
    frames = []
    for i in range(n):
        x = pts[i + 1] - pts[i]
        x /= np.linalg.norm(x)
        z = np.array([0.0, 0.0, 1.0])
        frames.append(np.column_stack([x, np.cross(z, x), z]))
    C = beams.chain_compliance(pts, frames, SQUARE, STEEL)
    # express in the exact tip frame (the last chord is turned by alpha / 2n from the tangent)
    _, F_tip = beams.arc_tip_frame(R, alpha)
    T = np.kron(np.eye(2), F_tip.T @ frames[-1])
    return T @ C @ T.T


def test_quarter_circle_textbook_values():
    """Bending only (EI), tip loads of a quarter-circle cantilever: towards the centre
    pi P R^3 / (4 EI), along the tangent (3 pi / 4 - 2) P R^3 / EI, cross term P R^3 / (2 EI)."""
    R = 0.2
    rigid_axial = beams.Section(1e6, SQUARE.Iy, SQUARE.Iz, 1e6)  # axial and torsion made rigid
    C = beams.arc_compliance(R, math.pi / 2, rigid_axial, STEEL)
    EI = STEEL.E * SQUARE.Iz
    assert C[1, 1] == pytest.approx(math.pi * R**3 / (4 * EI), rel=1e-9)
    assert C[0, 0] == pytest.approx((3 * math.pi / 4 - 2) * R**3 / EI, rel=1e-6)
    assert abs(C[0, 1]) == pytest.approx(R**3 / (2 * EI), rel=1e-6)
    assert C[5, 5] == pytest.approx(R * math.pi / 2 / EI, rel=1e-9)  # a tip moment about the arc axis


def test_arc_tends_to_straight_beam_when_the_radius_grows():
    L = 0.3
    for R in (1e3, 1e4):
        C_arc = beams.arc_compliance(R, L / R, SQUARE, STEEL)
        C_straight = beams.straight_compliance(L, SQUARE, STEEL)
        assert np.abs(C_arc - C_straight).max() <= 5 * L / R * np.abs(C_straight).max()


def test_finite_element_chain_converges_to_the_closed_form_as_n_to_the_minus_two():
    R, alpha = 0.1, math.pi / 2
    exact = beams.arc_compliance(R, alpha, SQUARE, STEEL)
    errors = []
    for n in (8, 16, 32, 64):
        errors.append(np.linalg.norm(_arc_chain(R, alpha, n) - exact) / np.linalg.norm(exact))
    rates = [math.log2(errors[i] / errors[i + 1]) for i in range(3)]
    assert errors[-1] < 1e-3
    assert all(1.8 < r < 2.2 for r in rates), (errors, rates)


def _series(length: float, n: int, section, material) -> np.ndarray:
    """Tip compliance of n equal straight segments in series, composed by statics alone:
    the tip wrench moved to each segment's tip (m_i = m + r x f), that segment's own tip
    twist carried rigidly to the beam tip (delta += theta_i x r)."""
    Cs = beams.straight_compliance(length / n, section, material)
    total = np.zeros((6, 6))
    for i in range(n):
        r = np.array([length - (i + 1) * length / n, 0.0, 0.0])  # segment tip -> beam tip
        W = np.eye(6)
        W[3:, :3] = np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
        total += W.T @ Cs @ W
    return total


@pytest.mark.parametrize("shear_factor", [None, 0.9])
def test_straight_compliance_composes_in_series_to_itself(shear_factor):
    """Cutting a cantilever into segments must not change it: checks the length scaling
    and the sign and size of every bending coupling, with and without shear."""
    section = beams.Section.circle(0.02, shear_factor=shear_factor)
    whole = beams.straight_compliance(0.5, section, STEEL)
    assert np.allclose(whole, whole.T) and np.all(np.linalg.eigvalsh(whole) > 0)
    np.testing.assert_allclose(_series(0.5, 7, section, STEEL), whole, rtol=1e-12, atol=1e-12 * np.abs(whole).max())


def test_straight_tip_deflections_match_the_textbook_cantilever():
    """delta = P L^3 / (3 E I) + P L / (k G A), theta = P L^2 / (2 E I), twist = T L / (G J)
    with I = pi d^4 / 64, A = pi d^2 / 4, J = pi d^4 / 32 of a solid round bar."""
    L, d, k = 0.5, 0.02, 0.9
    I, A, J = math.pi * d**4 / 64, math.pi * d**2 / 4, math.pi * d**4 / 32
    C = beams.straight_compliance(L, beams.Section.circle(d, shear_factor=k), STEEL)
    assert C[1, 1] == pytest.approx(L**3 / (3 * STEEL.E * I) + L / (k * STEEL.G * A), rel=1e-12)
    assert C[5, 1] == pytest.approx(L**2 / (2 * STEEL.E * I), rel=1e-12)  # +f_y turns the tip about +z
    assert C[4, 2] == pytest.approx(-(L**2) / (2 * STEEL.E * I), rel=1e-12)  # +f_z turns it about -y
    assert C[3, 3] == pytest.approx(L / (STEEL.G * J), rel=1e-12)
    assert C[0, 0] == pytest.approx(L / (STEEL.E * A), rel=1e-12)
    with pytest.raises(ValueError, match="arc radius"):
        beams.arc_compliance(0.1, 0.0, SQUARE, STEEL)

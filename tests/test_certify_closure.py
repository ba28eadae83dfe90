"""``certify``'s generic path (``pardesign.analysis.certify_closure``: Krawczyk's test on
the closure equations) against what does not go through it: the five-bar's singular loci
written by hand (its elbows-out inverse kinematics, the collinearity of the distal links
for type II, the reach circles for type I), and the Pinocchio path at random poses of the
proved boxes of the five-bar and the 3-RPR."""

from __future__ import annotations

import json

import numpy as np
import pytest

import pardesign
from pardesign.analysis.certify import PROVED, certify
from pardesign.analysis.indices import IndexSettings, index_model
from pardesign.errors import IndexSetupError
from pardesign.testing import reduced, run_main

try:
    from pardesign.analysis.intervals import require_codac

    require_codac()
except IndexSetupError:
    pytest.skip("codac (the [certify] extra) is not installed", allow_module_level=True)

# the five-bar's default design, written here (the declaration's defaults, checked below)
L1, L2, D = 0.25, 0.3, 0.2
BASE = (np.array([-D / 2, 0.0]), np.array([D / 2, 0.0]))
PRECISION = 0.04 if reduced() else 0.02
TYPE2_BOX = [(-0.05, 0.05), (0.12, 0.2)]  # the type-II curve crosses it near y = 0.15
TYPE1_BOX = [(-0.02, 0.02), (0.48, 0.56)]  # the reach circles (radius l1 + l2 about A_i) cross it near y = 0.54


def elbows(P: np.ndarray) -> list[np.ndarray] | None:
    """The elbows C_1, C_2 of the elbows-out mode (the declaration's docstring), or None
    out of reach."""
    out = []
    for Ai, sign in zip(BASE, (1.0, -1.0)):
        u = P - Ai
        s = float(np.hypot(*u))
        if not abs(L1 - L2) < s < L1 + L2:
            return None
        theta = np.arctan2(u[1], u[0]) + sign * np.arccos((L1 ** 2 + s * s - L2 ** 2) / (2 * L1 * s))
        out.append(Ai + L1 * np.array([np.cos(theta), np.sin(theta)]))
    return out


def collinearity(P: np.ndarray) -> float:
    """(P - C_1) x (P - C_2) / l2^2: zero where the distal links are aligned (type II)."""
    C = elbows(np.asarray(P, dtype=float))
    if C is None:
        return float("nan")
    a, b = P - C[0], P - C[1]
    return float(a[0] * b[1] - a[1] * b[0]) / L2 ** 2


def type2_curve(xs: np.ndarray, ylo: float, yhi: float) -> np.ndarray:
    """y of the type-II curve above each x, by bisection of ``collinearity``."""
    ys = []
    for x in xs:
        lo, hi = ylo, yhi
        s_lo = np.sign(collinearity(np.array([x, lo])))
        assert s_lo != np.sign(collinearity(np.array([x, hi])))
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if np.sign(collinearity(np.array([x, mid]))) == s_lo else (lo, mid)
        ys.append(0.5 * (lo + hi))
    return np.array(ys)


@pytest.fixture(scope="module")
def fivebar():
    decl = pardesign.load("fivebar")
    design = decl.resolve_design()
    assert (design["l1"], design["l2"], design["d"]) == (L1, L2, D)
    home = np.asarray(decl.home_pose(design))
    assert collinearity(home) > 0  # the home's side of the type-II curve
    return decl


@pytest.fixture(scope="module")
def type2_paving(fivebar):
    return certify(fivebar, None, TYPE2_BOX, precision=PRECISION)


def test_no_proved_box_meets_the_type2_curve_and_boxes_away_from_it_are_proved(type2_paving, rng):
    paving = type2_paving
    assert paving.path == "generic"
    xs = np.linspace(*TYPE2_BOX[0], 801)
    ys = type2_curve(xs, *TYPE2_BOX[1])
    curve = np.c_[xs, ys]
    proved = [k for k, s in enumerate(paving.status) if s == PROVED]
    assert proved
    for k in proved:  # above the curve over the box's whole width
        lo, hi = paving.lows[k], paving.highs[k]
        inside = (xs >= lo[0]) & (xs <= hi[0])
        at_edges = np.interp([lo[0], hi[0]], xs, ys)
        assert max(ys[inside].max(initial=-np.inf), at_edges.max()) < lo[1]
    # beyond the curve: the branch continued from home is in the other assembly mode
    other = [k for k, r in enumerate(paving.reasons) if "another assembly mode" in r]
    assert other and all(collinearity(0.5 * (paving.lows[k] + paving.highs[k])) < 0 for k in other)
    # on the home's side, farther from the curve than three precisions: proved (measured:
    # the undecided band is 2.3 precisions wide at 0.02, the pessimism of the inv_kappa bound)
    side = PRECISION * (TYPE2_BOX[1][1] - TYPE2_BOX[1][0])
    points = np.c_[rng.uniform(*TYPE2_BOX[0], 600), rng.uniform(*TYPE2_BOX[1], 600)]
    far = [P for P in points if collinearity(P) > 0 and np.min(np.hypot(*(curve - P).T)) > 3 * side]
    assert len(far) > 100
    lows, highs = paving.lows[proved], paving.highs[proved]
    missing = [P for P in far if not np.any(np.all((lows <= P) & (P <= highs), axis=1))]
    assert not missing, missing[:3]


def test_no_proved_box_meets_the_reach_circles(fivebar, rng):
    paving = certify(fivebar, None, TYPE1_BOX, precision=0.02)
    proved = [k for k, s in enumerate(paving.status) if s == PROVED]
    assert proved
    for k in proved:
        lo, hi = paving.lows[k], paving.highs[k]
        corners = [np.array([a, b]) for a in (lo[0], hi[0]) for b in (lo[1], hi[1])]
        # the farthest point of a box from A_i is a corner: every pose of the box is within reach
        assert max(np.hypot(*(c - Ai)) for c in corners for Ai in BASE) < L1 + L2
    # within reach by more than 25 precision lengths (0.02 of the box's longer side):
    # proved. Near a type-I singularity dg/dq is nearly singular and Krawczyk's test needs
    # boxes far smaller than the distance to it (measured: the undecided band is 17 to 18
    # precision lengths wide, at precisions 0.02 and 0.04)
    length = 0.02 * max(hi - lo for lo, hi in TYPE1_BOX)
    points = np.c_[rng.uniform(*TYPE1_BOX[0], 400), rng.uniform(*TYPE1_BOX[1], 400)]
    far = [P for P in points if L1 + L2 - max(np.hypot(*(P - Ai)) for Ai in BASE) > 25 * length]
    assert len(far) > 50
    lows, highs = paving.lows[proved], paving.highs[proved]
    assert all(np.any(np.all((lows <= P) & (P <= highs), axis=1)) for P in far)


def _sound(decl, paving, rng, count: int) -> None:
    """At random poses of the proved boxes, Pinocchio's closure continued from home is in
    the home's signature with every limited joint inside its bounds, and inv_kappa (the
    generic path at that configuration) at least the bound the certificate states."""
    from pardesign.kinematics import closure, modes

    mech = pardesign.Mechanism(decl)
    reference = modes.reference_mode(mech)
    generic = index_model(decl, mech.design, path="generic")
    kappa = generic.local_function(["kappa"])
    p = generic.parameter_vector(mech.design)
    bound = paving.summary()["bounds_proved"]["min_inv_kappa"]
    assert bound >= IndexSettings().singular_tolerance
    keep = [k for k, s in enumerate(paving.status) if s == PROVED]
    volume = np.prod(paving.highs[keep] - paving.lows[keep], axis=1)
    for k in rng.choice(keep, size=count, p=volume / volume.sum()):
        x = rng.uniform(paving.lows[k], paving.highs[k])
        q = closure.inverse_kinematics(mech, x, check_limits=False).q
        assert not closure.limit_violations(mech, q)
        assert modes.agrees(modes.signature(mech, reference.structure, q)[None, :], reference.signs)[0]
        values, _ = kappa(x, p, q)
        assert 1.0 / float(np.asarray(values).ravel()[0]) >= bound


def test_the_fivebar_certificate_is_sound_against_the_pinocchio_path(fivebar, type2_paving, rng):
    _sound(fivebar, type2_paving, rng, 40 if reduced() else 200)


def test_the_3rpr_is_certified_around_its_home_and_sound(rng):
    decl = pardesign.load("rpr3")
    design = decl.resolve_design()
    home = np.asarray(decl.home_pose(design))
    box = [(h - 0.04 * (hi - lo), h + 0.04 * (hi - lo)) for h, (lo, hi) in zip(home, decl.prescribed_workspace)]
    paving = certify(decl, None, box, precision=0.25)
    assert paving.path == "generic" and paving.shares()[PROVED] == pytest.approx(1.0, abs=1e-12)
    _sound(decl, paving, rng, 20 if reduced() else 100)


def test_the_generic_path_refuses_what_it_does_not_cover_by_name(tmp_path):
    for name, message in [("ups3s", "spherical joints"), ("ankle_upr", "over-constrained closure"),
                          ("delta4", "up to three coordinates")]:
        with pytest.raises(IndexSetupError, match=message):
            certify(pardesign.load(name), None, None, path="generic")
    with pytest.raises(IndexSetupError, match="'closed-form' is not available for fivebar; allowed: generic"):
        certify(pardesign.load("fivebar"), None, None, path="closed-form")
    done = run_main("certify", "fivebar", "--path", "generic", "--precision", "0.03", "--out", str(tmp_path / "c"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    doc = json.loads((tmp_path / "c" / "certificate.json").read_text())
    assert doc["path"] == "generic" and doc["volume_shares"]["proved"] > 0 and "undecided_by" in doc
    assert "(generic path)" in done.stdout


def test_the_bench_case_reports_the_certificate_against_a_grid_map(capsys):
    from pardesign.app.bench_cases import certify_case
    from pardesign.app.commands.bench import print_case

    case = certify_case("fivebar", 0.01, 10.0, smoke=True)  # smoke: precision 0.25
    assert case["path"] == "generic" and case["precision"] == 0.25 and case["boxes"] >= 1
    assert case["ratio"] == pytest.approx(case["baseline_seconds"] / case["seconds"])
    print_case(case)
    line = capsys.readouterr().out.strip()
    assert line.startswith("certify/fivebar: ") and "target 10 s" in line and "grid map" in line

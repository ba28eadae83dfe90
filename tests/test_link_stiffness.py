"""The virtual joint method with link compliance on the CasADi twin
(``pardesign.analysis.link_stiffness``) against the numpy VJM and MSA models at random
closed configurations and designs, its indices against the numpy principal stiffnesses,
and its design gradients against central differences of the numpy path."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.analysis import stiffness
from pardesign.analysis.global_indices import GlobalIndex
from pardesign.analysis.indices import LINK_STIFFNESS, index_model
from pardesign.analysis.link_stiffness import LinkCompliance
from pardesign.analysis.workspace import box_grid
from pardesign.errors import IndexSetupError
from pardesign.kinematics import closure
from pardesign.kinematics.grid_closure import home_assembly
from pardesign.model.casadi_twin import twin_of
from pardesign.testing import random_closed, random_design, reduced

WITH_LINKS = ["ankle_uprs", "puu3", "ups3s", "spm_coaxial", "agile_eye"]


def _compliance_function(decl) -> ca.Function:
    twin = twin_of(decl)
    design = decl.resolve_design()
    C = LinkCompliance(twin, home_assembly(decl, design), design).compliance_expr()
    return ca.Function("C", [twin.q, twin.p], [C])


@pytest.mark.parametrize("name", WITH_LINKS)
def test_symbolic_vjm_equals_the_numpy_vjm_and_msa(name, rng):
    decl = mechanisms.get(name)
    f = _compliance_function(decl)
    twin = twin_of(decl)
    for k in range(2 if reduced() else 4):
        mech = pardesign.Mechanism(decl, None if k == 0 else random_design(decl, rng, 0.2))
        q = random_closed(mech, rng).q
        C = np.asarray(f(q, twin.parameter_vector(mech.design)))
        vjm, msa = stiffness.vjm_compliance(mech, q), stiffness.msa_compliance(mech, q)
        scale = np.abs(vjm).max()
        # 1e-9, or the two numpy references' own disagreement where a pose is ill-conditioned
        # (measured: typically 1e-11; the worst coaxial-SPM pose seen, 2.6e-9 from the VJM
        # where the VJM and the MSA differ by 1e-8 of the largest entry)
        reference = np.abs(vjm - msa).max()
        assert np.abs(C - vjm).max() <= 1e-9 * scale + 10 * reference, (name, k)
        assert np.abs(C - msa).max() <= 1e-9 * scale + 10 * reference, (name, k)


@pytest.mark.parametrize("name", ["ankle_uprs", "puu3", "spm_coaxial"])
def test_link_indices_are_the_numpy_principal_stiffnesses(name, rng):
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    model = index_model(decl, design, path="generic")
    fn = model.local_function(list(LINK_STIFFNESS))
    mech = pardesign.Mechanism(decl, design)
    for _ in range(3):
        res = random_closed(mech, rng)
        values = np.asarray(fn(res.pose, model.parameter_vector(design), res.q)[0]).ravel()
        report = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, res.q), decl.task)
        task = report.rotational if decl.task.kind == "orientation" else report.translational
        task = task[np.isfinite(task)]  # the task's free directions (the ankle's third rotation is held rigidly)
        expected = [report.translational.min(), report.rotational.min(), np.sqrt(task.max() / task.min()),
                    np.sqrt(task.min() / task.max()), model.settings.threshold_deflection * report.translational.min()]
        np.testing.assert_allclose(values[: len(expected)], expected, rtol=1e-7)


def _numeric_mean(decl, design, grid, name: str) -> float:
    """The workspace mean of a link index by the numpy VJM, pose by pose (Pinocchio closure)."""
    mech = pardesign.Mechanism(decl, design)
    total = 0.0
    for x, w in zip(grid.points.T, grid.weights):
        q = closure.inverse_kinematics(mech, x).q
        report = stiffness.principal_stiffnesses(stiffness.vjm_compliance(mech, q), decl.task)
        total += w * (report.translational.min() if name == "link_stiffness_min_translation" else report.rotational.min())
    return total / grid.weights.sum()


@pytest.mark.parametrize("name, index", [("ankle_uprs", "link_stiffness_min_rotation"),
                                         ("puu3", "link_stiffness_min_translation"),
                                         ("spm_coaxial", "link_stiffness_min_rotation")])
def test_design_gradient_matches_central_differences_of_the_numpy_vjm(name, index):
    decl = mechanisms.get(name)
    design = decl.resolve_design()
    grid = box_grid(decl, counts=2, design=design)
    gi = GlobalIndex(index_model(decl, design, path="generic"), grid, [index], native=False)
    result = gi.evaluate(design)
    assert result.values[0] == pytest.approx(_numeric_mean(decl, design, grid, index), rel=1e-7)
    params = [prm for prm in gi.model.parameters]
    checked = 0
    for k, prm in enumerate(params):
        h = 1e-5 * max(1.0, abs(design[prm.name]))
        if not prm.lower <= design[prm.name] - h or not design[prm.name] + h <= prm.upper:
            continue  # at a bound (the SPM's gamma = 0): no central difference inside the box
        if reduced() and checked == 2:
            break
        checked += 1
        up = _numeric_mean(decl, dict(design, **{prm.name: design[prm.name] + h}), grid, index)
        down = _numeric_mean(decl, dict(design, **{prm.name: design[prm.name] - h}), grid, index)
        fd = (up - down) / (2 * h)
        # the difference's own error: the numpy VJM's rounding (about 1e-11 of the value,
        # through its null space and eigenvalues) over 2h, and h^2 truncation
        noise = 1e-11 * abs(result.values[0]) / h
        assert result.gradients[0, k] == pytest.approx(fd, rel=1e-5, abs=10 * noise), prm.name
    assert checked >= 2


def test_a_mechanism_without_elastic_links_is_refused_by_name():
    decl = mechanisms.get("rpr3")
    model = index_model(decl, decl.resolve_design(), path="generic")
    with pytest.raises(IndexSetupError, match="declares no elastic links"):
        model.local("link_stiffness_min_translation")


def test_strut_radius_trades_moving_mass_against_link_stiffness():
    """The 3-PUU's strut radius is a design parameter: the moving mass (index) is
    Pinocchio's total mass of the model, and a thicker strut is heavier and stiffer
    (by the numpy MSA, a model independent of the twin)."""
    import pinocchio as pin

    decl = mechanisms.get("puu3")
    model = index_model(decl, decl.resolve_design(), path="generic")
    mass = ca.Function("m", [model.p], [model.local("moving_mass")])
    stiffness_at = {}
    for radius in (0.01, 0.02):
        mech = pardesign.Mechanism(decl, {"strut_radius": radius})
        total = pin.computeTotalMass(mech.model.model)
        assert float(mass(model.parameter_vector(mech.design))) == pytest.approx(total, rel=1e-12)
        q = closure.assemble(mech).q
        stiffness_at[radius] = (total, stiffness.principal_stiffnesses(stiffness.msa_compliance(mech, q), mech.task).translational.min())
    (m1, k1), (m2, k2) = stiffness_at[0.01], stiffness_at[0.02]
    assert m2 > m1 and k2 > 4 * k1  # strut bending: EI grows as r^4


def _swept_bar_second_moment(start, towards, radius, angle, width, thickness, density):
    """Mass and int p p^T dm about the arc's centre of a rectangular bar swept along a
    circular arc, by Gauss-Legendre quadrature over the solid (an independent reference)."""
    e1 = start / np.linalg.norm(start)
    e2 = towards - (towards @ e1) * e1
    e2 /= np.linalg.norm(e2)
    n = np.cross(e1, e2)
    g, gw = np.polynomial.legendre.leggauss(24)
    mass, second = 0.0, np.zeros((3, 3))
    for th, wth in zip((g + 1) / 2 * angle, gw * angle / 2):
        radial = np.cos(th) * e1 + np.sin(th) * e2
        for a, wa in zip(g * width / 2, gw * width / 2):
            for b, wb in zip(g * thickness / 2, gw * thickness / 2):
                point = (radius + a) * radial + b * n
                dm = density * (radius + a) * wth * wa * wb  # the swept volume element
                mass += dm
                second += dm * np.outer(point, point)
    return mass, second


@pytest.mark.parametrize("name", ["spm_coaxial", "agile_eye"])
def test_spm_link_masses_and_inertias_follow_their_section(name, rng):
    """The SPMs' curved links are aluminium bars of section link_width x link_thickness:
    every link's mass and inertia about the centre O in Pinocchio's model equal a
    quadrature over the swept solid between the joint axes Pinocchio places, and the
    moving-mass index equals Pinocchio's total mass."""
    import pinocchio as pin

    decl = mechanisms.get(name)
    design = dict(random_design(decl, rng), link_width=0.03, link_thickness=0.006)
    mech = pardesign.Mechanism(decl, design)
    model, data = mech.model.model, mech.model.model.createData()
    pin.forwardKinematics(model, data, mech.model.q_home)
    full = decl.family_parameters(mech.design)
    axis = {model.names[j]: data.oMi[j].rotation[:, 2] for j in range(1, model.njoints)}
    for j in range(1, model.njoints):
        joint = model.names[j]
        if not joint.endswith(("_base", "_mid")):
            continue
        leg = joint.split("_")[0]
        start, towards, angle = (
            (axis[joint], axis[f"{leg}_mid"], full["alpha1"]) if joint.endswith("_base") else (axis[joint], axis[f"{leg}_top"], full["alpha2"])
        )
        ref_mass, ref_second = _swept_bar_second_moment(
            start, towards, full["link_radius"], angle, 0.03, 0.006, decl.link_density
        )
        world = data.oMi[j].act(model.inertias[j])
        c = world.lever
        about_centre = world.inertia + world.mass * (c @ c * np.eye(3) - np.outer(c, c))
        ref_about_centre = np.trace(ref_second) * np.eye(3) - ref_second
        assert world.mass == pytest.approx(ref_mass, rel=1e-12), joint
        np.testing.assert_allclose(about_centre, ref_about_centre, rtol=0, atol=1e-12 * np.abs(ref_about_centre).max())
    im = index_model(decl, mech.design, path="generic")
    moving = ca.Function("m", [im.p], [im.local("moving_mass")])
    assert float(moving(im.parameter_vector(mech.design))) == pytest.approx(pin.computeTotalMass(model), rel=1e-12)


def test_spm_link_section_deflection_and_its_slope_against_the_msa():
    """The coaxial SPM at home under the paper's wrench, against its links' thickness:
    the twin's deflection equals the numpy MSA's, and its exact thickness derivative
    equals central differences of the MSA (an independent structural model)."""
    from pardesign.app.reproduce import PAPER_WRENCH, spm_link_section

    rows = spm_link_section(reduced=True)
    decl = mechanisms.get("spm_coaxial")
    for row in rows:
        assert row["translation_m"] == pytest.approx(row["msa_translation_m"], rel=1e-9)
        assert row["rotation_rad"] == pytest.approx(row["msa_rotation_rad"], rel=1e-9)
        t, h = row["link_thickness_m"], 1e-6
        if t + h > decl.parameter("link_thickness").upper:
            continue  # at the upper bound: no central difference inside the box
        moved = []
        for tt in (t - h, t + h):
            mech = pardesign.Mechanism(decl, {"link_thickness": tt})
            moved.append(np.linalg.norm((stiffness.msa_compliance(mech, closure.assemble(mech).q) @ PAPER_WRENCH)[:3]))
        fd = (moved[1] - moved[0]) / (2 * h)
        assert row["d_translation_d_thickness"] == pytest.approx(fd, rel=1e-5)
    assert rows[0]["translation_m"] > rows[-1]["translation_m"]  # thinner links deflect more

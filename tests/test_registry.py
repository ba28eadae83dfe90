"""Every registered mechanism builds, assembles at home, and has its expected mobility."""

from __future__ import annotations

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.kinematics import velocity as kinematics
from pardesign.errors import DesignParameterError, UnknownMechanismError
from pardesign.model.mechanism import Mechanism
from pardesign.testing import random_closed, random_mechanism


def test_registry_holds_the_source_mechanisms_under_unique_names():
    """The four source mechanisms, the Agile Eye, the UP+R ankle, the planar ones and the Delta are
    registered (a user's own registrations may add more), each under its own name."""
    names = mechanisms.names()
    assert {"ankle_uprs", "puu3", "ups3s", "spm_coaxial", "agile_eye", "ankle_upr", "rpr3", "fivebar", "delta"} <= set(names)
    assert len(set(names)) == len(names) and names[0] == mechanisms.DEFAULT_MECHANISM
    assert all(mechanisms.get(n).name == n for n in names)


def test_unknown_mechanism_names_the_allowed_ones():
    with pytest.raises(UnknownMechanismError, match="allowed: ankle_uprs"):
        mechanisms.get("gough")


def test_every_parameter_documents_bounds_unit_and_meaning(name):
    decl = mechanisms.get(name)
    for p in decl.parameters:
        assert p.lower <= p.default <= p.upper and p.unit and p.doc
    assert decl.task.convention and len(decl.task.units) == decl.task.dim


def test_home_configuration_is_closed_for_random_designs(name, rng):
    decl = mechanisms.get(name)
    for _ in range(10):
        mech = random_mechanism(decl, rng)
        assert np.abs(mech.model.closure_residual(mech.model.q_home)).max() < 1e-12


def test_mobility_is_the_expected_one_at_random_closed_configurations(name, rng):
    decl = mechanisms.get(name)
    for _ in range(10):
        mech = random_mechanism(decl, rng)
        va = kinematics.velocity_analysis(mech, random_closed(mech, rng).q)
        assert va.mobility == decl.expected_mobility


@pytest.mark.parametrize(
    "name, redundancy", [("ankle_uprs", 3), ("puu3", 0), ("ups3s", 0), ("spm_coaxial", 6), ("agile_eye", 6)]
)
def test_degree_of_redundancy(name, redundancy):
    mech = Mechanism(mechanisms.get(name))
    assert kinematics.velocity_analysis(mech, mech.model.q_home).redundancy == redundancy


@pytest.mark.parametrize("legs", [3, 4, 5])
def test_redundant_spm_variants_keep_mobility_three(legs):
    mech = Mechanism(mechanisms.get("spm_coaxial"), {"legs": legs})
    va = kinematics.velocity_analysis(mech, mech.model.q_home)
    assert va.mobility == 3 and va.redundancy == 3 * legs - 3


def test_ankle_kutzbach_grubler_count_of_the_paper():
    mech = Mechanism(mechanisms.get("ankle_uprs"))
    kg = kinematics.kutzbach_grubler(mech.model.record)
    assert (kg.links, kg.joints, kg.freedoms) == (6, 7, 11)
    nu = kinematics.velocity_analysis(mech, mech.model.q_home).redundancy
    assert kg.mobility + nu == 2  # M = 6(6 - 7 - 1) + 11 + 3 = 2


def test_puu3_platform_only_translates(rng):
    mech = Mechanism(mechanisms.get("puu3"))
    for _ in range(20):
        q = random_closed(mech, rng).q
        assert np.abs(mech.model.platform_placement(q).rotation - np.eye(3)).max() < 1e-9


def test_bad_design_values_name_the_value_and_the_bounds():
    decl = mechanisms.get("puu3")
    with pytest.raises(DesignParameterError, match=r"R=5.0 is out of bounds; allowed: 0.2 <= R <= 1"):
        Mechanism(decl, {"R": 5.0})
    with pytest.raises(DesignParameterError, match="not a number"):
        Mechanism(decl, {"R": "wide"})
    with pytest.raises(DesignParameterError, match="out of bounds"):
        Mechanism(decl, {"R": float("nan")})
    with pytest.raises(DesignParameterError, match="unknown parameter 'radius'"):
        Mechanism(decl, {"radius": 0.4})
    with pytest.raises(DesignParameterError, match="whole number"):
        Mechanism(mechanisms.get("spm_coaxial"), {"legs": 3.5})


def test_design_overrides_are_not_mutated():
    overrides = {"R": 0.6}
    Mechanism(mechanisms.get("puu3"), overrides)
    assert overrides == {"R": 0.6}

"""One place per index (``pardesign.analysis.indices.LOCAL_INDICES``): each index is declared
once, and what is derived from the table (aliases, the generic-only list, the families, the
command line's help, the README's table) follows it."""

from __future__ import annotations

import re
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.indices import ALIASES, GENERIC_ONLY, LINK_STIFFNESS, LOCAL_INDICES, NEEDS, index_model, indices_of, resolve_index
from pardesign.app.common import index_help
from pardesign.errors import IndexSetupError
from pardesign.kinematics import closure
from pardesign.model.mechanism import Mechanism

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def test_every_entry_is_complete():
    for name, info in LOCAL_INDICES.items():
        assert info.family and info.formula is not None and info.better in ("higher", "lower") and info.doc, name
        assert set(info.needs) <= set(NEEDS), name


def test_the_derived_lists_follow_the_table():
    assert GENERIC_ONLY == ("type2_measure",) + LINK_STIFFNESS
    assert set(ALIASES) == {"gci", "conditioning", "velocity", "acceleration", "inertial_force", "Cn"}
    assert all(resolve_index(alias) == name for alias, name in ALIASES.items())
    assert indices_of("stiffness") == ("inv_stiffness_isotropy", "stiffness_isotropy", "stiffness_condition",
                                       "stiffness_min", "min_force")
    with pytest.raises(IndexSetupError, match="index family 'speed' unknown; families: velocity, stiffness"):
        indices_of("speed")


def test_the_command_lines_help_and_the_readme_name_every_index():
    text = index_help("the indices")
    table = README[README.index("| name (alias) | definition |"):]
    table = table[: table.index("\n\n")]
    for name, info in LOCAL_INDICES.items():
        assert name in text, name
        assert re.search(rf"`{name}`", table), f"README's index table has no row for {name}"
        for alias in info.aliases:
            assert alias in text and re.search(rf"`{name}` \([^)]*`{alias}`", table), alias


@pytest.mark.parametrize("path", ["closed-form", "generic"])
def test_every_formula_evaluates_where_its_needs_are_met(path):
    """The 3-PUU has both paths, actuator springs and flexible struts: every index its path can give is
    finite at a pose away from home, the generic-only ones refused on the closed form."""
    decl = mechanisms.get("puu3")
    design = decl.resolve_design()
    mech = Mechanism(decl, design)
    x = mech.home_pose() + np.array([0.05, -0.04, -0.05])
    model = index_model(decl, design, path=path)
    inputs = [model.x, model.p] + ([model.q] if path == "generic" else [])
    values = [x, model.parameter_vector(design)] + ([closure.inverse_kinematics(mech, x).q] if path == "generic" else [])
    for name in LOCAL_INDICES:
        if path == "closed-form" and name in GENERIC_ONLY:
            with pytest.raises(IndexSetupError, match=f"index {name} needs the passive joints"):
                model.local(name)
            continue
        if name == "rotation_sensitivity":  # a translation task has no rotation coordinates
            with pytest.raises(IndexSetupError, match="a translation task has no rotation coordinates"):
                model.local(name)
            continue
        value = float(ca.Function("f", inputs, [model.local(name)])(*values))
        assert np.isfinite(value) and (value > 0 or name == "moving_mass" and value >= 0), (name, value)

"""A declaration is a value: a frozen dataclass whose variants are ``dataclasses.replace``,
whose equality, hash, pickling and cache keys follow from its fields, and whose MJCF form
(``MjcfDeclaration``) is an ordinary value of one class, not a class made per import."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

import pardesign
from pardesign import mechanisms
from pardesign.analysis.indices import index_model
from pardesign.errors import DeclarationError
from pardesign.io import from_mjcf
from pardesign.io.mjcf import write_mjcf
from pardesign.io.mjcf_import import MjcfDeclaration
from pardesign.kinematics import closure
from pardesign.model.declaration import MechanismDeclaration, Parameter, TaskSpace, placement


@pytest.mark.parametrize("name", mechanisms.names())
def test_a_shipped_declaration_is_a_frozen_value(name):
    decl = mechanisms.get(name)
    assert dataclasses.is_dataclass(decl)
    assert decl == mechanisms.get(name) and hash(decl) == hash(mechanisms.get(name))
    with pytest.raises(dataclasses.FrozenInstanceError):
        decl.actuator_stiffness = (1.0,)  # type: ignore[misc]
    again = pickle.loads(pickle.dumps(decl))
    assert again == decl and again.cache_key({}) == decl.cache_key({})


def test_a_variant_is_a_replace_and_changes_what_is_computed():
    """``replace`` gives a new value with its own cache key, so a compiled model of the
    original is never reused for the variant: stiffer actuators, stiffer platform."""
    decl = mechanisms.get("ups3s")
    stiff = dataclasses.replace(decl, actuator_stiffness=(4.0e7,))
    assert stiff != decl and stiff.cache_key({}) != decl.cache_key({})
    assert decl.actuator_stiffness == (2.0e7,)  # the original is untouched
    design = decl.resolve_design()
    x = decl.home_pose(design)
    values = []
    for d in (decl, stiff):
        model = index_model(d, design)
        import casadi as ca

        values.append(float(ca.Function("k", [model.x, model.p], [model.local("stiffness_min")])(x, model.parameter_vector(design))))
    assert values[1] == pytest.approx(2 * values[0], rel=1e-12)  # K = J^-T diag(k) J^-1 is linear in k


def test_a_field_added_by_a_mechanism_is_part_of_the_value():
    decl = mechanisms.get("puu3")
    rigid = dataclasses.replace(decl, strut_modulus=1e30)
    assert rigid != decl and rigid.strut_modulus == 1e30 and decl.strut_modulus == 2.1e11
    assert rigid.cache_key({}) != decl.cache_key({})


def test_a_declaration_without_a_name_or_task_is_refused_where_it_is_written():
    with pytest.raises(DeclarationError, match="declaration Nameless sets no name, task; every declaration sets name, "
                                               "task, expected_mobility"):
        class Nameless(MechanismDeclaration):
            expected_mobility = 1

            def build(self, b, p):
                pass

            def home_pose(self, p):
                return np.zeros(1)


def test_a_user_declaration_written_with_plain_class_attributes_works():
    """The README's style: class attributes, no annotations, no decorator."""

    class Slider(MechanismDeclaration):
        name = "slider"
        parameters = (Parameter("a", 0.3, 0.1, 1.0, "m", "offset"),)
        task = TaskSpace(("x",), ("m",), "point", "x of the tip")
        expected_mobility = 1
        stroke = 0.5  # a plain constant, not a field

        def build(self, b, p):
            b.joint("P", "universe", "prismatic", placement(), [(1, 0, 0)], actuated=True, lower=-self.stroke, upper=self.stroke)
            b.body("P", 1.0, np.zeros(3), np.eye(3) * 1e-3)
            b.frame("tip", "P", placement(translation=np.array([p["a"], 0.0, 0.0])))
            b.platform("tip")

        def home_pose(self, p):
            return np.array([p["a"]])

    decl = Slider()
    assert [f.name for f in dataclasses.fields(decl) if f.name == "stroke"] == []
    assert dataclasses.replace(decl, name="other").name == "other"
    res = pardesign.close(pardesign.Mechanism(decl, {"a": 0.4}), [0.6])
    assert res.q[0] == pytest.approx(0.2, abs=1e-12)


def test_an_mjcf_import_is_a_value_of_one_class(tmp_path):
    paths = []
    for name in ("fivebar", "rpr3"):
        mech = pardesign.Mechanism(mechanisms.get(name))
        paths.append(write_mjcf(mech, closure.assemble(mech).q, tmp_path / f"{name}.xml"))
    first, second = (from_mjcf(p) for p in paths)
    assert type(first) is MjcfDeclaration and type(second) is MjcfDeclaration
    assert from_mjcf(paths[0]) == first and first != second
    # a variant is a new value (the compiled models of the import are not reused for it)
    assert dataclasses.replace(first, characteristic_length=0.3).cache_key({}) != first.cache_key({})
    again = pickle.loads(pickle.dumps(first))
    assert again == first and np.array_equal(again.file_q, first.file_q)

"""``pardesign check`` and the home-closure guard, on a declaration a user writes (the
README's Pendulum2) and on a broken copy of it (one frame moved by 1 cm)."""

from __future__ import annotations

import json
import math

import numpy as np

import pytest

import pardesign
from pardesign.analysis.consistency import run_checks
from pardesign.errors import DeclarationError
from pardesign.model import inertia, symbolic as sm
from pardesign.model.declaration import MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.testing import run_main


class Pendulum2(MechanismDeclaration):
    """The README's example, word for word apart from the optional ``tip_offset``."""
    name = "pendulum2"
    summary = "two revolute arms holding a ball joint"
    source = "example"
    parameters = (Parameter("a", 0.3, 0.1, 1.0, "m", "arm length"),)
    task = TaskSpace(("yaw",), ("rad",), "orientation", "platform = Rot(z, yaw)")
    expected_mobility = 1
    prescribed_workspace = ((-0.5, 0.5),)
    tip_offset = 0.0  # [m] moves the second tip off the first: a home that does not close

    def build(self, b, p):
        b.joint("R1", "universe", "revolute", placement(), [(0, 0, 1)], actuated=True)
        arm = inertia.rotate(inertia.rod_z(1.0, p["a"], 0.01), sm.rot_y(math.pi / 2))  # the rod along x
        b.body("R1", 1.0, sm.vec3(p["a"] / 2, 0, 0), arm)
        b.frame("tip", "R1", placement(translation=sm.vec3(p["a"], 0, 0)))
        b.joint("R2", "universe", "revolute", placement(translation=sm.vec3(0, 0, 0.1)), [(0, 0, 1)])
        b.frame("tip2", "R2", placement(translation=sm.vec3(p["a"] + self.tip_offset, 0, -0.1)))
        b.closure("ball", "point", "tip", "tip2")
        b.frame("platform", "R1", placement())
        b.platform("platform")

    def home_pose(self, p):
        return [0.0]

    def task_rotation(self, x, p):
        return sm.rot_z(x[0])

    def task_from_rotation(self, R, p):
        return [math.atan2(R[1, 0], R[0, 0])]


class BrokenPendulum2(Pendulum2):
    tip_offset = 0.01


def test_a_sound_declaration_passes_every_check_that_applies():
    checks = {c.name: c for c in run_checks(Pendulum2())}
    assert all(c.passed for c in checks.values() if c.passed is not None), [c for c in checks.values() if not c.passed]
    assert checks["closed form agrees with the closure"].passed is None  # none declared
    assert checks["mobility at home"].value == 1


def test_a_home_that_does_not_close_is_refused_with_its_residual():
    checks = run_checks(BrokenPendulum2())
    assert checks[0].name == "home configuration closes" and checks[0].passed is False
    assert checks[0].value == pytest.approx(0.01, rel=1e-9)  # the 1 cm the tip was moved
    with pytest.raises(DeclarationError, match=r"home configuration of pendulum2 does not close: closure residual 0\.01"):
        pardesign.close(pardesign.Mechanism(BrokenPendulum2()), [0.1])
    with pytest.raises(DeclarationError, match="does not close"):
        pardesign.WorkspaceMean(BrokenPendulum2(), "gci", wrt=["a"], counts=3)([0.3])


def test_check_command_reports_every_check(tmp_path):
    res = run_main("check", "puu3")
    assert res.returncode == 0, res.stderr
    assert "puu3: 6 of 6 checks passed" in res.stdout and res.stdout.count("  ok ") == 6
    doc = json.loads(run_main("check", "fivebar", "--json").stdout)
    assert doc["ran"] == doc["passed"] == 5
    assert [c["passed"] for c in doc["checks"]].count(None) == 1  # no closed form


def test_a_registered_user_mechanism_goes_through_the_commands(monkeypatch, tmp_path, capsys):
    """The README's Pendulum2 registered as the README says (in-process: the registry's
    factories patched): list, check, analyze and a generic-path map run on it, and the
    generic stiffness tests skip it with their reason (it declares no springs)."""
    from pardesign import mechanisms
    from pardesign.app.cli import main
    from pardesign.testing import declares_stiffness, require_stiffness

    factories = mechanisms._factories()
    monkeypatch.setattr(mechanisms, "_factories", lambda: {**factories, "pendulum2": Pendulum2})
    assert main(["list"]) == 0 and "pendulum2: two revolute arms" in capsys.readouterr().out
    assert main(["check", "pendulum2"]) == 0 and "5 of 5 checks passed" in capsys.readouterr().out
    assert main(["analyze", "pendulum2", "--pose", "0.2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mobility"] == 1
    assert main(["map", "pendulum2", "--vary", "a=0.2:0.4:3", "--index", "gci", "--counts", "4", "--out", str(tmp_path / "m.zarr")]) == 0
    import xarray as xr

    ds = xr.open_zarr(tmp_path / "m.zarr", consolidated=False)
    assert (ds["index_path"].values == 1).all() and (ds["coverage"].values == 1).all()  # the generic path, whole workspace
    assert not declares_stiffness(Pendulum2())
    with pytest.raises(pytest.skip.Exception, match="declares no actuator_stiffness"):
        require_stiffness(Pendulum2())

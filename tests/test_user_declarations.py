"""Mechanisms declared outside the package: a declaration in a user's Python file
(``path/to/file.py:NAME``) and one an installed package registers through the
``pardesign.mechanisms`` entry-point group (a distribution on ``sys.path``, its
``dist-info`` as pip writes it). Both reach every command without editing the checkout,
and give what the same declaration gives when registered."""

from __future__ import annotations

import importlib
import json
import sys
import textwrap

import pytest

import pardesign
from pardesign.errors import DeclarationError, UnknownMechanismError
from pardesign.testing import run_main

DECLARATION = textwrap.dedent('''
    """A user's five-bar: the built-in one with longer distal links by default."""
    from pardesign.mechanisms.planar import FiveBar
    from pardesign.model.declaration import Parameter


    class LongFiveBar(FiveBar):
        name: str = "long_fivebar"
        parameters: tuple = (
            Parameter("d", 0.2, 0.05, 0.5, "m", "distance between the actuated base revolutes"),
            Parameter("l1", 0.25, 0.1, 0.5, "m", "proximal links"),
            Parameter("l2", 0.4, 0.1, 0.6, "m", "distal links"),
            Parameter("home_height", 0.35, 0.1, 0.8, "m", "end point height at home"),
        )
''')


def test_a_declaration_in_a_users_file_reaches_the_commands(tmp_path):
    path = tmp_path / "my_mechanisms.py"
    path.write_text(DECLARATION)
    mech = f"{path}:LongFiveBar"
    done = run_main("analyze", mech, "--pose", "0.02,0.4", "--json")
    assert done.returncode == 0, done.stderr
    registered = run_main("analyze", "fivebar", "--set", "l2=0.4", "--pose", "0.02,0.4", "--json")
    mine, theirs = json.loads(done.stdout), json.loads(registered.stdout)
    assert mine["mechanism"] == "long_fivebar"
    assert mine["actuated"] == pytest.approx(theirs["actuated"], abs=1e-12)
    assert sum(mine["jacobian"], []) == pytest.approx(sum(theirs["jacobian"], []), abs=1e-12)
    listed = json.loads(run_main("list", mech, "--json").stdout)
    assert [d["name"] for d in listed] == ["long_fivebar"] and listed[0]["parameters"][2]["default"] == 0.4


def test_bad_declaration_files_are_named_in_one_line(tmp_path):
    path = tmp_path / "mine.py"
    path.write_text(DECLARATION)
    with pytest.raises(UnknownMechanismError, match="has no 'LongFivebar'.*did you mean 'LongFiveBar'"):
        pardesign.load(f"{path}:LongFivebar")
    (tmp_path / "broken.py").write_text("raise ValueError('no geometry yet')\n")
    with pytest.raises(DeclarationError, match="importing it raised ValueError: no geometry yet"):
        pardesign.load(f"{tmp_path / 'broken.py'}:Anything")
    (tmp_path / "other.py").write_text("NOT_A_MECHANISM = 3\n")
    with pytest.raises(DeclarationError, match="is a int, not a mechanism declaration"):
        pardesign.load(f"{tmp_path / 'other.py'}:NOT_A_MECHANISM")
    with pytest.raises(UnknownMechanismError, match="does not exist"):
        pardesign.load(f"{tmp_path / 'missing.py'}:X")
    (tmp_path / "exits.py").write_text("import sys\nsys.exit(0)\n")
    with pytest.raises(DeclarationError, match=r"called sys.exit\(0\)"):
        pardesign.load(f"{tmp_path / 'exits.py'}:X")
    (tmp_path / "builds.py").write_text(DECLARATION + "\n\nclass Raising(LongFiveBar):\n    name: str = 'raising'\n\n"
                                        "    def build(self, b, p):\n        raise KeyError('inner')\n")
    with pytest.raises(DeclarationError, match=r"its build\(\) raised KeyError: 'inner'"):
        pardesign.load(f"{tmp_path / 'builds.py'}:Raising")
    with pytest.raises(UnknownMechanismError, match=r"is a Python file: name the declaration in it, .*mine.py:NAME"):
        pardesign.load(str(path))
    done = run_main("analyze", f"{tmp_path / 'broken.py'}:Anything")
    assert done.returncode == 2 and "Traceback" not in done.stderr and "no geometry yet" in done.stderr


@pytest.fixture
def installed_plugin(tmp_path, monkeypatch):
    """A package ``rpr_plugin`` registering ``wide_rpr3`` as pip installs it: the module and its
    ``dist-info`` (METADATA, entry_points.txt) on ``sys.path``."""
    (tmp_path / "rpr_plugin").mkdir()
    (tmp_path / "rpr_plugin" / "__init__.py").write_text(textwrap.dedent('''
        from pardesign.mechanisms.planar import Rpr3
        from pardesign.model.declaration import Parameter


        class WideRpr3(Rpr3):
            name: str = "wide_rpr3"
            summary: str = "a 3-RPR with a wider base (a plugin's)"
    '''))
    info = tmp_path / "rpr_plugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: rpr-plugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[pardesign.mechanisms]\nwide_rpr3 = rpr_plugin:WideRpr3\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    importlib.invalidate_caches()
    yield
    sys.modules.pop("rpr_plugin", None)


def test_an_installed_package_registers_a_mechanism(installed_plugin):
    assert "wide_rpr3" in pardesign.mechanism_names()
    listed = json.loads(run_main("list", "--json").stdout)
    assert "wide_rpr3" in [d["name"] for d in listed]
    done = run_main("analyze", "wide_rpr3", "--json")
    registered = run_main("analyze", "rpr3", "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["actuated"] == pytest.approx(json.loads(registered.stdout)["actuated"], abs=1e-12)


def test_optimize_and_sweep_take_the_runs_workspace_and_characteristic_length(tmp_path):
    """``--workspace`` and ``--characteristic-length`` on optimize and sweep become the run's
    prescribed box and length: the optimum's objective is the workspace mean over that box
    (the API's WorkspaceMean on a declaration with that box)."""
    import dataclasses

    out = tmp_path / "opt"
    done = run_main("optimize", "fivebar", "--objective", "gci", "--vary", "l2=0.25:0.4", "--workspace", "x=-0.05:0.05",
                    "--workspace", "y=0.3:0.4", "--characteristic-length", "0.3", "--counts", "6", "--starts", "1",
                    "--method", "ipopt", "--out", str(out))
    assert done.returncode == 0, done.stderr
    doc = json.loads((out / "optimum.json").read_text())
    decl = dataclasses.replace(pardesign.load("fivebar"), prescribed_workspace=((-0.05, 0.05), (0.3, 0.4)),
                               characteristic_length=0.3)
    value, _ = pardesign.WorkspaceMean(decl, "gci", wrt=["l2"], counts=6)([doc["result"]["design"]["l2"]])
    assert doc["result"]["objective"] == pytest.approx(float(value), rel=1e-9)
    default_box = pardesign.WorkspaceMean(pardesign.load("fivebar"), "gci", wrt=["l2"], counts=6)([doc["result"]["design"]["l2"]])[0]
    assert abs(float(default_box) - float(value)) > 1e-3  # the box and length were not ignored
    bad = run_main("sweep", "fivebar", "--vary", "l2=0.25:0.4:2", "--index", "gci", "--workspace", "x=0.1:0.05",
                   "--out", str(tmp_path / "s.zarr"))
    assert bad.returncode == 2 and "LO < HI" in bad.stderr


def test_a_users_declaration_reaches_a_worker_process(tmp_path):
    """A sweep's worker unpickles the declaration in a fresh interpreter, where the user's file
    is no importable module: the copy imports the file again and keeps the variant's fields."""
    import dataclasses
    import pickle
    import subprocess

    path = tmp_path / "mine.py"
    path.write_text(DECLARATION)
    decl = dataclasses.replace(pardesign.load(f"{path}:LongFiveBar"), characteristic_length=0.25)
    code = ("import pickle, sys\n"
            "d = pickle.loads(sys.stdin.buffer.read())\n"
            "print(d.name, d.parameters[2].default, d.characteristic_length, type(d).__name__)\n")
    done = subprocess.run([sys.executable, "-c", code], input=pickle.dumps(decl), capture_output=True, timeout=120)
    assert done.returncode == 0, done.stderr.decode()
    assert done.stdout.decode().split() == ["long_fivebar", "0.4", "0.25", "LongFiveBar"]


def test_a_sweep_store_is_not_resumed_with_another_workspace(tmp_path):
    """The store records the declaration it was made for (its workspace, characteristic length, a
    file's contents): a run with another box would otherwise keep the first box's values."""
    store = str(tmp_path / "s.zarr")
    common = ("sweep", "fivebar", "--vary", "l1=0.2:0.3:2", "--index", "gci", "--counts", "3", "--threads", "--workers", "1",
              "--out", store)
    first = run_main(*common, "--workspace", "x=-0.05:0.05", "--workspace", "y=0.3:0.4")
    assert first.returncode == 0, first.stderr
    again = run_main(*common, "--workspace", "x=-0.05:0.05", "--workspace", "y=0.3:0.4")
    assert again.returncode == 0 and "2 already done" in again.stdout
    other = run_main(*common, "--workspace", "x=-0.02:0.02", "--workspace", "y=0.3:0.4")
    assert other.returncode == 2 and "the declaration (its workspace" in other.stderr

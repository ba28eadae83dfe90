"""The command line, as a user runs it: JSON contents, exit codes, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from pardesign import mechanisms
from pardesign.analysis.indices import available_paths, index_model

ROOT = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "optimize.py", *args], cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_list_json_describes_every_mechanism():
    out = run("list", "--json")
    assert out.returncode == 0
    docs = json.loads(out.stdout)
    assert [d["name"] for d in docs] == mechanisms.names()
    ankle = docs[0]
    assert ankle["expected_mobility"] == 2 and ankle["task"]["names"] == ["theta_x", "theta_y"]
    assert {"name", "default", "lower", "upper", "unit", "doc"} <= set(ankle["parameters"][0])


@pytest.mark.parametrize("name", mechanisms.names())
def test_analyze_json_has_the_documented_keys(name):
    out = run("analyze", name, "--json")
    assert out.returncode == 0, out.stderr
    a = json.loads(out.stdout)
    for key in ("mechanism", "design", "pose", "actuated", "passive", "residual", "iterations", "mobility",
                "redundancy", "jacobian", "condition_number", "singularity"):
        assert key in a
    assert a["mobility"] == mechanisms.get(name).expected_mobility
    assert a["residual"] < 1e-10
    J = np.array(a["jacobian"])
    assert J.shape == (mechanisms.get(name).task.dim, len(a["actuated"]))
    s = np.linalg.svd(J, compute_uv=False)
    assert abs(a["coordinate_condition_number"] - s[0] / s[-1]) < 1e-9 * a["coordinate_condition_number"]
    assert set(a["singularity"]) >= {"type_I", "type_II"}


@pytest.mark.parametrize("name", [n for n in mechanisms.names() if "closed-form" in available_paths(mechanisms.get(n))])
def test_analyze_condition_number_is_the_kappa_index_of_the_closed_form(name):
    """At a pose off home (a symmetric home has a double eigenvalue, which the closed-form
    3x3 eigenvalues resolve to sqrt(eps) only; see results/VALIDATION.md)."""
    from pardesign.model.mechanism import Mechanism
    from pardesign.testing import pose_offset

    decl = mechanisms.get(name)
    mech = Mechanism(decl)
    x = mech.home_pose() + 0.5 * pose_offset(mech)
    a = json.loads(run("analyze", name, "--pose=" + ",".join(repr(float(v)) for v in x), "--json").stdout)
    model = index_model(decl, a["design"], path="closed-form")
    kappa = float(np.asarray(model.local_function(["kappa"])(x, model.parameter_vector(a["design"]))[0]).ravel()[0])
    assert abs(a["condition_number"] - kappa) < 1e-9 * kappa


def test_analyze_reports_the_homogenised_condition_number_of_the_indices():
    """The ankle at home: the kappa index is 3.5, where the Euler-rate Jacobian's
    coordinate condition number is 28.57 (the issue's numbers)."""
    a = json.loads(run("analyze", "ankle_uprs", "--json").stdout)
    assert a["condition_number"] == pytest.approx(3.5, rel=1e-6)
    assert a["coordinate_condition_number"] == pytest.approx(28.5714, rel=1e-5)


def test_analyze_with_design_pose_and_rotation_vector():
    a = json.loads(run("analyze", "ups3s", "--set", "l1=0.3", "--pose", "0.1,0,0.05", "--json").stdout)
    assert a["design"]["l1"] == 0.3 and a["pose"]["alpha1"] == 0.1
    b = json.loads(run("analyze", "ups3s", "--rotvec", "0.1,0,0", "--json").stdout)
    assert abs(b["pose"]["alpha1"] - 0.1) < 1e-12 and abs(b["platform"]["rotvec"][0] - 0.1) < 1e-9


def test_a_singular_pose_is_reported_as_such():
    a = json.loads(run("analyze", "spm_coaxial", "--pose", "0,0,0", "--json").stdout)
    assert a["singularity"]["singular"] and a["singularity"]["type_II"]["singular"]
    assert a["jacobian"] is None and a["condition_number"] is None and a["coordinate_condition_number"] is None


def test_default_text_output_of_the_readme_command():
    out = run("analyze", "ankle_uprs")
    assert out.returncode == 0 and "mobility 2 (expected 2)" in out.stdout


@pytest.mark.parametrize(
    "args, words",
    [
        (("analyze", "gough"), "unknown mechanism 'gough'"),
        (("analyze", "puu3", "--set", "R=9"), "R='9' is out of bounds"),
        (("analyze", "puu3", "--set", "Rfixed=0.4"), "unknown parameter 'Rfixed'"),
        (("analyze", "puu3", "--set", "R=wide"), "is not a number"),
        (("analyze", "puu3", "--set", "R"), "NAME=VALUE"),
        (("analyze", "puu3", "--pose", "0,0"), "has 2 values; expected 3"),
        (("analyze", "puu3", "--pose", "0,0,x"), "comma-separated numbers"),
        (("analyze", "puu3", "--pose", "0,0,nan"), "not finite"),
        (("analyze", "puu3", "--pose", "0,0,-3"), "not reachable"),
        (("analyze", "ankle_uprs", "--pose", "1.5,0"), "violates joint limits"),
        (("analyze", "ankle_uprs", "--rotvec", "0,0,0.3"), "not an orientation"),
        (("analyze", "puu3", "--rotvec", "0,0,0.3"), "translation mechanism"),
        (("frobnicate",), "unknown command 'frobnicate'; allowed: list"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, words):
    out = run(*args)
    assert out.returncode == 2
    assert words in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "Traceback" not in out.stderr
    assert out.stdout == ""


@pytest.mark.parametrize("args, shown", [
    (["analyze", "puu3", "--pose", "-0.02,0.01,-0.9"], "x=-0.02"),
    (["analyze", "agile_eye", "--rotvec", "-0.1,0.2,0.1"], "agile_eye at pose"),
])
def test_a_negative_first_number_is_read_as_users_write_it(args, shown):
    res = run(*args)
    assert res.returncode == 0, res.stderr
    assert shown in res.stdout


@pytest.mark.parametrize("argv, heavy", [
    (["--help"], ("numpy", "casadi", "pinocchio", "matplotlib", "xarray")),
    (["list"], ("casadi", "pinocchio", "matplotlib", "xarray", "dask")),
])
def test_help_and_list_do_not_load_the_numerical_libraries(argv, heavy, tmp_path):
    """What makes ``--help`` start in 0.05 s and ``list`` without CasADi: the command line
    imports only the command it runs, the package's API names load when used, and
    ``pardesign.model.symbolic`` imports CasADi at its first symbolic use."""
    code = ("import contextlib, io, sys\n"
            "from pardesign.app.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n"
            f"        status = main({argv!r})\n"
            "    except SystemExit as e:\n"
            "        status = e.code\n"
            f"print(status, [m for m in {heavy!r} if m in sys.modules])\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "0 []", res.stdout


def test_a_mistyped_command_is_named_with_the_nearest_one():
    from pardesign.testing import run_main

    res = run_main("anlyze", "ankle_uprs")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert "unknown command 'anlyze' (did you mean 'analyze'?); allowed: list, analyze" in res.stderr

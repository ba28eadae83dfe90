"""The installed distribution: one import package (``pardesign``) that does not collide
with a user's own ``design`` or ``mechanisms``, its console script, its metadata, and
the dependency versions it runs with inside the declared bounds."""

from __future__ import annotations

import importlib.metadata
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from packaging.requirements import Requirement

import pardesign
from pardesign.testing import run_cli

DIST = "parallel-design"


def _python(code: str, cwd: Path) -> subprocess.CompletedProcess:
    # "-c" puts the working directory first on sys.path, as a user's project would be
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=120)


def test_a_users_own_design_and_mechanisms_packages_keep_working(tmp_path):
    for pkg in ("design", "mechanisms"):
        (tmp_path / pkg).mkdir()
        (tmp_path / pkg / "__init__.py").write_text(f"WHO = 'the user {pkg}'\n")
        (tmp_path / pkg / "declaration.py").write_text("OWN = True\n")
    res = _python("import design, mechanisms, design.declaration, pardesign\n"
                  "assert design.WHO == 'the user design' and mechanisms.WHO == 'the user mechanisms'\n"
                  "assert design.declaration.OWN\n"
                  "print(pardesign.load('ankle_uprs').name, pardesign.mechanism_names()[0])", tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout.split() == ["ankle_uprs", "ankle_uprs"]
    cli = run_cli("list", cwd=tmp_path)
    assert cli.returncode == 0 and cli.stdout.startswith("ankle_uprs:"), cli.stderr
    script = shutil.which("pardesign", path=str(Path(sys.executable).parent)) or shutil.which("pardesign")
    assert script is not None, "the console script 'pardesign' is not installed"
    res = subprocess.run([script, "analyze", "puu3", "--json"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert res.returncode == 0 and '"mobility": 3' in res.stdout, res.stderr


@pytest.mark.parametrize("name", ["design", "mechanisms", "optimize"])
def test_no_generic_top_level_name_is_installed(tmp_path, name):
    res = _python(f"import importlib.util; print(importlib.util.find_spec({name!r}) is None)", tmp_path)
    assert res.returncode == 0 and res.stdout.strip() == "True", res.stdout + res.stderr


def test_metadata_version_license_and_urls():
    meta = importlib.metadata.metadata(DIST)
    assert meta["Version"] == pardesign.__version__
    assert meta.get("License-Expression") == "BSD-3-Clause"
    assert any(u.startswith("Homepage, ") for u in meta.get_all("Project-URL") or [])
    assert set(pardesign.__all__) <= set(dir(pardesign))
    for name in pardesign.__all__:
        obj = getattr(pardesign, name)
        if callable(obj):
            assert obj.__doc__, f"pardesign.{name} has no docstring"


def test_the_installed_dependencies_are_inside_the_declared_bounds():
    """CI installs from scratch, so this runs against the newest versions the bounds allow
    (their upper end); a bound that a release has outgrown fails here."""
    for text in importlib.metadata.requires(DIST) or []:
        req = Requirement(text)
        if req.marker is not None and not req.marker.evaluate({"extra": "test"}):
            continue
        installed = importlib.metadata.version(req.name)
        assert req.specifier.contains(installed, prereleases=True), f"{req.name} {installed} is outside {req.specifier}"

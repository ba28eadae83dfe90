"""``mypy`` is clean on the package, run as the README says: ``mypy`` from the repository root.

The package is laid out from two folders (``design/`` and ``mechanisms/``); the
configuration in ``pyproject.toml`` points mypy at ``.typing/pardesign``, a committed tree
of links that mirrors the installed ``pardesign`` package. The tree must follow the folders:
a module added to ``design/`` without its link would go unchecked.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / ".typing" / "pardesign"


def test_the_link_tree_mirrors_the_package_folders():
    expected = {e.name: e.resolve() for e in (ROOT / "design").iterdir() if e.name != "__pycache__"}
    expected["mechanisms"] = (ROOT / "mechanisms").resolve()
    found = {e.name: e.resolve() for e in TREE.iterdir()}
    assert found == expected, f"missing links: {sorted(set(expected) - set(found))}, stale: {sorted(set(found) - set(expected))}"


@pytest.mark.skipif(shutil.which("mypy", path=str(Path(sys.executable).parent)) is None and shutil.which("mypy") is None,
                    reason="mypy is not installed (pip install -e '.[test]')")
def test_mypy_from_the_repository_root_is_clean(tmp_path, request):
    # mypy's incremental cache in pytest's cache directory (as the compiled code's): a file
    # is checked again when it or what it imports changed
    cache = request.config.cache.mkdir("mypy") if getattr(request.config, "cache", None) is not None else tmp_path / "cache"
    res = subprocess.run([sys.executable, "-m", "mypy", "--cache-dir", str(cache)],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-5000:] + res.stderr[-2000:]
    assert "Success" in res.stdout and "source files" in res.stdout, res.stdout  # it checked something

"""``mypy`` is clean on the installed package (the configuration in ``pyproject.toml``).

The package is laid out from two folders (``design/`` and ``mechanisms/``), so mypy runs
on a tree of links that mirrors the installed ``pardesign`` package.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import pardesign
from pardesign import mechanisms

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("mypy", path=str(Path(sys.executable).parent)) is None and shutil.which("mypy") is None,
                    reason="mypy is not installed (pip install -e '.[test]')")
def test_mypy_is_clean_on_the_package(tmp_path):
    tree = tmp_path / "pardesign"
    tree.mkdir()
    for entry in Path(pardesign.__file__).resolve().parent.iterdir():
        if entry.name != "__pycache__":
            os.symlink(entry, tree / entry.name)
    os.symlink(Path(mechanisms.__file__).resolve().parent, tree / "mechanisms")
    res = subprocess.run([sys.executable, "-m", "mypy", "--config-file", str(ROOT / "pyproject.toml"), "--cache-dir", str(tmp_path / "cache"),
                          "-p", "pardesign"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-5000:] + res.stderr[-2000:]

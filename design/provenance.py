"""Where an output came from: the package version, the git commit of the source when it
is a checkout, the command line, the versions of the numerical libraries and the time.

Every JSON document (``pardesign.io.documents``), map and sweep store (attributes) and
dynamics CSV (a ``.provenance.json`` file next to it) carries it; the design, the
workspace box and counts are recorded by each output beside it.
"""

from __future__ import annotations

import datetime as _dt
import functools
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Any


@functools.lru_cache(maxsize=1)
def git_commit() -> str | None:
    """The commit of the checkout the package runs from (``None`` for an installed copy
    or without git); ``+dirty`` when tracked files differ from it."""
    here = Path(__file__).resolve().parent
    root = next((d for d in (here, *here.parents) if (d / ".git").exists()), None)
    if root is None:
        return None
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True, text=True, timeout=10)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return head.stdout.strip() + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")


def _command_line() -> str | None:
    """The command as the user typed it (``python -m pardesign`` shown as ``pardesign``)."""
    if not sys.argv or not sys.argv[0]:
        return None
    program = Path(sys.argv[0]).name
    return shlex.join(["pardesign" if program == "__main__.py" else program, *sys.argv[1:]])


def provenance(**context: Any) -> dict[str, Any]:
    """The provenance record, with ``context`` (e.g. ``design=``, ``workspace=``) added."""
    import casadi
    import numpy
    import pinocchio

    from pardesign.version import __version__

    record: dict[str, Any] = {
        "pardesign": __version__,
        "git_commit": git_commit(),
        "command": _command_line(),
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "libraries": {"casadi": casadi.__version__, "pinocchio": pinocchio.__version__, "numpy": numpy.__version__},  # type: ignore[attr-defined]
    }
    record.update(context)
    return record

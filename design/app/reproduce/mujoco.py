"""MuJoCo's verdict on the project's inverse dynamics (open-loop simulation with the computed forces).

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def mujoco(out: Path, reduced: bool = False) -> dict[str, Any]:
    """MuJoCo as an independent judge of the inverse dynamics (``pardesign.app.mujoco_judge``)."""
    from pardesign.app.mujoco_judge import write_figure

    return write_figure(out, reduced)

"""A drawing of every mechanism.

A task of ``reproduce`` (``pardesign.app.reproduce``)."""

from __future__ import annotations

from pathlib import Path
from typing import Any


from pardesign import mechanisms
from pardesign.kinematics import closure
from pardesign.viz.drawing import draw
from pardesign.model.mechanism import Mechanism
from pardesign.model.mechanism import pose_offset



def show(out: Path, reduced: bool = False) -> dict[str, Any]:
    written = {}
    for name in mechanisms.names():
        mech = Mechanism(mechanisms.get(name))
        x = mech.home_pose() + pose_offset(mech, (0.2, -0.15, 0.1), (0.04, -0.03, -0.05))
        res = closure.inverse_kinematics(mech, x)
        label = ", ".join(f"{n}={v:.3g} {u}" for n, v, u in zip(mech.task.names, x, mech.task.units))
        written[name] = str(draw(mech, res.q, out / f"show_{name}.png", f"{name} at {label}"))
    return written

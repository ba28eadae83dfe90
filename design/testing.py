"""Helpers for testing a mechanism declaration (used by this project's suite, and by a
user's tests of their own declarations): random bounded designs, random closed poses, and
running the command line in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Sequence

import numpy as np

from pardesign.errors import InfeasibleDesignError
from pardesign.kinematics import closure
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism


def random_design(decl: MechanismDeclaration, rng: np.random.Generator, shrink: float = 0.3) -> dict[str, float]:
    """A design with each continuous parameter uniform in a box around its default
    (``shrink`` of the distance to each bound), integer parameters at their defaults."""
    out = {}
    for p in decl.parameters:
        if p.integer:
            out[p.name] = p.default
        else:
            out[p.name] = float(rng.uniform(p.default - shrink * (p.default - p.lower), p.default + shrink * (p.upper - p.default)))
    return out


def random_mechanism(decl: MechanismDeclaration, rng: np.random.Generator, shrink: float = 0.3) -> Mechanism:
    """A ``Mechanism`` at a random design that can be assembled (designs whose geometry
    has no real home, e.g. SPM cones that no link pair can join, are drawn again)."""
    for _ in range(50):
        try:
            return Mechanism(decl, random_design(decl, rng, shrink))
        except InfeasibleDesignError:
            continue
    raise AssertionError(f"no feasible random design of {decl.name} in 50 draws")


def pose_scale(mech: Mechanism, angular: float, linear: float) -> np.ndarray:
    """Per task coordinate: ``angular`` [rad] for angles, ``linear`` [m] for lengths."""
    return np.array([angular if u == "rad" else linear for u in mech.task.units])


def pose_offset(mech: Mechanism, angular: Sequence[float] = (0.2, -0.15, 0.1), linear: Sequence[float] = (0.05, -0.04, -0.06)) -> np.ndarray:
    """A fixed offset from home, coordinate i taken from ``angular`` [rad] or ``linear``
    [m] by its unit."""
    return np.array([angular[i] if u == "rad" else linear[i] for i, u in enumerate(mech.task.units)])


def pose_span(mech: Mechanism) -> np.ndarray:
    """Size of the random pose offsets from home: 0.3 rad or 0.1 m per coordinate."""
    return pose_scale(mech, 0.3, 0.1)


def random_closed(mech: Mechanism, rng: np.random.Generator) -> closure.ClosureResult:
    """Inverse kinematics at a random pose near home (continuation from home)."""
    x = mech.home_pose() + rng.uniform(-1, 1, mech.task.dim) * pose_span(mech)
    return closure.inverse_kinematics(mech, x)


def has_closed_form(decl: MechanismDeclaration) -> bool:
    """Whether the declaration gives a closed-form inverse kinematics."""
    return type(decl).explicit_actuated_ik is not MechanismDeclaration.explicit_actuated_ik


STIFFNESS_INDICES = ("stiffness_isotropy", "inv_stiffness_isotropy", "stiffness_condition", "stiffness_min", "min_force")
"""Indices that need the declaration's ``actuator_stiffness`` (or its stiffness model)."""


def declares_stiffness(decl: MechanismDeclaration) -> bool:
    """Whether a declaration gives what stiffness needs: actuator springs (or its own model)."""
    return bool(tuple(getattr(decl, "actuator_stiffness", ()) or ())) or type(decl).cartesian_stiffness is not MechanismDeclaration.cartesian_stiffness


def require_stiffness(decl: MechanismDeclaration) -> None:
    """Skip a generic stiffness test, with the reason, for a declaration without springs."""
    import pytest

    if not declares_stiffness(decl):
        pytest.skip(f"{decl.name} declares no actuator_stiffness: its stiffness is not defined")


def run_cli(*args: str, cwd: str | Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python -m pardesign ARGS`` in a subprocess and capture its output."""
    return subprocess.run([sys.executable, "-m", "pardesign", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout)


def reduced() -> bool:
    """True when ``PARDESIGN_REDUCED=1``: tests shorten their random-design loops (CI)."""
    return os.environ.get("PARDESIGN_REDUCED", "") == "1"

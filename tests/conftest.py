"""Shared fixtures: every registered mechanism, random bounded designs and closed poses."""

from __future__ import annotations

import os

import numpy as np
import pytest

import mechanisms
from design import closure
from design.errors import InfeasibleDesignError
from design.mechanism import Mechanism

REDUCED = os.environ.get("PARDESIGN_REDUCED", "") == "1"
ALL = mechanisms.names()


def random_design(decl, rng: np.random.Generator, shrink: float = 0.3) -> dict[str, float]:
    """A design with each continuous parameter uniform in a box around its default
    (``shrink`` of the distance to each bound), integer parameters at their defaults."""
    out = {}
    for p in decl.parameters:
        if p.integer:
            out[p.name] = p.default
        else:
            out[p.name] = float(rng.uniform(p.default - shrink * (p.default - p.lower), p.default + shrink * (p.upper - p.default)))
    return out


def random_mechanism(decl, rng: np.random.Generator, shrink: float = 0.3) -> Mechanism:
    """A ``Mechanism`` at a random design that can be assembled (designs whose geometry
    has no real home, e.g. SPM cones that no link pair can join, are drawn again)."""
    for _ in range(50):
        try:
            return Mechanism(decl, random_design(decl, rng, shrink))
        except InfeasibleDesignError:
            continue
    raise AssertionError(f"no feasible random design of {decl.name} in 50 draws")


def pose_span(mech: Mechanism) -> float:
    """Size of the random pose offsets from home: 0.3 rad or 0.1 m."""
    return 0.3 if mech.task.kind == "orientation" else 0.1


def random_closed(mech: Mechanism, rng: np.random.Generator) -> closure.ClosureResult:
    """Inverse kinematics at a random pose near home (continuation from home)."""
    x = mech.home_pose() + rng.uniform(-1, 1, mech.task.dim) * pose_span(mech)
    return closure.inverse_kinematics(mech, x)


@pytest.fixture(params=ALL)
def name(request) -> str:
    return request.param


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261214)

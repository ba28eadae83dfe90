"""Helpers for testing a mechanism declaration (used by this project's suite, and by a
user's tests of their own declarations): random bounded designs, random closed poses, and
running the command line in a subprocess."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from pardesign.analysis.indices import indices_of
from pardesign.errors import InfeasibleDesignError
from pardesign.kinematics import closure
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism, pose_offset, pose_scale  # noqa: F401  (part of this helper module)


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


def pose_span(mech: Mechanism) -> np.ndarray:
    """Size of the random pose offsets from home: 0.3 rad or 0.1 m per coordinate; for a
    task of more than three coordinates at most the prescribed box's half-widths (turns of
    0.3 rad about three axes at once with shifts of 0.1 m leave a hexapod's reach)."""
    span = pose_scale(mech, 0.3, 0.1)
    box = mech.declaration.prescribed_workspace
    if mech.task.dim > 3 and box:
        span = np.minimum(span, [(hi - lo) / 2 for lo, hi in box])
    return span


def random_closed(mech: Mechanism, rng: np.random.Generator) -> closure.ClosureResult:
    """Inverse kinematics at a random pose near home (continuation from home)."""
    x = mech.home_pose() + rng.uniform(-1, 1, mech.task.dim) * pose_span(mech)
    return closure.inverse_kinematics(mech, x)


def has_closed_form(decl: MechanismDeclaration) -> bool:
    """Whether the declaration gives a closed-form inverse kinematics."""
    return decl.has_closed_form


STIFFNESS_INDICES = indices_of("stiffness")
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


def run_main(*args: str, cwd: str | Path | None = None) -> subprocess.CompletedProcess:
    """Run the command line in this process (``pardesign.app.cli.main``) with its output
    captured, as ``run_cli`` would report it: no interpreter start, and compiled functions
    built by earlier calls are reused. An exception that escapes ``main`` (which the
    command line would print as a traceback) propagates to the caller."""
    import contextlib
    import io

    from pardesign.app.cli import main

    out, err = io.StringIO(), io.StringIO()
    before = os.getcwd()
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(list(args))
            except SystemExit as exc:  # --help and --version end the parse with an exit
                code = exc.code if isinstance(exc.code, int) else 0
    finally:
        os.chdir(before)
    return subprocess.CompletedProcess(["pardesign", *args], code, out.getvalue(), err.getvalue())


def reduced() -> bool:
    """True when ``PARDESIGN_REDUCED=1``: tests shorten their random-design loops (CI)."""
    return os.environ.get("PARDESIGN_REDUCED", "") == "1"

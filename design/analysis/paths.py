"""Which index path a computation takes, and the check that keeps a closed form honest.

The closed-chain model is the source of truth. A declaration's closed-form inverse
kinematics (``explicit_actuated_ik``) is an accelerator: it is used only where it agrees
with the loop closure of the model started from the declared home assembly. The check,
``closed_form_disagreement``, compares the closed form with the numeric (Pinocchio)
closure at the home pose of a design and, optionally, at sample poses reached by
continuation from home; where they differ the generic path is used and the reason is
recorded. A different branch is never taken silently.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from pardesign.analysis.indices import available_paths
from pardesign.errors import ClosureError, IndexSetupError, InfeasibleDesignError
from pardesign.model.declaration import MechanismDeclaration

AGREEMENT_TOL = 1e-7
"""Largest difference [m or rad] between the closed form's and the closure's actuated
coordinates that counts as agreement."""


def closed_form_disagreement(declaration: MechanismDeclaration, design: Mapping[str, float],
                             poses: Sequence[Sequence[float]] | np.ndarray = ()) -> str | None:
    """``None`` when the closed form gives the closure's actuated coordinates at the home
    pose of ``design`` and at ``poses``; otherwise what differs (an unassemblable design
    or an unreachable sample pose is not a disagreement: it is reported elsewhere)."""
    from pardesign.kinematics import closure
    from pardesign.model.mechanism import Mechanism

    try:
        mech = Mechanism(declaration, design)
        home = closure.assemble(mech)
    except (InfeasibleDesignError, ClosureError):
        return None
    checks = [(mech.home_pose(), home.q)]
    for x in poses:
        try:
            checks.append((np.asarray(x, dtype=float), closure.inverse_kinematics(mech, x, check_limits=False).q))
        except ClosureError:
            continue
    act = mech.model.actuated_q
    for x, q in checks:
        qa_closed_form = np.asarray(declaration.explicit_actuated_ik(list(x), mech.design), dtype=float).ravel()
        qa_closure = q[act]
        if qa_closed_form.shape != qa_closure.shape or not np.all(np.abs(qa_closed_form - qa_closure) <= AGREEMENT_TOL):
            return (f"the closed form of {declaration.name} gives actuators {np.round(qa_closed_form, 6).tolist()} at pose "
                    f"{np.round(x, 6).tolist()}, the closure from home {np.round(qa_closure, 6).tolist()} (another branch)")
    return None


def choose_path(declaration: MechanismDeclaration, requested: str | None, design: Mapping[str, float],
                poses: Sequence[Sequence[float]] | np.ndarray = ()) -> tuple[str, str | None]:
    """``(path, note)``: the path for ``design``. ``requested`` None (auto) takes the
    closed form where it exists and agrees, else the generic path (``note`` says why);
    ``"closed-form"`` is an ``IndexSetupError`` where there is none or where it
    disagrees; ``"generic"`` is always possible."""
    paths = available_paths(declaration)
    if requested not in (None, "closed-form", "generic"):
        raise IndexSetupError(f"path {requested!r} unknown; allowed: closed-form, generic")
    if requested == "generic":
        return "generic", None
    if "closed-form" not in paths:
        if requested == "closed-form":
            raise IndexSetupError(f"{declaration.name} has no closed-form inverse kinematics; it has the generic path only")
        return "generic", f"{declaration.name} has no closed form"
    disagreement = closed_form_disagreement(declaration, design, poses)
    if disagreement is None:
        return "closed-form", None
    if requested == "closed-form":
        raise IndexSetupError(f"{disagreement}; use the generic path")
    return "generic", disagreement


def path_for_indices(requested: str | None, indices: Sequence[str]) -> str | None:
    """The requested path, or ``"generic"`` when none is requested and an index needs the
    passive joints (``indices`` resolved names)."""
    from pardesign.analysis.indices import GENERIC_ONLY

    return "generic" if requested is None and any(n in GENERIC_ONLY for n in indices) else requested


def sample_poses(points: np.ndarray, n: int = 5) -> np.ndarray:
    """``n`` poses spread over a grid (``points``: dim x size), first and last included:
    where a closed form is checked beyond the home pose."""
    return points[:, np.linspace(0, points.shape[1] - 1, n).astype(int)].T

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

from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.analysis.indices import available_paths
from pardesign.codegen import BufferedCall
from pardesign.errors import ClosureError, IndexSetupError, InfeasibleDesignError
from pardesign.model.declaration import MechanismDeclaration

AGREEMENT_TOL = 1e-7
"""Largest difference [m or rad] between the closed form's and the closure's actuated
coordinates that counts as agreement."""


def _disagreement(declaration: MechanismDeclaration, x: np.ndarray, qa_closed_form: np.ndarray, qa_closure: np.ndarray) -> str | None:
    if qa_closed_form.shape != qa_closure.shape or not np.all(np.abs(qa_closed_form - qa_closure) <= AGREEMENT_TOL):
        return (f"the closed form of {declaration.name} gives actuators {np.round(qa_closed_form, 6).tolist()} at pose "
                f"{np.round(x, 6).tolist()}, the closure from home {np.round(qa_closure, 6).tolist()} (another branch)")
    return None


def _buffered(twin: Any, f: Any) -> BufferedCall:
    """``f`` through bound buffers, once per twin (a map calls it at every design)."""
    calls = twin.__dict__.setdefault("_buffered_calls", {})
    if f.name() not in calls:
        calls[f.name()] = BufferedCall(f)
    return calls[f.name()]


def home_disagreement(declaration: MechanismDeclaration, design: Mapping[str, float]) -> tuple[bool, str | None]:
    """The check of ``closed_form_disagreement`` at the home pose alone, on the CasADi twin
    (no model is built: a map checks every design this way). The declared home closes
    (residual at most ``closure.HOME_TOL``), so the closure from home stays there and its
    actuated coordinates are the declared home values. ``(decided, disagreement)``:
    undecided where a home does not close or is not finite, or an import gives its own home
    configuration; the caller then runs the full check, which says why."""
    from pardesign.kinematics.symbolic_closure import closed_home
    from pardesign.model.casadi_twin import twin_of

    twin = twin_of(declaration, declaration.structural_design(design))
    closed_form = twin.explicit_actuated_ik
    p = twin.parameter_vector(design)
    q = closed_home(twin, p) if closed_form is not None else None
    if q is None or closed_form is None:
        return False, None
    with np.errstate(all="ignore"):
        x = np.asarray(declaration.home_pose(design), dtype=float).ravel()
        qa = _buffered(twin, closed_form)(x, p)[0].ravel()
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(qa))):
        return False, None
    act = [twin.idx_q[j.name] for j in twin.record.joints if j.actuated]
    return True, _disagreement(declaration, x, qa, q[act])


def closed_form_disagreement(declaration: MechanismDeclaration, design: Mapping[str, float],
                             poses: Sequence[Sequence[float]] | np.ndarray = ()) -> str | None:
    """``None`` when the closed form gives the closure's actuated coordinates at the home
    pose of ``design`` and at ``poses``; otherwise what differs (an unassemblable design
    or an unreachable sample pose is not a disagreement: it is reported elsewhere)."""
    from pardesign.kinematics import closure
    from pardesign.model.mechanism import Mechanism

    if len(poses) == 0:  # the home pose only: on the twin, where it can decide
        decided, found = home_disagreement(declaration, design)
        if decided:
            return found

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
        found = _disagreement(declaration, x, qa_closed_form, q[act])
        if found:
            return found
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

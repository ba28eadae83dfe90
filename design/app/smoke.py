"""Smoke runs: ``PARDESIGN_SMOKE=1`` runs any command on the smallest work that still
goes through all of it.

The test suite runs the README's commands this way, so that every documented command is
executed as written without paying for full grids: at most ``CELLS`` grid cells per task
coordinate and ``DESIGNS`` designs per varied parameter, one optimizer start, short
trajectories, two Pareto levels, ``bench`` on small grids and ``reproduce --reduced``.

Each command first checks what the user gave, as it always does (a smoke run refuses
exactly what a full run refuses), and only then caps it here, at the point of use. The run
says so on standard error at its start, and names each cap: its numbers are not results.
"""

from __future__ import annotations

import os
import sys
from typing import TYPE_CHECKING

from pardesign.errors import UsageError

if TYPE_CHECKING:  # the command line imports this module: --help and list never load numpy
    import numpy as np

SMOKE_ENV = "PARDESIGN_SMOKE"
CELLS = 4  # [-] task grid cells per coordinate, at most (even: a symmetric box's centre, often an isotropic pose where inv_kappa has a kink, stays off the grid)
DESIGNS = 3  # [-] designs per varied parameter of a design grid, at most
STARTS = 1  # [-] optimizer starts, at most
TRAJECTORY_SAMPLES = 31  # [-] samples of a built-in trajectory, at most
PARETO_LEVELS = 2  # [-] levels of a Pareto front, at most


def active() -> bool:
    """True when ``PARDESIGN_SMOKE=1``; any other value but unset or 0 is refused (a typo
    would silently run the full work)."""
    value = os.environ.get(SMOKE_ENV, "")
    if value not in ("", "0", "1"):
        raise UsageError(f"{SMOKE_ENV}={value!r}: set it to 1 for a smoke run, or unset it (or 0)")
    return value == "1"


def announce() -> None:
    """One line on standard error at the start of a smoke run."""
    if active():
        print(f"warning: {SMOKE_ENV}=1: a smoke run (small grids, one start, short trajectories); its numbers are not results",
              file=sys.stderr, flush=True)


def _said(option: str, old: object, new: object) -> None:
    print(f"warning: {SMOKE_ENV}=1: {option} {old} -> {new}", file=sys.stderr, flush=True)


def cap(option: str, value: int, limit: int) -> int:
    """``value`` (already checked by the command), at most ``limit`` in a smoke run."""
    if not active() or value <= limit:
        return value
    _said(option, value, limit)
    return limit


def cap_counts(counts: int | list[int]) -> int | list[int]:
    """Task grid cells (one count or one per coordinate), at most ``CELLS`` each."""
    if not active():
        return counts
    new = min(counts, CELLS) if isinstance(counts, int) else [min(int(c), CELLS) for c in counts]
    if new != counts:
        _said("--counts", counts if isinstance(counts, int) else ",".join(map(str, counts)),
              new if isinstance(new, int) else ",".join(map(str, new)))
    return new


def cap_axes(vary: list[tuple[str, "np.ndarray"]]) -> list[tuple[str, "np.ndarray"]]:
    """Design grid axes (name, values), each at most ``DESIGNS`` values over the same span
    (an integer parameter's values are picked among its own)."""
    if not active():
        return vary
    import numpy as np

    out = []
    for name, values in vary:
        values = np.asarray(values)
        if values.size > DESIGNS:
            picked = values[np.unique(np.linspace(0, values.size - 1, DESIGNS).round().astype(int))]
            _said("--vary", f"{name} ({values.size} values)", f"{picked.size} values")
            values = picked
        out.append((name, values))
    return out

"""Trajectory CSV files: a header row ``t,<task names>`` (the mechanism's task coordinate
names, in task units) then one row of numbers per sample, times strictly increasing by
steps of 1e-6 to 1e6 s.

A file is parsed as data (no code is run); a malformed one gets a ``TrajectoryError``
naming the line.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from pardesign.analysis.trajectories import Trajectory, from_samples
from pardesign.errors import TrajectoryError
from pardesign.model.declaration import MechanismDeclaration


MIN_TIME_STEP = 1e-6
"""Shortest time step between samples [s] (1 MHz sampling): shorter ones make the spline's
rates and accelerations overflow or lose every digit."""
MAX_TIME_STEP = 1e6
"""Longest time step [s] (11 days)."""


def from_csv(path: str | Path, declaration: MechanismDeclaration) -> Trajectory:
    """Read ``t,<task names>`` rows (see the module docstring)."""
    path = Path(path)
    names = list(declaration.task.names)
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (spreadsheet exports) is no part of the header
    except (OSError, UnicodeDecodeError) as exc:
        raise TrajectoryError(f"cannot read trajectory file {str(path)!r}: {exc}") from None
    rows = list(csv.reader(text.splitlines()))
    if not rows:
        raise TrajectoryError(f"{path}: empty file; expected a header 't,{','.join(names)}'")
    header = [h.strip() for h in rows[0]]
    if header != ["t"] + names:
        raise TrajectoryError(f"{path}, line 1: header {','.join(header)!r} must be 't,{','.join(names)}' "
                              f"({', '.join(f'{n} [{u}]' for n, u in zip(names, declaration.task.units))})")
    data: list[list[float]] = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise TrajectoryError(f"{path}, line {lineno}: {len(row)} values, expected {len(header)}")
        try:
            values = [float(c) for c in row]
        except ValueError:
            raise TrajectoryError(f"{path}, line {lineno}: {','.join(row)!r} is not all numbers") from None
        if not all(math.isfinite(v) for v in values):
            raise TrajectoryError(f"{path}, line {lineno}: values must be finite")
        if data and values[0] <= data[-1][0]:
            raise TrajectoryError(f"{path}, line {lineno}: time {values[0]} does not increase (previous {data[-1][0]})")
        if data and not MIN_TIME_STEP <= values[0] - data[-1][0] <= MAX_TIME_STEP:
            raise TrajectoryError(f"{path}, line {lineno}: time step {values[0] - data[-1][0]:.3g} s outside "
                                  f"{MIN_TIME_STEP:g}..{MAX_TIME_STEP:g} s (rates from it would be meaningless)")
        data.append(values)
    if len(data) < 4:
        raise TrajectoryError(f"{path}: {len(data)} samples; a trajectory needs at least 4")
    arr = np.array(data)
    t, x = arr[:, 0], arr[:, 1:]
    return from_samples(path.stem, t, x)

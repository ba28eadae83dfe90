"""Trajectory CSV files: a header row ``t,<task names>`` (the mechanism's task coordinate
names, in task units) then one row of numbers per sample, times strictly increasing by
steps of 1e-6 to 1e6 s.

A file is parsed as data (no code is run), and only a regular file of at most
``MAX_BYTES`` and ``trajectories.MAX_SAMPLES`` rows is read; a malformed one gets a
``TrajectoryError`` naming the line and column, never the file's contents (the file may
be a link to a file the user did not mean to show).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from pardesign.analysis.trajectories import MAX_SAMPLES, Trajectory, from_samples
from pardesign.errors import TrajectoryError
from pardesign.io.user_files import read_user_text
from pardesign.model.declaration import MechanismDeclaration


MIN_TIME_STEP = 1e-6
"""Shortest time step between samples [s] (1 MHz sampling): shorter ones make the spline's
rates and accelerations overflow or lose every digit."""
MAX_TIME_STEP = 1e6
"""Longest time step [s] (11 days)."""
MAX_BYTES = 4 * 1024 * 1024
"""Largest trajectory file read [bytes] (200 bytes a row at ``MAX_SAMPLES`` rows)."""


def from_csv(path: str | Path, declaration: MechanismDeclaration) -> Trajectory:
    """Read ``t,<task names>`` rows (see the module docstring)."""
    path = Path(path)
    names = list(declaration.task.names)
    # a byte-order mark (spreadsheet exports) is no part of the header
    text = read_user_text(path, "trajectory file", TrajectoryError, MAX_BYTES, encoding="utf-8-sig")
    try:
        rows = list(csv.reader(text.splitlines()))
    except csv.Error as exc:  # e.g. a NUL byte, a field larger than csv's limit
        raise TrajectoryError(f"{path}: not a CSV file ({exc.__class__.__name__})") from None
    expected = f"'t,{','.join(names)}' ({', '.join(f'{n} [{u}]' for n, u in zip(names, declaration.task.units))})"
    if not rows:
        raise TrajectoryError(f"{path}: empty file; expected a header {expected}")
    header = [h.strip() for h in rows[0]]
    if header != ["t"] + names:
        wrong = next((i for i, (a, b) in enumerate(zip(header, ["t"] + names)) if a != b), min(len(header), len(names) + 1))
        raise TrajectoryError(f"{path}, line 1: the header has {len(header)} columns and differs from the expected at "
                              f"column {wrong + 1}; it must be {expected}")
    if len(rows) - 1 > MAX_SAMPLES:
        raise TrajectoryError(f"{path}: {len(rows) - 1:,} rows after the header; at most {MAX_SAMPLES:,} samples are read")
    data: list[list[float]] = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise TrajectoryError(f"{path}, line {lineno}: {len(row)} values, expected {len(header)}")
        values = []
        for column, cell in enumerate(row, start=1):
            try:
                values.append(float(cell))
            except ValueError:
                raise TrajectoryError(f"{path}, line {lineno}, column {column}: not a number") from None
        if not all(math.isfinite(v) for v in values):
            raise TrajectoryError(f"{path}, line {lineno}: values must be finite (no nan or inf)")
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

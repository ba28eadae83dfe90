"""Progress bars on standard error for long runs (tqdm; silent when not a terminal)."""

from __future__ import annotations

from typing import Any


def progress_bar(total: int, label: str, unit: str = "design") -> Any:
    """A bar with ``update(n)`` and ``close()``: the ``progress`` factory of maps and sweeps."""
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit=unit, disable=None)

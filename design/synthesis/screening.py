"""Constraint screening: which poses of the grid IPOPT sees as constraints (those near
violation in their family, and the few of smallest margin), and the IPOPT statuses that
count as a success."""

from __future__ import annotations


import numpy as np





def finite_abs_max(M: np.ndarray) -> np.ndarray:
    """Largest finite |margin| per family (rows; ``keepdims``): a family's absent columns are +inf."""
    A = np.where(np.isfinite(M), np.abs(M), 0.0)
    return A.max(axis=1, keepdims=True) if A.size else np.zeros((M.shape[0], 1))


SCREEN_MARGIN = 0.1
"""Poses whose margin in some family is within this share of the family's range of
violation are among the constraints IPOPT sees (constraint screening)."""
SCREEN_PER_FAMILY = 8
"""The poses of smallest margin in each family are always among them too."""
SCREEN_ROUNDS = 8
"""Solves at most: after each, the whole grid is checked and its violators added."""
SUCCESS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
"""IPOPT return statuses that count as a success; any other is a failed start."""

def near_violation(M: np.ndarray) -> np.ndarray:
    """The screening rule (``GridFunctions.screen``) on margins ``M`` (rows x columns)."""
    scale = np.maximum(finite_abs_max(M), 1e-12)
    near = M <= SCREEN_MARGIN * scale
    k = min(SCREEN_PER_FAMILY, M.shape[1])
    if M.size:
        smallest = np.argpartition(M, k - 1, axis=1)[:, :k]
        near[np.arange(M.shape[0])[:, None], smallest] = True
    return near & np.isfinite(M)  # +inf: a column that a family does not have

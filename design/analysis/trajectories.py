"""Task-space trajectories: the source papers' motions, and sampled ones (user CSV files,
read by ``pardesign.io.trajectory_csv``).

A ``Trajectory`` holds sample times ``t`` [s] and the task coordinates ``x``, rates
``xd`` and accelerations ``xdd`` (N x n, task units per s and s^2). Built-in:

- ``staicu_z``, ``staicu_x``, ``staicu_general`` (3-UPS/S, ``003_b15999328f2cfd4f.txt``
  eq. (7)): ``alpha_l = alpha*_l (1 - cos(pi t / 3))``, t in [0, 3] s, with
  ``alpha* = (pi/12, pi/18, pi/36)``; the single-axis motions keep that axis' amplitude
  and hold the other angles at zero. Rest to rest.
- ``ankle_gait`` (UP+R+S ankle, ``000_ea2edffc21f8a62c.txt`` section 1.6): the
  Fourier-fitted human gait ``theta_x(t)``, ``theta_y(t)`` (fundamental 5.3 rad/s), over one
  period 2 pi / 5.3 s.
- ``puu3_circle`` (3-PUU): a horizontal circle of radius 0.1 m about the default home,
  travelled once in 2 s with a cycloidal (rest-to-rest) angle law.

CSV files: a header row ``t,<task names>`` (the mechanism's task coordinate names, in
task units) then one row of numbers per sample, times strictly increasing. Rates and
accelerations come from the not-a-knot cubic spline through the samples (scipy). A file
is parsed as data (no code is run); a malformed one gets a ``TrajectoryError`` naming the
line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import MechanismError, TrajectoryError


@dataclass
class Trajectory:
    """Sample times [s] and task coordinates, rates and accelerations (one row per sample)."""
    name: str
    t: np.ndarray  # N [s]
    x: np.ndarray  # N x n
    xd: np.ndarray
    xdd: np.ndarray

    @property
    def size(self) -> int:
        return self.t.size


def _harmonic(t: np.ndarray, amplitude: np.ndarray, omega: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, rates and accelerations of ``amplitude (1 - cos(omega t))``."""
    c, s = np.cos(omega * t)[:, None], np.sin(omega * t)[:, None]
    return amplitude * (1 - c), amplitude * omega * s, amplitude * omega**2 * c


STAICU_AMPLITUDES = np.array([math.pi / 12, math.pi / 18, math.pi / 36])


def staicu(axes: tuple[int, ...], samples: int = 301) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Staicu's rest-to-rest motion about the given axes: ``(t, x, xd, xdd)``."""
    t = np.linspace(0.0, 3.0, samples)
    amp = np.zeros(3)
    amp[list(axes)] = STAICU_AMPLITUDES[list(axes)]
    x, xd, xdd = _harmonic(t, amp[None, :], math.pi / 3)
    return t, x, xd, xdd


GAIT_OMEGA = 5.3  # [rad/s]
# theta = a0 + a1 cos(w t) + b1 sin(w t) + a2 cos(2 w t) + b2 sin(2 w t) [rad]
GAIT_COEFFICIENTS = {"theta_x": (-0.044, -0.1, 0.004, -0.02, 0.066), "theta_y": (0.035, -0.058, 0.073, 0.1, 0.009)}


def ankle_gait(samples: int = 301) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The ankle paper's Fourier-fitted gait over one period: ``(t, x, xd, xdd)``."""
    w = GAIT_OMEGA
    t = np.linspace(0.0, 2 * math.pi / w, samples)
    cols = []
    for a0, a1, b1, a2, b2 in GAIT_COEFFICIENTS.values():
        c1, s1, c2, s2 = np.cos(w * t), np.sin(w * t), np.cos(2 * w * t), np.sin(2 * w * t)
        x = a0 + a1 * c1 + b1 * s1 + a2 * c2 + b2 * s2
        xd = w * (-a1 * s1 + b1 * c1) + 2 * w * (-a2 * s2 + b2 * c2)
        xdd = -(w**2) * (a1 * c1 + b1 * s1) - 4 * w**2 * (a2 * c2 + b2 * s2)
        cols.append((x, xd, xdd))
    x, xd, xdd = (np.column_stack([c[k] for c in cols]) for k in range(3))
    return t, x, xd, xdd


def puu3_circle(samples: int = 201, radius: float = 0.1, duration: float = 2.0, depth: float = -0.95):
    """A horizontal circle of the 3-PUU platform with a cycloidal angle law: ``(t, x, xd, xdd)``."""
    t = np.linspace(0.0, duration, samples)
    u = t / duration
    s = 2 * math.pi * (u - np.sin(2 * math.pi * u) / (2 * math.pi))  # cycloidal angle, rest to rest
    sd = 2 * math.pi * (1 - np.cos(2 * math.pi * u)) / duration
    sdd = (2 * math.pi) ** 2 * np.sin(2 * math.pi * u) / duration**2
    x = np.column_stack([radius * (np.cos(s) - 1), radius * np.sin(s), np.full_like(s, depth)])
    xd = np.column_stack([-radius * np.sin(s) * sd, radius * np.cos(s) * sd, np.zeros_like(s)])
    xdd = np.column_stack([-radius * (np.cos(s) * sd**2 + np.sin(s) * sdd), radius * (-np.sin(s) * sd**2 + np.cos(s) * sdd), np.zeros_like(s)])
    return t, x, xd, xdd


BUILTIN: dict[str, tuple[str, Callable[..., tuple]]] = {
    "staicu_z": ("ups3s", lambda n: staicu((2,), n)),
    "staicu_x": ("ups3s", lambda n: staicu((0,), n)),
    "staicu_general": ("ups3s", lambda n: staicu((0, 1, 2), n)),
    "ankle_gait": ("ankle_uprs", lambda n: ankle_gait(n)),
    "puu3_circle": ("puu3", lambda n: puu3_circle(n)),
}


MAX_SAMPLES = 20_000
"""Most samples of one trajectory (built in or read from a file): the closed-chain
dynamics costs about a millisecond per sample, so this bounds a run to about a minute."""


def builtin(name: str, mechanism: str, samples: int = 301) -> Trajectory:
    """The built-in trajectory ``name`` for ``mechanism``, or a ``TrajectoryError`` naming those that exist."""
    own = ", ".join(k for k, (m, _) in BUILTIN.items() if m == mechanism)
    if name not in BUILTIN:
        raise TrajectoryError(f"unknown trajectory {name!r}; built-in for {mechanism}: "
                              + (own or "none") + " (or a .csv file of t, task coordinates)")
    owner, make = BUILTIN[name]
    if owner != mechanism:
        raise TrajectoryError(f"trajectory {name!r} is for {owner}, not {mechanism}; for {mechanism}: "
                              + (own or "none built in (give a .csv file of t," + "task coordinates)"))
    if not 4 <= samples <= MAX_SAMPLES:
        raise TrajectoryError(f"samples {samples} must be in 4..{MAX_SAMPLES}")
    t, x, xd, xdd = make(samples)
    return Trajectory(name, t, x, xd, xdd)


def from_samples(name: str, t: np.ndarray, x: np.ndarray) -> Trajectory:
    """A trajectory through sampled task coordinates: rates and accelerations from the
    not-a-knot cubic spline through the samples (times strictly increasing)."""
    from scipy.interpolate import CubicSpline

    spline = CubicSpline(t, x, axis=0)
    return Trajectory(name, t, x, spline(t, 1), spline(t, 2))

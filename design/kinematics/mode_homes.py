"""The home assembly of every design in one asked assembly mode, by continuation in the
design.

A design's declared home configuration fixes its mode. A computation asked in another
mode (``--mode SIGNATURE``) starts from a configuration in that mode at the base design's
home pose (``modes.configuration_in_mode``) and needs one at every other design it
visits (a design map, a sweep, an optimizer's iterates). Searching each design afresh
(random starts) could land on a configuration with the same signature on another branch;
instead each design is reached from the nearest design already solved, along a straight
path in the design's continuous parameters in steps of at most ``DESIGN_STEP`` of their
ranges, closing the loops at the home pose at every step (the Pinocchio path). A design
whose path breaks, jumps (``closure.BRANCH_JUMP``) or ends in another signature is in
another mode: ``ModeChangeError``, the same outcome as a design whose declared home
changes mode.
"""

from __future__ import annotations

import math
import threading
from typing import Any, Mapping

import numpy as np

from pardesign.errors import ClosureError, InfeasibleDesignError, MechanismError, ModeChangeError
from pardesign.kinematics import closure
from pardesign.kinematics.modes import ModeReference, agrees, configuration_in_mode, reference_mode, signature
from pardesign.model.mechanism import Mechanism

DESIGN_STEP = 0.05
"""Largest step of the design continuation, as a share of each parameter's declared range."""
MAX_DESIGN_STEPS = 200
"""Steps of one design continuation at most (a path across every range takes 20)."""


class ModeHomes:
    """Home configurations in the mode ``signs`` for designs of ``declaration`` near
    ``base_design`` (thread-safe: the designs solved are shared, each read under a lock)."""

    def __init__(self, declaration: Any, base_design: Mapping[str, float], mode: str):
        self.declaration = declaration
        self.base_design = declaration.resolve_design(base_design)
        mech = Mechanism(declaration, self.base_design)
        home_reference = reference_mode(mech)
        signs = home_reference.structure.parse(mode)
        self.reference = ModeReference(home_reference.structure, signs)
        self.home_text = home_reference.text
        q_base = configuration_in_mode(mech, home_reference, signs)
        self._continuous = [prm for prm in declaration.continuous_parameters()]
        self._solved: list[tuple[np.ndarray, np.ndarray]] = [(self._scaled(self.base_design), q_base)]
        self._structural = {prm.name: self.base_design[prm.name] for prm in declaration.parameters if prm.integer}
        self._lock = threading.Lock()

    @property
    def text(self) -> str:
        """The asked mode's signature."""
        return self.reference.text

    def _scaled(self, design: Mapping[str, float]) -> np.ndarray:
        return np.array([(design[p.name] - p.lower) / (p.upper - p.lower) if p.upper > p.lower else 0.0
                         for p in self._continuous])

    def at(self, design: Mapping[str, float]) -> np.ndarray:
        """A closed configuration at ``design``'s home pose in the asked mode, continued
        from the nearest design solved before (``ModeChangeError`` if the mode does not
        continue to it; ``InfeasibleDesignError`` if the design cannot be assembled)."""
        design = self.declaration.resolve_design(design)
        changed = [n for n, v in self._structural.items() if design[n] != v]
        if changed:
            raise ModeChangeError(f"{self.declaration.name}: mode {self.text} is followed from the base design; the structural "
                                  f"parameter {changed[0]}={design[changed[0]]:g} differs from the base's {self._structural[changed[0]]:g}")
        z = self._scaled(design)
        with self._lock:
            z0, q = min(self._solved, key=lambda item: float(np.abs(item[0] - z).max()))
        n = max(1, math.ceil(float(np.abs(z - z0).max()) / DESIGN_STEP))
        if n > MAX_DESIGN_STEPS:  # cannot happen within the bounds; kept as the bound of the work
            raise ModeChangeError(f"{self.declaration.name}: design too far from the designs solved in mode {self.text}")
        start = {p.name: p.lower + z0[i] * (p.upper - p.lower) for i, p in enumerate(self._continuous)}
        mech = None
        for k in range(1, n + 1):
            step = {name: start[name] + (design[name] - start[name]) * k / n for name in start}
            try:
                mech = Mechanism(self.declaration, self.declaration.resolve_design({**design, **step}))
                res = closure.solve(mech, q, x_target=np.asarray(mech.home_pose(), dtype=float),
                                    what=f"{self.declaration.name}'s home in mode {self.text}")
            except ClosureError as exc:
                raise ModeChangeError(f"{self.declaration.name}: the home in mode {self.text} does not continue to this design "
                                      f"({exc.reason} on the way)") from None
            except MechanismError as exc:  # a design on the way cannot be built: not assembled
                raise InfeasibleDesignError(str(exc)) from None
            jump = float(np.abs(mech.model.difference(q, res.q)).max())
            if jump > closure.BRANCH_JUMP:
                raise ModeChangeError(f"{self.declaration.name}: the home in mode {self.text} jumped by {jump:.3g} [rad or m] "
                                      "on the way to this design (another branch)")
            q = res.q
        assert mech is not None
        if not agrees(signature(mech, self.reference.structure, q)[None, :], self.reference.signs)[0]:
            raise ModeChangeError(f"{self.declaration.name}: assembly mode changes: this design's home continued from mode "
                                  f"{self.text} is in mode {self.reference.structure.format(signature(mech, self.reference.structure, q))}")
        if closure.limit_violations(mech, q):
            raise InfeasibleDesignError(f"{self.declaration.name}: the home in mode {self.text} violates joint limits at this "
                                        f"design: {'; '.join(closure.limit_violations(mech, q))}")
        with self._lock:
            self._solved.append((z, q))
        return q

"""Loop closure over a whole task grid, compiled: the generic path of the indices.

Every pose of a grid is closed by a Gauss-Newton step and chord steps on the twin's
closure and task residual (``symbolic_closure.chord_closure_function``), mapped over the
grid and compiled, so one call closes every pose from its start configuration. Starts:

- a new design: continuation from the home assembly (the numeric Pinocchio model's, so
  both paths are on the declared branch) to the grid point nearest the home pose, then
  outwards over the grid, each pose started from a closed neighbour (breadth first), so
  the grid stays on the home branch wherever it is connected to home;
- a design near the last one (an optimizer step, the next cell of a sweep): every pose
  from its own solution at the last design, in one call; poses that do not close from
  there are closed again by continuation from their neighbours.

A pose is closed when the max-norm of its residual is below ``TOL``. One that stays far
from zero (above ``UNREACHABLE``: a least-squares minimum of the residual that is not a
solution) is ``unreachable``; one in between is ``not converged``.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from collections import deque
from typing import TYPE_CHECKING, Callable, Mapping, Sequence

import numpy as np

from pardesign.codegen import BackgroundBuild, BufferedCall, MappedCall
from pardesign.kinematics.symbolic_closure import chord_closure_function
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.errors import ModeChangeError
# one definition with the Pinocchio path's continuation: its jump test and its longest path
from pardesign.kinematics.closure import BRANCH_JUMP, MAX_CONTINUATION_STEPS
from pardesign.kinematics.modes import ModeReference, agrees, block_function, layout_key, reference_mode
from pardesign.model.kernel import Reason

if TYPE_CHECKING:
    from pardesign.kinematics.mode_homes import ModeHomes

TOL = 1e-10
"""A pose is closed when the max-norm of its residual is below this [m or rad]."""
UNREACHABLE = 1e-8
"""A residual that stays above this [m or rad] after every round (a least-squares minimum that is not a solution, or a slow approach to the boundary of the workspace): the pose is unreachable."""
STEPS = 3
"""Chord steps per call, after its Gauss-Newton step (``chord_closure_function``): from
a 1 % design change the first correction is about 1e-3 and each chord step multiplies
the error by about as much; poses not closed after them get another call."""
ROUNDS = 3
"""Calls over the grid at most, each ``STEPS`` more steps for the poses still open."""
COMPILE_MIN_POSES = 1000
"""Grids smaller than this run the generic path's functions on the CasADi virtual machine:
compiling their large expressions (tens of seconds) would cost more than it saves."""
CONTINUATION_STEP = 0.05
"""Largest task-space step [rad or m] of the continuation from home."""
HALVINGS = 2
"""Times a continuation step from a closed neighbour is halved where it does not close."""



class GridClosure:
    """Closes the loops of ``twin`` at the ``size`` poses of a grid in one compiled call,
    keeping every pose in the reference design's assembly and working mode
    (``pardesign.kinematics.modes``)."""

    def __init__(self, twin: CasadiTwin, size: int, steps: int = STEPS, native: bool = True):
        self.twin, self.size = twin, size
        single = chord_closure_function(twin, steps)
        native = native and size >= COMPILE_MIN_POSES
        # the one compiled closure serves one pose and the grid; built while the caller goes on
        self._closure = BackgroundBuild(single, f"grid_closure_{twin.declaration.name}", size, [2], native=native)
        self._blocks: BackgroundBuild | None = None
        self._native_wanted = native
        self._reference: ModeReference | None = None
        self.homes: "ModeHomes | None" = None  # an asked mode's homes (set_reference with a mode)
        self._layout: tuple | None = None
        self._local = threading.local()

    @property
    def reference(self) -> ModeReference | None:
        """The mode every pose is kept in (``set_reference``)."""
        return self._reference

    @reference.setter
    def reference(self, reference: ModeReference | None) -> None:
        self._reference = reference
        if reference is None or layout_key(reference.structure) == self._layout:
            return
        # the blocks' entries at one pose and over the grid (compiled with the closure)
        blocks = block_function(self.twin, reference.structure)
        self._blocks = BackgroundBuild(blocks, f"mode_blocks_{self.twin.declaration.name}", self.size, [2, 3],
                                       native=self._native_wanted)
        self._layout = layout_key(reference.structure)

    @property
    def native(self) -> bool:
        """Whether the closure runs compiled."""
        return self._closure.native

    @property
    def single(self) -> BufferedCall:
        return self._closure.single

    @property
    def mapped(self) -> MappedCall:
        return self._closure.mapped

    @property
    def mode_single(self) -> BufferedCall:
        assert self._blocks is not None, "set a reference mode first"
        return self._blocks.single

    @property
    def mode_mapped(self) -> MappedCall:
        assert self._blocks is not None, "set a reference mode first"
        return self._blocks.mapped

    def set_reference(self, declaration, design: Mapping[str, float], mode: str | None = None) -> ModeReference:
        """Keep the mode of ``design``'s home assembly (the base of a map, sweep or
        optimization; by default the first design solved), or the asked ``mode`` (a
        signature), whose home at every design is continued from ``design``'s
        (``ModeHomes``)."""
        from pardesign.kinematics.mode_homes import ModeHomes
        from pardesign.model.mechanism import Mechanism

        if mode is not None:
            self.homes = ModeHomes(declaration, design, mode)
            self.reference = self.homes.reference
            return self.reference
        mech = Mechanism(declaration, declaration.resolve_design(design))
        self.reference = reference_mode(mech, home_assembly(declaration, mech.design))
        return self.reference

    # The warm start is per thread, so each thread's results depend only on its own calls:
    # a given sequence of designs gives the same values bit for bit in any thread, alone
    # or beside others sharing this object (a shared start would make them depend on how
    # the threads interleave, at the closure tolerance).
    @property
    def last_q(self) -> np.ndarray | None:
        """nq x size: this thread's last design's solutions (the warm start), or None."""
        return getattr(self._local, "q", None)

    @last_q.setter
    def last_q(self, q: np.ndarray | None) -> None:
        self._local.q = q

    @property
    def last_other_mode(self) -> int:
        """Poses of this thread's last solve that closed only in another mode."""
        return getattr(self._local, "other_mode", 0)

    # ---- one call over the grid ------------------------------------------------
    def _solve_all(self, points: np.ndarray, p: np.ndarray, q_start: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        q, res = self.mapped(q_start, points, p)
        return q, res.ravel()

    def _solve_one(self, q0: np.ndarray, x: np.ndarray, p: np.ndarray, rounds: int = 12) -> tuple[np.ndarray, float]:
        q, res = q0, np.inf
        for _ in range(rounds):
            qn, r = self.single(q, x, p)
            q, res = qn.ravel(), float(r[0, 0])
            if res < TOL or not np.all(np.isfinite(q)):
                break
        return q, (res if np.isfinite(res) and np.all(np.isfinite(q)) else np.inf)

    # ---- modes -----------------------------------------------------------------
    def _in_mode(self, points: np.ndarray, p: np.ndarray, q: np.ndarray, closed: np.ndarray) -> np.ndarray:
        """Per pose: closed and in the reference mode (poses not closed: False)."""
        ref = self.reference
        assert ref is not None
        ok = closed.copy()
        if not closed.any() or ref.structure.size == 0:
            return ok
        dets, scales = self.mode_mapped(np.where(closed, np.nan_to_num(q), 0.0), points, p, ref.structure.reduction)
        ok[closed] = agrees(ref.structure.signatures_from_dets(dets[:, closed], scales[:, closed]), ref.signs)
        return ok

    def _single_in_mode(self, q: np.ndarray, x: np.ndarray, p: np.ndarray) -> bool:
        ref = self.reference
        assert ref is not None
        if ref.structure.size == 0:
            return True
        dets, scales = self.mode_single(q, x, p, ref.structure.reduction)
        return bool(agrees(ref.structure.signatures_from_dets(dets, scales), ref.signs)[0])

    # ---- starts --------------------------------------------------------------
    def _continue(self, q_start: np.ndarray, x_start: np.ndarray, x: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, float]:
        """Continuation in task space from a closed ``q_start`` at ``x_start`` to ``x``, in
        steps of at most ``CONTINUATION_STEP`` (large steps can jump to another assembly
        branch or working mode), each halved up to ``HALVINGS`` times where it does not
        close (near a singularity the branch bends sharply)."""
        q, res = q_start, 0.0
        steps = float(np.abs(x - x_start).max()) / CONTINUATION_STEP
        if not steps <= MAX_CONTINUATION_STEPS:  # NaN included: as the Pinocchio path, unreachable
            return q_start, np.inf
        n = max(1, int(np.ceil(steps)))
        done, step = 0.0, 1.0 / n
        halvings = 0
        while done < 1.0:
            t = min(1.0, done + step)
            qn, rn = self._solve_one(q, x_start + (x - x_start) * t, p)
            if rn < TOL and float(np.abs(qn - q).max()) <= BRANCH_JUMP:
                q, res, done = qn, rn, t
                continue
            if halvings == HALVINGS:  # the path broke before the pose: not reachable from there on this branch
                return qn, (rn if t == 1.0 and np.isfinite(rn) else np.inf)
            step, halvings = step / 2, halvings + 1
        return q, res

    def _fan(self, points: np.ndarray, p: np.ndarray, q: np.ndarray, res: np.ndarray, todo: np.ndarray,
             q_home: np.ndarray, x_home: np.ndarray) -> None:
        """Continuation from home to every pose of ``todo`` at once (straight task-space
        paths in steps of at most ``CONTINUATION_STEP``, one grid call per step, a pose
        dropped where its path breaks or jumps), in place: the Pinocchio path's
        continuation from home, for the poses no closed neighbour reaches."""
        size = points.shape[1]
        steps = np.abs(points - x_home[:, None]).max(axis=0) / CONTINUATION_STEP
        # a path longer than the Pinocchio path's longest is not tried (NaN included): unreachable
        alive = todo & (steps <= MAX_CONTINUATION_STEPS)
        n = np.where(alive, np.maximum(1, np.ceil(np.where(alive, steps, 0.0))), 0).astype(int)
        current = np.repeat(q_home[:, None], size, axis=1)
        for k in range(1, int(n.max(initial=0)) + 1):
            frac = np.minimum(k, np.maximum(n, 1)) / np.maximum(n, 1)
            targets = x_home[:, None] + (points - x_home[:, None]) * frac
            qn, rn = self._solve_all(targets, p, current)
            for _ in range(ROUNDS - 1):
                again = alive & (rn >= TOL) & np.isfinite(rn)
                if not again.any():
                    break
                q2, r2 = self._solve_all(targets, p, np.nan_to_num(qn))
                qn[:, again], rn[again] = q2[:, again], r2[again]
            step_ok = (rn < TOL) & np.isfinite(qn).all(axis=0) & (np.abs(np.nan_to_num(qn) - current).max(axis=0) <= BRANCH_JUMP)
            alive &= step_ok
            current = np.where(alive, qn, current)
            if not alive.any():
                break
        reached = alive & todo
        q[:, reached], res[reached] = current[:, reached], 0.0

    def _spread(self, points: np.ndarray, shape: Sequence[int], p: np.ndarray, q: np.ndarray, res: np.ndarray,
                seeds: list[int], refused: np.ndarray) -> None:
        """Breadth-first over the grid from the closed ``seeds``: every pose not closed
        yet is closed from a closed neighbour (in place); a closure in another mode is not
        kept (``refused`` marks it) and does not spread."""
        strides = np.cumprod((1,) + tuple(shape[::-1]))[:-1][::-1]
        queue = deque(seeds)
        tried = set(seeds)
        while queue:
            i = queue.popleft()
            index = np.unravel_index(i, tuple(shape))
            for a in range(len(shape)):
                for d in (-1, 1):
                    k = index[a] + d
                    if not 0 <= k < shape[a]:
                        continue
                    j = i + d * int(strides[a])
                    if j in tried:
                        continue
                    tried.add(j)
                    if not res[j] < TOL:
                        qj, rj = self._continue(q[:, i], points[:, i], points[:, j], p)
                        if rj < TOL and not self._single_in_mode(qj, points[:, j], p):
                            refused[j] = True
                            continue
                        if rj < TOL:
                            q[:, j], res[j] = qj, rj
                        else:
                            res[j] = min(res[j], rj) if np.isfinite(res[j]) else rj
                            continue
                    queue.append(j)

    def solve(self, points: np.ndarray, shape: Sequence[int], p: np.ndarray, home: Callable[[], np.ndarray],
              x_home: np.ndarray, check_warm: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``(q, reason)`` at every grid point (``q``: nq x size, ``filled`` where the
        pose did not close) for design vector ``p``, every closed pose in the reference
        mode (``set_reference``; poses that close only in another mode get the reason
        ``other assembly mode``).

        After a previous solve every pose starts from its last solution; poses that do not
        close from there in the reference mode are closed from closed neighbours, and those
        no neighbour reaches by continuation from home (``home()``: the home assembly at
        this design, called only then). With ``check_warm`` False the poses closed from
        their last solutions are not checked here: the caller reads their signs from its own
        compiled per-pose function (``modes.block_expressions``: the Jacobians are computed
        there anyway) and hands the poses in another mode to ``reject``, which must follow."""
        assert self.reference is not None, "set_reference first"
        size = points.shape[1]
        run = _Run(points, shape, p, home, x_home, np.full((self.twin.nq, size), np.nan), np.full(size, np.inf),
                   np.zeros(size, dtype=bool))
        last = self.last_q
        if last is not None:
            q, res = self._solve_all(points, p, last)
            finite = np.isfinite(q).all(axis=0)
            for _ in range(ROUNDS - 1):  # more steps where the first ones were not enough
                open_ = (res >= TOL) & (res < UNREACHABLE) & finite
                if not open_.any():
                    break
                q2, res2 = self._solve_all(points, p, np.nan_to_num(q))
                q[:, open_], res[open_] = q2[:, open_], res2[open_]
                finite = np.isfinite(q).all(axis=0)
            res[~(np.isfinite(res) & finite)] = np.inf
            run.q, run.res = q, res
            if check_warm:
                self._keep_in_mode(run, res < TOL)
        else:
            run.fanned = True
            self._fan_from_home(run, np.ones(size, dtype=bool))  # every pose from home, as the Pinocchio path's continuation
        self._complete(run)
        self._local.pending = None if check_warm else run
        return self._finish(run)

    def reject(self, wrong: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """After ``solve(..., check_warm=False)``: the poses ``wrong`` (closed, but in
        another mode by the caller's signs) are refused and closed again from neighbours
        and from home; the new ``(q, reason)``."""
        run = getattr(self._local, "pending", None)
        assert run is not None, "reject follows solve(..., check_warm=False)"
        run.refused |= wrong
        run.res[wrong] = np.inf
        self._complete(run)
        return self._finish(run)

    # ---- the phases of a solve -----------------------------------------------------
    def _keep_in_mode(self, run: "_Run", new: np.ndarray) -> None:
        kept = self._in_mode(run.points, run.p, run.q, new)
        run.refused[new & ~kept] = True
        run.res[new & ~kept] = np.inf

    def _fan_from_home(self, run: "_Run", todo: np.ndarray) -> None:
        if run.q_home is None:
            run.q_home = run.home()
            if not self._single_in_mode(run.q_home, run.x_home, run.p):
                raise ModeChangeError(f"{self.twin.declaration.name}: assembly mode changes: the home assembly of this "
                                      f"design is in another assembly or working mode than the reference design's "
                                      f"({self.reference.text})")  # type: ignore[union-attr]
        self._fan(run.points, run.p, run.q, run.res, todo, run.q_home, run.x_home)
        self._keep_in_mode(run, todo & (run.res < TOL))

    def _complete(self, run: "_Run") -> None:
        """Close what is still open: from home if nothing is closed, then from closed
        neighbours, then from home once more (and from neighbours of what that closed)."""
        if not (run.res < TOL).any() and not run.fanned:
            run.fanned = True
            self._fan_from_home(run, np.ones(run.res.size, dtype=bool))
        for _ in range(2):
            closed = run.res < TOL
            if closed.all() or not closed.any():
                break
            self._spread(run.points, run.shape, run.p, run.q, run.res, list(np.flatnonzero(closed)), run.refused)
            run.res[~np.isfinite(run.res)] = np.inf  # a diverged solve: unreachable
            open_ = ~(run.res < TOL)
            if run.fanned or not open_.any():
                break
            run.fanned = True
            self._fan_from_home(run, open_)  # poses no closed neighbour reached: from home, then spread from them
            if not (open_ & (run.res < TOL)).any():
                break

    def _finish(self, run: "_Run") -> tuple[np.ndarray, np.ndarray]:
        closed = run.res < TOL
        refused = run.refused & ~closed
        reason = np.full(closed.size, int(Reason.FEASIBLE), dtype=np.int8)
        if not closed.all():
            reason[~closed] = np.where(run.res[~closed] > UNREACHABLE, int(Reason.UNREACHABLE), int(Reason.NOT_CONVERGED))
            reason[refused] = int(Reason.OTHER_ASSEMBLY_MODE)
        self._local.other_mode = int(refused.sum())
        # the next design's start: this one's solutions (zeros where none: those poses
        # close from there or from a closed neighbour)
        self.last_q = run.q if closed.all() else np.where(closed, np.nan_to_num(run.q), 0.0)
        return filled(run.q, closed), reason

    def solve_design(self, points: np.ndarray, shape: Sequence[int], declaration, design: Mapping[str, float],
                     home_q: np.ndarray | None = None, check_warm: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """``solve`` at a design given as values (its home assembly from the numeric model
        when needed, or ``home_q``, a closed configuration at the home pose: another mode's;
        ``InfeasibleDesignError`` if it cannot be assembled, ``ModeChangeError`` if it is in
        another mode than the reference's), with the poses that did not close ``filled``."""
        design = declaration.resolve_design(design)
        if self.reference is None:
            self.set_reference(declaration, design)
        x_home = np.asarray(declaration.home_pose(design), dtype=float)
        if home_q is not None:
            home = lambda: np.asarray(home_q, dtype=float)  # noqa: E731
        elif self.homes is not None:  # an asked mode: its home continued to this design
            home = lambda: self.homes.at(design)  # type: ignore[union-attr]  # noqa: E731
        else:
            home = lambda: home_assembly(declaration, design)  # noqa: E731
        return self.solve(points, shape, self.twin.parameter_vector(design), home, x_home, check_warm)


@dataclass
class _Run:
    """The state of one grid solve (``GridClosure.solve``), kept until ``reject``."""

    points: np.ndarray
    shape: Sequence[int]
    p: np.ndarray
    home: Callable[[], np.ndarray]
    x_home: np.ndarray
    q: np.ndarray
    res: np.ndarray
    refused: np.ndarray  # closed, but only in another mode
    q_home: np.ndarray | None = None
    fanned: bool = False


def filled(q: np.ndarray, closed: np.ndarray) -> np.ndarray:
    """``q`` with the columns of poses that did not close replaced by a closed pose's (or
    zeros): finite inputs for compiled per-pose functions, which give those poses no weight."""
    if closed.all():
        return q.copy()
    filler = np.nan_to_num(q[:, closed][:, :1]) if closed.any() else np.zeros((q.shape[0], 1))
    return np.where(closed, np.nan_to_num(q), filler)


def home_assembly(declaration, design) -> np.ndarray:
    """The declared home configuration closed at ``design`` (the numeric Pinocchio path:
    ``InfeasibleDesignError`` if the design cannot be assembled)."""
    from pardesign.kinematics.closure import assemble
    from pardesign.model.mechanism import Mechanism

    return assemble(Mechanism(declaration, design)).q

"""Assembly and working modes: a discrete signature of every closed configuration.

A closed configuration ``q`` of a mechanism with closure constraints ``K v = 0`` (``K``:
Pinocchio's constraint Jacobian, rows x nv), actuated velocities ``v_a`` and task motion
``T v`` (``T``: the motion rows of the platform's world-aligned Jacobian, the rows a task
kind constrains: ``TaskSpace.motion_rows``) leaves one of its modes only through a
singularity:

- a **working mode** (a branch of the inverse kinematics: elbow up or down of a leg) only
  through a type-I singularity, where ``W = [Kr; T]`` is singular;
- an **assembly mode** (a branch of the direct kinematics: the platform above or below
  the plane of its legs) only through a type-II singularity, where ``A = Kr_u`` (the
  passive columns of ``Kr``) is singular.

``Kr = U K`` are the closure rows reduced to their row space: over-constrained closures
(a planar loop closed by 3-D points, a spherical one by welds) have rows that are
combinations of the others with coefficients fixed in the closure frame (zero rows, or a
lever arm), so the rows are mapped once, at the reference design's home assembly, onto an
orthonormal basis of their span (per closure, the basis Gram-Schmidt makes of the unit
vectors projected onto that span: unique, the same on every machine). Then ``W`` and ``A``
are square for every mechanism with as many actuators and task coordinates as degrees of
freedom.

**The signature** is the sign of the determinant of each diagonal block of the block
triangular forms of ``W`` and of ``A`` (Dulmage-Mendelsohn: a perfect matching of the
structural pattern, taken on random configurations so that no accidental zero of one pose
splits a block, and the strongly connected components of its graph). The blocks of ``W``
are the legs whose inverse kinematics is solved one after another once the pose is given
(the five-bar's two legs, the Agile Eye's three), so each leg's working mode is a sign of
its own; ``A``'s blocks are the groups of passive joints the actuators determine together
(one for a fully parallel mechanism). ``det W`` and ``det A`` are the products of their
blocks', so a block's sign changes only where the whole matrix is singular: two
configurations joined by a path that crosses no singularity share the signature. A
signature is written ``"+-/+"``: the working signs, a slash, the assembly signs.

What it does not separate: modes of a cuspidal mechanism (the 3-RPR can change assembly
mode without crossing a singularity; its signature then stays while the configuration
differs) and modes separated by an even number of crossings of one block. The grid
closures keep poses on the home's branch by continuation from closed neighbours as well;
the signature is the check that refuses what continuation alone would have mixed.

A sign is undefined (``0``) where its block is singular to rounding (Hadamard's ratio
below ``DEFINED_RATIO``): an undefined sign agrees with either sign, and such poses are
singular for the indices anyway.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import casadi as ca
import numpy as np
import pinocchio as pin
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, maximum_bipartite_matching

from pardesign.codegen import BufferedCall
from pardesign.errors import SignatureError
from pardesign.model.kernel import rank
from pardesign.model.casadi_twin import CasadiTwin
from pardesign.model.mechanism import Mechanism, task_rate_map_expr

DEFINED_RATIO = 1e-9
"""A block's sign is defined where Hadamard's ratio ``|det| / prod |row_i|`` exceeds this
(at most a block's inverse condition number; rounding of a 1e-10 closure moves a
determinant by far less)."""

PATTERN_SAMPLES = 3
"""Random (unclosed) configurations whose Jacobian patterns are joined with the home's:
the structural pattern, free of the accidental zeros of one special pose."""


@dataclass(frozen=True)
class Block:
    """A diagonal block of a block triangular form: its rows and columns (ascending)."""

    rows: tuple[int, ...]
    columns: tuple[int, ...]
    joints: tuple[str, ...]  # the joints of its columns (each once), for messages


@dataclass(frozen=True)
class ModeStructure:
    """How the signature of a mechanism is read from its mode matrix ``G = [K; T]``
    (``mode_matrix``): the reduction ``U`` of the closure rows and the blocks of ``W`` and
    ``A`` (``None`` where the matrix is not square: redundant actuation, or a task with
    fewer coordinates than degrees of freedom)."""

    mechanism: str
    closure_rows: int  # rows of K
    task_rows: tuple[int, ...]  # motion rows of the platform Jacobian in T
    reduction: np.ndarray  # U: r x closure_rows
    passive: tuple[int, ...]  # passive velocity columns
    working: tuple[Block, ...] | None
    assembly: tuple[Block, ...] | None

    @property
    def size(self) -> int:
        """Number of signs in a signature."""
        return len(self.working or ()) + len(self.assembly or ())

    @property
    def blocks(self) -> tuple[tuple[str, Block], ...]:
        """Every block, ``("working", b)`` then ``("assembly", b)``: the order of the signs."""
        return tuple(("working", b) for b in self.working or ()) + tuple(("assembly", b) for b in self.assembly or ())

    def block_matrices(self, G: Any, reduction: Any = None) -> list[Any]:
        """The square blocks whose determinants' signs are the signature, from one mode
        matrix ``G`` (numpy or CasADi; ``reduction``: ``U`` as a CasADi symbol, default the
        numbers): ``Kr = U K``, ``W = [Kr; T]``, ``A = Kr[:, passive]``."""
        U = self.reduction if reduction is None else reduction
        m = self.closure_rows
        Kr = U @ G[:m, :]
        out: list[Any] = []
        for kind, b in self.blocks:
            rows: list[Any]
            if kind == "working":
                W_rows = [Kr[i, :] if i < Kr.shape[0] else G[m + i - Kr.shape[0], :] for i in b.rows]
                rows = [r[:, list(b.columns)] if isinstance(r, (ca.SX, ca.MX)) else r[list(b.columns)] for r in W_rows]
            else:
                cols = [self.passive[c] for c in b.columns]
                rows = [Kr[i, :][:, cols] if isinstance(Kr, (ca.SX, ca.MX)) else Kr[i, cols] for i in b.rows]
            out.append(ca.vertcat(*rows) if isinstance(G, (ca.SX, ca.MX)) else np.array(rows))
        return out

    def signatures(self, G: np.ndarray) -> np.ndarray:
        """The signs (int8: +1, -1, or 0 where undefined) of mode matrices ``G``
        (poses x (closure rows + task rows) x nv), one row per pose (the Pinocchio path)."""
        G = np.asarray(G, dtype=float)
        if G.ndim == 2:
            G = G[None]
        per_pose = [self.block_matrices(g) for g in G]
        if not self.blocks:
            return np.zeros((G.shape[0], 0), dtype=np.int8)
        return np.stack([block_signs(np.array([blocks[k] for blocks in per_pose])) for k in range(len(self.blocks))], axis=1)

    def signatures_from_dets(self, dets: np.ndarray, scales: np.ndarray) -> np.ndarray:
        """The signs from ``block_function``'s outputs (blocks x poses each): the grids' path."""
        dets, scales = np.atleast_2d(dets), np.atleast_2d(scales)
        return defined_signs(dets, scales).T

    def describe(self) -> list[str]:
        """One line per sign: what it is and which joints it belongs to."""
        lines = [f"working mode of {' '.join(b.joints)}" for b in self.working or ()]
        lines += [f"assembly mode of {' '.join(b.joints)}" for b in self.assembly or ()]
        return lines

    def format(self, signs: Sequence[int] | np.ndarray) -> str:
        """``"+-/+"``: the working signs, a slash, the assembly signs (``0``: undefined)."""
        chars = {1: "+", -1: "-", 0: "0"}
        nw = len(self.working or ())
        s = [chars[int(v)] for v in signs]
        return "".join(s[:nw]) + "/" + "".join(s[nw:])

    def parse(self, text: str) -> np.ndarray:
        """The signs of a signature written as ``format`` writes it."""
        nw, na = len(self.working or ()), len(self.assembly or ())
        parts = str(text).strip().split("/")
        values = {"+": 1, "-": -1}
        if len(parts) != 2 or len(parts[0]) != nw or len(parts[1]) != na or any(c not in values for c in "".join(parts)):
            raise SignatureError(f"mode {text!r} of {self.mechanism} must be {nw} working sign{'s' * (nw != 1)}, a slash and "
                                 f"{na} assembly sign{'s' * (na != 1)}, each + or - (e.g. {'+' * nw}/{'+' * na})")
        return np.array([values[c] for c in parts[0] + parts[1]], dtype=np.int8)


def agrees(signs: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per pose: no sign differs from ``reference`` (an undefined sign, 0, agrees with any)."""
    signs = np.atleast_2d(signs)
    return ~np.any((signs * reference[None, :]) < 0, axis=1)


def block_signs(B: np.ndarray) -> np.ndarray:
    """Per pose, the sign of the determinant of ``B`` (poses x k x k), 0 where the block is
    singular to rounding (``defined_signs``)."""
    return defined_signs(np.linalg.det(B), np.prod(np.linalg.norm(B, axis=2), axis=1))


def defined_signs(det: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """``sign(det)``, 0 where Hadamard's ratio ``|det| / prod |row_i|`` (``scale``: the
    product of the block's row norms; the ratio is 1 for orthogonal rows, 0 at a
    singularity) is at most ``DEFINED_RATIO``: there the sign is rounding."""
    return np.where(np.abs(det) > DEFINED_RATIO * scale, np.sign(det), 0).astype(np.int8)


# ---- the structure, from the Pinocchio model ----------------------------------------
def task_rows(motion: Any, rate_map: Any) -> Any:
    """The task rows ``T`` of the mode matrix from the platform's motion rows (numpy or
    CasADi): the motion rows themselves when the task has a coordinate per motion row (no
    dependence on how the task's angles are written), else ``E(x)^T`` times them (a task
    of two angles on three angular rows: the rates the task coordinates see)."""
    if rate_map.shape[0] == rate_map.shape[1]:
        return motion
    return rate_map.T @ motion


def task_row_count(declaration: Any) -> int:
    """Rows of ``T`` in the mode matrix (``task_rows``)."""
    return len(declaration.task.motion_rows())if len(declaration.task.motion_rows()) == declaration.task.dim else declaration.task.dim


def mode_matrix(mech: Mechanism, q: np.ndarray) -> np.ndarray:
    """``G = [K; T]`` at ``q``: Pinocchio's constraint Jacobian over the task rows
    (``task_rows``) of the platform's world-aligned Jacobian (``q`` need not close:
    patterns use random configurations too)."""
    pm = mech.model
    pm.update(q)
    K = pm.constraint_jacobian()
    M = pm.data.oMf[pm.platform_frame_id]
    motion = mech.task.motion_jacobian(pm.platform_jacobian(pin.LOCAL_WORLD_ALIGNED), M.rotation)
    E = mech.task_rate_map(mech.pose_from_placement(M.rotation, M.translation))
    return np.vstack([K, task_rows(motion, E)])


def _row_basis(K: np.ndarray) -> np.ndarray:
    """Orthonormal rows spanning the column space of ``K`` (rows x cols), made
    deterministic: Gram-Schmidt of the unit vectors projected onto that span."""
    r = rank(K) if K.size and np.abs(K).max() > 0 else 0
    if r == 0:
        return np.zeros((0, K.shape[0]))
    Q = np.linalg.svd(K, full_matrices=False)[0][:, :r]
    P = Q @ Q.T  # the projector: unique, whatever basis the SVD returned
    basis: list[np.ndarray] = []
    for e in P.T:  # P e_i for each unit vector, in order
        v = e - sum((b @ e) * b for b in basis) if basis else e.copy()
        n = np.linalg.norm(v)
        if n > 1e-6:
            basis.append(v / n)
        if len(basis) == r:
            break
    return np.array(basis)


def _blocks(pattern: np.ndarray, joints: Sequence[str]) -> tuple[Block, ...] | None:
    """Diagonal blocks of the block triangular form of a square pattern (None if it is
    structurally singular)."""
    n = pattern.shape[0]
    match = maximum_bipartite_matching(csr_matrix(pattern.astype(np.int8)), perm_type="column")
    if np.any(match < 0):
        return None
    # row i depends on row k when it has an entry in the column matched to row k
    column_row = np.empty(n, dtype=int)
    column_row[match] = np.arange(n)
    edges = pattern[:, match]  # edges[i, k]: row i uses row k's column
    count, labels = connected_components(csr_matrix(edges.astype(np.int8)), directed=True, connection="strong")
    blocks = []
    for c in range(count):
        rows = tuple(int(i) for i in np.flatnonzero(labels == c))
        cols = tuple(sorted(int(match[i]) for i in rows))
        blocks.append(Block(rows, cols, tuple(dict.fromkeys(joints[j] for j in cols))))
    return tuple(sorted(blocks, key=lambda b: b.columns[0]))


def _velocity_joint_names(mech: Mechanism) -> list[str]:
    pm = mech.model
    names = [""] * pm.nv
    for j in pm.joints.values():
        for k in range(j.idx_v, j.idx_v + j.nv):
            names[k] = j.name
    return names


def mode_structure(mech: Mechanism, q_home: np.ndarray) -> ModeStructure:
    """The signature's structure for ``mech``, its closure rows reduced at ``q_home`` (a
    closed configuration: the reference design's home assembly)."""
    pm = mech.model
    G0 = mode_matrix(mech, q_home)
    m = pm.constraint_dim
    K0 = G0[:m]
    blocks, start = [], 0
    for cm in pm.constraint_models:
        size = cm.residualSize()
        blocks.append((start, size))
        start += size
    U = np.zeros((0, m))
    if m:
        parts = []
        for s, size in blocks:
            B = _row_basis(K0[s:s + size])
            full = np.zeros((B.shape[0], m))
            full[:, s:s + size] = B
            parts.append(full)
        U = np.vstack(parts)
        if U.shape[0] != rank(K0):  # redundancy across closures: reduce all rows together
            U = _row_basis(K0)
    # Rows in groups that a change of frame mixes (the reduced rows of one closure, the
    # task rows): a row's pattern is its group's, so no block splits because a joint axis
    # happens to be aligned with a world axis (the Agile Eye's base axes along z).
    groups = [np.flatnonzero(np.any(np.abs(U[:, s:s + size]) > 0, axis=1)) for s, size in blocks]
    if sum(len(g) for g in groups) != U.shape[0] or any(np.intersect1d(a, b).size for i, a in enumerate(groups) for b in groups[i + 1:]):
        groups = [np.arange(U.shape[0])]
    groups.append(U.shape[0] + np.arange(G0.shape[0] - m))
    rng = np.random.default_rng(0)
    pattern = np.zeros((U.shape[0] + G0.shape[0] - m, pm.nv), dtype=bool)
    for q in [q_home] + [pm.random_configuration(rng) for _ in range(PATTERN_SAMPLES)]:
        G = mode_matrix(mech, q)
        W = np.vstack([U @ G[:m], G[m:]])
        pattern |= np.abs(W) > 1e-12 * max(1.0, float(np.abs(W).max()))
    for g in groups:
        if g.size:
            pattern[g] = pattern[g].any(axis=0)
    names = _velocity_joint_names(mech)
    passive = tuple(int(i) for i in pm.passive_v)
    r = U.shape[0]
    working = _blocks(pattern, names) if pattern.shape[0] == pm.nv else None
    assembly = None
    if r == len(passive):
        # columns in A's own numbering (positions in ``passive``)
        assembly = _blocks(pattern[:r][:, list(passive)], [names[i] for i in passive]) if r else ()
    return ModeStructure(mech.name, m, tuple(mech.task.motion_rows()), U, passive, working, assembly)


def signature(mech: Mechanism, structure: ModeStructure, q: np.ndarray) -> np.ndarray:
    """The signs of closed configuration ``q`` (Pinocchio path)."""
    return structure.signatures(mode_matrix(mech, q))[0]


@dataclass(frozen=True)
class ModeReference:
    """The mode a computation keeps: the structure and the signs of a reference home
    assembly (the base design's)."""

    structure: ModeStructure
    signs: np.ndarray

    @property
    def text(self) -> str:
        return self.structure.format(self.signs)


def reference_mode(mech: Mechanism, q_home: np.ndarray | None = None) -> ModeReference:
    """The mode of ``mech``'s home assembly (``q_home``, default: assembled from the
    declared home): structure and signs."""
    if q_home is None:
        from pardesign.kinematics.closure import assemble

        q_home = assemble(mech).q
    structure = mode_structure(mech, q_home)
    return ModeReference(structure, signature(mech, structure, q_home))


def mode_matrix_expr(twin: CasadiTwin, x: ca.SX) -> ca.SX:
    """``G = [K; T]`` of ``mode_matrix`` on the twin, at ``twin.q`` for task coordinates
    ``x`` (those of the closed pose) and design ``twin.p``."""
    decl = twin.declaration
    frame = twin.record.platform_frame
    motion = decl.task.motion_jacobian(twin.frame_jacobian_expr(frame), twin.oMf[frame][0])
    E = task_rate_map_expr(decl, x, twin.design_values)
    return ca.vertcat(twin.constraint_jacobian_expr, task_rows(motion, E))


def mode_matrix_function(twin: CasadiTwin) -> ca.Function:
    """``(q, x, p) -> vec(G)``: ``mode_matrix_expr`` as a function (column-major entries:
    ``unvec`` makes matrices of them)."""
    x = ca.SX.sym("x", twin.declaration.task.dim)
    return ca.Function("mode_matrix", [twin.q, x, twin.p], [ca.vec(mode_matrix_expr(twin, x))], {"cse": True})


def unvec(columns: np.ndarray, rows: int) -> np.ndarray:
    """Mode matrices (poses x rows x nv) from ``mode_matrix_function``'s outputs
    (rows*nv x poses)."""
    columns = np.asarray(columns, dtype=float)
    size = columns.shape[1]
    return columns.T.reshape(size, -1, rows).transpose(0, 2, 1)


def householder_determinant(M: ca.SX) -> ca.SX:
    """The determinant of a square CasADi matrix from its Householder QR factorisation:
    ``det M = (-1)^(n-1) prod r_kk`` (each of the n-1 reflections has determinant -1).
    Backward stable like the numeric determinant, without row exchanges (branches), and
    O(n^3) operations, far fewer than a cofactor expansion (``casadi.det``)."""
    n = M.shape[0]
    A = ca.SX(M)
    det: ca.SX = ca.SX(1)
    for k in range(n - 1):
        x = A[k:, k]
        v = ca.vertcat(x[0] + ca.if_else(x[0] >= 0, 1, -1) * ca.norm_2(x), x[1:])  # no cancellation in v[0]
        vv = ca.fmax(ca.dot(v, v), 1e-300)  # a zero column: r_kk = 0 and the determinant 0
        sub = A[k:, k:]
        A[k:, k:] = sub - 2 * ca.mtimes(v, ca.mtimes(v.T, sub)) / vv
        det = -det * A[k, k]
    return det * A[n - 1, n - 1]


def block_expressions(twin: CasadiTwin, structure: ModeStructure, x: ca.SX, U: ca.SX) -> tuple[ca.SX, ca.SX]:
    """``(dets, scales)`` at ``twin.q`` (design ``twin.p``, task coordinates ``x``): for
    every block of ``structure.block_matrices`` its determinant (``householder_determinant``)
    and the product of its row norms (Hadamard's bound), the reduction ``U`` a symbol
    (so that one compiled function serves every reference design of the same layout);
    what ``signatures_from_dets`` reads. Inside a per-pose function that computes the
    Jacobians anyway (the generic indices), they cost only the determinants."""
    blocks = structure.block_matrices(mode_matrix_expr(twin, x), U)
    dets = [b[0, 0] if b.shape[0] == 1 else householder_determinant(b) for b in blocks]
    scales = []
    for b in blocks:
        scale: ca.SX = ca.SX(1)
        for i in range(b.shape[0]):
            scale = scale * ca.norm_2(b[i, :])
        scales.append(scale)
    return (ca.vertcat(*dets) if blocks else ca.SX(0, 1)), (ca.vertcat(*scales) if blocks else ca.SX(0, 1))


def block_function(twin: CasadiTwin, structure: ModeStructure) -> ca.Function:
    """``(q, x, p, U) -> (dets, scales)``: ``block_expressions`` as a function."""
    x = ca.SX.sym("x", twin.declaration.task.dim)
    U = ca.SX.sym("U", *structure.reduction.shape)
    dets, scales = block_expressions(twin, structure, x, U)
    return ca.Function("mode_blocks", [twin.q, x, twin.p, U], [dets, scales], {"cse": True})


def layout_key(structure: ModeStructure) -> tuple:
    """What a compiled ``block_function`` depends on besides the twin."""
    return (structure.closure_rows, structure.reduction.shape, structure.passive,
            tuple((kind, b.rows, b.columns) for kind, b in structure.blocks))


_BLOCK_FUNCTIONS: "weakref.WeakKeyDictionary[CasadiTwin, dict[tuple, BufferedCall]]" = weakref.WeakKeyDictionary()


def _block_call(twin: CasadiTwin, structure: ModeStructure) -> BufferedCall:
    calls = _BLOCK_FUNCTIONS.setdefault(twin, {})
    key = layout_key(structure)
    if key not in calls:
        calls[key] = BufferedCall(block_function(twin, structure))
    return calls[key]


def home_signs(declaration: Any, design: Mapping[str, float], structure: ModeStructure) -> np.ndarray:
    """The signs of ``design``'s home assembly read with ``structure`` (a reference
    design's): on the twin where the declared home closes as written (no model is built;
    a map checks every design), else from the numeric assembly (``InfeasibleDesignError``
    or ``ClosureError`` if it cannot be assembled)."""
    from pardesign.kinematics.closure import assemble
    from pardesign.kinematics.symbolic_closure import closed_home
    from pardesign.model.casadi_twin import twin_of

    design = declaration.resolve_design(design)
    twin = twin_of(declaration, declaration.structural_design(design))
    p = twin.parameter_vector(design)
    x = np.asarray(declaration.home_pose(design), dtype=float).ravel()
    q = closed_home(twin, p)
    if q is None:
        q = assemble(Mechanism(declaration, design)).q
    dets, scales = _block_call(twin, structure)(q, x, p, structure.reduction)
    return structure.signatures_from_dets(dets, scales)[0]


def home_in_mode(declaration: Any, design: Mapping[str, float], reference: ModeReference) -> bool:
    """Whether ``design``'s declared home assembly is in the mode ``reference`` (True where
    it cannot be assembled: the evaluation of that design says so with its own reason)."""
    from pardesign.errors import ClosureError, InfeasibleDesignError

    try:
        return bool(agrees(home_signs(declaration, design, reference.structure), reference.signs)[0])
    except (InfeasibleDesignError, ClosureError):
        return True


@dataclass(frozen=True)
class FoundMode:
    """A closed configuration at a pose found by ``find_modes``, with its signature."""

    q: np.ndarray
    signs: np.ndarray
    type1_inverse_condition: float
    type2_inverse_condition: float
    limits: tuple[str, ...]  # joint limits it violates (empty: none)
    home: bool  # the configuration the continuation from home reaches


MODE_STARTS = 64
"""Random starts of ``find_modes`` (Newton from random configurations; a seeded generator)."""


def find_modes(mech: Mechanism, x: np.ndarray, reference: ModeReference, starts: int = MODE_STARTS, seed: int = 0) -> list[FoundMode]:
    """The distinct closed configurations at task coordinates ``x`` that Newton finds from
    the continuation from home and from ``starts`` random configurations (not a proof that
    there are no others: a search), one per signature and configuration, the home's first."""
    from pardesign.errors import ClosureError
    from pardesign.kinematics import closure
    from pardesign.kinematics.velocity import velocity_analysis

    pm = mech.model
    rng = np.random.default_rng(seed)
    found: list[FoundMode] = []

    turning = [j for j in pm.record.joints if j.kind in ("revolute", "universal")]
    angles_q = np.array([k for j in turning for k in range(pm.joints[j.name].idx_q, pm.joints[j.name].idx_q + pm.joints[j.name].nq)], dtype=int)
    angles_v = np.array([k for j in turning for k in range(pm.joints[j.name].idx_v, pm.joints[j.name].idx_v + pm.joints[j.name].nv)], dtype=int)

    def add(q: np.ndarray, home: bool) -> None:
        q = q.copy()
        if not home:  # angles whole turns apart are one configuration: keep the turn nearest zero
            q[angles_q] = np.remainder(q[angles_q] + np.pi, 2 * np.pi) - np.pi
        for f in found:
            d = pm.difference(f.q, q)
            d[angles_v] = np.remainder(d[angles_v] + np.pi, 2 * np.pi) - np.pi
            if float(np.abs(d).max()) < 1e-6:
                return
        va = velocity_analysis(mech, q)
        found.append(FoundMode(q, signature(mech, reference.structure, q), va.type1.inverse_condition,
                               va.type2.inverse_condition, tuple(closure.limit_violations(mech, q)), home))

    try:
        add(closure.inverse_kinematics(mech, x, check_limits=False).q, True)
    except ClosureError:
        pass
    for _ in range(starts):
        try:
            res = closure.solve(mech, pm.random_configuration(rng), x_target=np.asarray(x, dtype=float), max_iter=60)
        except ClosureError:
            continue
        add(res.q, False)
    return found


def configuration_in_mode(mech: Mechanism, reference: ModeReference, signs: np.ndarray, starts: int = MODE_STARTS) -> np.ndarray:
    """A closed configuration at the home pose with ``signs`` (``SignatureError`` naming
    the modes found if there is none): the home of a computation asked in that mode."""
    found = find_modes(mech, mech.home_pose(), reference, starts)
    for f in found:
        if agrees(f.signs[None, :], signs)[0] and not f.limits:
            return f.q
    listed = ", ".join(dict.fromkeys(reference.structure.format(f.signs) for f in found)) or "none"
    raise SignatureError(f"no configuration of {mech.name} in mode {reference.structure.format(signs)} at its home pose "
                         f"within the joint limits ({starts} starts); modes found there: {listed} (pardesign modes "
                         f"{mech.name} lists them)")

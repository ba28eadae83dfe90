"""Local performance indices at a pose, as CasADi expressions of the pose and the design.

The fast path: the declaration's closed-form actuated inverse kinematics ``qa(x, p)``
gives the inverse Jacobian ``J^-1 = d qa / d x`` by automatic differentiation, so every
index below is one expression of the task coordinates ``x`` and the continuous design
parameters ``p`` (with exact derivatives in both). Definitions (``n`` task coordinates,
``n_a`` actuators, ``n_a > n`` for redundant actuation):

Homogenised Jacobians
    ``D = diag(1/L_c for prismatic actuators, 1 for revolute ones)`` with the
    characteristic length ``L_c`` [m] (``IndexSettings.characteristic_length``, default
    the declaration's): actuator rates in [rad/s] or [L_c/s]. ``K = D J^-1`` (n_a x n) and
    ``J = (K^T K)^-1 K^T`` (n x n_a; ``K^-1`` when square, the minimum-norm forward map
    for redundant actuation). The platform velocity is ``E(x) x_dot`` (angular velocity
    for orientation tasks, linear for translation), ``M = E^T E`` the task metric, so the
    singular values ``sigma_i`` of the physical Jacobian ``E J`` are the square roots of
    the eigenvalues of ``M J J^T``; they do not depend on how the task is parameterised
    nor on the orientation of the world frame.
``kappa``, ``inv_kappa``
    2-norm condition number ``sigma_max / sigma_min`` of ``E J`` and its inverse (local
    conditioning index; its workspace mean is the global conditioning index GCI).
``kappa_frobenius``, ``inv_kappa_frobenius``
    ``||EJ||_F ||(EJ)^+||_F / n`` (Gosselin and Angeles' Frobenius form, smooth at
    isotropy) and its inverse.
``manipulability``, ``sigma_min``
    ``prod sigma_i`` (Yoshikawa) and ``sigma_min`` [rad/rad, m/L_c ...: homogenised units].
``stiffness_isotropy``, ``inv_stiffness_isotropy``, ``stiffness_condition``, ``stiffness_min``, ``min_force``
    With ``K_x`` the task-space stiffness (actuator springs ``J^-T diag(k) J^-1`` with the
    declaration's ``actuator_stiffness``, or the declaration's own ``cartesian_stiffness``
    model) and ``lambda_i`` the eigenvalues of ``M^-1 K_x`` (principal stiffnesses of the
    platform's free motions [N/m or N m/rad]): ``Cn = sqrt(lambda_max / lambda_min)`` (the
    condition number of ``001_6a72690d6cd8dde4.txt`` eq. (14); for equal actuator springs
    it equals ``kappa``), its inverse, ``lambda_max / lambda_min``, ``lambda_min`` and the
    smallest force (moment) that deflects the platform by ``threshold_deflection``:
    ``delta lambda_min`` (the solution of the paper's Lagrange-multiplier problem (15)). In
    this model the constrained directions are rigid; ``pardesign.analysis.stiffness`` adds links.
``kappa_acceleration``, ``inv_kappa_acceleration``
    Second-order influence coefficients: ``H_k = dJ/d theta_k = sum_m (dJ/dx_m) J_mk``
    (the derivative of J along the motion, ``theta = D qa``), so that
    ``x_ddot = J theta_ddot + sum_k H_k theta_dot theta_dot_k``. The acceleration map
    ``A = [J, H_1, ..., H_na]`` takes actuator accelerations and products of unit actuator
    speeds to task accelerations; ``kappa_acceleration`` is its condition number (square
    roots of the eigenvalues of ``M A A^T``). With ``H = 0`` it equals ``kappa``.
``kappa_inertial``, ``inv_kappa_inertial``
    The combined ``k_{J+H}`` of the ankle paper, stated here as the condition number of
    ``J^T M A``: the actuator forces that a unit platform inertia demands for actuator
    accelerations and unit speeds (``tau = J^T M (J theta_ddot + H theta_dot^2)``).
    Computed from the eigenvalues of ``M A A^T M J J^T``; with ``H = 0`` it equals
    ``kappa^2``.

Feasibility of a pose (``reason``): 1 ``unreachable`` if a square root of the inverse
kinematics has a negative argument (recorded by ``pardesign.model.symbolic``), 2 ``joint limit`` if
an actuated coordinate leaves its declared range, 3 ``singular`` if ``inv_kappa`` is below
``singular_tolerance``, else 0 ``feasible`` (4 ``not converged`` is used by the numeric
path only). Passive joint limits are checked by the numeric path, not here.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any, Callable, Mapping, Sequence

import casadi as ca
import numpy as np

if TYPE_CHECKING:
    from pardesign.codegen import MappedCall

from pardesign.caching import ValueCache
from pardesign.model import symbolic as sm
from pardesign.model.casadi_twin import CasadiTwin, twin_of
from pardesign.model.declaration import MechanismDeclaration, TaskSpace, cone_margin, require_declaration
from pardesign.errors import IndexSetupError, did_you_mean
from pardesign.model.mechanism import homogenised, task_rate_map_expr
from pardesign.model.spectra import eigenvalues, product_eigenvalues
from pardesign.model.kernel import REASONS, NormalEquations, Reason, actuator_rate_scale, actuator_stiffnesses, cholesky



IndexFormula = Callable[[Any], ca.SX]
"""How an index is computed from an ``IndexModel`` (its eigenvalues, Jacobians, compliance;
typed ``Any``: the model's class is defined below its table)."""

NEEDS = ("generic path", "stiffness model", "second order")
"""What an index may need beyond the first-order kinematics: the passive joints (the generic
path), a stiffness model (actuator springs or the declaration's own), second derivatives."""


@dataclass(frozen=True)
class IndexInfo:
    """One local index, declared once: its unit, which way is better, its meaning, its
    family, what it needs (``NEEDS``), its aliases and its formula. The tables, the
    aliases, the command line's choices and the test lists are derived from these."""
    unit: str
    better: str  # "higher" or "lower"
    doc: str
    family: str = ""
    formula: IndexFormula | None = field(default=None, compare=False, repr=False)
    needs: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()


def _index(name: str, unit: str, better: str, doc: str, formula: IndexFormula, needs: tuple[str, ...] = (),
           aliases: tuple[str, ...] = ()) -> tuple[str, IndexInfo]:
    return name, IndexInfo(unit, better, doc, "", formula, needs, aliases)


def _family(family: str, *entries: tuple[str, IndexInfo]) -> list[tuple[str, IndexInfo]]:
    return [(name, replace(info, family=family)) for name, info in entries]


def _inverse(f: IndexFormula) -> IndexFormula:
    return lambda m: 1 / f(m)


def _product_root(mu: list[ca.SX]) -> ca.SX:
    prod = mu[0]
    for v in mu[1:]:
        prod = prod * v
    return 1 / ca.sqrt(prod)


def _frobenius(m: Any) -> ca.SX:
    B = m.velocity_gram
    return ca.sqrt(ca.trace(B) * ca.trace(_inv(B))) / m.n


_STIFF = ("stiffness model",)
_GENERIC = ("generic path",)
_LINK = ("generic path", "stiffness model")
_SECOND = ("second order",)

LOCAL_INDICES: dict[str, IndexInfo] = dict(
    _family("velocity",
            _index("inv_kappa", "-", "higher", "inverse 2-norm condition number of the homogenised Jacobian",
                   lambda m: m._ratio(m.velocity_eigenvalues), aliases=("gci", "conditioning", "velocity")),
            _index("kappa", "-", "lower", "2-norm condition number of the homogenised Jacobian",
                   lambda m: 1 / m._ratio(m.velocity_eigenvalues)),
            _index("inv_kappa_frobenius", "-", "higher", "inverse Frobenius condition number", _inverse(_frobenius)),
            _index("kappa_frobenius", "-", "lower", "Frobenius condition number ||J|| ||J^+|| / n", _frobenius),
            _index("manipulability", "homogenised", "higher", "product of the singular values of J",
                   lambda m: _product_root(m.velocity_eigenvalues)),
            _index("sigma_min", "homogenised", "higher", "smallest singular value of J",
                   lambda m: 1 / ca.sqrt(m.velocity_eigenvalues[-1]))) +
    _family("stiffness",
            _index("inv_stiffness_isotropy", "-", "higher", "1 / Cn", lambda m: m._ratio(m.stiffness_eigenvalues), _STIFF),
            _index("stiffness_isotropy", "-", "lower", "Cn = sqrt(lambda_max / lambda_min) of the stiffness",
                   lambda m: 1 / m._ratio(m.stiffness_eigenvalues), _STIFF, aliases=("Cn",)),
            _index("stiffness_condition", "-", "lower", "lambda_max / lambda_min of the stiffness",
                   lambda m: m.stiffness_eigenvalues[-1] / m.stiffness_eigenvalues[0], _STIFF),
            _index("stiffness_min", "N/m or N m/rad", "higher", "smallest principal stiffness",
                   lambda m: m.stiffness_eigenvalues[0], _STIFF),
            _index("min_force", "N or N m", "higher", "smallest force giving the threshold deflection",
                   lambda m: m.settings.threshold_deflection * m.stiffness_eigenvalues[0], _STIFF)) +
    _family("acceleration",
            _index("inv_kappa_acceleration", "-", "higher", "inverse condition number of [J, H]",
                   lambda m: m._ratio(m.acceleration_eigenvalues), _SECOND, aliases=("acceleration",)),
            _index("kappa_acceleration", "-", "lower", "condition number of the acceleration map [J, H]",
                   lambda m: 1 / m._ratio(m.acceleration_eigenvalues), _SECOND)) +
    _family("inertial",
            _index("inv_kappa_inertial", "-", "higher", "inverse of k_{J+H}", lambda m: m._ratio(m.inertial_eigenvalues),
                   _SECOND, aliases=("inertial_force",)),
            _index("kappa_inertial", "-", "lower", "k_{J+H}: condition number of J^T M [J, H]",
                   lambda m: 1 / m._ratio(m.inertial_eigenvalues), _SECOND)) +
    _family("constraint",
            _index("type2_measure", "-", "higher", "constraint (type-II) conditioning: geometric over arithmetic mean of "
                   "the eigenvalues of Jc_u^T Jc_u (0 at a type-II singularity; generic path only)",
                   lambda m: m.type2_measure, _GENERIC)) +
    _family("link stiffness",
            _index("link_stiffness_min_translation", "N/m", "higher", "smallest principal translational stiffness with "
                   "link compliance (VJM; generic path only)", lambda m: m._link_index("link_stiffness_min_translation"), _LINK),
            _index("link_stiffness_min_rotation", "N m/rad", "higher", "smallest principal rotational stiffness with link "
                   "compliance (VJM; generic path only)", lambda m: m._link_index("link_stiffness_min_rotation"), _LINK),
            _index("link_stiffness_isotropy", "-", "lower", "sqrt(k_max / k_min) of the task's principal stiffnesses with "
                   "link compliance (VJM; generic path only)", lambda m: m._link_index("link_stiffness_isotropy"), _LINK),
            _index("inv_link_stiffness_isotropy", "-", "higher", "1 / link_stiffness_isotropy",
                   lambda m: m._link_index("inv_link_stiffness_isotropy"), _LINK),
            _index("link_min_force", "N", "higher", "smallest force giving the threshold deflection with link compliance "
                   "(threshold x link_stiffness_min_translation; generic path only)",
                   lambda m: m._link_index("link_min_force"), _LINK)) +
    _family("sensitivity",
            _index("translation_sensitivity", "m per actuator unit", "lower", "kinematic sensitivity (Cardou, Bouchard and "
                   "Gosselin 2010): the largest platform displacement [m] per unit 2-norm of actuator displacements, the "
                   "largest singular value of the linear rows of the physical Jacobian; needs no characteristic length",
                   lambda m: m._sensitivity("translation")),
            _index("rotation_sensitivity", "rad per actuator unit", "lower", "kinematic sensitivity: the largest platform "
                   "rotation [rad] per unit 2-norm of actuator displacements (angular rows; no characteristic length)",
                   lambda m: m._sensitivity("rotation"))) +
    _family("mass",
            _index("moving_mass", "kg", "lower", "mass of every moving body: a design quantity, the same at every pose "
                   "(the inertia side of a stiffness-mass trade-off)",
                   lambda m: sum((b.mass for b in m.twin.record.bodies if b.joint != "universe"), ca.SX(0)))))
"""Every local index by canonical name, grouped by family (``IndexInfo``)."""
LINK_STIFFNESS = tuple(n for n, i in LOCAL_INDICES.items() if i.family == "link stiffness")
"""The link-compliant stiffness indices (``pardesign.analysis.link_stiffness``: the VJM on the twin)."""
GENERIC_ONLY = tuple(n for n, i in LOCAL_INDICES.items() if "generic path" in i.needs)
"""Indices that need the passive joints, hence the generic path."""
ALIASES = {alias: n for n, i in LOCAL_INDICES.items() for alias in i.aliases}
"""Other names of indices (``gci`` is ``inv_kappa``)."""


def indices_of(family: str) -> tuple[str, ...]:
    """The canonical names of the indices of one family, in table order."""
    if family not in {i.family for i in LOCAL_INDICES.values()}:
        raise IndexSetupError(f"index family {family!r} unknown; families: "
                              + ", ".join(dict.fromkeys(i.family for i in LOCAL_INDICES.values())))
    return tuple(n for n, i in LOCAL_INDICES.items() if i.family == family)


def index_unit(name: str, task: TaskSpace) -> str:
    """The unit of a local index for the coordinates of ``task``."""
    unit = LOCAL_INDICES[resolve_index(name)].unit
    if " or " in unit:
        translational, rotational = unit.split(" or ")
        return task.spec.unit(translational, rotational)
    return unit


NUMERIC_MEASURES = ("type1_inverse_condition", "type2_inverse_condition", "inertia_condition", "reason_numeric")
"""What a workspace map adds with ``--numeric`` (the Pinocchio path per pose): not indices of the CasADi paths."""


def resolve_index(name: str) -> str:
    """Canonical local index name, or an error naming the allowed ones."""
    if not isinstance(name, str):
        raise IndexSetupError(f"an index name is a str, not {type(name).__name__} {name!r:.60}; allowed: "
                              + ", ".join(list(LOCAL_INDICES) + list(ALIASES)))
    canonical = ALIASES.get(name, name)
    if canonical in NUMERIC_MEASURES:
        raise IndexSetupError(f"{name} is a measure of the numeric (Pinocchio) path, not an index: a workspace map "
                              f"with --numeric adds it (e.g. map MECH --index gci --numeric)")
    if canonical not in LOCAL_INDICES:
        allowed = ", ".join(list(LOCAL_INDICES) + list(ALIASES))
        raise IndexSetupError(f"unknown index {name!r}{did_you_mean(name, list(LOCAL_INDICES) + list(ALIASES))}; allowed: {allowed}")
    return canonical


def resolve_indices(names: Sequence[str]) -> list[str]:
    """Canonical names of a list of indices, each once (``gci`` and ``inv_kappa`` are one
    index: naming it twice is refused, not averaged into two equal columns)."""
    if isinstance(names, str) or not names:
        raise IndexSetupError(f"indices {names!r:.60} must be a non-empty list of index names, e.g. ['gci']")
    out: list[str] = []
    for n in names:
        canonical = resolve_index(n)
        if canonical in out:
            raise IndexSetupError(f"index {n!r} is given twice (as {canonical}); give each index once")
        out.append(canonical)
    return out


@dataclass(frozen=True)
class IndexSettings:
    """Settings shared by every index: characteristic length [m], singular tolerance, threshold deflection, root floor."""
    characteristic_length: float | None = None  # [m]; None: the declaration's
    singular_tolerance: float = 1e-3  # inv_kappa below this is singular
    threshold_deflection: float = 1e-4  # [m or rad], for min_force
    root_floor: float = 1e-12  # floor of square-root arguments (see pardesign.model.symbolic)

    def with_length(self, declaration: MechanismDeclaration) -> "IndexSettings":
        """These settings with the characteristic length resolved (the declaration's if unset)."""
        if self.characteristic_length is not None:
            if not (self.characteristic_length > 0 and np.isfinite(self.characteristic_length)):
                raise IndexSetupError(f"characteristic length {self.characteristic_length!r} must be a positive number [m]")
            return self
        length = float(declaration.characteristic_length)
        if length == 1.0 and declaration.task.spec.mixes_units(declaration.task.dim):
            # a task of lengths and angles: the indices weigh them through this length
            warnings.warn(f"{declaration.name}: its task mixes lengths and angles and its characteristic length is "
                          "1 m (the default where none is declared): indices weigh 1 rad like 1 m; give the platform's "
                          "size as --characteristic-length [m] (or declare characteristic_length)", stacklevel=3)
        return replace(self, characteristic_length=length)


_MODELS: ValueCache["IndexModel"] = ValueCache()  # keyed by declaration value, structural parameters, settings


def _inv(A: ca.SX) -> ca.SX:
    return ca.inv_minor(A) if A.shape[0] <= 3 else ca.inv(A)


PATHS = ("closed-form", "generic")
"""How an index model gets the actuated coordinates of a pose: the declaration's
closed-form inverse kinematics, or the loop closure of the twin (any declaration)."""


class IndexModel:
    """Per-pose CasADi expressions of every local index of one declaration.

    ``path="closed-form"``: expressions of ``(x, p)`` through the declaration's
    ``explicit_actuated_ik``. ``path="generic"``: expressions of ``(x, p, q)`` with ``q``
    the closed configuration of pose ``x`` (``pardesign.kinematics.grid_closure``
    solves it); derivatives in ``x`` and ``p`` are total derivatives through the closure
    by the implicit function theorem: with ``g(q, x, p) = 0`` the closure and task
    residual and ``G = dg/dv``, ``dv/dx`` is the least-squares solution of
    ``G dv/dx = -dg/dx`` (over-constrained closures included: ``G`` has full column rank
    away from singularities; corrected semi-normal equations), likewise in ``p``. Both give the same values and gradients (tested to 1e-9).
    """

    def __init__(self, declaration: MechanismDeclaration, structural: Mapping[str, float] | None = None,
                 settings: IndexSettings | None = None, path: str = "closed-form"):
        if path not in PATHS:
            raise IndexSetupError(f"index path {path!r} unknown; allowed: {', '.join(PATHS)}")
        self.declaration = declaration
        self.path = path
        self.settings = (settings or IndexSettings()).with_length(declaration)
        self.twin = twin_of(declaration, structural or {})
        self.parameters = self.twin.parameters
        self.p = self.twin.p
        n = declaration.task.dim
        self.x = ca.SX.sym("x", n)
        values = self.twin.design_values
        self.values = values
        self.actuated = [j for j in self.twin.record.joints if j.actuated]
        self.n, self.na = n, len(self.actuated)
        # The home configuration's own square roots: conditions on the design alone for
        # the declared home to exist (the numeric path starts every closure from it).
        from pardesign.model.declaration import Builder

        with sm.recorded_square_roots(self.settings.root_floor) as home_roots:
            declaration.build(Builder(), values)
        self.design_roots = [r for r in home_roots if ca.depends_on(r, self.p)]
        if path == "closed-form":
            xs = [self.x[i] for i in range(n)]
            with sm.recorded_square_roots(self.settings.root_floor) as roots:
                qa = declaration.explicit_actuated_ik(xs, values)
                if qa is None:
                    raise IndexSetupError(f"{declaration.name} has no closed-form actuated inverse kinematics; "
                                          "use the generic path (--path generic)")
                self.qa = ca.vertcat(*qa)
            self.roots = [r for r in roots if ca.depends_on(r, self.x)]
            self.q = ca.SX.sym("q", 0)
            self._Jinv = ca.jacobian(self.qa, self.x)  # task-coordinate inverse Jacobian
        else:
            from pardesign.kinematics.symbolic_closure import closure_and_task_jacobian, task_residual

            twin = self.twin
            self.q = twin.q
            g = ca.vertcat(twin.residual_expr, task_residual(twin, twin.q, self.x))
            normal = NormalEquations(closure_and_task_jacobian(twin, self.x))  # dg/dv at the closed q
            self._normal, self._g, self._g_x = normal, g, ca.jacobian(g, self.x)
            # dv/dx enters the index expressions as this symbol, so that d_dp can take its
            # design derivative by the adjoint of the solve (``_through_solve``) instead of
            # differentiating the factorisation; ``explicit`` puts the solve in its place
            self._dv_dx = ca.SX.sym("dv_dx", twin.nv, n)
            self._dv_dx_solved = -normal.solve(self._g_x)
            self._dv_dp = -normal.solve(ca.jacobian(g, self.p))
            act_q = [twin.idx_q[j.name] for j in self.actuated]
            act_v = [twin.idx_v[j.name] for j in self.actuated]
            self.qa = ca.vertcat(*[twin.q[i] for i in act_q])
            self.roots = []  # reachability is the closure's (reason from the grid closure)
            self._Jinv = ca.vertcat(*[self._dv_dx[i, :] for i in act_v])
        Lc = self.settings.characteristic_length
        assert Lc is not None  # with_length resolved it
        self.D = ca.diag(ca.DM(np.array(actuator_rate_scale([j.kind for j in self.actuated], Lc))))
        E = homogenised(task_rate_map_expr(declaration, self.x, values), declaration.task.linear_rows(), Lc)
        self.M = ca.mtimes(E.T, E)
        self.Minv = _inv(self.M)

    # ---- total derivatives (through the closure on the generic path) -------------
    def explicit(self, expr: ca.SX) -> ca.SX:
        """``expr`` with the symbol standing for ``dv/dx`` replaced by its solve: an
        expression of ``pose_inputs`` alone (what compiled functions take)."""
        if self.path == "closed-form" or not ca.depends_on(expr, ca.vec(self._dv_dx)):
            return expr
        return ca.substitute(expr, self._dv_dx, self._dv_dx_solved)

    def d_dx(self, expr: ca.SX) -> ca.SX:
        """Derivative of an expression of ``(x, p[, q])`` in the pose ``x`` (rows: the
        entries of ``expr``), ``q`` following the closure on the generic path."""
        if self.path == "closed-form":
            return ca.jacobian(expr, self.x)
        out = ca.jacobian(expr, self.x) + ca.mtimes([ca.jacobian(expr, self.q), self.twin.tangent_map, self._dv_dx])
        if ca.depends_on(expr, ca.vec(self._dv_dx)):
            out += ca.mtimes(ca.jacobian(expr, ca.vec(self._dv_dx)), self._d2v_dx2)
        return out

    @cached_property
    def _d2v_dx2(self) -> ca.SX:
        """``d vec(dv/dx) / dx`` through the closure (forward, as ``d_dx``)."""
        Z = self._dv_dx_solved
        return ca.jacobian(ca.vec(Z), self.x) + ca.mtimes([ca.jacobian(ca.vec(Z), self.q), self.twin.tangent_map, Z])

    @cached_property
    def _d2v_dxdp(self) -> ca.SX:
        """``d vec(dv/dx) / dp`` through the closure (forward)."""
        Z = ca.vec(self._dv_dx_solved)
        return ca.jacobian(Z, self.p) + ca.mtimes([ca.jacobian(Z, self.q), self.twin.tangent_map, self._dv_dp])

    def d_dp(self, expr: ca.SX) -> ca.SX:
        """Derivative of an expression in the continuous design parameters ``p``, ``q``
        following the closure on the generic path: the design gradient (explicit, see
        ``explicit``; ``expr`` may hold the ``dv/dx`` symbol, as ``local_implicit`` gives)."""
        if self.path == "closed-form":
            return ca.jacobian(expr, self.p)
        if expr.numel() == 0:  # nothing per pose (e.g. a trajectory objective and no pose constraint)
            return ca.SX(0, self.p.numel())
        nq, nv = self.q.numel(), self.twin.tangent_map.shape[1]
        Zv = ca.vec(self._dv_dx)
        through_solve = ca.depends_on(expr, Zv)
        if expr.numel() >= self.p.numel():
            out = ca.jacobian(expr, self.p) + ca.mtimes([ca.jacobian(expr, self.q), self.twin.tangent_map, self._dv_dp])
            if through_solve:
                out += ca.mtimes(ca.jacobian(expr, Zv), self._d2v_dxdp)
            return self.explicit(out)
        # Few rows (a global index's sum): the adjoint form, one reverse sweep through
        # (q, p) and one closure solve per row instead of one per parameter.
        both = ca.jacobian(expr, ca.vertcat(self.q, self.p))
        if through_solve:
            both += self._through_solve(expr)
        d_dv = ca.mtimes(both[:, :nq], self.twin.tangent_map)  # rows x nv
        assert d_dv.shape[1] == nv
        # lam^T dg/dp by one reverse sweep of lam^T g, not one forward sweep per parameter
        lam = ca.SX.sym("lam", self._g.shape[0], expr.numel())
        lam_dg_dp = ca.jacobian(ca.mtimes(lam.T, self._g), self.p)
        return self.explicit(both[:, nq:] - ca.substitute(lam_dg_dp, lam, self._normal.adjoint(d_dv.T)))

    def _through_solve(self, expr: ca.SX) -> ca.SX:
        """The part of ``d expr / d(q, p)`` that passes through ``Z = dv/dx``, the
        least-squares solution of ``G Z = -g_x`` (a consistent system: the closure rows are
        homogeneous): ``dZ = -G^+ (dG Z + d g_x)``, so with ``F = d expr / dZ`` the part is
        ``-d/d(q, p) <Lam, G Z + g_x>`` at fixed ``Lam = G^+T F`` (one adjoint solve per
        row) and fixed ``Z``: a reverse sweep through the Jacobian's expression, not
        through the factorisation."""
        n, nv, m = self.n, self.twin.nv, self._g.shape[0]
        Zv = ca.vec(self._dv_dx)
        F = ca.jacobian(expr, Zv)  # rows x (nv n), column-major vec
        Zc = ca.SX.sym("Z", nv, n)  # dv/dx held fixed in the sweep
        G = self._normal.matrix  # the closure-and-task Jacobian
        residual = ca.mtimes(G, Zc) + self._g_x  # m x n, zero on the closed set
        held = [ca.SX.sym(f"lam{r}", m, n) for r in range(expr.numel())]
        sweep = ca.jacobian(ca.vertcat(*[-ca.sum1(ca.sum2(L * residual)) for L in held]), ca.vertcat(self.q, self.p))
        lams = [self._normal.adjoint(ca.reshape(F[r, :].T, nv, n)) for r in range(expr.numel())]
        return ca.substitute(sweep, ca.vertcat(ca.vec(Zc), *[ca.vec(L) for L in held]), ca.vertcat(Zv, *[ca.vec(L) for L in lams]))

    @cached_property
    def Jinv(self) -> ca.SX:
        """The task-coordinate inverse Jacobian ``d qa / d x`` (n_a x n)."""
        return self.explicit(self._Jinv)

    @cached_property
    def K_task(self) -> ca.SX:
        """Task-space stiffness (n x n): the declaration's model or actuator springs."""
        return self.explicit(self._K_task)

    @cached_property
    def K(self) -> ca.SX:
        """The homogenised inverse Jacobian ``D J^-1`` (n_a x n)."""
        return self.explicit(self._K)

    @cached_property
    def J(self) -> ca.SX:
        """The homogenised forward Jacobian ``(K^T K)^-1 K^T`` (n x n_a)."""
        return self.explicit(self._J)

    @cached_property
    def H(self) -> list[ca.SX]:
        """Second-order influence coefficients ``H_k`` (n x n_a each), k over actuators."""
        return [self.explicit(Hk) for Hk in self._H]

    # ---- building blocks (generic path: in terms of the dv/dx symbol) ------------
    @cached_property
    def _K_task(self) -> ca.SX:
        xs = [self.x[i] for i in range(self.n)]
        K = self.declaration.cartesian_stiffness(xs, self.values, [self.qa[i] for i in range(self.na)])
        return K if K is not None else self._spring_stiffness()

    def _spring_stiffness(self) -> ca.SX:
        k = actuator_stiffnesses(self.declaration, self.na)
        return ca.mtimes([self._Jinv.T, ca.diag(ca.DM(k)), self._Jinv])

    @cached_property
    def _K(self) -> ca.SX:
        return ca.mtimes(self.D, self._Jinv)

    @cached_property
    def _J(self) -> ca.SX:
        K = self._K
        return ca.mtimes(_inv(ca.mtimes(K.T, K)), K.T)

    @cached_property
    def _H(self) -> list[ca.SX]:
        J = self._J
        dJ = self.d_dx(ca.vec(J))  # (n n_a) x n
        out = []
        for k in range(self.na):
            Hk = ca.SX.zeros(self.n, self.na)
            for m in range(self.n):
                Hk += ca.reshape(dJ[:, m], self.n, self.na) * J[m, k]
            out.append(Hk)
        return out

    @cached_property
    def velocity_gram(self) -> ca.SX:
        """``M^-1 K^T K``: its eigenvalues are 1 / sigma_i^2 of ``E J``."""
        return ca.mtimes(self.Minv, ca.mtimes(self._K.T, self._K))

    @cached_property
    def velocity_eigenvalues(self) -> list[ca.SX]:
        """Ascending eigenvalues ``nu`` of the velocity Gram."""
        return product_eigenvalues(self.Minv, ca.mtimes(self._K.T, self._K))

    @cached_property
    def acceleration_gram(self) -> ca.SX:
        """``A A^T`` of the acceleration map ``A = [J, H_1, ..., H_na]``."""
        AAt = ca.mtimes(self._J, self._J.T)
        for Hk in self._H:
            AAt += ca.mtimes(Hk, Hk.T)
        return AAt

    @cached_property
    def acceleration_eigenvalues(self) -> list[ca.SX]:
        """Eigenvalues of ``M A A^T`` (``kappa_acceleration``)."""
        return product_eigenvalues(self.M, self.acceleration_gram)

    @cached_property
    def inertial_eigenvalues(self) -> list[ca.SX]:
        """Eigenvalues of ``M A A^T M J J^T`` (``kappa_inertial``)."""
        return product_eigenvalues(ca.mtimes([self.M, self.acceleration_gram, self.M]), ca.mtimes(self._J, self._J.T))

    @cached_property
    def stiffness_eigenvalues(self) -> list[ca.SX]:
        """Ascending principal stiffnesses: eigenvalues of ``M^-1 K_x``."""
        return product_eigenvalues(self.Minv, self._K_task)

    def _sensitivity(self, block: str) -> ca.SX:
        """``sigma_max`` of the translation or rotation rows of the physical (not homogenised)
        forward Jacobian ``E(x) (J^-1)^+`` (platform velocity per actuator rate): unchanged
        by the characteristic length, the Euler convention and a rotation of the world."""
        task = self.declaration.task
        E = task_rate_map_expr(self.declaration, self.x, self.values)  # rows: the platform's physical velocity
        # (a two-angle orientation task has three angular rows: the legs' reaction turns it about the third axis)
        rows = task.linear_rows() if block == "translation" else [r for r in range(E.shape[0]) if r not in task.linear_rows()]
        if not rows:
            raise IndexSetupError(f"index {block}_sensitivity: a {task.kind} task has no {block} coordinates")
        Jinv = self._Jinv
        forward = ca.mtimes(_inv(ca.mtimes(Jinv.T, Jinv)), Jinv.T)  # task rates per actuator rate
        Jb = ca.mtimes(E, forward)[rows, :]
        return ca.sqrt(eigenvalues(ca.mtimes(Jb, Jb.T))[-1])

    def _ratio(self, mu: list[ca.SX]) -> ca.SX:
        """sqrt(mu_min / mu_max): the inverse condition number of eigenvalues of a Gram."""
        return ca.sqrt(ca.fmax(mu[0], 0) / mu[-1])

    # ---- local indices ---------------------------------------------------------
    def local(self, name: str) -> ca.SX:
        """The local index ``name`` (or an alias) as an expression of ``pose_inputs``."""
        return self.explicit(self.local_implicit(name))

    def local_implicit(self, name: str) -> ca.SX:
        """The local index ``name`` with ``dv/dx`` as a symbol on the generic path: for
        ``d_dp``, whose result is explicit; pass the value itself through ``explicit``."""
        name = resolve_index(name)
        if name in GENERIC_ONLY:
            if self.path != "generic":
                raise IndexSetupError(f"index {name} needs the passive joints: the generic path (--path generic)")
        formula = LOCAL_INDICES[name].formula
        assert formula is not None  # every table entry has one
        return formula(self)

    @cached_property
    def link_compliance(self) -> ca.SX:
        """The platform's 6x6 compliance with link compliance (VJM on the twin), an
        expression of ``(q, p)``; its independent closure rows are chosen at the home
        configuration of the declaration's default design."""
        from pardesign.analysis.link_stiffness import LinkCompliance
        from pardesign.kinematics.grid_closure import home_assembly

        design = self.declaration.resolve_design(self.structural_of())
        return LinkCompliance(self.twin, home_assembly(self.declaration, design), design).compliance_expr()

    def _link_index(self, name: str) -> ca.SX:
        """A link-compliant stiffness index: principal stiffnesses are the inverse
        eigenvalues of the compliance blocks the task kind reports (as ``stiffness``)."""
        lin, ang, _ = self.declaration.task.spec.reported_rows(self.n)
        C = self.link_compliance
        blocks = {"translation": [r for r in lin], "rotation": [3 + r for r in ang]}
        if name in ("link_stiffness_isotropy", "inv_link_stiffness_isotropy"):
            rows = blocks["translation" if self.declaration.task.linear_rows() else "rotation"]  # the rows the task describes
        else:
            rows = blocks["rotation" if name == "link_stiffness_min_rotation" else "translation"]
        if not rows:
            raise IndexSetupError(f"index {name}: a {self.declaration.task.kind} task reports no such stiffness")
        mu = eigenvalues(C[rows, rows])  # principal compliances, ascending
        if name in ("link_stiffness_isotropy", "inv_link_stiffness_isotropy"):
            # over the task's free directions: a 2-DoF orientation task's third rotation is
            # held rigidly by the legs (zero compliance), not a principal stiffness of the task
            free = mu[-min(self.n, len(rows)):]
            ratio = ca.sqrt(free[0] / free[-1])
            return ratio if name.startswith("inv") else 1 / ratio
        k_min = 1 / mu[-1]
        return self.settings.threshold_deflection * k_min if name == "link_min_force" else k_min

    @cached_property
    def type2_measure(self) -> ca.SX:
        """``det(A)^(1/n_u) / (tr(A) / n_u)`` with ``A = Jc_u^T Jc_u`` (the closure Jacobian's
        passive columns): in [0, 1], zero exactly where ``Jc_u`` loses rank (a type-II,
        constraint singularity), smooth elsewhere (``det`` from a Cholesky factor)."""
        twin = self.twin
        Jc = ca.mtimes(ca.jacobian(twin.residual_expr, twin.q), twin.tangent_map)
        actuated_v = {twin.idx_v[j.name] for j in self.actuated}
        passive = [i for i in range(twin.nv) if i not in actuated_v]
        Ju = ca.horzcat(*[Jc[:, i] for i in passive])
        A = ca.mtimes(Ju.T, Ju)
        n_u = len(passive)
        L = cholesky(A + 1e-300 * ca.SX.eye(n_u))
        log_det = sum(2 * ca.log(ca.fmax(L[i][i], 1e-150)) for i in range(n_u))
        return ca.exp(log_det / n_u) / (ca.trace(A) / n_u)

    @cached_property
    def reason(self) -> ca.SX:
        """Feasibility code of the pose (see the module docstring)."""
        reach = ca.SX(1)
        for r in self.roots:
            reach = ca.logic_and(reach, r > 0)
        stroke = ca.SX(1)
        if self.path == "closed-form":  # actuated strokes
            for i, j in enumerate(self.actuated):
                if not j.turns_fully:
                    stroke = ca.logic_and(stroke, ca.logic_and(self.qa[i] >= j.lower, self.qa[i] <= j.upper))
        else:  # every joint but spherical and full-turn ones, as the numeric path (closure.limit_violations)
            for j in self.twin.record.joints:
                i = self.twin.idx_q[j.name]
                for k in range(j.limited_coordinates):
                    v = self.q[i + k]
                    stroke = ca.logic_and(stroke, ca.logic_and(v >= j.lower - 1e-12, v <= j.upper + 1e-12))
            for c in self.twin.record.cones:
                stroke = ca.logic_and(stroke, cone_margin(c, lambda f: self.twin.oMf[f][0]) >= -1e-12)
        singular = self.local("inv_kappa") < self.settings.singular_tolerance
        return ca.if_else(ca.logic_not(reach), int(Reason.UNREACHABLE),
                          ca.if_else(ca.logic_not(stroke), int(Reason.JOINT_LIMIT), ca.if_else(singular, int(Reason.SINGULAR), int(Reason.FEASIBLE))))

    @cached_property
    def branch_determinant(self) -> ca.SX | None:
        """Closed-form path: ``det(dqa/dx)``, or None (generic path, or as many actuators as
        task coordinates not). The closed form follows one working mode, so within it this
        determinant changes sign exactly across a type-II singularity: its sign is the
        assembly sign of the closed-form path (``ClosedFormModes``)."""
        if self.path != "closed-form" or self.na != self.n:
            return None
        return ca.det(self._Jinv)

    @property
    def pose_inputs(self) -> list[ca.SX]:
        """What the per-pose expressions depend on: ``[x, p]``, and ``q`` (the closed
        configuration of the pose) on the generic path."""
        return [self.x, self.p] if self.path == "closed-form" else [self.x, self.p, self.q]

    def local_function(self, names: Sequence[str]) -> ca.Function:
        """``(x, p) -> (values, reason)`` (generic path: ``(x, p, q)``): the named local
        indices at one pose."""
        vals = ca.vertcat(*[self.local(n) for n in names])
        labels = ["x", "p", "q"][: len(self.pose_inputs)]
        return ca.Function("local_indices", self.pose_inputs, [vals, self.reason], labels, ["values", "reason"])

    def parameter_vector(self, design: Mapping[str, float]) -> np.ndarray:
        """The vector of continuous parameters of a design, in the model's order."""
        return self.twin.parameter_vector(design)

    def structural_of(self) -> dict[str, float]:
        """The structural (integer) parameters the model was built with."""
        return dict(self.twin.structural)


def in_branch(det, home_sign):
    """1 where a pose is in the home's mode on the closed-form path, else 0: its
    ``det(dqa/dx)`` does not have the sign opposite to ``home_sign`` (the sign at the home
    pose, 0 for a singular home: every pose kept). A determinant that is zero or NaN
    (unreachable) is kept; the reasons decide. One formula for numpy arrays and CasADi
    expressions (the compiled index applies it inside its own call)."""
    return 1 - (det * home_sign < 0)


class ClosedFormModes:
    """The closed-form path's assembly mode over a grid: a pose is in the home's mode when
    ``det(dqa/dx)`` (``IndexModel.branch_determinant``) has the sign it has at the home
    pose of the same design (``in_branch``; a pose where it is zero to rounding is singular:
    kept, the indices mask it). One compiled call at home (``home_sign``), and one over the
    grid (``in_mode``) for callers whose own compiled call does not compute the sign."""

    def __init__(self, model: IndexModel, size: int, native: bool = True):
        from pardesign.codegen import BufferedCall

        self.model = model
        det = model.branch_determinant
        self.active = det is not None
        if det is None:
            return
        f = ca.Function("branch_determinant", [model.x, model.p], [det], {"cse": True})
        self._function, self._size, self._native = f, size, native
        self.single = BufferedCall(f)  # one pose on the virtual machine: no compiler for the home's sign
        self._mapped: MappedCall | None = None

    @property
    def mapped(self) -> "MappedCall":
        """The determinant over the grid, compiled when first asked (``in_mode``; the
        global index computes it in its own call and never asks)."""
        from pardesign.codegen import MappedCall, compiled_item, instructions

        if self._mapped is None:
            f = self._function
            one, block, _ = compiled_item(f, [1]) if self._native else (f, None, False)
            self._mapped = MappedCall(one, f"branch_determinant_{self.model.declaration.name}", self._size, [1],
                                      cost=instructions(f), block=block)
        return self._mapped

    def home_sign(self, p: np.ndarray, design: Mapping[str, float]) -> float:
        """The sign of ``det(dqa/dx)`` at ``design``'s home pose; 0 (every pose kept) where
        the path has no such sign or the home is singular."""
        if not self.active:
            return 0.0
        x_home = np.asarray(self.model.declaration.home_pose(design), dtype=float)
        home = float(self.single(x_home, p)[0].ravel()[0])
        return float(np.sign(home)) if np.isfinite(home) else 0.0

    def in_mode(self, points: np.ndarray, p: np.ndarray, design: Mapping[str, float]) -> np.ndarray:
        """Per grid point: in the mode of ``design``'s home (all True when not active)."""
        sign = self.home_sign(p, design)
        if sign == 0:
            return np.ones(points.shape[1], dtype=bool)
        return in_branch(self.mapped(points, p)[0].ravel(), sign).astype(bool)


def available_paths(declaration: MechanismDeclaration) -> tuple[str, ...]:
    """The index paths a declaration has: the generic one always, the closed form when it
    declares ``explicit_actuated_ik``."""
    return declaration.index_paths


def index_model(declaration: MechanismDeclaration, design: Mapping[str, float] | None = None,
                settings: IndexSettings | None = None, path: str | None = None) -> IndexModel:
    """The index model of a declaration with the structural parameters of ``design``, on
    ``path`` (default: the closed form where the declaration has one, else generic)."""
    declaration = require_declaration(declaration, "index_model")
    if settings is not None and not isinstance(settings, IndexSettings):
        raise IndexSetupError(f"settings {settings!r:.60} must be an IndexSettings (or None for the defaults)")
    structural = declaration.structural_design(declaration.resolve_design(design))
    settings = settings or IndexSettings()
    path = path or available_paths(declaration)[0]
    if path not in available_paths(declaration):
        raise IndexSetupError(f"{declaration.name} has no {path} path; it has: {', '.join(available_paths(declaration))}")
    key = (declaration.cache_key(structural), settings, path)
    return _MODELS.get(key, lambda: IndexModel(declaration, structural, settings, path))

"""Consistency checks of a mechanism declaration (``pardesign check MECH``): what a new
declaration must satisfy before its maps and optima can be trusted.

1. the declared home configuration closes (``closure.HOME_TOL``);
2. the mobility at home is the declared ``expected_mobility``;
3. the task maps invert each other (pose -> platform placement -> pose) at home and at
   sample poses;
4. the CasADi twin equals the Pinocchio model (joint and frame placements, closure
   residual, constraint Jacobian) at random configurations;
5. the closed-form inverse kinematics, where declared, agrees with the closure from
   home at sample poses (``paths.closed_form_disagreement``);
6. the inverse Jacobian of the velocity analysis equals central differences of the
   actuated coordinates of the closure along each task coordinate.

Each check gives its measured value, its tolerance and whether it passed; a check that
cannot run (an unreachable sample pose, no closed form) says why.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pardesign.errors import MechanismError
from pardesign.model.declaration import MechanismDeclaration

SAMPLE_OFFSETS = ((0.05, -0.04, 0.03), (-0.03, 0.02, -0.05))
"""Sample poses: home plus these offsets [rad for angles; a fifth of them, m, for lengths]."""


@dataclass
class Check:
    """One consistency check: ``value`` measured against ``tolerance`` (both None when the
    check did not run, ``detail`` says why)."""
    name: str
    passed: bool | None  # None: not applicable or could not run
    value: float | None
    tolerance: float | None
    detail: str

    def as_dict(self) -> dict:
        return dict(self.__dict__)


def _sample_poses(mech) -> list[np.ndarray]:
    home = mech.home_pose()
    out = []
    for offset in SAMPLE_OFFSETS:
        step = np.array([offset[i % 3] if u == "rad" else offset[i % 3] / 5 for i, u in enumerate(mech.task.units)])
        out.append(home + step)
    return out


def run_checks(declaration: MechanismDeclaration, design: dict | None = None, seed: int = 0) -> list[Check]:
    """Every check of the module docstring, in order."""
    import pinocchio as pin

    from pardesign.analysis.paths import AGREEMENT_TOL, closed_form_disagreement
    from pardesign.analysis.indices import available_paths
    from pardesign.kinematics import closure
    from pardesign.kinematics.velocity import velocity_analysis
    from pardesign.model.casadi_twin import twin_of
    from pardesign.model.mechanism import Mechanism

    checks: list[Check] = []
    mech = Mechanism(declaration, design)
    r = float(np.abs(mech.model.closure_residual(mech.model.q_home)).max()) if mech.model.constraint_dim else 0.0
    checks.append(Check("home configuration closes", r <= closure.HOME_TOL, r, closure.HOME_TOL, "max-norm closure residual [m or rad]"))
    if r > closure.HOME_TOL:
        return checks  # nothing else starts anywhere sensible
    home = closure.assemble(mech)
    va = velocity_analysis(mech, home.q)
    checks.append(Check("mobility at home", va.mobility == declaration.expected_mobility, float(va.mobility), None,
                        f"nv - rank(Jc); declared {declaration.expected_mobility}"))
    poses = [mech.home_pose()]
    closed = [home.q]
    for x in _sample_poses(mech):
        try:
            closed.append(closure.inverse_kinematics(mech, x, check_limits=False).q)
            poses.append(x)
        except MechanismError:
            continue
    worst = max(float(np.abs(closure.pose_of(mech, q) - x).max()) for x, q in zip(poses, closed))
    checks.append(Check("task coordinates round trip", worst <= 1e-9, worst, 1e-9,
                        f"pose -> closure -> platform placement -> pose at {len(poses)} poses"))
    # twin against Pinocchio at random configurations
    twin = twin_of(declaration, {k: v for k, v in mech.design.items() if declaration.parameter(k).integer})
    p = twin.parameter_vector(mech.design)
    rng = np.random.default_rng(seed)
    pm = mech.model
    diff = 0.0
    for q in [pm.random_configuration(rng) for _ in range(5)] + closed:
        pm.update(q)
        diff = max(diff, float(np.abs(np.asarray(twin.residual(q, p)).ravel() - pm.closure_residual()).max(initial=0.0)),
                   float(np.abs(np.asarray(twin.constraint_jacobian(q, p)) - pm.constraint_jacobian()).max(initial=0.0)),
                   float(np.abs(np.asarray(twin.platform_jacobian(q, p)) - pm.platform_jacobian(pin.LOCAL_WORLD_ALIGNED)).max()))
    checks.append(Check("CasADi twin equals Pinocchio", diff <= 1e-10, diff, 1e-10,
                        "closure residual, constraint and platform Jacobians at 5 random and the closed configurations"))
    if "closed-form" in available_paths(declaration):
        off = closed_form_disagreement(declaration, mech.design, np.array(poses[1:]).reshape(-1, mech.task.dim))
        checks.append(Check("closed form agrees with the closure", off is None, None, AGREEMENT_TOL,
                            off or f"actuated coordinates at home and {len(poses) - 1} sample poses [m or rad]"))
    else:
        checks.append(Check("closed form agrees with the closure", None, None, None, "no closed form declared: the generic path only"))
    # inverse Jacobian against central differences of the closure, Richardson-extrapolated
    # (steps h and h/2: error O(h^4)), so that a pose near a singularity, where the
    # second-order error of one step grows as (h / distance)^2, is measured too
    h = 1e-6
    worst_fd, scale = 0.0, 1e-300
    act = pm.actuated_q

    def central(x: np.ndarray, q: np.ndarray, i: int, step: float) -> np.ndarray:
        dx = np.zeros(mech.task.dim)
        dx[i] = step
        qp = closure.inverse_kinematics(mech, x + dx, q_start=q, check_limits=False).q[act]
        qm = closure.inverse_kinematics(mech, x - dx, q_start=q, check_limits=False).q[act]
        return (qp - qm) / (2 * step)

    for x, q in zip(poses, closed):
        Jinv = np.asarray(velocity_analysis(mech, q).Jinv)
        for i in range(mech.task.dim):
            fd = (4 * central(x, q, i, h / 2) - central(x, q, i, h)) / 3
            worst_fd = max(worst_fd, float(np.abs(Jinv[:, i] - fd).max()))
            scale = max(scale, float(np.abs(fd).max()))
    rel = worst_fd / scale
    checks.append(Check("inverse Jacobian equals finite differences", rel <= 1e-6, rel, 1e-6,
                        f"relative to the largest entry, central differences (h = {h:g} and {h / 2:g}, Richardson) at "
                        f"{len(poses)} poses"))
    return checks

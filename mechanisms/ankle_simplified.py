"""The small-angle simplified dynamic model of the UP+R+S ankle (section 3.2 of
``000_ea2edffc21f8a62c.txt``), for comparison with the full closed-chain model.

Generalised coordinates theta = (theta_x, theta_y); Lagrange's equations
``Q = M(theta) theta_dd + (d(M theta_d)/d theta) theta_d - dT/d theta + dV/d theta``
(``M`` the Hessian of the kinetic energy in the rates), then the actuator forces from
virtual work, ``Q = (d qa / d theta)^T tau`` with ``qa = (alpha, l_s)``. Foot and fork are
exact (their motion is simple); the pull-rod branch uses the paper's approximations
``u1 ~ r sin(theta_x) sin(theta_y) / L``, ``u2 ~ (r - r cos(theta_y)) / L``,
``l_s ~ L - r cos(theta_x) sin(theta_y)`` and, for the spin of the lower rod about its own
axis, ``u3 ~ 0`` (the printed u3 formula is damaged; the exact spin is below 1e-3 rad
along the gait and only the rod's tiny axial inertia sees it). Bodies, masses and
inertias are those of the ``ankle_uprs`` declaration (no guide offset).
"""

from __future__ import annotations

from typing import Mapping

import casadi as ca

from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder
from pardesign.errors import DesignParameterError
from pardesign.mechanisms.ankle_uprs import AnkleUprs
from pardesign.model.declaration import GRAVITY
from pardesign.model.kernel import angular_jacobian



def simplified_inverse_dynamics(design: Mapping[str, float]) -> ca.Function:
    """``(theta, theta_d, theta_dd) -> tau`` [N m for the motor, N for the slider]."""
    decl = AnkleUprs()
    p = decl.resolve_design(design)
    if p["guide_offset"] != 0:
        raise DesignParameterError("the simplified ankle model assumes guide_offset = 0 (the guide above C)")
    record = Builder()
    decl.build(record, p)
    bodies = {b.joint: b for b in record.bodies}
    r, L = p["r"], p["L"]
    th, thd, thdd = ca.SX.sym("theta", 2), ca.SX.sym("theta_d", 2), ca.SX.sym("theta_dd", 2)
    tx, ty = th[0], th[1]
    ls = L - r * ca.cos(tx) * ca.sin(ty)
    u1 = r * ca.sin(tx) * ca.sin(ty) / L
    u2 = (r - r * ca.cos(ty)) / L
    R_U = ca.mtimes(sm.rot_x(u1), sm.rot_y(u2))
    slider = ca.vertcat(r, 0, ls)
    frames = {  # joint frame of each body: rotation, origin
        "S": (ca.mtimes(sm.rot_x(tx), sm.rot_y(ty)), ca.SX.zeros(3)),
        "R_motor": (sm.rot_x(tx), ca.SX.zeros(3)),
        "P_slider": (ca.SX.eye(3), slider),
        "U_top": (R_U, slider),
        "R3": (R_U, slider + ca.mtimes(R_U, ca.vertcat(0, 0, -L / 2))),
    }
    T, V = 0, 0
    for joint, (R, o) in frames.items():
        b = bodies[joint]
        c = o + ca.mtimes(R, ca.DM(b.com))
        vel = ca.mtimes(ca.jacobian(c, th), thd)
        w = ca.mtimes(angular_jacobian(R, th), thd)
        I_w = ca.mtimes([R, ca.DM(b.inertia), R.T])
        T += 0.5 * b.mass * ca.dot(vel, vel) + 0.5 * ca.dot(w, ca.mtimes(I_w, w))
        V += -b.mass * ca.dot(ca.DM(GRAVITY), c)
    M = ca.hessian(T, thd)[0]
    Q = ca.mtimes(M, thdd) + ca.mtimes(ca.jacobian(ca.mtimes(M, thd), th), thd) - ca.gradient(T, th) + ca.gradient(V, th)
    dqa = ca.jacobian(ca.vertcat(tx, ls), th)
    tau = ca.solve(dqa.T, Q)
    return ca.Function("ankle_simplified_id", [th, thd, thdd], [tau], ["theta", "theta_d", "theta_dd"], ["tau"])

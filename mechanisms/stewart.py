"""The 6-UPS Gough-Stewart platform: six prismatic legs between a base and a platform.

Geometry (the symmetric 6-6 arrangement, joints in three pairs on two circles): the base
U joints B_i lie on a circle of radius ``rb`` in pairs centred at 0, 120 and 240 deg, each
pair spread by +-``alpha_b``; the platform S joints P_i (platform frame) lie on a circle of
radius ``rp`` in pairs centred at 60, 180 and 300 deg, spread by +-``alpha_p``. Leg 2k
joins the base joint at 120 k - alpha_b to the platform joint at 120 k - 60 + alpha_p,
leg 2k+1 the base joint at 120 k + alpha_b to the platform joint at 120 k + 60 - alpha_p,
so each platform pair is reached from two base pairs (Fichter 1986). At home the platform
is centred at height ``h`` with the world's orientation.

Each leg: a universal joint at B_i (its two axes normal to the leg at home; each angle
limited to +-``u_limit``, a box, and the leg to a cone of half-angle ``u_cone`` about its
home direction, the yokes' reach; the defaults 0.8 rad leave the default design's box far
inside, up to 0.40 rad), an actuated prismatic
joint whose coordinate is the leg length rho_i = |B_i P_i| [m] (limits ``leg_min``,
``leg_max``: the stroke), a cylinder on the U joint and a piston on the slider (solid
rods), and a spherical joint at P_i whose stud (the leg) keeps within a cone of half-angle
``s_limit`` about its direction at home, fixed in the platform (a ``ConeLimit``; the 0.7
rad default leaves the default design's prescribed box inside, up to 0.66 rad there). Leg
0 carries the platform; legs 1-5 are cut at their platform spherical joints (point closures).

Task (x, y, z, phi, theta, psi): the platform centre [m] and its roll-pitch-yaw angles
``R = Rot(z, psi) Rot(y, theta) Rot(x, phi)`` [rad] (the pose task's default). Closed-form
inverse kinematics: rho_i = |t + R P_i - B_i|, an accelerator the tests hold equal to the
closure.

Reference: E. F. Fichter, "A Stewart platform-based manipulator: general theory and
practical construction", Int. J. Robotics Research 5(2), 1986, 157-182 (this arrangement,
and its singularity at a rotation of +-90 deg about the vertical axis).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement

LEGS = 6
CYLINDER = (1.0, 0.4, 0.03)  # mass [kg], length [m], radius [m] of a cylinder (on the U joint; assumed)
PISTON = (0.6, 0.4, 0.02)  # ... of a piston (on the slider, ending at the S joint; assumed)
POSE_TASK = TaskSpace(
    names=("x", "y", "z", "phi", "theta", "psi"),
    units=("m", "m", "m", "rad", "rad", "rad"),
    kind="pose",
    convention="platform centre (x, y, z); R = Rot(z, psi) Rot(y, theta) Rot(x, phi) (roll-pitch-yaw, world axes)",
)
"""The task of both hexapods: the pose task with its default angles."""
PAIR_ANGLES = (
    Parameter("alpha_b", 0.2618, 0.02, 0.9, "rad", "half-angle between the two base joints of a pair"),
    Parameter("alpha_p", 0.2618, 0.02, 0.9, "rad", "half-angle between the two platform joints of a pair"),
)
"""The spread of the joint pairs of both hexapods (``leg_angles``)."""


def leg_angles(p: Mapping[str, Any]) -> list[tuple[Any, Any]]:
    """Per leg: the polar angles [rad] of its base joint and of its platform joint."""
    out = []
    for k in range(3):
        centre = 2 * math.pi * k / 3
        out.append((centre - p["alpha_b"], centre - math.pi / 3 + p["alpha_p"]))
        out.append((centre + p["alpha_b"], centre + math.pi / 3 - p["alpha_p"]))
    return out


def joint_points(p: Mapping[str, Any]) -> list[tuple[Any, Any]]:
    """Per leg: the base joint B_i (world) and the platform joint P_i (platform frame) [m]."""
    return [(p["rb"] * sm.vec3(sm.cos(a), sm.sin(a), 0.0), p["rp"] * sm.vec3(sm.cos(c), sm.sin(c), 0.0))
            for a, c in leg_angles(p)]


class Stewart(MechanismDeclaration):
    name: str = "stewart"
    summary: str = "6-UPS Gough-Stewart platform (symmetric 6-6, prismatic legs), spatial pose task"
    source: str = "Gough-Stewart platform in Fichter's (1986) symmetric 6-6 arrangement; closed-form leg lengths"
    parameters: tuple[Parameter, ...] = (
        Parameter("rb", 0.5, 0.2, 1.0, "m", "radius of the circle of the base U joints"),
        Parameter("rp", 0.3, 0.1, 0.6, "m", "radius of the circle of the platform S joints"),
        *PAIR_ANGLES,
        Parameter("h", 0.6, 0.3, 1.2, "m", "height of the platform centre above the base at home"),
        Parameter("m_platform", 5.0, 0.1, 50.0, "kg", "mass of the platform (a disc of radius rp)"),
    )
    task: TaskSpace = POSE_TASK
    expected_mobility: int = 6
    characteristic_length: float = 0.3  # [m]: the default platform radius, weighs rotation against translation
    actuator_stiffness: tuple[float, ...] = (2.0e7,)  # each leg drive [N/m] (assumed)
    # +-0.1 m in x and y, 0.5 to 0.7 m in z, +-10 deg about each axis (a requirement: the
    # box stays where it is when the design changes)
    prescribed_workspace: tuple[tuple[float, float], ...] = (
        (-0.1, 0.1), (-0.1, 0.1), (0.5, 0.7), (-math.pi / 18, math.pi / 18), (-math.pi / 18, math.pi / 18),
        (-math.pi / 18, math.pi / 18))
    leg_min: float = 0.35  # [m]: shortest leg (stroke limit)
    leg_max: float = 1.0  # [m]: longest leg
    u_limit: float = 0.8  # [rad]: each angle of a base U joint
    u_cone: float = 0.8  # [rad]: half-angle of each U joint's cone about the leg's home direction
    s_limit: float = 0.7  # [rad]: half-angle of each S joint's cone about the leg's home direction

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        centre = sm.vec3(0.0, 0.0, p["h"])
        points = joint_points(p)
        ez = sm.vec3(0.0, 0.0, 1.0)
        P0 = centre + points[0][1]
        for i, (B, P) in enumerate(points):
            leg = centre + P - B
            along = sm.normalize(leg)
            R_leg = sm.frame_from_z(along, sm.cross(ez, along))
            b.joint(f"U{i}", "universe", "universal", placement(R_leg, B), lower=-self.u_limit, upper=self.u_limit)
            m, length, radius = CYLINDER
            b.body(f"U{i}", m, sm.vec3(0.0, 0.0, length / 2), inertia.rod_z(m, length, radius), f"cylinder{i}")
            b.joint(f"P{i}", f"U{i}", "prismatic", placement(), [(0.0, 0.0, 1.0)], actuated=True, home=sm.norm(leg),
                    lower=self.leg_min, upper=self.leg_max)
            m, length, radius = PISTON
            b.body(f"P{i}", m, sm.vec3(0.0, 0.0, -length / 2), inertia.rod_z(m, length, radius), f"piston{i}")
            b.frame(f"tip{i}", f"P{i}", placement())  # the stud: z along the leg
            if i == 0:  # the platform hangs on leg 0's spherical joint, its axes the world's at home
                b.joint("S0", "P0", "spherical", placement(sm.transpose(R_leg)))
                b.frame("platform", "S0", placement(translation=-1.0 * P))
                b.body("S0", p["m_platform"], -1.0 * P, inertia.disc_z(p["m_platform"], p["rp"], 0.02), "platform")
            else:
                b.frame(f"S{i}_on_platform", "S0", placement(translation=centre + P - P0))
                b.closure(f"S{i}", "point", f"tip{i}", f"S{i}_on_platform")
            b.cone_limit(f"U{i} cone", f"tip{i}", "universe", self.u_cone, axis2=along)  # the leg's home direction
            b.cone_limit(f"S{i} cone", f"tip{i}", "platform", self.s_limit, axis2=along)  # platform axes = world's at home
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, float(p["h"]), 0.0, 0.0, 0.0])

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """Leg lengths rho_i = |t + R P_i - B_i| [m]."""
        t, R = self.task_position(x, p), self.task_rotation(x, p)
        return [sm.norm(t + sm.matmul(R, P) - B) for B, P in joint_points(p)]


class HexapodRus(MechanismDeclaration):
    """A 6-RUS hexapod: six actuated base revolutes turning cranks, rods with a universal
    joint at the crank and a spherical joint at the platform. Declared without a closed
    form: every index goes through the generic closure.

    Base revolute i at the base joint point of the Stewart arrangement (radius ``rb``, pairs
    +-``alpha_b``), its axis tangent to the base circle (``e_z x r_i``, r_i radial); the
    crank (length ``a``) turns in the vertical plane through r_i: crank tip
    ``A_i + a (cos theta_i r_i - sin theta_i e_z)``, theta_i [rad] the actuated coordinate
    (0: radially outward, negative: upward). Rod (length ``b``) from the crank tip to the
    platform joint (radius ``rp``, pairs +-``alpha_p``, as the Stewart platform's). At home
    the platform is centred at height ``h`` with the world's orientation and each crank is
    in the branch with its tip outward of the base joint (the larger theta of the two). The
    parameter bounds keep the home well inside the cranks' reach (a tall home with short
    rods stretches the legs straight: the edge of the workspace).
    Task: the pose task's default (centre and roll-pitch-yaw)."""

    name: str = "hexapod_rus"
    summary: str = "6-RUS hexapod (actuated base cranks, rods with U and S joints), spatial pose task"
    source: str = "6-RUS hexapod in the Stewart platform's 6-6 arrangement; no closed form declared"
    parameters: tuple[Parameter, ...] = (
        Parameter("rb", 0.5, 0.35, 0.65, "m", "radius of the circle of the base revolutes"),
        Parameter("rp", 0.35, 0.25, 0.45, "m", "radius of the circle of the platform S joints"),
        *PAIR_ANGLES,
        Parameter("a", 0.3, 0.2, 0.4, "m", "crank length"),
        Parameter("b", 0.7, 0.55, 0.85, "m", "rod length"),
        Parameter("h", 0.7, 0.6, 0.8, "m", "height of the platform centre above the base at home"),
        Parameter("m_platform", 3.0, 0.1, 50.0, "kg", "mass of the platform (a disc of radius rp)"),
    )
    task: TaskSpace = POSE_TASK
    expected_mobility: int = 6
    characteristic_length: float = 0.35  # [m]: the default platform radius
    actuator_stiffness: tuple[float, ...] = (2.0e3,)  # each crank drive [N m/rad] (assumed)
    # +-0.05 m in x and y, 0.65 to 0.75 m in z, +-8 deg about each axis
    prescribed_workspace: tuple[tuple[float, float], ...] = (
        (-0.05, 0.05), (-0.05, 0.05), (0.65, 0.75), (-math.pi / 22.5, math.pi / 22.5), (-math.pi / 22.5, math.pi / 22.5),
        (-math.pi / 22.5, math.pi / 22.5))
    u_limit: float = 1.2  # [rad]: each angle of a rod's U joint

    @staticmethod
    def home_cranks(p: Mapping[str, Any]) -> list[Any]:
        """theta_i at home [rad]: with d = P_i - A_i, ``(d . r_i) cos theta - d_z sin theta
        = (|d|^2 + a^2 - b^2) / (2 a)``, the larger root."""
        centre = sm.vec3(0.0, 0.0, p["h"])
        out = []
        for (A, P), (beta, _) in zip(joint_points(p), leg_angles(p)):
            d = centre + P - A
            r = sm.vec3(sm.cos(beta), sm.sin(beta), 0.0)
            u, w = sm.dot(d, r), d[2]
            k = (sm.dot(d, d) + p["a"] ** 2 - p["b"] ** 2) / (2 * p["a"])
            out.append(-sm.atan2(w, u) + sm.arccos(k / sm.sqrt(u * u + w * w)))
        return out

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        centre = sm.vec3(0.0, 0.0, p["h"])
        ez = sm.vec3(0.0, 0.0, 1.0)
        points = joint_points(p)
        P0 = centre + points[0][1]
        for i, ((A, P), (beta, _), theta) in enumerate(zip(points, leg_angles(p), self.home_cranks(p))):
            r = sm.vec3(sm.cos(beta), sm.sin(beta), 0.0)
            R_base = sm.columns(r, -1.0 * ez, sm.cross(ez, r))  # x radial, z the axis: x turns to r cos - e_z sin
            b.joint(f"R{i}", "universe", "revolute", placement(R_base, A), actuated=True, home=theta, lower=-math.pi, upper=math.pi)
            b.body(f"R{i}", 0.3, sm.vec3(p["a"] / 2, 0.0, 0.0), inertia.box(0.3, p["a"], 0.03, 0.02), f"crank{i}")
            tip = A + p["a"] * (sm.cos(theta) * r - sm.sin(theta) * ez)
            rod = centre + P - tip
            F = sm.frame_from_z(rod, sm.cross(ez, rod))  # the rod's frame at home (world)
            R_crank = sm.matmul(R_base, sm.rot_z(theta))  # the crank's frame at home (world)
            b.joint(f"U{i}", f"R{i}", "universal", placement(sm.matmul(sm.transpose(R_crank), F), sm.vec3(p["a"], 0.0, 0.0)),
                    lower=-self.u_limit, upper=self.u_limit)
            b.body(f"U{i}", 0.4, sm.vec3(0.0, 0.0, p["b"] / 2), inertia.rod_z(0.4, p["b"], 0.01), f"rod{i}")
            if i == 0:
                b.joint("S0", "U0", "spherical", placement(sm.transpose(F), sm.vec3(0.0, 0.0, p["b"])))
                b.frame("platform", "S0", placement(translation=-1.0 * P))
                b.body("S0", p["m_platform"], -1.0 * P, inertia.disc_z(p["m_platform"], p["rp"], 0.02), "platform")
            else:
                b.frame(f"tip{i}", f"U{i}", placement(translation=sm.vec3(0.0, 0.0, p["b"])))
                b.frame(f"S{i}_on_platform", "S0", placement(translation=centre + P - P0))
                b.closure(f"S{i}", "point", f"tip{i}", f"S{i}_on_platform")
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, float(p["h"]), 0.0, 0.0, 0.0])

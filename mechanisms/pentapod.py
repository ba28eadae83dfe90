"""A five-DOF 3T2R platform: five prismatic UPS legs and a passive central UPU spine (5-UPS/UPU).

The spine fixes what a five-axis task leaves out: the platform's rotation about its own z
axis (the tool axis). It is a universal joint at the base centre (axes x, then y), a
passive prismatic joint along it and a universal joint at the platform centre (axes x,
then y), so the platform origin is ``t = s Rot(x, a1) Rot(y, b1) e_z`` and the platform
turns by ``R = Rot(x, a1) Rot(y, b1) Rot(x, a2) Rot(y, b2)``: the spine's two universal
joints transmit no rotation about the tool axis but the cardan coupling of their angles.
Architectures of this family (five actuated legs around a passive constraining leg) are
built as five-axis machine tools, e.g. the 5-UPS/PRPU of Lu and Xu (2007).

Legs: the first five legs of the Gough-Stewart platform's 6-6 arrangement
(``pardesign.mechanisms.stewart``: base joints on a circle of radius ``rb`` in pairs spread
by +-``alpha_b``, platform joints on a circle of radius ``rp`` in pairs spread by
+-``alpha_p``). Five legs cannot be placed with a rotational symmetry: the wrenches of n
legs that a rotation of order n maps onto each other span at most three dimensions (their
Fourier modes 0 and +-1), a type-II singularity at every pose; the Stewart platform's
pairs break that, and the spine's couple about the tool axis replaces the sixth leg. Each leg's
prismatic joint is actuated (its coordinate the leg length [m], stroke ``leg_min`` to
``leg_max``), each U joint limited to +-``u_limit`` per angle. The platform hangs on the
spine; the five legs are cut at their platform S joints (point closures).

Task (3T2R): the platform centre (x, y, z) [m] and the tilt (phi, theta) [rad] of its z
axis, ``a = Rot(y, theta) Rot(x, phi) e_z``. Closed-form inverse kinematics: the spine's
angles from the direction of ``t``, the platform joint's angles from ``a`` seen in the
spine's frame, then the leg lengths ``|t + R P_k - B_k|``; an accelerator the tests hold
equal to the closure.

Reference: Y. Lu, J.-Y. Xu, "Kinematics and statics of a 5-UPS/PRPU parallel machine tool",
Robotica 2007 (a five-DOF 3T2R platform with a central constraining leg).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement
from pardesign.mechanisms.stewart import PAIR_ANGLES
from pardesign.mechanisms.stewart import joint_points as hexapod_joint_points

LEGS = 5
CYLINDER = (1.0, 0.4, 0.03)  # mass [kg], length [m], radius [m] of a leg's cylinder (assumed)
PISTON = (0.6, 0.4, 0.02)  # ... of a leg's piston (assumed)
SPINE = (1.5, 0.4, 0.04)  # ... of each of the spine's two tubes (assumed)
TOOL_AXIS_TASK = TaskSpace(
    names=("x", "y", "z", "phi", "theta"),
    units=("m", "m", "m", "rad", "rad"),
    kind="3T2R",
    convention="platform centre (x, y, z); tool axis a = Rot(y, theta) Rot(x, phi) e_z; the rotation about a is the spine's",
)


def joint_points(p: Mapping[str, Any]) -> list[tuple[Any, Any]]:
    """Per leg: the base joint B_k (world) and the platform joint P_k (platform frame) [m]."""
    return hexapod_joint_points(p)[:LEGS]


def spine_rotation(t: Any, a: Any) -> Any:
    """The platform rotation the spine gives a platform centre ``t`` [m] with tool axis ``a``:
    ``Rot(x, a1) Rot(y, b1)`` turns e_z onto ``t / |t|``, then ``Rot(x, a2) Rot(y, b2)`` turns
    e_z onto ``a`` in that frame (each ``Rot(x, u) Rot(y, v) e_z = (sin v, -sin u cos v, cos u cos v)``)."""
    d = sm.normalize(t)
    R1 = sm.matmul(sm.rot_x(sm.atan2(-d[1], d[2])), sm.rot_y(sm.arcsin(d[0])))
    c = sm.matmul(sm.transpose(R1), a)
    return sm.matmul(R1, sm.matmul(sm.rot_x(sm.atan2(-c[1], c[2])), sm.rot_y(sm.arcsin(c[0]))))


class PentapodUpu(MechanismDeclaration):
    name: str = "pentapod_upu"
    summary: str = "5-UPS/UPU five-axis platform (five prismatic legs, passive spine), 3T2R task"
    source: str = "five UPS legs around a passive UPU spine (a 3T2R machine-tool architecture); closed-form leg lengths"
    parameters: tuple[Parameter, ...] = (
        Parameter("rb", 0.5, 0.3, 0.8, "m", "radius of the circle of the base U joints"),
        Parameter("rp", 0.3, 0.15, 0.5, "m", "radius of the circle of the platform S joints"),
        *PAIR_ANGLES,
        Parameter("h", 0.6, 0.4, 0.9, "m", "height of the platform centre above the base at home"),
        Parameter("m_platform", 5.0, 0.1, 50.0, "kg", "mass of the platform (a disc of radius rp)"),
    )
    task: TaskSpace = TOOL_AXIS_TASK
    expected_mobility: int = 5
    characteristic_length: float = 0.3  # [m]: the default platform radius
    actuator_stiffness: tuple[float, ...] = (2.0e7,)  # each leg drive [N/m] (assumed)
    # +-0.1 m in x and y, 0.5 to 0.7 m in z, the tool axis tilted by up to +-10 deg about x and y
    prescribed_workspace: tuple[tuple[float, float], ...] = (
        (-0.1, 0.1), (-0.1, 0.1), (0.5, 0.7), (-math.pi / 18, math.pi / 18), (-math.pi / 18, math.pi / 18))
    leg_min: float = 0.3  # [m]: shortest leg (stroke limit)
    leg_max: float = 1.1  # [m]: longest leg
    spine_min: float = 0.3  # [m]: shortest spine
    spine_max: float = 1.2  # [m]: longest spine
    u_limit: float = 0.8  # [rad]: each angle of a U joint

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        centre = sm.vec3(0.0, 0.0, p["h"])
        ez = sm.vec3(0.0, 0.0, 1.0)
        m, length, radius = SPINE
        b.joint("Ub", "universe", "universal", placement(), lower=-self.u_limit, upper=self.u_limit)
        b.body("Ub", m, sm.vec3(0.0, 0.0, length / 2), inertia.rod_z(m, length, radius), "spine_tube")
        b.joint("spine", "Ub", "prismatic", placement(), [(0.0, 0.0, 1.0)], home=p["h"], lower=self.spine_min,
                upper=self.spine_max)
        b.body("spine", m, sm.vec3(0.0, 0.0, -length / 2), inertia.rod_z(m, length, radius), "spine_rod")
        b.joint("Up", "spine", "universal", placement(), lower=-self.u_limit, upper=self.u_limit)
        b.frame("platform", "Up", placement())
        b.body("Up", p["m_platform"], sm.vec3(0.0, 0.0, 0.0), inertia.disc_z(p["m_platform"], p["rp"], 0.02), "platform")
        for k, (B, P) in enumerate(joint_points(p)):
            leg = centre + P - B
            along = sm.normalize(leg)
            R_leg = sm.frame_from_z(along, sm.cross(ez, along))
            b.joint(f"U{k}", "universe", "universal", placement(R_leg, B), lower=-self.u_limit, upper=self.u_limit)
            m, length, radius = CYLINDER
            b.body(f"U{k}", m, sm.vec3(0.0, 0.0, length / 2), inertia.rod_z(m, length, radius), f"cylinder{k}")
            b.joint(f"P{k}", f"U{k}", "prismatic", placement(), [(0.0, 0.0, 1.0)], actuated=True, home=sm.norm(leg),
                    lower=self.leg_min, upper=self.leg_max)
            m, length, radius = PISTON
            b.body(f"P{k}", m, sm.vec3(0.0, 0.0, -length / 2), inertia.rod_z(m, length, radius), f"piston{k}")
            b.frame(f"tip{k}", f"P{k}", placement())
            b.frame(f"S{k}_on_platform", "Up", placement(translation=P))
            b.closure(f"S{k}", "point", f"tip{k}", f"S{k}_on_platform")
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, float(p["h"]), 0.0, 0.0])

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """Leg lengths |t + R P_k - B_k| [m], R the spine's rotation (``spine_rotation``)."""
        t = self.task_position(x, p)
        R = spine_rotation(t, sm.matmul(self.task_rotation(x, p), sm.vec3(0.0, 0.0, 1.0)))
        return [sm.norm(t + sm.matmul(R, P) - B) for B, P in joint_points(p)]

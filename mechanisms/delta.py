"""Clavel's Delta robot, declared without any closed-form inverse kinematics.

Three actuated revolutes on the base at A_i = R e_i (e_i the radial unit at azimuth
eta_i = 120 deg i), axes along the tangents t_i; arms of length ``arm`` (at angle theta_i
below the horizontal, outward at theta = 0); forearms of length ``forearm``, each the
kinematic equivalent of the spatial parallelogram: a strut between two universal joints
whose first and last axes are parallel to the arm's axis, so the platform translates
without turning (the 3-RUU translational architecture). Platform joints at C_i = P + r e_i.
Task: the platform centre P = (x, y, z). Leg 1 carries the platform; legs 2 and 3 close
on it by welds. Home: theta_i = 30 deg, P on the axis.

Masses (assumed): aluminium arms of 2 cm square section (1.08 kg/m), carbon forearms of
0.2 kg/m, a 0.2 kg platform disc.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement

AZIMUTHS = tuple(2 * math.pi * i / 3 for i in range(3))
HOME_ANGLE = math.pi / 6  # [rad] arm angle below the horizontal at home
ARM_MASS_PER_LENGTH = 2700.0 * 0.02 * 0.02  # [kg/m]
FOREARM_MASS_PER_LENGTH = 0.2  # [kg/m]


class Delta(MechanismDeclaration):
    name: str = "delta"
    summary: str = "Delta robot (Clavel): 3 actuated revolutes, parallelogram forearms, pure translation"
    source: str = "Clavel 1988 architecture; no closed form declared"
    parameters: tuple[Parameter, ...] = (
        Parameter("base_radius", 0.2, 0.05, 0.5, "m", "radius of the circle of the base revolutes A_i"),
        Parameter("platform_radius", 0.05, 0.01, 0.2, "m", "radius of the circle of the platform joints C_i"),
        Parameter("arm", 0.2, 0.05, 0.5, "m", "arm length (base revolute to elbow)"),
        Parameter("forearm", 0.45, 0.1, 1.0, "m", "forearm (parallelogram) length"),
        Parameter("m_platform", 0.2, 0.01, 5.0, "kg", "mass of the platform"),
    )
    task: TaskSpace = TaskSpace(("x", "y", "z"), ("m", "m", "m"), "translation", "platform centre P = (x, y, z); constant orientation")
    expected_mobility: int = 3
    actuator_stiffness: tuple[float, ...] = (2000.0,)  # each base motor [N m/rad] (assumed)
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-0.08, 0.08), (-0.08, 0.08), (-0.5, -0.35))

    @staticmethod
    def home_depth(p: Mapping[str, Any]) -> Any:
        """h [m]: the platform centre at (0, 0, -h) at home."""
        reach = p["base_radius"] + p["arm"] * math.cos(HOME_ANGLE) - p["platform_radius"]
        return p["arm"] * math.sin(HOME_ANGLE) + sm.sqrt(p["forearm"] ** 2 - reach * reach)

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        h = self.home_depth(p)
        P_home = sm.vec3(0.0, 0.0, -1.0 * h)
        ez = sm.vec3(0.0, 0.0, 1.0)
        for i, eta in enumerate(AZIMUTHS, start=1):
            e = sm.vec3(math.cos(eta), math.sin(eta), 0.0)
            t = sm.vec3(-math.sin(eta), math.cos(eta), 0.0)
            A = p["base_radius"] * e
            R_A = sm.columns(e, t, sm.cross(e, t))  # x radial, y the revolute axis t_i, z up
            R_arm = sm.matmul(R_A, sm.rot_y(HOME_ANGLE))  # the arm frame at home (x along the arm)
            B = A + p["arm"] * (math.cos(HOME_ANGLE) * e - math.sin(HOME_ANGLE) * ez)
            C = P_home + p["platform_radius"] * e
            s = sm.normalize(C - B)
            u2 = sm.normalize(sm.cross(s, t))
            R_U = sm.columns(t, u2, s)
            b.joint(f"R{i}", "universe", "revolute", placement(R_A, A), [(0.0, 1.0, 0.0)], actuated=True, home=HOME_ANGLE,
                    lower=-math.pi / 2, upper=math.pi / 2)
            m_arm = ARM_MASS_PER_LENGTH * p["arm"]
            b.body(f"R{i}", m_arm, sm.vec3(p["arm"] / 2, 0.0, 0.0), inertia.box(m_arm, p["arm"], 0.02, 0.02), f"arm{i}")
            b.joint(f"U{i}_top", f"R{i}", "universal", placement(sm.matmul(sm.transpose(R_arm), R_U), sm.vec3(p["arm"], 0.0, 0.0)),
                    [(1, 0, 0), (0, 1, 0)], lower=-1.4, upper=1.4)
            m_fore = FOREARM_MASS_PER_LENGTH * p["forearm"]
            b.body(f"U{i}_top", m_fore, sm.vec3(0.0, 0.0, p["forearm"] / 2), inertia.rod_z(m_fore, p["forearm"], 0.005), f"forearm{i}")
            b.joint(f"U{i}_bottom", f"U{i}_top", "universal", placement(translation=sm.vec3(0.0, 0.0, p["forearm"])),
                    [(0, 1, 0), (1, 0, 0)], lower=-1.4, upper=1.4)
            to_platform = placement(sm.transpose(R_U), sm.matmul(sm.transpose(R_U), -p["platform_radius"] * e))
            if i == 1:
                b.frame("platform", f"U{i}_bottom", to_platform)
                b.body(f"U{i}_bottom", p["m_platform"], sm.matmul(sm.transpose(R_U), -p["platform_radius"] * e),
                       inertia.rotate(inertia.disc_z(p["m_platform"], p["platform_radius"], 0.01), sm.transpose(R_U)), "platform")
            else:
                b.frame(f"platform_from_leg{i}", f"U{i}_bottom", to_platform)
                b.closure(f"leg{i}_weld", "weld", f"platform_from_leg{i}", "platform")
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, -float(self.home_depth(p))])

    def task_position(self, x: Any, p: Mapping[str, Any]) -> Any:
        return sm.vec3(x[0], x[1], x[2])

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        return np.array(t, dtype=float)[:3]

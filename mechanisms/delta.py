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

``Delta4`` adds the fourth axis of the pick-and-place Deltas (ABB's FlexPicker): a tool on
a revolute about the platform's vertical axis, turned by a base motor at the centre through
a telescopic shaft between two universal joints (input, intermediate and output shafts: a
double Cardan joint whose inner yokes are in phase). Its task is 3T1R, (x, y, z, psi): the
tool frame at the platform centre, turned by psi about the vertical. Base and platform stay
parallel, so the shaft makes equal angles with both and transmits the motor's angle
exactly (the double Cardan joint's constant-velocity condition): psi equals the fourth
motor's angle, a fact the tests hold the closure to.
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
        self.build_legs(b, p)
        b.platform("platform")

    def on_platform(self, b: Builder, p: Mapping[str, Any], joint: str, where: Any) -> None:
        """What a variant mounts on the platform (leg 1's last ``joint``, the platform frame
        at ``where`` in it), declared right after that joint: joints stay in depth-first
        order, as a file of nested bodies (an MJCF export) reads them back. Nothing here."""

    def build_legs(self, b: Builder, p: Mapping[str, Any]) -> None:
        """The three legs; the frame ``platform`` (at the centre, world axes) on leg 1's last joint."""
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
                self.on_platform(b, p, f"U{i}_bottom", to_platform)
            else:
                b.frame(f"platform_from_leg{i}", f"U{i}_bottom", to_platform)
                b.closure(f"leg{i}_weld", "weld", f"platform_from_leg{i}", "platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, -float(self.home_depth(p))])

    def task_position(self, x: Any, p: Mapping[str, Any]) -> Any:
        return sm.vec3(x[0], x[1], x[2])

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        return np.array(t, dtype=float)[:3]


class Delta4(Delta):
    name: str = "delta4"
    summary: str = "Delta robot with the fourth axis (a tool turned by a telescopic double-Cardan shaft), 3T1R task"
    source: str = "Clavel's Delta with the FlexPicker's fourth axis; no closed form declared"
    task: TaskSpace = TaskSpace(("x", "y", "z", "psi"), ("m", "m", "m", "rad"), "3T1R",
                                "tool frame at the platform centre P = (x, y, z), turned by psi about the vertical")
    expected_mobility: int = 4
    characteristic_length: float = 0.05  # [m]: the default platform radius
    actuator_stiffness: tuple[float, ...] = (2000.0,)  # each motor [N m/rad] (assumed)
    prescribed_workspace: tuple[tuple[float, float], ...] = (
        (-0.08, 0.08), (-0.08, 0.08), (-0.5, -0.35), (-math.pi / 2, math.pi / 2))
    shaft_mass: float = 0.1  # [kg]: each half of the telescopic shaft (assumed)
    tool_mass: float = 0.1  # [kg] (assumed)

    def on_platform(self, b: Builder, p: Mapping[str, Any], joint: str, where: Any) -> None:
        b.joint("tool", joint, "revolute", where, [(0.0, 0.0, 1.0)], lower=-2 * math.pi, upper=2 * math.pi)
        b.body("tool", self.tool_mass, sm.vec3(0.0, 0.0, -0.02), inertia.rod_z(self.tool_mass, 0.04, 0.01), "tool")
        b.frame("tool_frame", "tool", placement())

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        self.build_legs(b, p)
        h = self.home_depth(p)
        down = sm.rot_x(math.pi)  # the shaft's frames: z down along the shaft at home
        b.joint("R4", "universe", "revolute", placement(), [(0.0, 0.0, 1.0)], actuated=True, lower=-2 * math.pi, upper=2 * math.pi)
        b.body("R4", 0.05, sm.vec3(0.0, 0.0, 0.0), inertia.disc_z(0.05, 0.02, 0.01), "shaft_input")
        b.joint("U4_top", "R4", "universal", placement(down), [(1, 0, 0), (0, 1, 0)], lower=-1.4, upper=1.4)
        b.body("U4_top", self.shaft_mass, sm.vec3(0.0, 0.0, 0.1), inertia.rod_z(self.shaft_mass, 0.2, 0.006), "shaft_outer")
        b.joint("S4", "U4_top", "prismatic", placement(), [(0.0, 0.0, 1.0)], home=h, lower=0.05, upper=2.0)
        b.body("S4", self.shaft_mass, sm.vec3(0.0, 0.0, -0.1), inertia.rod_z(self.shaft_mass, 0.2, 0.004), "shaft_inner")
        b.joint("U4_bottom", "S4", "universal", placement(), [(0, 1, 0), (1, 0, 0)], lower=-1.4, upper=1.4)
        b.body("U4_bottom", 0.02, sm.vec3(0.0, 0.0, 0.0), inertia.disc_z(0.02, 0.015, 0.01), "shaft_output_yoke")
        b.frame("shaft_output", "U4_bottom", placement(sm.transpose(down)))  # back to world axes at home
        b.closure("shaft_weld", "weld", "shaft_output", "tool_frame")
        b.platform("tool_frame")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, -float(self.home_depth(p)), 0.0])

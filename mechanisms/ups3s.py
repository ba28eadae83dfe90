"""3-UPS/S spherical parallel mechanism with three prismatic actuators (Staicu 2009).

Source: ``003_b15999328f2cfd4f.txt``. A platform turns about a central spherical joint D
on the vertical axis; three legs each have a Hooke joint A1 on the base (a cross of mass
m1, modelled as two revolute joints), a cylinder (length l2, mass m2), an actuated piston
(length l3, mass m3, displacement lambda from home) and a spherical joint A4 on the
platform. Geometry of the paper: l0 = OA1 = l / sqrt(3), cos(beta) = l0 / (l1 + l3),
h = OG = (l1 + l3) sin(beta), OD = DG = h / 2, GA4 = l0; at home each platform joint is
turned by pi/3 about the axis from its base joint, so each leg has length l1 + l3.

Assumptions (the paper gives no inertia tensors): cylinder and piston are solid rods of
radius 0.05 m and 0.03 m, the Hooke cross a sphere of radius 0.05 m, the platform a disc
of radius l0 and thickness 0.05 m. The loops are cut at the platform spherical joints.

Task coordinates: Staicu's angles (alpha1, alpha2, alpha3) of eqs. (4)-(6); the platform
rotation (world from platform) is the transpose of his R = d32 d21 d10, which equals
Rot(x, alpha1) Rot(y, alpha2) Rot(z, alpha3).
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import (
    Builder,
    MechanismDeclaration,
    Parameter,
    TaskSpace,
    placement,
)

LEG_NAMES = ("A", "B", "C")
BASE_ANGLES = (0.0, 2 * math.pi / 3, -2 * math.pi / 3)  # alpha_1^i of eq. (1)
PLATFORM_TWIST = math.pi / 3  # alpha_3 of eq. (1): platform joint turned from its base joint


def _staicu_rotation(a1: Any, a2: Any, a3: Any) -> Any:
    """Platform rotation from Staicu's eqs. (4)-(6), transposed to world-from-platform."""

    def d(a: Any) -> Any:
        c, s = sm.cos(a), sm.sin(a)
        return sm.matrix3([[c, s, 0], [-s, c, 0], [0, 0, 1]])

    th1 = sm.matrix3([[0, 0, -1], [0, 1, 0], [1, 0, 0]])
    th2 = sm.matrix3([[0, 1, 0], [-1, 0, 0], [0, 0, 1]])
    d10 = sm.matmul(d(a1), th1)
    d21 = sm.matmul(sm.matmul(d(a2), th1), th2)
    d32 = sm.matmul(sm.matmul(sm.matmul(d(a3), th2), th1), th2)
    return sm.transpose(sm.matmul(sm.matmul(d32, d21), d10))


class Ups3s(MechanismDeclaration):
    name: str = "ups3s"
    summary: str = "3-UPS/S spherical parallel mechanism with prismatic actuators (Staicu 2009)"
    source: str = "003_b15999328f2cfd4f.txt"
    parameters: tuple[Parameter, ...] = (
        Parameter("l", 0.75, 0.3, 1.5, "m", "side of the base triangle; l0 = OA1 = l/sqrt(3)"),
        Parameter("l1", 0.25, 0.05, 0.6, "m", "offset from the Hooke joint A1 to the piston at home"),
        Parameter("l2", 1.2, 0.3, 2.0, "m", "cylinder length (mass and inertia only)"),
        Parameter("l3", 1.25, 0.3, 2.0, "m", "piston length"),
        Parameter("m1", 0.35, 0.01, 10.0, "kg", "mass of a Hooke joint cross"),
        Parameter("m2", 2.5, 0.01, 50.0, "kg", "mass of a cylinder"),
        Parameter("m3", 1.5, 0.01, 50.0, "kg", "mass of a piston"),
        Parameter("mp", 5.0, 0.01, 100.0, "kg", "mass of the moving platform"),
    )
    task: TaskSpace = TaskSpace(
        names=("alpha1", "alpha2", "alpha3"),
        units=("rad", "rad", "rad"),
        kind="orientation",
        convention="Staicu's eqs. (4)-(6): platform rotation = Rot(x,alpha1) Rot(y,alpha2) Rot(z,alpha3) about D",
    )
    expected_mobility: int = 3
    actuator_stiffness: tuple[float, ...] = (2.0e7,)  # each piston drive [N/m] (assumed; the paper has none)
    # +-20, 15, 10 deg about the central configuration [rad] (Staicu's motions peak at
    # 2 alpha* = 30, 20, 10 deg, one sign only; the piston strokes, -0.3 to 0.5 m, are
    # assumed: the paper gives none, and its general motion retracts piston C by 0.2 m)
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-math.pi / 9, math.pi / 9), (-math.pi / 12, math.pi / 12), (-math.pi / 18, math.pi / 18))

    @staticmethod
    def geometry(p: Mapping[str, Any]) -> dict[str, Any]:
        """Derived lengths of the paper: l0, beta, h, h1 = OD, h2 = DG [m, rad]."""
        l0 = p["l"] / math.sqrt(3.0)
        beta = sm.arccos(l0 / (p["l1"] + p["l3"]))
        h = (p["l1"] + p["l3"]) * sm.sin(beta)
        return {"l0": l0, "beta": beta, "h": h, "h1": h / 2, "h2": h / 2}

    @classmethod
    def joint_points(cls, p: Mapping[str, Any]) -> list[tuple[Any, Any]]:
        """Per leg: base joint A1 (world) and platform joint A4 (platform frame at D) [m]."""
        g = cls.geometry(p)
        out = []
        for eta in BASE_ANGLES:
            a1 = sm.vec3(g["l0"] * math.cos(eta), g["l0"] * math.sin(eta), 0.0)
            eta4 = eta + PLATFORM_TWIST
            out.append((a1, sm.vec3(g["l0"] * math.cos(eta4), g["l0"] * math.sin(eta4), g["h2"])))
        return out

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        g = self.geometry(p)
        l0, h1, h2 = g["l0"], g["h1"], g["h2"]
        ez = sm.vec3(0.0, 0.0, 1.0)
        b.joint("S_D", "universe", "spherical", placement(translation=sm.vec3(0.0, 0.0, h1)))
        b.body("S_D", p["mp"], sm.vec3(0.0, 0.0, h2), inertia.disc_z(p["mp"], l0, 0.05), "platform")
        b.frame("platform", "S_D", placement())
        for leg, (a1, a4_plat) in zip(LEG_NAMES, self.joint_points(p)):
            a4 = a4_plat + sm.vec3(0.0, 0.0, h1)
            s = sm.normalize(a4 - a1)
            R_leg = sm.frame_from_z(s, sm.cross(ez, s))
            b.joint(f"U1_{leg}", "universe", "revolute", placement(R_leg, a1), [(1, 0, 0)], lower=-1.2, upper=1.2)
            b.body(f"U1_{leg}", p["m1"], sm.vec3(0.0, 0.0, 0.0), inertia.sphere(p["m1"], 0.05), f"cross_{leg}")
            b.joint(f"U2_{leg}", f"U1_{leg}", "revolute", placement(), [(0, 1, 0)], lower=-1.2, upper=1.2)
            b.body(f"U2_{leg}", p["m2"], sm.vec3(0.0, 0.0, p["l2"] / 2), inertia.rod_z(p["m2"], p["l2"], 0.05), f"cylinder_{leg}")
            b.joint(
                f"P_{leg}", f"U2_{leg}", "prismatic", placement(translation=sm.vec3(0.0, 0.0, p["l1"])),
                [(0, 0, 1)], actuated=True, lower=-0.3, upper=0.5,
            )
            b.body(f"P_{leg}", p["m3"], sm.vec3(0.0, 0.0, p["l3"] / 2), inertia.rod_z(p["m3"], p["l3"], 0.03), f"piston_{leg}")
            b.frame(f"A4_{leg}_leg", f"P_{leg}", placement(translation=sm.vec3(0.0, 0.0, p["l3"])))
            b.frame(f"A4_{leg}_platform", "S_D", placement(translation=a4_plat))
            b.closure(f"S_{leg}", "point", f"A4_{leg}_leg", f"A4_{leg}_platform")
        b.platform("platform")

    def elastic_links(self, p: Mapping[str, float]) -> list:
        """Cylinder and piston of every leg: straight steel rods of the radii used for
        their inertias (0.05 m and 0.03 m; the paper gives no sections)."""
        from pardesign.model.beams import Material, Section
        from pardesign.model.elastic import ElasticLink

        steel = Material(2.1e11, 0.3)
        out = []
        for leg in LEG_NAMES:
            out.append(ElasticLink(f"U2_{leg}", f"joint:P_{leg}", "straight", Section.circle(0.1), steel))
            out.append(ElasticLink(f"P_{leg}", f"frame:A4_{leg}_leg", "straight", Section.circle(0.06), steel))
        return out

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.zeros(3)

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """Piston displacements lambda_i = |A4_i - A1_i| - (l1 + l3) [m]."""
        D = sm.vec3(0.0, 0.0, self.geometry(p)["h1"])
        R = self.task_rotation(x, p)
        return [sm.norm(D + sm.matmul(R, a4) - a1) - (p["l1"] + p["l3"]) for a1, a4 in self.joint_points(p)]

    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        return _staicu_rotation(x[0], x[1], x[2])

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        a = math.atan2(-R[1, 2], R[2, 2])
        b = math.asin(max(-1.0, min(1.0, R[0, 2])))
        c = math.atan2(-R[0, 1], R[0, 0])
        return np.array([a, b, c])

"""Planar parallel mechanisms declared without any closed-form inverse kinematics: every
index, map and sweep of them goes through the generic closure path.

- ``rpr3``: the planar 3-RPR. Base revolutes A_i on a circle of radius ``base_radius``
  at alpha_i = 90 deg + 120 deg i, actuated prismatic legs (coordinate: the leg length
  rho_i [m]), platform revolutes B_i on a circle of radius ``platform_radius`` at
  alpha_i + 60 deg in the platform frame (with equal angles the legs would meet at the
  centre at home: a type-II singularity). Task (x, y, phi): the platform frame at (x, y, 0),
  rotated by phi about z. Leg 0 carries the platform; legs 1 and 2 are cut at their
  platform revolutes (point closures).
- ``fivebar``: the planar five-bar. Actuated revolutes at A_1 = (-d/2, 0) and
  A_2 = (d/2, 0) (coordinates: the angles theta_i of the proximal links from +x),
  proximal links ``l1``, distal links ``l2`` joined at the end point P. Task (x, y) = P
  (a point task: the end frame turns with the first distal link). The loop is cut at P;
  the home working mode is "elbows out" (theta_1 = beta_1 + gamma_1, theta_2 = beta_2 -
  gamma_2 with beta_i the direction of A_i P and gamma_i the elbow angle).

Both are in the xy-plane; out-of-plane closure equations are redundant (the closures are
3-D points), which the closure treats as any over-constrained mechanism. Links are steel
bars of 2 cm square section (masses follow the lengths: 3.12 kg/m).
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import Builder, MechanismDeclaration, Parameter, TaskSpace, placement

BAR_MASS_PER_LENGTH = 7800.0 * 0.02 * 0.02  # [kg/m]: steel bar of 2 cm square section
ALPHAS = tuple(math.pi / 2 + 2 * math.pi * i / 3 for i in range(3))
PLATFORM_OFFSET = math.pi / 3  # [rad]: platform joints turned from the base joints
EZ = (0.0, 0.0, 1.0)


def _bar(b: Builder, joint: str, length: Any, name: str) -> None:
    """A bar along the x axis of ``joint``'s frame, from its origin to ``length``."""
    m = BAR_MASS_PER_LENGTH * length
    b.body(joint, m, sm.vec3(length / 2, 0.0, 0.0), inertia.box(m, length, 0.02, 0.02), name)


class Rpr3(MechanismDeclaration):
    name: str = "rpr3"
    summary: str = "planar 3-RPR parallel manipulator (actuated leg lengths)"
    source: str = "planar 3-RPR (Gosselin and Angeles 1990 architecture); no closed form declared"
    parameters: tuple[Parameter, ...] = (
        Parameter("base_radius", 0.5, 0.2, 1.0, "m", "radius of the circle of the base revolutes A_i"),
        Parameter("platform_radius", 0.2, 0.05, 0.5, "m", "radius of the circle of the platform revolutes B_i"),
        Parameter("m_platform", 1.0, 0.01, 20.0, "kg", "mass of the platform (a disc)"),
    )
    task: TaskSpace = TaskSpace(("x", "y", "phi"), ("m", "m", "rad"), "planar", "platform frame at (x, y, 0), rotated by phi about z")
    expected_mobility: int = 3
    characteristic_length: float = 0.2  # [m]: homogenises leg rates and the platform's in-plane velocity
    actuator_stiffness: tuple[float, ...] = (1.0e6,)  # each leg drive [N/m] (assumed)
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-0.1, 0.1), (-0.1, 0.1), (-0.3, 0.3))

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        Rb, rp = p["base_radius"], p["platform_radius"]
        ez = sm.as_vector(EZ)
        corners = [rp * sm.vec3(math.cos(a + PLATFORM_OFFSET), math.sin(a + PLATFORM_OFFSET), 0.0) for a in ALPHAS]
        for i, a in enumerate(ALPHAS):
            A = Rb * sm.vec3(math.cos(a), math.sin(a), 0.0)
            leg = corners[i] - A  # platform at home: centred, world axes
            along = sm.normalize(leg)
            R_leg = sm.columns(along, sm.cross(ez, along), ez)  # x along the leg at home
            b.joint(f"R{i}", "universe", "revolute", placement(R_leg, A), [EZ], lower=-math.pi, upper=math.pi)
            b.joint(f"P{i}", f"R{i}", "prismatic", placement(), [(1.0, 0.0, 0.0)], actuated=True, home=sm.norm(leg),
                    lower=0.02, upper=1.5)
            _bar(b, f"P{i}", sm.norm(leg), f"leg{i}")
            if i == 0:
                b.joint("B0", "P0", "revolute", placement(), [EZ], lower=-math.pi, upper=math.pi)
                to_centre = sm.matmul(sm.transpose(R_leg), -1.0 * corners[0])
                b.frame("platform", "B0", placement(sm.transpose(R_leg), to_centre))
                b.body("B0", p["m_platform"], to_centre, inertia.rotate(inertia.disc_z(p["m_platform"], rp, 0.01), sm.transpose(R_leg)), "platform")
                R0 = R_leg
            else:
                b.frame(f"tip{i}", f"P{i}", placement())
                b.frame(f"B{i}_on_platform", "B0", placement(translation=sm.matmul(sm.transpose(R0), corners[i] - corners[0])))
                b.closure(f"B{i}", "point", f"tip{i}", f"B{i}_on_platform")
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.zeros(3)


class FiveBar(MechanismDeclaration):
    name: str = "fivebar"
    summary: str = "planar five-bar (2 actuated base revolutes), end-point task"
    source: str = "planar five-bar linkage; no closed form declared"
    parameters: tuple[Parameter, ...] = (
        Parameter("d", 0.2, 0.05, 0.5, "m", "distance between the actuated base revolutes A_1, A_2"),
        Parameter("l1", 0.25, 0.1, 0.5, "m", "length of the proximal links"),
        Parameter("l2", 0.3, 0.1, 0.6, "m", "length of the distal links"),
        Parameter("home_height", 0.35, 0.1, 0.8, "m", "height of the end point P above the base line at home"),
    )
    task: TaskSpace = TaskSpace(("x", "y"), ("m", "m"), "point", "end point P = (x, y) in the base plane")
    expected_mobility: int = 2
    actuator_stiffness: tuple[float, ...] = (500.0,)  # each base motor [N m/rad] (assumed)
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-0.08, 0.08), (0.3, 0.4))

    @staticmethod
    def home_angles(p: Mapping[str, Any]) -> list[tuple[Any, Any]]:
        """(theta_i, psi_i) at home: the proximal angle from +x and the distal joint's
        angle relative to it [rad], elbows out."""
        P = sm.vec3(0.0, p["home_height"], 0.0)
        out = []
        for sign, ax in ((1.0, -p["d"] / 2), (-1.0, p["d"] / 2)):
            u = P - sm.vec3(ax, 0.0, 0.0)
            s = sm.norm(u)
            beta = sm.atan2(u[1], u[0])
            gamma = sm.arccos((p["l1"] ** 2 + s * s - p["l2"] ** 2) / (2 * p["l1"] * s))
            theta = beta + sign * gamma
            elbow = sm.vec3(ax, 0.0, 0.0) + p["l1"] * sm.vec3(sm.cos(theta), sm.sin(theta), 0.0)
            w = P - elbow
            out.append((theta, sm.atan2(w[1], w[0]) - theta))
        return out

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        for i, ((theta, psi), ax) in enumerate(zip(self.home_angles(p), (-p["d"] / 2, p["d"] / 2)), start=1):
            b.joint(f"A{i}", "universe", "revolute", placement(translation=sm.vec3(ax, 0.0, 0.0)), [EZ], actuated=True,
                    home=theta, lower=-math.pi, upper=math.pi)
            _bar(b, f"A{i}", p["l1"], f"proximal{i}")
            b.joint(f"C{i}", f"A{i}", "revolute", placement(translation=sm.vec3(p["l1"], 0.0, 0.0)), [EZ],
                    home=psi, lower=-math.pi, upper=math.pi)
            _bar(b, f"C{i}", p["l2"], f"distal{i}")
            b.frame(f"P{i}", f"C{i}", placement(translation=sm.vec3(p["l2"], 0.0, 0.0)))
        b.closure("P", "point", "P1", "P2")
        b.frame("platform", "C1", placement(translation=sm.vec3(p["l2"], 0.0, 0.0)))
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, float(p["home_height"])])

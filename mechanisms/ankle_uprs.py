"""UP+R+S spherical parallel bionic ankle, 2-DOF (source ``000_ea2edffc21f8a62c.txt``).

Axes: origin O at the ankle centre, z up along the shank, x forward towards the pull-rod,
y lateral. Links (n = 6): shank (base), foot platform, arc fork, slider, upper and lower
pull-rods. Joints (g = 7, sum f = 11): the central spherical joint S at O (shank-foot);
the gear motor, a revolute about x through O (shank-fork, actuated, angle alpha); the
fork-foot revolute about the fork's y axis through O; the slider, prismatic on a vertical
guide at x = r2 (actuated, height l_s of the slider above O); a universal joint slider -
upper rod (angles u1 about x, u2 about y, as the paper's R_4 = Rot(x,u1) Rot(y,u2)); R3,
a revolute about the rod axis between the upper and lower rods (angle u3); a universal
joint lower rod - foot at the point C = r e_x of the foot. So the foot orientation is
Rot(x, theta_x) Rot(y, theta_y) with alpha = theta_x, and M = 6(6-7-1) + 11 + 3 = 2 with
3 redundant constraints (S and the fork both hold O).

Reconstruction (the printed slider formula is damaged): the pull-rod of length L joins the
slider to C; with the guide offset r2 = r + guide_offset, the exact slider height is
l_s = -r cos(tx) sin(ty) + sqrt(L^2 - (r cos(ty) - r2)^2 - (r sin(tx) sin(ty))^2), whose
small-angle form with r2 = r is the paper's l_s ~ L - r cos(theta_x) sin(theta_y).
Loops are cut by welding copies of the foot at the ends of the fork and pull-rod chains.
Masses follow from steel (density 7800 kg/m^3) and the stated cross sections; the arc fork
is a half ring of radius ``fork_radius`` with a 10 mm x 10 mm section, the foot a disc of
radius r and thickness ``plate_thickness``, the rods solid of diameter ``rod_diameter``.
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


class AnkleUprs(MechanismDeclaration):
    name: str = "ankle_uprs"
    summary: str = "UP+R+S spherical parallel bionic ankle, 2-DOF (arc fork motor + slider pull-rod)"
    source: str = "000_ea2edffc21f8a62c.txt"
    parameters: tuple[Parameter, ...] = (
        Parameter("r", 0.035, 0.02, 0.10, "m", "platform radius: distance from O to the pull-rod joint C on the foot"),
        Parameter("L", 0.10, 0.05, 0.20, "m", "pull-rod length (upper + lower rods, split in halves)"),
        Parameter("guide_offset", 0.0, -0.02, 0.02, "m", "r2 - r: offset of the slider guide from above C"),
        Parameter("fork_radius", 0.06, 0.03, 0.15, "m", "radius of the arc fork (inertia and stiffness only)"),
        Parameter("rod_diameter", 0.01, 0.004, 0.03, "m", "diameter of the pull-rods"),
        Parameter("plate_thickness", 0.006, 0.002, 0.03, "m", "thickness of the foot plate"),
        Parameter("density", 7800.0, 1000.0, 20000.0, "kg/m^3", "density of the links (45 steel)"),
    )
    task: TaskSpace = TaskSpace(
        names=("theta_x", "theta_y"),
        units=("rad", "rad"),
        kind="orientation",
        convention="foot rotation = Rot(x, theta_x) Rot(y, theta_y) (paper's R_1^0); inversion/eversion, plantar/dorsiflexion",
    )
    expected_mobility: int = 2
    central_spherical: bool = True  # False: the UP+R comparison mechanism of the paper
    # The paper's index values are those of lengths in centimetres (kappa(J) = r / 1 cm
    # at home; results/VALIDATION.md): 1 cm/s of slider counts as 1 rad/s of motor.
    characteristic_length: float = 0.01
    actuator_stiffness: tuple[float, ...] = (5.0e3, 2.0e7)  # gear motor [N m/rad], slider drive [N/m] (assumed)
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-math.pi / 4, math.pi / 4), (-math.pi / 4, math.pi / 4))  # the paper's

    @staticmethod
    def slider_home(p: Mapping[str, Any]) -> Any:
        """Slider height above O at home [m]: the rod spans from (r2, 0, l_s) to (r, 0, 0)."""
        return sm.sqrt(p["L"] ** 2 - p["guide_offset"] ** 2)

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        r, L, rho = p["r"], p["L"], p["density"]
        r2 = r + p["guide_offset"]
        rod_area = math.pi * p["rod_diameter"] ** 2 / 4
        m_foot = rho * math.pi * r * r * p["plate_thickness"]
        foot_inertia = (m_foot, sm.vec3(0.0, 0.0, -p["plate_thickness"] / 2), inertia.disc_z(m_foot, r, p["plate_thickness"]), "foot")
        if self.central_spherical:  # foot platform on the central spherical joint
            b.joint("S", "universe", "spherical", placement())
            b.body("S", *foot_inertia)
            b.frame("foot", "S", placement())
        # Branch 2: gear motor about x, then the fork-foot revolute about the fork's y axis.
        b.joint("R_motor", "universe", "revolute", placement(), [(1, 0, 0)], actuated=True, lower=-1.2, upper=1.2)
        rf = p["fork_radius"]
        m_fork = rho * 1e-4 * math.pi * rf  # 10 mm x 10 mm section, half ring
        com_fork = sm.vec3(0.0, 0.0, 2 * rf / math.pi)
        # Half ring in the y-z plane about O: I_x = m rf^2, I_y = I_z = m rf^2 / 2 about O.
        i_o = sm.matrix3([[m_fork * rf * rf, 0, 0], [0, m_fork * rf * rf / 2, 0], [0, 0, m_fork * rf * rf / 2]])
        c = com_fork
        shift = m_fork * (sm.dot(c, c) * sm.identity3(c) - sm.outer(c, c))  # parallel axis theorem
        b.body("R_motor", m_fork, com_fork, i_o - shift, "fork")
        b.joint("R_fork", "R_motor", "revolute", placement(), [(0, 1, 0)], lower=-1.2, upper=1.2)
        if self.central_spherical:
            b.frame("foot_from_fork", "R_fork", placement())
            b.closure("fork_weld", "weld", "foot_from_fork", "foot")
        else:  # UP+R: the foot hangs on the fork's revolute
            b.body("R_fork", *foot_inertia)
            b.frame("foot", "R_fork", placement())
        # Branch 3: slider on the vertical guide, upper rod, R3 about the rod axis, lower rod.
        b.joint(
            "P_slider", "universe", "prismatic", placement(translation=sm.vec3(r2, 0.0, 0.0)), [(0, 0, 1)],
            actuated=True, home=self.slider_home(p), lower=0.0, upper=0.4,
        )
        m_slider = rho * 0.02 ** 3
        b.body("P_slider", m_slider, sm.vec3(0.0, 0.0, 0.0), inertia.box(m_slider, 0.02, 0.02, 0.02), "slider")
        # The rod frame has the rod along -z; at home it is turned about y towards C.
        psi = sm.atan2(p["guide_offset"], self.slider_home(p))
        R_rod = sm.rot_y(psi)
        b.joint("U_top", "P_slider", "universal", placement(R_rod), [(1, 0, 0), (0, 1, 0)], lower=-1.0, upper=1.0)
        m_half = rho * rod_area * L / 2
        rod_inertia = inertia.rod_z(m_half, L / 2, p["rod_diameter"] / 2)
        b.body("U_top", m_half, sm.vec3(0.0, 0.0, -L / 4), rod_inertia, "upper_rod")
        b.joint("R3", "U_top", "revolute", placement(translation=sm.vec3(0.0, 0.0, -L / 2)), [(0, 0, 1)], lower=-1.0, upper=1.0)
        b.body("R3", m_half, sm.vec3(0.0, 0.0, -L / 4), rod_inertia, "lower_rod")
        b.joint(
            "U_bottom", "R3", "universal", placement(sm.transpose(R_rod), sm.vec3(0.0, 0.0, -L / 2)),
            [(1, 0, 0), (0, 1, 0)], lower=-1.5, upper=1.5,
        )
        b.frame("foot_from_rod", "U_bottom", placement(translation=sm.vec3(-r, 0.0, 0.0)))
        b.closure("rod_weld", "weld", "foot_from_rod", "foot")
        b.platform("foot")

    def elastic_links(self, p: Mapping[str, float]) -> list:
        """The upper and lower pull-rods: straight solid rods of 45 steel (E = 210 GPa).
        The fork, the foot and the central spherical joint are rigid in this model."""
        from pardesign.model.beams import Material, Section
        from pardesign.model.elastic import ElasticLink

        rod, steel = Section.circle(p["rod_diameter"]), Material(2.1e11, 0.3)
        return [ElasticLink("U_top", "joint:R3", "straight", rod, steel), ElasticLink("R3", "joint:U_bottom", "straight", rod, steel)]

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.zeros(2)

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """alpha = theta_x [rad] and the exact slider height l_s [m] (module docstring)."""
        tx, ty = x[0], x[1]
        r, L, r2 = p["r"], p["L"], p["r"] + p["guide_offset"]
        cx = r * sm.cos(ty) - r2
        cy = r * sm.sin(tx) * sm.sin(ty)
        return [tx, -r * sm.cos(tx) * sm.sin(ty) + sm.sqrt(L * L - cx * cx - cy * cy)]

    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        return sm.matmul(sm.rot_x(x[0]), sm.rot_y(x[1]))

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        return np.array([math.atan2(R[2, 1], R[1, 1]), math.atan2(R[0, 2], R[0, 0])])


class AnkleUpr(AnkleUprs):
    """The paper's comparison mechanism UP+R: the same ankle without the central
    spherical joint, the foot carried by the fork's revolute (mobility 2, no redundant
    constraint). For the stiffness comparison the fork is elastic: a half ring of radius
    ``fork_radius`` and 10 mm x 10 mm section in the fork's y-z plane, clamped to the motor
    hub at its crown (0, 0, fork_radius) and carrying the foot's bearings at its ends
    (0, +-fork_radius, 0) - an assumption: the paper does not describe the fork."""

    name: str = "ankle_upr"
    summary: str = "UP+R ankle: the UP+R+S ankle without its central spherical joint (the paper's comparison)"
    central_spherical: bool = False

    def elastic_links(self, p: Mapping[str, float]) -> list:
        from pardesign.model.beams import Material, Section, arc_compliance, arc_tip_frame
        from pardesign.model.elastic import ElasticLink, transport

        steel, square = Material(2.1e11, 0.3), Section.rectangle(0.01, 0.01)
        rf = float(p["fork_radius"])
        K = np.zeros((6, 6))
        for side in (1.0, -1.0):  # two quarter rings, crown (z) to bearing (+-y)
            local = np.column_stack([[0.0, 0.0, 1.0], [0.0, side, 0.0], np.cross([0.0, 0.0, 1.0], [0.0, side, 0.0])])
            tip, F = arc_tip_frame(rf, math.pi / 2)
            Rt = local @ F
            Rb = np.kron(np.eye(2), Rt)
            K_tip = np.linalg.inv(Rb @ arc_compliance(rf, math.pi / 2, square, steel) @ Rb.T)
            G = transport(local @ tip)  # twist at the bearing from the twist at O
            K += G.T @ K_tip @ G
        fork = ElasticLink("R_motor", "joint:R_fork", "matrix", square, steel, compliance=np.linalg.inv(K))
        return [fork] + super().elastic_links(p)

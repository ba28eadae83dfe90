"""3-PUU pure translational parallel manipulator (source ``001_6a72690d6cd8dde4.txt``).

Axes: origin O at the centre of the upper fixed base, z up; the platform hangs below.
Guide i starts at A1_i = R e_i on the base circle (e_i at azimuth 0, 120, 240 deg) and
runs down and inwards with slope ``phi`` from the horizontal, along
d_i = -cos(phi) e_i - sin(phi) e_z; the actuated slider A_i = A1_i + q_i d_i (q_i is the
paper's distance |A1 A|). A strut of length L joins A_i to the lower universal joint at
a_i = P + r e_i, P the platform point (TCP). In each leg the first axis of the upper
universal joint and the last axis of the lower one are parallel (the tangent t_i), and so
are the two middle axes: the platform only translates. Vertical (phi = pi/2) and
horizontal (phi = 0) guides need no special algorithm in this vector form; they are
ordinary values of phi (the paper's special cases come from its tetrahedron-vertex
formulation, whose vertex goes to infinity or into the base plane).

Home: the sliders at q = q_home; the platform then hangs at depth
q_home sin(phi) + sqrt(L^2 - g^2) with g = R - r - q_home cos(phi). The paper gives no
masses: slider and platform (disc of radius r) masses are parameters with stated
defaults; the struts are solid round steel rods whose mass follows their radius
``strut_radius`` (default 0.015 m) and length (4.7 kg at the defaults). Loops are cut by welding the ends of legs 2 and 3 to
the platform carried by leg 1.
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

AZIMUTHS = (0.0, 2 * math.pi / 3, 4 * math.pi / 3)


class Puu3(MechanismDeclaration):
    name: str = "puu3"
    summary: str = "3-PUU pure translational parallel manipulator with sloped linear guides"
    source: str = "001_6a72690d6cd8dde4.txt"
    parameters: tuple[Parameter, ...] = (
        Parameter("R", 0.5, 0.2, 1.0, "m", "radius of the fixed base circle through the guide tops A1"),
        Parameter("r", 0.12, 0.03, 0.4, "m", "radius of the platform circle through the lower joints a"),
        Parameter("L", 0.85, 0.3, 1.5, "m", "strut length"),
        Parameter("phi", math.pi / 3, 0.0, math.pi / 2, "rad", "slope of the guides from the horizontal"),
        Parameter("q_home", 0.13, 0.0, 1.0, "m", "slider travel from A1 at the home pose"),
        Parameter("m_slider", 1.0, 0.01, 20.0, "kg", "mass of a slider (assumed)"),
        Parameter("strut_radius", 0.015, 0.005, 0.05, "m", "radius of the solid round steel struts (stiffness and mass)"),
        Parameter("m_platform", 2.0, 0.01, 50.0, "kg", "mass of the platform (assumed)"),
    )
    task: TaskSpace = TaskSpace(
        names=("x", "y", "z"),
        units=("m", "m", "m"),
        kind="translation",
        convention="position of the platform point P (TCP projection) in the base frame; orientation constant",
    )
    expected_mobility: int = 3
    actuator_stiffness: tuple[float, ...] = (2.5e7, 2.5e7, 2.5e7)  # the paper's k_q ~ 25 N/um [N/m]
    strut_modulus: float = 2.1e11  # steel [Pa] (the paper gives EA/L but no section)
    strut_bending: bool = True  # False: struts rigid in bending (axial compliance only, the paper's series model)
    strut_density: float = 7850.0  # steel [kg/m^3]: the struts' mass follows their section and length
    # A 0.3 m x 0.3 m x 0.25 m box below the default home (depth 0.902 m) [m]: above it
    # the sliders would have to pass their upper stops (q < 0).
    prescribed_workspace: tuple[tuple[float, float], ...] = ((-0.15, 0.15), (-0.15, 0.15), (-1.1, -0.85))

    @staticmethod
    def guide(p: Mapping[str, Any], eta: float) -> tuple[Any, Any, Any]:
        """Radial unit e_i, tangent t_i and guide direction d_i of the leg at azimuth eta."""
        e = sm.vec3(math.cos(eta), math.sin(eta), 0.0)
        t = sm.vec3(-math.sin(eta), math.cos(eta), 0.0)
        d = -sm.cos(p["phi"]) * e - sm.sin(p["phi"]) * sm.vec3(0.0, 0.0, 1.0)
        return e, t, d

    @staticmethod
    def home_geometry(p: Mapping[str, Any]) -> dict[str, Any]:
        """Horizontal gap g [m] and platform depth [m] at home."""
        g = p["R"] - p["r"] - p["q_home"] * sm.cos(p["phi"])
        depth = p["q_home"] * sm.sin(p["phi"]) + sm.sqrt(p["L"] ** 2 - g * g)
        return {"gap": g, "depth": depth}

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        hg = self.home_geometry(p)
        P_home = sm.vec3(0.0, 0.0, -hg["depth"])
        for i, eta in enumerate(AZIMUTHS, start=1):
            e, t, d = self.guide(p, eta)
            A1 = p["R"] * e
            A = A1 + p["q_home"] * d
            a = P_home + p["r"] * e
            s = sm.normalize(a - A)
            u2 = sm.normalize(sm.cross(s, t))
            R_U = sm.columns(t, u2, s)
            R_P = sm.columns(t, sm.cross(d, t), d)
            b.joint(
                f"P{i}", "universe", "prismatic", placement(R_P, A1), [(0, 0, 1)], actuated=True,
                home=p["q_home"], lower=0.0, upper=1.2,
            )
            b.body(f"P{i}", p["m_slider"], sm.vec3(0.0, 0.0, 0.0), inertia.box(p["m_slider"], 0.05, 0.05, 0.05), f"slider{i}")
            b.joint(f"U{i}_top", f"P{i}", "universal", placement(sm.matmul(sm.transpose(R_P), R_U)), [(1, 0, 0), (0, 1, 0)], lower=-1.4, upper=1.4)
            m_strut = self.strut_mass(p)
            b.body(f"U{i}_top", m_strut, sm.vec3(0.0, 0.0, p["L"] / 2), inertia.rod_z(m_strut, p["L"], p["strut_radius"]), f"strut{i}")
            b.joint(f"U{i}_bottom", f"U{i}_top", "universal", placement(translation=sm.vec3(0.0, 0.0, p["L"])), [(0, 1, 0), (1, 0, 0)], lower=-1.4, upper=1.4)
            to_platform = placement(sm.transpose(R_U), sm.matmul(sm.transpose(R_U), -p["r"] * e))
            if i == 1:
                b.frame("platform", f"U{i}_bottom", to_platform)
                b.body(
                    f"U{i}_bottom", p["m_platform"], sm.matmul(sm.transpose(R_U), -p["r"] * e),
                    inertia.rotate(inertia.disc_z(p["m_platform"], p["r"], 0.02), sm.transpose(R_U)), "platform",
                )
            else:
                b.frame(f"platform_from_leg{i}", f"U{i}_bottom", to_platform)
                b.closure(f"leg{i}_weld", "weld", f"platform_from_leg{i}", "platform")
        b.platform("platform")

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        return np.array([0.0, 0.0, -float(self.home_geometry(p)["depth"])])

    def strut_mass(self, p: Mapping[str, Any]) -> Any:
        """Mass of one solid round steel strut of radius ``strut_radius`` and length ``L`` [kg]."""
        return self.strut_density * math.pi * p["strut_radius"] ** 2 * p["L"]

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """Slider travels q_i [m]: the root of |P + r e_i - A1_i - q d_i| = L on the home
        assembly branch. The roots are ``q = b -/+ sqrt(b^2 - |w|^2 + L^2)``; on the root
        taken, the strut (slider to platform joint) has the component ``+/- sqrt(...)``
        along the guide direction d_i, so the branch is the sign of that component at
        home, ``g cos(phi) + sqrt(L^2 - g^2) sin(phi)`` (g the home gap): the smaller root
        when the strut leans along the guide, the larger one when it leans against it
        (e.g. a slider that has passed the platform radius at home). The sign changes only
        where the strut is normal to its guide, a type-I singularity."""
        P = sm.vec3(x[0], x[1], x[2])
        g = p["R"] - p["r"] - p["q_home"] * sm.cos(p["phi"])
        along = sm.sign(g * sm.cos(p["phi"]) + sm.sqrt(p["L"] ** 2 - g * g) * sm.sin(p["phi"]))
        out = []
        for eta in AZIMUTHS:
            e, _, d = self.guide(p, eta)
            w = P + (p["r"] - p["R"]) * e
            b = sm.dot(w, d)
            out.append(b - along * sm.sqrt(b * b - sm.dot(w, w) + p["L"] ** 2))
        return out

    def elastic_links(self, p: Mapping[str, float]) -> list:
        """The struts: straight steel rods between the universal joints."""
        from pardesign.model.beams import Material, Section
        from pardesign.model.elastic import ElasticLink

        rod = Section.circle_expr(2 * p["strut_radius"])
        if not self.strut_bending:  # second moments far above the rod's: only the axial compliance is left
            rod = Section(rod.area, 1e2, 1e2, 1e2)
        return [ElasticLink(f"U{i}_top", f"joint:U{i}_bottom", "straight", rod, Material(self.strut_modulus, 0.3)) for i in (1, 2, 3)]

    def cartesian_stiffness(self, x: Sequence[Any], p: Mapping[str, Any], qa: Sequence[Any]) -> Any:
        """The paper's model: each actuator spring k_q in series with its strut's axial
        stiffness EA/L, bending neglected. With n_i the strut's unit vector and d_i its
        guide, a strut force s_i gives n_i . dP = s_i ((n_i . d_i)^2 / k_q + L / (EA)),
        so K = sum_i n_i n_i^T / ((n_i . d_i)^2 / k_q + L / (EA)) [N/m]. (The printed
        eq. (16) mixes EA/L with compliances; this is its dimensionally consistent form.)"""
        P = sm.vec3(x[0], x[1], x[2])
        area = math.pi * p["strut_radius"] ** 2
        K = 0
        for (eta, k_q), q in zip(zip(AZIMUTHS, self.actuator_stiffness), qa):
            e, _, d = self.guide(p, eta)
            n = (P + p["r"] * e - p["R"] * e - q * d) / p["L"]
            compliance = sm.dot(n, d) ** 2 / k_q + p["L"] / (self.strut_modulus * area)
            K = K + sm.outer(n, n) / compliance
        return K

    def task_position(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        return sm.vec3(x[0], x[1], x[2])

    def task_from_position(self, t: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        return np.asarray(t, dtype=float).copy()

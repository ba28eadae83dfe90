"""Spherical parallel manipulators n-RRR (3 to 5 legs) and two presets.

Source: ``004_311e33f1c703d35a.txt`` (coaxial SPM, case 1) and the Agile Eye. Every joint
axis passes through the centre O. In the symmetric frame (z the symmetry axis) leg i at
azimuth eta_i = 2 pi (i-1) / n has the actuated proximal axis
u_i = (sin g cos eta_i, sin g sin eta_i, -cos g) (base cone angle g = ``gamma``) and, at the
home orientation R = I, the distal axis v_i = (sin b cos eta'_i, sin b sin eta'_i, cos b)
fixed in the platform (platform cone angle b = ``beta``, eta'_i = eta_i + ``twist``). The
intermediate axis w_i makes the angle alpha1 with u_i and alpha2 with v_i; of the two
solutions the one on the side of u_i x v_i is taken (the working mode). The coaxial case 1
of the paper is g = 0 (all u_i along -z), b = 90 deg (v_i in the platform plane,
120 deg apart), alpha1 = alpha2 = 90 deg. The proximal and distal links are circular arcs
of radius ``link_radius`` and section ``link_width`` x ``link_thickness``; their mass,
centre of mass and inertia are those of that aluminium bar bent through alpha1 or alpha2
(``inertia.curved_bar``), so stiffness and inertia trade off through the section.

Loops are cut by welding copies of the platform at the ends of legs 2..n. Redundancy:
6 (n - 1) closure equations of rank 3 n - 3, so 3 n - 3 redundant constraints.

Home: the coaxial preset's home orientation is Rot(x, 45 deg), because R = I is a type-II
singularity of case 1 (see ``SpmCoaxial.home_rotation``). With 4 legs 90 deg apart and
alpha1 = alpha2 = 90 deg, opposite legs have collinear distal axes and coplanar (w_i, v_i)
pairs, so the passive constraint Jacobian is rank-deficient at every pose: that variant is
type-II singular everywhere (an architecture singularity, reported, not hidden).

Task coordinates: roll, pitch, yaw with platform rotation Rot(z, yaw) Rot(y, pitch)
Rot(x, roll) (the paper's tilt-and-torsion angles are singular at the home pose).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar, Mapping, Sequence

import numpy as np

from pardesign.model import beams
from pardesign.model import inertia
from pardesign.model import symbolic as sm
from pardesign.model.declaration import (
    Builder,
    MechanismDeclaration,
    Parameter,
    TaskSpace,
    placement,
)

_DEG = math.pi / 180


def leg_axes(
    p: Mapping[str, Any], n: int, base_rotation: Any = None, home_rotation: Any = None
) -> list[tuple[Any, Any, Any]]:
    """Home axes (u_i, w_i, v_i) of every leg, in world coordinates; the platform is at
    ``home_rotation`` (identity if None) and the base frame turned by ``base_rotation``."""
    out = []
    g, b = p["gamma"], p["beta"]
    ca1, ca2 = sm.cos(p["alpha1"]), sm.cos(p["alpha2"])
    for i in range(n):
        eta = 2 * math.pi * i / n
        etap = eta + p["twist"]
        u = sm.vec3(sm.sin(g) * math.cos(eta), sm.sin(g) * math.sin(eta), -sm.cos(g))
        v = sm.vec3(sm.sin(b) * sm.cos(etap), sm.sin(b) * sm.sin(etap), sm.cos(b))
        if home_rotation is not None:
            v = sm.matmul(home_rotation, v)
        k = sm.dot(u, v)
        a_u = (ca1 - k * ca2) / (1 - k * k)
        a_v = (ca2 - k * ca1) / (1 - k * k)
        n_uv = sm.cross(u, v)
        c = sm.sqrt(1 - (a_u * a_u + a_v * a_v + 2 * a_u * a_v * k)) / sm.norm(n_uv)
        w = a_u * u + a_v * v + c * n_uv
        if base_rotation is not None:
            u, w, v = (sm.matmul(base_rotation, x) for x in (u, w, v))
        out.append((u, w, v))
    return out


def _curved_link(a: Any, b: Any, angle: Any, p: Mapping[str, Any], density: float) -> tuple[Any, Any, Any]:
    """Mass [kg], centre of mass [m] and inertia about it [kg m^2], in world axes, of the
    curved link of section ``link_width`` x ``link_thickness`` from axis ``a`` to axis
    ``b`` (unit vectors ``angle`` apart) at radius ``link_radius`` about the centre O."""
    e2 = sm.normalize(b - sm.dot(a, b) * a)
    arc_axes = sm.columns(a, e2, sm.cross(a, e2))
    mass, com, inertia_local = inertia.curved_bar(density, p["link_radius"], angle, p["link_width"], p["link_thickness"])
    return mass, sm.matmul(arc_axes, com), inertia.rotate(inertia_local, arc_axes)


class SpmFamily(MechanismDeclaration):
    """The general n-RRR spherical parallel manipulator; presets set names and defaults."""

    name: str = "spm"
    summary: str = "spherical parallel manipulator n-RRR"
    source: str = "004_311e33f1c703d35a.txt"
    parameters: tuple[Parameter, ...] = ()
    task: TaskSpace = TaskSpace(
        names=("roll", "pitch", "yaw"),
        units=("rad", "rad", "rad"),
        kind="orientation",
        convention="platform rotation = Rot(z, yaw) Rot(y, pitch) Rot(x, roll) about the centre O",
    )
    expected_mobility: int = 3
    actuator_stiffness: tuple[float, ...] = (1.0e6,)  # K_act of the paper, every leg [N m/rad]
    # roll, pitch, yaw about the home Rot(x, 45 deg) [rad]
    prescribed_workspace: tuple[tuple[float, float], ...] = ((15 * _DEG, 75 * _DEG), (-30 * _DEG, 30 * _DEG), (-30 * _DEG, 30 * _DEG))

    # The stiffness paper's links: square section L_thk = 10 mm (the defaults of link_width
    # and link_thickness), "aluminium" as printed
    link_material: beams.Material = beams.Material(2.2e9, 0.37)
    link_density: float = 2700.0  # aluminium [kg/m^3]: the links' masses follow their section and arc

    def elastic_links(self, p: Mapping[str, float]) -> list:
        """Proximal (u -> w) and distal (w -> v) curved links of every leg: arcs of
        radius ``link_radius`` about the centre O."""
        from pardesign.model.elastic import ElasticLink

        full = self.family_parameters(p)
        out = []
        for i in range(1, self.n_legs(full) + 1):
            for joint, tip in ((f"R{i}_base", f"R{i}_mid"), (f"R{i}_mid", f"R{i}_top")):
                section = beams.Section.rectangle_expr(full["link_width"], full["link_thickness"], larger="width")
                out.append(ElasticLink(joint, f"joint:{tip}", "arc", section, self.link_material, full["link_radius"]))
        return out

    def base_rotation(self, p: Mapping[str, Any]) -> Any:
        """Rotation applied to the symmetric frame (identity for the general family)."""
        return None

    def family_parameters(self, p: Mapping[str, Any]) -> Mapping[str, Any]:
        """All family parameters (alpha1, alpha2, beta, gamma, twist, legs, ...) of a
        preset's design; presets that fix some of them fill them in."""
        return p

    def home_rotation(self) -> np.ndarray | None:
        """Platform rotation at the home configuration (identity if None)."""
        return None

    def n_legs(self, p: Mapping[str, Any]) -> int:
        return int(round(float(p["legs"])))

    def build(self, b: Builder, p: Mapping[str, Any]) -> None:
        p = self.family_parameters(p)
        n = self.n_legs(p)
        rho = p["link_radius"]
        Rh = self.home_rotation()
        for i, (u, w, v) in enumerate(leg_axes(p, n, self.base_rotation(p), Rh), start=1):
            R1 = sm.frame_from_z(u, w)
            R2 = sm.frame_from_z(w, v)
            R3 = sm.frame_from_z(v, w)
            b.joint(f"R{i}_base", "universe", "revolute", placement(R1), [(0, 0, 1)], actuated=True, lower=-math.pi, upper=math.pi)
            m1, c1, I1 = _curved_link(u, w, p["alpha1"], p, self.link_density)
            b.body(f"R{i}_base", m1, sm.matmul(sm.transpose(R1), c1), inertia.rotate(I1, sm.transpose(R1)), f"proximal{i}")
            b.joint(f"R{i}_mid", f"R{i}_base", "revolute", placement(sm.matmul(sm.transpose(R1), R2)), [(0, 0, 1)], lower=-math.pi, upper=math.pi)
            m2, c2, I2 = _curved_link(w, v, p["alpha2"], p, self.link_density)
            b.body(f"R{i}_mid", m2, sm.matmul(sm.transpose(R2), c2), inertia.rotate(I2, sm.transpose(R2)), f"distal{i}")
            b.joint(f"R{i}_top", f"R{i}_mid", "revolute", placement(sm.matmul(sm.transpose(R2), R3)), [(0, 0, 1)], lower=-math.pi, upper=math.pi)
            to_platform = placement(sm.transpose(R3) if Rh is None else sm.matmul(sm.transpose(R3), Rh))
            if i == 1:
                b.frame("platform", "R1_top", to_platform)
                b.body("R1_top", p["m_platform"], sm.vec3(0.0, 0.0, 0.0), inertia.rotate(inertia.disc_z(p["m_platform"], rho, 0.01), sm.transpose(R3)), "platform")
            else:
                b.frame(f"platform_from_leg{i}", f"R{i}_top", to_platform)
                b.closure(f"leg{i}_weld", "weld", f"platform_from_leg{i}", "platform")
        b.platform("platform")

    def explicit_actuated_ik(self, x: Sequence[Any], p: Mapping[str, Any]) -> list[Any]:
        """Proximal angles [rad] from the tan-half-angle quadratic of w_i(theta) . v_i =
        cos(alpha2), w_i(theta) the home w_i turned about u_i; the root that is 0 at home
        (the home working mode), written in the form that stays finite there."""
        full = self.family_parameters(p)
        Rh = self.home_rotation()
        R = self.task_rotation(x, p)
        Rrel = R if Rh is None else sm.matmul(R, np.asarray(Rh).T)
        out = []
        for u, w0, v0 in leg_axes(full, self.n_legs(full), self.base_rotation(full), Rh):
            v = sm.matmul(Rrel, v0)
            uw, uv = sm.dot(u, w0), sm.dot(u, v)
            A = sm.dot(w0, v) - uw * uv
            B = sm.dot(sm.cross(u, w0), v)
            C = uw * uv - sm.cos(full["alpha2"])
            # (C - A) t^2 + 2 B t + (A + C) = 0; the home root is t = (A + C) / (-B - sgn sqrt(D))
            sgn = sm.sign(sm.dot(sm.cross(u, w0), v0))  # sign of B at home
            disc = B * B - (C - A) * (A + C)
            t = (A + C) / (-B - sgn * sm.sqrt(disc))
            out.append(2 * sm.atan2(t, 1.0))
        return out

    def home_pose(self, p: Mapping[str, float]) -> np.ndarray:
        Rh = self.home_rotation()
        return np.zeros(3) if Rh is None else self.task_from_rotation(Rh, p)

    def task_rotation(self, x: Sequence[Any], p: Mapping[str, Any]) -> Any:
        return sm.matmul(sm.matmul(sm.rot_z(x[2]), sm.rot_y(x[1])), sm.rot_x(x[0]))

    def task_from_rotation(self, R: np.ndarray, p: Mapping[str, float]) -> np.ndarray:
        pitch = math.asin(max(-1.0, min(1.0, -R[2, 0])))
        return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


_COMMON = (
    Parameter("link_radius", 0.1, 0.02, 0.5, "m", "radius of the curved links"),
    Parameter("m_platform", 0.3, 0.001, 10.0, "kg", "mass of the platform (assumed)"),
    Parameter("link_width", 0.01, 0.01, 0.05, "m", "section of the curved links: radial side (towards the centre)"),
    Parameter("link_thickness", 0.01, 0.002, 0.01, "m", "section of the curved links: side along the arc's axis "
              "(at most the width: the torsion constant's form)"),
)


class SpmCoaxial(SpmFamily):
    """The coaxial SPM of the paper (case 1) with 3, 4 or 5 legs."""

    name: str = "spm_coaxial"
    summary: str = "coaxial 3-RRR spherical parallel manipulator (redundant 4- and 5-leg variants via legs)"
    parameters: tuple[Parameter, ...] = (
        Parameter("alpha1", 90 * _DEG, 30 * _DEG, 120 * _DEG, "rad", "angle of the proximal links (u_i to w_i)"),
        Parameter("alpha2", 90 * _DEG, 30 * _DEG, 120 * _DEG, "rad", "angle of the distal links (w_i to v_i)"),
        Parameter("beta", 90 * _DEG, 30 * _DEG, 150 * _DEG, "rad", "platform cone angle of the distal axes v_i"),
        Parameter("gamma", 0.0, 0.0, 80 * _DEG, "rad", "base cone angle of the proximal axes u_i (0: coaxial)"),
        Parameter("twist", 0.0, -math.pi, math.pi, "rad", "azimuth of v_i relative to u_i at home"),
        Parameter("legs", 3, 3, 5, "-", "number of legs (4 and 5: redundant actuation)", integer=True),
    ) + _COMMON

    def home_rotation(self) -> np.ndarray:
        # R = I is a type-II singularity of case 1: with u_i along -z and alpha1 = alpha2 =
        # 90 deg, every w_i and v_i is horizontal and every row w_i x v_i of J1 is vertical.
        return np.asarray(sm.rot_x(math.pi / 4))


_AGILE_GAMMA = math.acos(1 / math.sqrt(3))


class AgileEye(SpmFamily):
    """The Agile Eye: mutually orthogonal base axes along x, y, z, isotropic at home."""

    name: str = "agile_eye"
    summary: str = "Agile Eye 3-RRR SPM (alpha1 = alpha2 = 90 deg, base axes along x, y, z)"
    source: str = "Gosselin & Hamel 1994 (preset of the SPM family)"
    parameters: tuple[Parameter, ...] = (
        Parameter("alpha1", 90 * _DEG, 45 * _DEG, 120 * _DEG, "rad", "angle of the proximal links"),
        Parameter("alpha2", 90 * _DEG, 45 * _DEG, 120 * _DEG, "rad", "angle of the distal links"),
    ) + _COMMON

    prescribed_workspace: tuple[tuple[float, float], ...] = ((-30 * _DEG, 30 * _DEG),) * 3  # roll, pitch, yaw about R = I [rad]

    def family_parameters(self, p: Mapping[str, Any]) -> dict[str, Any]:
        q = dict(p)
        q.update(gamma=_AGILE_GAMMA, beta=math.pi - _AGILE_GAMMA, twist=-2 * math.pi / 3, legs=3)
        return q

    def base_rotation(self, p: Mapping[str, Any]) -> Any:
        # Rows are the symmetric-frame proximal axes, ordered for a right-handed frame:
        # u_1 -> x, u_3 -> y, u_2 -> z.
        u = [np.array([math.sin(_AGILE_GAMMA) * math.cos(e), math.sin(_AGILE_GAMMA) * math.sin(e), -math.cos(_AGILE_GAMMA)])
             for e in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)]
        Q = np.vstack([u[0], u[2], u[1]])
        if np.linalg.det(Q) < 0:
            raise AssertionError("agile eye base frame is left-handed")
        return Q

    def n_legs(self, p: Mapping[str, Any]) -> int:
        return 3

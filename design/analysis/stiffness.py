"""Cartesian stiffness of a closed mechanism: virtual joint method and matrix structural
analysis, on the same elastic model.

Elastic model: rigid bodies, except the declared flexible links (``ElasticLink``: a
straight beam or a circular arc between the body's joint and one distal attachment, with
its beam compliance from ``pardesign.model.beams``); actuators are springs of the declaration's
``actuator_stiffness`` on their joint coordinate; passive joints are free; closures are
rigid. The platform receives a wrench ``w = (f, m)`` [N, N m] at its frame origin (world
axes) and moves by the twist ``d = (delta, theta)`` [m, rad]; ``d = C w`` with the 6x6
Cartesian compliance ``C`` (zero in directions the model holds rigidly) and ``K = C^-1``
where it exists.

- **VJM** (``vjm_compliance``): a 6-D virtual spring at the tip of every flexible link;
  the closure rows and the platform twist are linear in the joint velocities (Pinocchio
  frame Jacobians) and the virtual twists; minimising the elastic energy under the
  closure constraints gives ``[[-A_e C_e A_e^T, A_u], [A_u^T, 0]] [lam; u] =
  [-A_e C_e J_e^T w; J_u^T w]``, ``e = C_e (J_e^T w - A_e^T lam)``, ``d = J_e e + J_u u``
  (e elastic coordinates: actuators and virtual springs; u passive joints).
- **MSA** (``msa_compliance``): the direct stiffness method on nodes (two per joint, one
  per frame) with 6 displacements each: beam elements (12x12, from the same cantilever
  compliance), joint constraints (the relative twist of a joint's two nodes lies in its
  motion subspace, with a spring for actuators), rigid-body and support constraints,
  closures, the wrench at the platform node; the KKT system is solved by least squares.

Both raise ``SingularPoseError`` when the structure has a zero-stiffness mode that the
wrench excites (no static equilibrium), e.g. at a type-II singularity with rigid links.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from pardesign.model import beams
from pardesign.model import symbolic as sm
from pardesign.model.elastic import ElasticLink, tip_carries, transport
from pardesign.errors import DeclarationError, SingularPoseError
from pardesign.model.mechanism import Mechanism
from pardesign.model.declaration import TaskSpace
from pardesign.model.kernel import actuator_stiffnesses, null_space


class _Geometry:
    """World geometry of a closed configuration: joint origins and axes, frames, links."""

    def __init__(self, mech: Mechanism, q: np.ndarray, links: list[ElasticLink]):
        pm = mech.model
        pm.update(q)
        self.mech, self.pm, self.q = mech, pm, q
        self.joints = {j.name: j for j in pm.record.joints}
        self.frames = {f.name: f for f in pm.record.frames}
        self.origin = {n: pm.data.oMi[pm.joints[n].pin_id].translation.copy() for n in self.joints}
        self.rot = {n: pm.data.oMi[pm.joints[n].pin_id].rotation.copy() for n in self.joints}
        self.frame_pos = {n: pm.data.oMf[pm.frame_ids[n]].translation.copy() for n in self.frames}
        self.links = {}
        for link in links:
            if link.joint not in self.joints:
                raise DeclarationError(f"elastic link on unknown joint {link.joint!r}")
            kind, _, name = link.tip.partition(":")
            if (kind == "joint" and name not in self.joints) or (kind == "frame" and name not in self.frames) or kind not in ("joint", "frame"):
                raise DeclarationError(f"elastic link tip {link.tip!r} must be 'joint:NAME' or 'frame:NAME' of the declaration")
            self.links[link.joint] = link
        self.anchor = dict(self.origin)
        for link in self.links.values():
            if link.kind == "arc":
                c = np.asarray(link.center, dtype=float)
                self.anchor[link.joint] = c + link.radius * self.axis(link.joint)
                kind, _, name = link.tip.partition(":")
                if kind == "joint":
                    self.anchor[name] = c + link.radius * self.axis(name)

    def axis(self, joint: str) -> np.ndarray:
        """World direction of a 1-DoF joint's axis at q."""
        a = self.rot[joint] @ np.asarray(self.joints[joint].axes[0], dtype=float)
        return a / np.linalg.norm(a)

    def tip_point(self, link: ElasticLink) -> np.ndarray:
        kind, _, name = link.tip.partition(":")
        return self.anchor[name] if kind == "joint" else self.frame_pos[name]

    def beam(self, link: ElasticLink) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tip point, tip frame (columns, world) and tip compliance (tip frame)."""
        root, tip = self.anchor[link.joint], self.tip_point(link)
        if link.kind == "straight":
            x = tip - root
            length = float(np.linalg.norm(x))
            x = x / length
            helper = np.array([0.0, 0.0, 1.0]) if abs(x[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
            y = np.cross(helper, x)
            y /= np.linalg.norm(y)
            return tip, np.column_stack([x, y, np.cross(x, y)]), beams.straight_compliance(length, link.section, link.material)
        if link.kind == "matrix":
            return tip, self.rot[link.joint], np.asarray(link.compliance, dtype=float)
        if link.kind != "arc":
            raise DeclarationError(f"elastic link kind {link.kind!r} must be 'straight', 'arc' or 'matrix'")
        c = np.asarray(link.center, dtype=float)
        r_hat = (root - c) / np.linalg.norm(root - c)
        t_hat = (tip - c) / np.linalg.norm(tip - c)
        angle = math.acos(max(-1.0, min(1.0, float(r_hat @ t_hat))))
        y = t_hat - (r_hat @ t_hat) * r_hat
        y /= np.linalg.norm(y)
        local = np.column_stack([r_hat, y, np.cross(r_hat, y)])  # arc frame: root on x
        _, F = beams.arc_tip_frame(link.radius, angle)
        return tip, local @ F, beams.arc_compliance(link.radius, angle, link.section, link.material)

    def downstream(self, link: ElasticLink, frame: str) -> bool:
        """Does the link's tip carry ``frame`` (a frame name) in the kinematic tree?"""
        return tip_carries(link, frame, self.frames, self.joints)


def _actuator_compliance(mech: Mechanism) -> np.ndarray:
    k = actuator_stiffnesses(mech.declaration, len(mech.model.actuated_v))
    return np.array([1.0 / v if v < math.inf else 0.0 for v in k])


def elastic_links(mech: Mechanism, rigid_links: bool = False) -> list[ElasticLink]:
    """The declaration's flexible links at this design (none with ``rigid_links``)."""
    if rigid_links:
        return []
    return list(mech.declaration.elastic_links(mech.design))


def vjm_compliance(mech: Mechanism, q: np.ndarray, rigid_links: bool = False) -> np.ndarray:
    """6x6 Cartesian compliance of the platform by the virtual joint method."""
    links = elastic_links(mech, rigid_links)
    geo = _Geometry(mech, q, links)
    pm = mech.model
    nv = pm.nv
    link_list = list(geo.links.values())
    beams_ = [geo.beam(link) for link in link_list]
    ncols = nv + 6 * len(link_list)

    def frame_twist_columns(frame: str) -> np.ndarray:
        """LWA twist (6 x ncols) of a frame per joint velocity and virtual twist."""
        J = np.zeros((6, ncols))
        J[:, :nv] = pin.getFrameJacobian(pm.model, pm.data, pm.frame_ids[frame], pin.LOCAL_WORLD_ALIGNED)
        p_f = geo.frame_pos[frame]
        for k, (link, (p_t, R_t, _)) in enumerate(zip(link_list, beams_)):
            if geo.downstream(link, frame):
                cols = slice(nv + 6 * k, nv + 6 * k + 6)
                J[:3, cols] = np.hstack([R_t, -sm.skew(p_f - p_t) @ R_t])
                J[3:, cols] = np.hstack([np.zeros((3, 3)), R_t])
        return J

    rows = []
    for c in pm.record.closures:
        J1, J2 = frame_twist_columns(c.frame1), frame_twist_columns(c.frame2)
        if c.kind == "point":
            rows.append(J1[:3] - J2[:3])
        else:
            rows.append(J1 - transport(geo.frame_pos[c.frame1] - geo.frame_pos[c.frame2]) @ J2)
    A = np.vstack(rows) if rows else np.zeros((0, ncols))
    Jp = frame_twist_columns(pm.record.platform_frame)
    act = list(pm.actuated_v)
    elastic = act + list(range(nv, ncols))
    passive = [i for i in range(nv) if i not in act]
    Ce = np.zeros((len(elastic), len(elastic)))
    Ce[: len(act), : len(act)] = np.diag(_actuator_compliance(mech))
    for k, (_, _, C_tip) in enumerate(beams_):
        s = len(act) + 6 * k
        Ce[s : s + 6, s : s + 6] = C_tip
    order = elastic + passive
    Ke = np.linalg.inv(Ce)  # block diagonal: 1/c for actuators, C_tip^-1 for links
    return _condensed_compliance(A[:, order], Jp[:, order], Ke, len(elastic), f"{mech.name} (VJM)")


def _condensed_compliance(A: np.ndarray, J: np.ndarray, K: np.ndarray, n_elastic: int, what: str) -> np.ndarray:
    """Compliance ``J N (N^T K N)^-1 N^T J^T`` of coordinates z = N y (``A z = 0``) with
    the energy ``1/2 z^T K z`` (K acting on the first ``n_elastic`` coordinates) and the
    output twist ``J z``. The constraints are eliminated by their null space, so the
    stiffness scale never meets the constraint scale in one matrix."""
    N = null_space(A)
    Kfull = np.zeros((A.shape[1], A.shape[1]))
    Kfull[:n_elastic, :n_elastic] = K
    Kr = N.T @ Kfull @ N
    Kr = (Kr + Kr.T) / 2
    lam = np.linalg.eigvalsh(Kr)
    if lam.size and lam[0] <= 1e-12 * max(lam[-1], 1e-300):
        raise SingularPoseError(f"{what}: the structure has a zero-stiffness mode (no static equilibrium for every load)")
    B = J @ N
    C = B @ np.linalg.solve(Kr, B.T)
    return (C + C.T) / 2


def _motion_subspace(geo: _Geometry, joint: str) -> np.ndarray:
    j = geo.joints[joint]
    cols = []
    if j.kind == "revolute":
        cols = [np.concatenate([np.zeros(3), geo.axis(joint)])]
    elif j.kind == "prismatic":
        cols = [np.concatenate([geo.axis(joint), np.zeros(3)])]
    elif j.kind == "universal":
        # R = R0 Rot(a1, q1) Rot(a2, q2): world axes R0 a1 = R Rot(a2, -q2) a1 and R a2
        q2 = geo.q[geo.pm.joints[joint].idx_q + 1]
        a1, a2 = (np.asarray(a, dtype=float) for a in j.axes)
        w1 = geo.rot[joint] @ _rot(a2, -q2) @ a1
        w2 = geo.rot[joint] @ a2
        cols = [np.concatenate([np.zeros(3), w1]), np.concatenate([np.zeros(3), w2])]
    else:  # spherical
        cols = [np.concatenate([np.zeros(3), e]) for e in np.eye(3)]
    return np.column_stack(cols)


def _rot(axis: np.ndarray, angle: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    K = sm.skew(axis)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def _complement(S: np.ndarray) -> np.ndarray:
    u, _, _ = np.linalg.svd(S)
    return u[:, S.shape[1]:]


def msa_compliance(mech: Mechanism, q: np.ndarray, rigid_links: bool = False) -> np.ndarray:
    """6x6 Cartesian compliance of the platform by matrix structural analysis."""
    links = elastic_links(mech, rigid_links)
    geo = _Geometry(mech, q, links)
    pm = mech.model
    record = pm.record
    nodes: dict[str, int] = {}
    pos: list[np.ndarray] = []

    def node(key: str, p: np.ndarray) -> int:
        if key not in nodes:
            nodes[key] = len(pos)
            pos.append(np.asarray(p, dtype=float))
        return nodes[key]

    for j in record.joints:
        node(f"{j.name}-", geo.anchor[j.name])
        node(f"{j.name}+", geo.anchor[j.name])
    for f in record.frames:
        node(f"frame:{f.name}", geo.frame_pos[f.name])
    N = len(pos)
    stiff = np.zeros((6 * N, 6 * N))
    cons: list[np.ndarray] = []

    def block(n: int) -> slice:
        return slice(6 * n, 6 * n + 6)

    def add_constraint(pairs: list[tuple[int, np.ndarray]]) -> None:
        rows = pairs[0][1].shape[0]
        row = np.zeros((rows, 6 * N))
        for n, M in pairs:
            row[:, block(n)] += M
        cons.append(row)

    comp = _actuator_compliance(mech)
    act_index = {name: i for i, name in enumerate(pm.actuated_joints)}
    # joints: the relative twist of the two nodes lies in the motion subspace
    for j in record.joints:
        a, b = nodes[f"{j.name}-"], nodes[f"{j.name}+"]
        S = _motion_subspace(geo, j.name)
        P = _complement(S)
        add_constraint([(b, P.T), (a, -P.T)])
        if j.actuated:
            c = comp[act_index[j.name]]
            s = S[:, 0] / np.linalg.norm(S[:, 0])
            if c == 0:
                add_constraint([(b, s[None, :]), (a, -s[None, :])])
            else:
                k = np.outer(s, s) / c
                for n1, s1 in ((a, -1), (b, 1)):
                    for n2, s2 in ((a, -1), (b, 1)):
                        stiff[block(n1), block(n2)] += s1 * s2 * k
        if j.parent == "universe":
            add_constraint([(a, np.eye(6))])  # support
    # bodies: nodes of a body = its joint's "+" node, its children's "-" nodes, its frames
    members: dict[str, list[int]] = {j.name: [nodes[f"{j.name}+"]] for j in record.joints}
    for j in record.joints:
        if j.parent != "universe":
            members[j.parent].append(nodes[f"{j.name}-"])
    for f in record.frames:
        if f.joint == "universe":  # a frame of the base: supported as the base is
            add_constraint([(nodes[f"frame:{f.name}"], np.eye(6))])
        else:
            members[f.joint].append(nodes[f"frame:{f.name}"])
    for name, group in members.items():
        link = geo.links.get(name)
        if link is None:
            ref = group[0]
            for n in group[1:]:
                add_constraint([(n, np.eye(6)), (ref, -transport(pos[n] - pos[ref]))])
            continue
        kind, _, tip_name = link.tip.partition(":")
        tip_node = nodes[f"{tip_name}-"] if kind == "joint" else nodes[f"frame:{tip_name}"]
        root = group[0]
        p_t, R_t, C_tip = geo.beam(link)
        Rb = np.kron(np.eye(2), R_t)
        K_tip = np.linalg.inv(Rb @ C_tip @ Rb.T)  # world axes at the tip
        G = transport(pos[tip_node] - pos[root])
        Ke = np.block([[G.T @ K_tip @ G, -G.T @ K_tip], [-K_tip @ G, K_tip]])
        idx = np.r_[block(root), block(tip_node)]
        stiff[np.ix_(idx, idx)] += Ke
        for n in group[1:]:  # other attachments ride rigidly on the root
            if n != tip_node:
                add_constraint([(n, np.eye(6)), (root, -transport(pos[n] - pos[root]))])
    for c in record.closures:
        n1, n2 = nodes[f"frame:{c.frame1}"], nodes[f"frame:{c.frame2}"]
        if c.kind == "point":
            sel = np.hstack([np.eye(3), np.zeros((3, 3))])
            add_constraint([(n1, sel), (n2, -sel)])
        else:
            add_constraint([(n1, np.eye(6)), (n2, -np.eye(6))])
    Cm = np.vstack(cons)
    plat = nodes[f"frame:{record.platform_frame}"]
    J = np.zeros((6, 6 * N))
    J[:, block(plat)] = np.eye(6)
    C = _condensed_compliance(Cm, J, stiff, 6 * N, f"{mech.name} (MSA)")
    return (C + C.T) / 2


@dataclass
class StiffnessReport:
    """Principal stiffnesses (translational [N/m], rotational [N m/rad]) and their
    directions (unit world vectors, one per column); inf where rigid.

    Only what the task kind means: for a planar task the in-plane translations (x, y) and
    the rotation about z (a planar model says nothing out of its plane); for a point task
    the point's translations (its frame's rotation is free, not a stiffness); for
    translation and orientation tasks both blocks, the one the task does not describe
    being the stiffness with which the legs hold the platform (``held``)."""
    compliance: np.ndarray  # 6x6, world axes at the platform origin
    translational: np.ndarray  # principal stiffnesses of the translational block [N/m] (inf: rigid)
    rotational: np.ndarray  # [N m/rad]
    translational_directions: np.ndarray  # 3 x (number of translational values)
    rotational_directions: np.ndarray
    held: str | None = None  # "translational" or "rotational": the block the legs hold, not the task


def principal_stiffnesses(C: np.ndarray, task: TaskSpace | None = None, rigid_tol: float = 1e-15) -> StiffnessReport:
    """Eigen-decomposition of the translational and rotational compliance blocks (the
    rows ``task`` reports, ``TaskKind.reported_rows``; every row without a task); a
    principal stiffness is the inverse of a principal compliance (inf where the model is
    rigid, i.e. the compliance is below ``rigid_tol`` relative to the largest)."""
    lin, ang, held = task.spec.reported_rows(task.dim) if task is not None else ([0, 1, 2], [0, 1, 2], None)
    scale = max(np.abs(C).max(), 1e-300)
    out = []
    for rows, offset in ((lin, 0), (ang, 3)):
        idx = [offset + r for r in rows]
        blk = C[np.ix_(idx, idx)]
        lam, vec = np.linalg.eigh((blk + blk.T) / 2)
        k = np.array([1 / v if v > rigid_tol * scale else math.inf for v in lam])
        order = np.argsort(k)
        directions = np.zeros((3, len(rows)))
        directions[rows, :] = vec[:, order]  # world vectors, zero off the reported axes
        out.append((k[order], directions))
    return StiffnessReport(C, out[0][0], out[1][0], out[0][1], out[1][1], held)

"""Elastic-link data of a declaration: which bodies are flexible beams and how.

A declaration's ``elastic_links(p)`` returns ``ElasticLink`` records (a straight beam, a
circular arc, or a given tip compliance matrix between a body's joint and one distal
attachment, with its section and material from ``pardesign.model.beams``); the stiffness
analyses (``pardesign.analysis.stiffness``) turn them into compliances.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from pardesign.model import beams
from pardesign.model import symbolic as sm


@dataclass(frozen=True)
class ElasticLink:
    """A flexible link: the body of ``joint`` between that joint and ``tip`` (a child
    joint ``"joint:NAME"`` or a frame ``"frame:NAME"``)."""

    joint: str
    tip: str
    kind: str  # "straight", "arc" or "matrix"
    section: beams.Section
    material: beams.Material
    radius: float = 0.0  # arc radius [m]
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)  # arc centre (world, fixed) [m]
    # kind "matrix": a given 6x6 tip compliance in the axes of the link's joint frame
    compliance: np.ndarray | None = field(default=None, compare=False)


def transport(arm: np.ndarray) -> np.ndarray:
    """Twist at point b from the (world-aligned) twist at point a, arm = p_b - p_a."""
    G = np.eye(6)
    G[:3, 3:] = -np.asarray(sm.skew(np.asarray(arm, dtype=float)))
    return G


def tip_carries(link: ElasticLink, frame: str, frames: dict, joints: dict) -> bool:
    """Does the link's tip carry ``frame`` in the kinematic tree? ``frames`` and ``joints``
    map names to the declaration's specs (``FrameSpec.joint``, ``JointSpec.parent``)."""
    kind, _, name = link.tip.partition(":")
    if kind == "frame":
        return frame == name
    j = frames[frame].joint
    while j != "universe":
        if j == name:
            return True
        j = joints[j].parent
    return False

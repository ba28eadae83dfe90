"""The checks of an MJCF file and of the import options before and after Pinocchio reads it:
numeric attributes (finite, the right number of values, non-zero directions), the
structure Pinocchio 4.1 would misread, equalities, masses and inertias, the stored
workspace box. Part of the MJCF import (``pardesign.io.mjcf_import``)."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from pardesign.errors import MechanismFileError
from pardesign.io.mjcf_parse import equality_names


@dataclass(frozen=True)
class PlacementParameter:
    """A design parameter of an imported mechanism that moves one placement.

    ``targets``: joints (their placements in their parents at q = 0) or sites (their
    placements in their bodies), moved together (the same length of three legs). ``kind``: ``length`` (the translation's length [m]; default its length in
    the file) or ``offset`` (a displacement [m] along ``axis``, in the parent frame, from
    the file's placement; default 0)."""

    name: str
    targets: tuple[str, ...]
    kind: str
    lower: float
    upper: float
    axis: tuple[float, float, float] | None = None
    doc: str = ""


NUMERIC_ATTRIBUTES = {"pos", "quat", "axis", "euler", "axisangle", "xyaxes", "zaxis", "range", "ref", "mass",
                      "diaginertia", "fullinertia", "anchor", "relpose", "size", "fromto", "boundmass", "boundinertia"}
"""MJCF attributes that hold numbers: checked finite before Pinocchio's parser reads them."""
VALUE_COUNTS = {"pos": 3, "quat": 4, "axis": 3, "euler": 3, "axisangle": 4, "xyaxes": 6, "zaxis": 3, "range": 2, "ref": 1,
                "mass": 1, "boundmass": 1, "boundinertia": 1, "diaginertia": 3, "fullinertia": 6, "anchor": 3, "relpose": 7, "fromto": 6}
"""How many numbers each attribute holds: Pinocchio 4.1 reads a short one past its end
(``pos="-0.1 0"`` gave z = 2e243) and drops the extra ones of a long one."""
NON_ZERO_VECTORS = ("axis", "quat", "zaxis")
"""Directions that mean nothing at zero length (MuJoCo refuses them; Pinocchio reads them)."""


def checked_options(actuated: Any, parameters: Any, characteristic_length: Any, actuator_stiffness: Any,
                     workspace: Any) -> tuple[list[str] | None, list[PlacementParameter], float | None, tuple[float, ...],
                                          tuple[tuple[float, float], ...]]:
    """The import options as the types they must be, or a ``MechanismFileError`` naming the bad one."""
    if actuated is not None:
        if isinstance(actuated, str) or not all(isinstance(a, str) for a in actuated):
            raise MechanismFileError(f"actuated joints {actuated!r} must be a list of joint names")
        actuated = list(actuated)
    if isinstance(parameters, (str, bytes)) or not hasattr(parameters, "__iter__"):
        raise MechanismFileError(f"design parameters {parameters!r} must be a list of PlacementParameter")
    parameters = list(parameters)
    for prm in parameters:
        if not isinstance(prm, PlacementParameter):
            raise MechanismFileError(f"design parameter {prm!r} must be a PlacementParameter")
        if not isinstance(prm.name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", prm.name):
            raise MechanismFileError(f"design parameter name {prm.name!r} must be an identifier (letters, digits, _)")
        if isinstance(prm.targets, str) or not hasattr(prm.targets, "__iter__") or \
                not all(isinstance(t, str) for t in prm.targets):
            raise MechanismFileError(f"design parameter {prm.name}: targets {prm.targets!r} must be a list of joint or site names")
        for bound in (prm.lower, prm.upper):
            if isinstance(bound, bool) or not isinstance(bound, (int, float)) or not math.isfinite(bound):
                raise MechanismFileError(f"design parameter {prm.name}: bound {bound!r} must be a finite number [m]")
        if prm.kind == "length" and prm.axis is not None:
            raise MechanismFileError(f"design parameter {prm.name}: a length parameter takes no axis")
    if characteristic_length is not None:
        if isinstance(characteristic_length, bool) or not isinstance(characteristic_length, (int, float)) or \
                not (math.isfinite(characteristic_length) and characteristic_length > 0):
            raise MechanismFileError(f"characteristic length {characteristic_length!r} must be a positive number [m]")
    if isinstance(actuator_stiffness, (str, bytes)) or not all(
            isinstance(k, (int, float)) and not isinstance(k, bool) and k > 0 for k in actuator_stiffness):
        raise MechanismFileError(f"actuator stiffness {actuator_stiffness!r} must be positive numbers [N/m or N m/rad]")
    boxes = []
    for item in workspace:
        try:
            lo, hi = (float(v) for v in item)
        except (TypeError, ValueError):
            raise MechanismFileError(f"workspace range {item!r} must be (low, high)") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi and max(abs(lo), abs(hi)) <= MAX_WORKSPACE):
            raise MechanismFileError(f"workspace range {item!r} must be finite with low < high, inside +-{MAX_WORKSPACE:g} "
                                     "[m or rad]")
        boxes.append((lo, hi))
    return actuated, parameters, characteristic_length, tuple(float(k) for k in actuator_stiffness), tuple(boxes)


def refuse_doctype(data: bytes, path: Path) -> None:
    """A document type declaration (``DOCTYPE``, ``ENTITY``) is refused: an entity is
    expanded by Python's XML reader but read raw by Pinocchio's and MuJoCo's, so the file
    would mean two things."""
    for word in (b"<!DOCTYPE", b"<!ENTITY"):
        if word.lower() in data.lower():
            raise MechanismFileError(f"{path}: the file has a {word[2:].decode()} declaration; model files are read "
                                     "without document types or entities (write the values in place)")


def check_structure(root: ET.Element, path: Path) -> None:
    """What Pinocchio 4.1's parser would drop without a word: every body tree but the
    first under ``<worldbody>``, and included files (parsed relative to an unknown place)."""
    if root.find(".//include") is not None:
        raise MechanismFileError(f"{path}: <include> is not supported; write the included file's elements into this one")
    for element in root.iter():
        for attr in NUMERIC_ATTRIBUTES & set(element.attrib):
            try:
                values = [float(v) for v in element.attrib[attr].split()]
            except ValueError:
                values = [math.nan]
            name = element.get("name")
            where = f"{path}: <{element.tag}{f' name={name!r}' if name else ''}> {attr}={element.attrib[attr][:40]!r}"
            if not values or not all(math.isfinite(v) for v in values):
                # Pinocchio 4.1 reads such a token as uninitialised memory (e.g. pos="nan 0 0" -> 2e243)
                raise MechanismFileError(f"{where} must be finite numbers")
            expected = VALUE_COUNTS.get(attr)
            if expected is not None and len(values) != expected:
                raise MechanismFileError(f"{where} holds {len(values)} numbers; it takes {expected}")
            if attr in NON_ZERO_VECTORS and math.sqrt(sum(v * v for v in values)) < 1e-12:
                raise MechanismFileError(f"{where} has zero length: it gives no direction")
            if attr in ("mass", "boundmass", "boundinertia") and values[0] < 0:
                raise MechanismFileError(f"{where}: a mass is not negative [kg]")
            if attr in ("mass", "diaginertia", "fullinertia", "boundmass", "boundinertia") and \
                    max(abs(v) for v in values) > MAX_MASS_OR_INERTIA:
                raise MechanismFileError(f"{where}: at most {MAX_MASS_OR_INERTIA:g} [kg or kg m^2] (beyond, the dynamics overflow)")
            if attr in ("diaginertia", "fullinertia") and not inertia_is_physical(values):
                raise MechanismFileError(f"{where} is not an inertia: its matrix must be positive semi-definite and "
                                         "its principal moments obey the triangle inequality")
    world = root.find("worldbody")
    trees = [b.get("name", "?") for b in (world.findall("body") if world is not None else [])]
    if len(trees) > 1:
        raise MechanismFileError(f"{path}: <worldbody> holds {len(trees)} body trees ({', '.join(trees)}); hang every body from "
                                 "one top-level body (Pinocchio 4.1's parser reads only the first tree)")


MAX_WORKSPACE = 1e3
"""Largest magnitude of a workspace bound [m or rad] a file or an import option gives (a box
of +-1e300 would overflow the grid's cell volumes)."""
MAX_MASS_OR_INERTIA = 1e9
"""Largest mass [kg] or inertia entry [kg m^2] read from a file."""


def inertia_is_physical(values: Sequence[float]) -> bool:
    """``diaginertia`` (3) or ``fullinertia`` (6: ixx iyy izz ixy ixz iyz) of a rigid body:
    positive semi-definite with principal moments obeying the triangle inequality (to
    rounding), as MuJoCo checks."""
    if len(values) == 3:
        d = np.array(values, dtype=float)
    else:
        ixx, iyy, izz, ixy, ixz, iyz = values
        d = np.linalg.eigvalsh(np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]], dtype=float))
    tol = 1e-9 * max(float(np.abs(d).max()), 1e-300)
    return bool(np.all(d >= -tol) and all(d[i] + d[(i + 1) % 3] >= d[(i + 2) % 3] - tol for i in range(3)))


def check_equalities(root: ET.Element, path: Path, points: Any, welds: Any) -> None:
    """Every ``connect`` and ``weld`` of the file became a constraint, and there is one."""
    for tag, models in (("connect", points), ("weld", welds)):
        written = len(equality_names(root, tag))
        if written != len(models):
            raise MechanismFileError(f"{path}: the file has {written} <{tag}> equalities but Pinocchio's parser kept "
                                     f"{len(models)}; give every equality its own name")
    if not len(points) + len(welds):
        raise MechanismFileError(f"{path}: the file has no loop closure (<connect> or <weld> equality): not a closed chain")


def stored_workspace(meta: dict[str, str], path: Path) -> tuple[tuple[float, float], ...]:
    """The prescribed workspace written by ``export`` (JSON list of (low, high)), if any."""
    if not meta.get("workspace"):
        return ()
    try:
        box = json.loads(meta["workspace"])
        pairs = tuple((float(lo), float(hi)) for lo, hi in box)
    except (json.JSONDecodeError, TypeError, ValueError):
        raise MechanismFileError(f"{path}: metadata pardesign.workspace is not a list of (low, high) pairs") from None
    for lo, hi in pairs:
        if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo and max(abs(lo), abs(hi)) <= MAX_WORKSPACE):
            raise MechanismFileError(f"{path}: metadata pardesign.workspace range [{lo:g}, {hi:g}] must be finite with high > low, "
                                     f"inside +-{MAX_WORKSPACE:g} [m or rad]")
    return pairs


MAX_MJCF_BYTES = 16 * 1024 * 1024
"""Largest MJCF file read [bytes] (meshes are separate files and never read)."""

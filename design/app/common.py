"""What the command modules share: the argument parser class, parsing of design values,
poses, workspace boxes and counts, the registry look-up, and printing a result."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from pardesign import mechanisms
from pardesign.errors import PoseError, UsageError
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism
from pardesign.io.documents import dumps


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (``UsageError``), no usage block."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def mechanism_help() -> str:
    return f"one of: {', '.join(mechanisms.names())}"


def add_mechanism_arguments(p: argparse.ArgumentParser, pose: bool = True) -> None:
    """The arguments of a command that works on one mechanism at one design (and pose)."""
    p.add_argument("mechanism", help=mechanism_help())
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    if pose:
        p.add_argument("--pose", metavar="V1,V2,...", help="task coordinates (default: home pose)")


def declaration(name: str) -> MechanismDeclaration:
    """The registered declaration ``name`` (an ``UnknownMechanismError`` naming the allowed)."""
    return mechanisms.get(name)


def parse_sets(items: Sequence[str] | None) -> dict[str, str]:
    """``--set NAME=VALUE`` items as a dict (values checked later against the bounds)."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set {item!r} must be NAME=VALUE")
        k, v = item.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def parse_numbers(text: str, what: str) -> list[float]:
    try:
        return [float(t) for t in text.split(",") if t.strip() != ""]
    except ValueError:
        raise PoseError(f"{what} {text!r} must be comma-separated numbers") from None


def mechanism_at(args: argparse.Namespace) -> Mechanism:
    """The mechanism named by ``args.mechanism`` at the design of ``args.set``."""
    return Mechanism(declaration(args.mechanism), parse_sets(args.set))


def pose_of(mech: Mechanism, pose: str | None) -> np.ndarray:
    """``--pose`` as task coordinates (default: the home pose)."""
    return mech.home_pose() if pose is None else mech.check_pose(parse_numbers(pose, "--pose"))


def finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def matrix(A: np.ndarray | None) -> list[list[float]] | None:
    return None if A is None else [[float(v) for v in row] for row in A]


def task_bounds(decl: MechanismDeclaration, items: Sequence[str] | None) -> list[tuple[float, float]] | None:
    """``--workspace COORD=LO:HI`` items over the prescribed workspace (None: all prescribed)."""
    if not items:
        return None
    bounds = dict(zip(decl.task.names, decl.prescribed_workspace))
    for item in items:
        name, _, rng = item.partition("=")
        name = name.strip()
        if name not in decl.task.names:
            raise UsageError(f"--workspace {item!r}: unknown task coordinate {name!r}; allowed: {', '.join(decl.task.names)}")
        if rng.count(":") != 1:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        values = parse_numbers(rng.replace(":", ","), f"--workspace {name}")
        if len(values) != 2:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        bounds[name] = (values[0], values[1])
    return [bounds[n] for n in decl.task.names]


def parse_counts(text: str | None, default: int) -> int | list[int]:
    """``--counts N[,N...]``: grid cells per task coordinate."""
    if text is None:
        return default
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise UsageError(f"--counts {text!r} must be integers separated by commas") from None
    if min(values) < 1 or max(values) > 2000:
        raise UsageError(f"--counts {text!r}: each count must be in 1..2000")
    return values[0] if len(values) == 1 else values


def output_directory(text: str) -> Path:
    """``--out DIR``: an existing directory or a path where one can be made."""
    out = Path(text)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {text!r} is not a directory")
    return out


def emit(result: Any, as_json: bool, printer: Callable[[Any], None]) -> int:
    """Print a command's result as one JSON document or as text."""
    if as_json:
        print(dumps(result), end="")
    else:
        printer(result)
    return 0

"""What the command modules share: the argument parser (``pardesign.app.parser``), parsing of design values,
poses, workspace boxes and counts, the registry look-up, and printing a result."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from pardesign import mechanisms
from pardesign.analysis.workspace import MAX_POSES  # one bound for the API and the command line
from pardesign.errors import PoseError, UsageError
from pardesign.model.declaration import MechanismDeclaration
from pardesign.model.mechanism import Mechanism
from pardesign.io.documents import dumps


def share(text: str) -> float:
    """An argparse type: a number in 0..1 (a share of the workspace)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number; give a share of the workspace in 0..1") from None
    if not 0.0 <= v <= 1.0:  # NaN fails too
        raise argparse.ArgumentTypeError(f"{text!r} must be a share of the workspace in 0..1")
    return v


def non_negative_int(text: str) -> int:
    """An argparse type: an integer >= 0 (a random seed)."""
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} must be a non-negative integer") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"{text!r} must be a non-negative integer")
    return v


def mechanism_help() -> str:
    return (f"one of: {', '.join(mechanisms.names())}; or an MJCF file FILE.xml, or a URDF file FILE.urdf with its "
            "closures (see the import options)")


def add_import_arguments(p: argparse.ArgumentParser) -> None:
    """The options of a mechanism file (``pardesign.io.mjcf_import``, ``pardesign.io.urdf_import``);
    a file written by ``export`` needs none of them."""
    g = p.add_argument_group("file import (when the mechanism is FILE.xml or FILE.urdf)")
    g.add_argument("--closures", metavar="FILE.yaml", help="URDF: the closures file in the Gepetto convention "
                   "(closed_loop, type, name_mot; default: robot.yaml beside the URDF)")
    g.add_argument("--actuated", metavar="J1,J2,...", help="actuated joints (default: the file's actuators, a URDF's name_mot)")
    g.add_argument("--platform", metavar="SITE", help="the site (MJCF) or link/frame (URDF) the task coordinates describe "
                   "(default: platform; a URDF also effector)")
    g.add_argument("--plane", choices=("xy", "yz", "zx"), help="point and planar tasks: the plane of the file's axes the "
                   "coordinates lie in (default: found from a planar mechanism's joint axes)")
    g.add_argument("--task-frame", metavar="SITE", help="express the task in a site or link fixed to the base (its axes "
                   "and origin) instead of the file's world")
    g.add_argument("--home-key", metavar="NAME", help="MJCF: close the file's <keyframe> NAME instead of its qpos0")
    g.add_argument("--home-q", metavar="JOINT=VALUE,...", help="joint values [rad or m] replacing the file's before its "
                   "configuration is closed (a file stored unassembled, or another assembly mode)")
    g.add_argument("--task", metavar="KIND", help="orientation (roll, pitch, yaw from home), translation or point "
                   "(x, y, z), planar (x, y, phi), pose (x, y, z, then roll, pitch, yaw from home)")
    g.add_argument("--like", metavar="MECH", help="use a registered mechanism's task coordinates, workspace and "
                   "actuator stiffnesses")
    g.add_argument("--length", action="append", metavar="NAME=TARGET[+TARGET...]:LO:HI",
                   help="design parameter [m]: the length of joint or site placements; repeatable")
    g.add_argument("--offset", action="append", metavar="NAME=TARGET[+TARGET...]:X,Y,Z:LO:HI",
                   help="design parameter [m]: a displacement of placements along a direction (parent frame); repeatable")
    g.add_argument("--box", action="append", metavar="COORD=LO:HI",
                   help="the prescribed workspace, one range per task coordinate (maps, sweeps, optimization)")


def _placement_parameters(args: argparse.Namespace) -> list[Any]:
    from pardesign.io.mjcf_import import PlacementParameter

    out = []
    for flag, kind in (("--length", "length"), ("--offset", "offset")):
        for item in getattr(args, flag[2:], None) or []:
            form = "NAME=TARGET[+TARGET...]:LO:HI" if kind == "length" else "NAME=TARGET[+TARGET...]:X,Y,Z:LO:HI"
            name, sep, rest = item.partition("=")
            parts = rest.rsplit(":", 2 if kind == "length" else 3)  # targets first: they may hold a colon
            if not sep or not name.strip() or len(parts) != (3 if kind == "length" else 4) or not parts[0].strip():
                raise UsageError(f"{flag} {item!r} must be {form}")
            lo, hi = parse_numbers(f"{parts[-2]},{parts[-1]}", f"{flag} {name.strip()} bounds")
            axis = tuple(parse_numbers(parts[1], f"{flag} {name.strip()} direction")) if kind == "offset" else None
            if axis is not None and len(axis) != 3:
                raise UsageError(f"{flag} {item!r}: the direction must be three numbers X,Y,Z")
            targets = tuple(t.strip() for t in parts[0].split("+"))
            if any(":" in t or not t for t in targets):
                raise UsageError(f"{flag} {item!r} must be {form}")
            out.append(PlacementParameter(name.strip(), targets, kind, lo, hi, axis))
    return out


def index_help(what: str) -> str:
    """Help text naming every index and alias (``--index``, ``--objective``)."""
    from pardesign.analysis.indices import ALIASES, LOCAL_INDICES

    aliases = ", ".join(f"{a} = {c}" for a, c in ALIASES.items())
    return f"{what}; one of: {', '.join(LOCAL_INDICES)} (aliases {aliases})"


def trajectory_help() -> str:
    """Help text naming the built-in trajectories and their mechanisms."""
    from pardesign.analysis.trajectories import BUILTIN

    return ("a built-in trajectory (" + ", ".join(f"{n} for {m}" for n, (m, _) in BUILTIN.items())
            + ") or a CSV file 't,<task names>'")


def add_mechanism_argument(p: argparse.ArgumentParser) -> None:
    """The mechanism a command works on: a registered name or an MJCF file, with the
    file's import options."""
    p.add_argument("mechanism", help=mechanism_help())
    add_import_arguments(p)


def add_mechanism_arguments(p: argparse.ArgumentParser, pose: bool = True) -> None:
    """The arguments of a command that works on one mechanism at one design (and pose)."""
    add_mechanism_argument(p)
    p.add_argument("--set", action="append", metavar="NAME=VALUE", help="design parameter (SI units); repeatable")
    if pose:
        p.add_argument("--pose", metavar="V1,V2,...", help="task coordinates (default: home pose)")
        p.add_argument("--rotvec", metavar="X,Y,Z", help="platform rotation vector [rad], instead of --pose (orientation mechanisms; pose mechanisms: "
                       "the centre stays at home's)")


def declaration(args: argparse.Namespace) -> MechanismDeclaration:
    """The declaration ``args.mechanism`` names: a registered one (an ``UnknownMechanismError``
    naming the allowed), or an MJCF file read with the import options."""
    from pardesign.io.mjcf_import import from_mjcf, is_mjcf_path
    from pardesign.io.urdf_import import from_urdf, is_urdf_path

    name = args.mechanism
    flags = ("actuated", "platform", "task", "like", "length", "offset", "box", "closures", "plane", "task_frame", "home_q",
             "home_key")
    if not is_mjcf_path(name) and not is_urdf_path(name):
        used = [f"--{k.replace('_', '-')}" for k in flags if getattr(args, k, None)]
        if used:
            raise UsageError(f"{', '.join(used)}: import options apply to a mechanism file (FILE.xml, FILE.urdf), not to "
                             f"the registered {name}")
        return mechanisms.get(name)
    actuated = getattr(args, "actuated", None)
    if actuated is not None and (not actuated.strip() or any(not a.strip() for a in actuated.split(","))):
        raise UsageError(f"--actuated {actuated!r} must be comma-separated joint names, none empty")
    options: dict[str, Any] = dict(actuated=[a.strip() for a in actuated.split(",")] if actuated else None,
                   platform=getattr(args, "platform", None), task=getattr(args, "task", None),
                   parameters=_placement_parameters(args), plane=getattr(args, "plane", None),
                   task_frame=getattr(args, "task_frame", None), home_q=_home_values(getattr(args, "home_q", None)))
    if is_urdf_path(name):
        if getattr(args, "like", None) or getattr(args, "home_key", None):
            raise UsageError("--like and --home-key apply to an MJCF file; a URDF names its task (--task) and its home "
                             "(--home-q)")
        options["closures"] = getattr(args, "closures", None)
        reader: Callable[..., MechanismDeclaration] = from_urdf
    else:
        if getattr(args, "closures", None):
            raise UsageError("--closures applies to a URDF file; an MJCF file holds its closures (connect, weld)")
        options["like"] = getattr(args, "like", None)
        options["home_key"] = getattr(args, "home_key", None)
        reader = from_mjcf
    decl = reader(name, **options)
    boxes = getattr(args, "box", None)
    if not boxes:
        return decl
    ranges: dict[str, tuple[float, float]] = {}
    for item in boxes:
        coord, sep, rest = item.partition("=")
        if not sep or coord.strip() not in decl.task.names or coord.strip() in ranges:
            raise UsageError(f"--box {item!r} must be COORD=LO:HI, once per task coordinate ({', '.join(decl.task.names)})")
        lo_hi = rest.split(":")
        if len(lo_hi) != 2:
            raise UsageError(f"--box {item!r} must be COORD=LO:HI")
        lo, hi = parse_numbers(",".join(lo_hi), f"--box {coord.strip()}")
        ranges[coord.strip()] = (lo, hi)
    missing = [c for c in decl.task.names if c not in ranges]
    if missing:
        raise UsageError(f"--box gives no range for {', '.join(missing)}: give one per task coordinate")
    return reader(name, workspace=[ranges[c] for c in decl.task.names], **options)


def _home_values(text: str | None) -> dict[str, float] | None:
    """``--home-q JOINT=VALUE,...`` as joint values [rad or m]."""
    if not text:
        return None
    out: dict[str, float] = {}
    for item in text.split(","):
        joint, sep, value = item.partition("=")
        if not sep or not joint.strip() or joint.strip() in out:
            raise UsageError(f"--home-q {text!r} must be JOINT=VALUE,... with each joint once")
        out[joint.strip()] = parse_numbers(value, f"--home-q {joint.strip()}")[0]
    return out


def parse_sets(items: Sequence[str] | None) -> dict[str, str]:
    """``--set NAME=VALUE`` items as a dict (values checked later against the bounds)."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise UsageError(f"--set {item!r} must be NAME=VALUE")
        k, v = item.split("=", 1)
        if k.strip() in out:
            raise UsageError(f"--set {k.strip()} is given twice ({out[k.strip()]} and {v.strip()}); give each parameter once")
        out[k.strip()] = v.strip()
    return out


def parse_numbers(text: str, what: str) -> list[float]:
    """Comma-separated numbers; an empty item (``1,,2``, a trailing comma) is refused, not skipped."""
    items = text.split(",")
    if any(t.strip() == "" for t in items):
        raise PoseError(f"{what} {text!r} has an empty item; give comma-separated numbers")
    try:
        return [float(t) for t in items]
    except ValueError:
        raise PoseError(f"{what} {text!r} must be comma-separated numbers") from None


def mechanism_at(args: argparse.Namespace) -> Mechanism:
    """The mechanism named by ``args.mechanism`` at the design of ``args.set``."""
    return Mechanism(declaration(args), parse_sets(args.set))


def pose_of(mech: Mechanism, pose: str | None, rotvec: str | None = None) -> np.ndarray:
    """``--pose`` (or ``--rotvec``) as task coordinates (default: the home pose)."""
    if pose is not None and rotvec is not None:
        raise UsageError("give either --pose or --rotvec, not both")
    if rotvec is not None:
        return mech.pose_from_rotvec(parse_numbers(rotvec, "--rotvec"))
    return mech.home_pose() if pose is None else mech.check_pose(parse_numbers(pose, "--pose"))


def finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def matrix(A: np.ndarray | None) -> list[list[float]] | None:
    return None if A is None else [[float(v) for v in row] for row in A]


def task_bounds(decl: MechanismDeclaration, items: Sequence[str] | None) -> list[tuple[float, float]] | None:
    """``--workspace COORD=LO:HI`` items over the prescribed workspace (None: all prescribed)."""
    if not items:
        return None
    if getattr(decl, "import_arguments", {}).get("workspace"):
        raise UsageError("--workspace and --box both give the task box: --box sets a file's prescribed workspace, "
                         "--workspace a box for this run; give one of them")
    bounds = dict(zip(decl.task.names, decl.prescribed_workspace))
    given: set[str] = set()
    for item in items:
        name, _, rng = item.partition("=")
        name = name.strip()
        if name not in decl.task.names:
            raise UsageError(f"--workspace {item!r}: unknown task coordinate {name!r}; allowed: {', '.join(decl.task.names)}")
        if name in given:
            raise UsageError(f"--workspace {name} is given twice; give each task coordinate once")
        given.add(name)
        if rng.count(":") != 1:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        values = parse_numbers(rng.replace(":", ","), f"--workspace {name}")
        if len(values) != 2:
            raise UsageError(f"--workspace {item!r} must be COORD=LO:HI")
        bounds[name] = (values[0], values[1])
    missing = [n for n in decl.task.names if n not in bounds]
    if missing:
        raise UsageError(f"--workspace gives no range for {', '.join(missing)} and {decl.name} prescribes none; give one "
                         "per task coordinate")
    return [bounds[n] for n in decl.task.names]


def run_declaration(args: argparse.Namespace) -> MechanismDeclaration:
    """The declaration with this run's task box (``--workspace``) and characteristic
    length (``--characteristic-length``) as its prescribed ones (``optimize``, ``sweep``:
    every worker process sees them). A file is imported again with them."""
    import dataclasses

    decl = declaration(args)
    bounds = task_bounds(decl, getattr(args, "workspace", None))
    length = getattr(args, "characteristic_length", None)
    if bounds is None and length is None:
        return decl
    if length is not None and not (math.isfinite(length) and length > 0):
        raise UsageError(f"--characteristic-length {length!r} must be a positive length [m]")
    for n, (lo, hi) in zip(decl.task.names, bounds or []):
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise UsageError(f"--workspace {n}={lo:g}:{hi:g} must be finite with LO < HI")
    imported = getattr(decl, "import_arguments", None)
    if imported:
        again = dict(imported)
        again.pop("format", None)
        if bounds is not None:
            again["workspace"] = bounds
        if length is not None:
            again["characteristic_length"] = length
        return decl.reader(**again)  # type: ignore[attr-defined]
    return dataclasses.replace(decl, prescribed_workspace=tuple(bounds) if bounds is not None else decl.prescribed_workspace,
                               characteristic_length=length if length is not None else decl.characteristic_length)


MAX_DESIGNS = 1_000_000
"""Most designs in one design map, sweep or optimizer grid."""
MAX_POSE_EVALUATIONS = 10_000_000_000
"""Most designs x poses in one run (days of work at about a microsecond per pose)."""


def default_counts(decl: MechanismDeclaration, per_coordinate: int) -> int:
    """The default cells per task coordinate: ``per_coordinate``, or fewer for a task of
    more than three coordinates, so its grid has at most ``per_coordinate ** 3`` poses
    (the six-coordinate pose task: 6 instead of 40, 4 instead of 20)."""
    dim = decl.task.dim
    return per_coordinate if dim <= 3 else max(2, int(per_coordinate ** (3 / dim) + 1e-9))


COUNTS_HELP = "(default {n}; fewer for tasks of more than 3 coordinates: at most {n}^3 poses)"
"""How a command's ``--counts`` help states ``default_counts``."""


def check_work(decl: MechanismDeclaration, counts: int | Sequence[int], designs: int = 1, what: str = "--counts") -> None:
    """Refuse, before starting, a task grid or a design grid too large to compute."""
    per = [int(counts)] * decl.task.dim if isinstance(counts, (int, np.integer)) else [int(c) for c in counts]
    poses = math.prod(per)
    if poses > MAX_POSES:
        raise UsageError(f"{what} {','.join(map(str, per))}: {poses:,} poses in the task grid of {decl.name}; at most {MAX_POSES:,}")
    if designs > MAX_DESIGNS:
        raise UsageError(f"{designs:,} designs; at most {MAX_DESIGNS:,} in one run (fewer values per --vary)")
    if designs * poses > MAX_POSE_EVALUATIONS:
        raise UsageError(f"{designs:,} designs x {poses:,} poses = {designs * poses:.3g} pose evaluations; at most "
                         f"{MAX_POSE_EVALUATIONS:.0e} in one run (fewer designs or a coarser --counts)")


def check_vary_against_set(vary_names: Sequence[str], sets: dict[str, str]) -> None:
    """A parameter is either varied or fixed, and varied once."""
    seen: set[str] = set()
    for n in vary_names:
        if n in seen:
            raise UsageError(f"--vary {n} is given twice; each design parameter may be varied once")
        seen.add(n)
        if n in sets:
            raise UsageError(f"{n} is both varied (--vary) and fixed (--set {n}={sets[n]}); give one of them")


def parse_counts(text: str | None, default: int) -> int | list[int]:
    """``--counts N[,N...]``: grid cells per task coordinate (``default``: already
    ``default_counts`` of the mechanism)."""
    if text is None:
        return default
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise UsageError(f"--counts {text!r} must be integers separated by commas") from None
    if min(values) < 1 or max(values) > 2000:
        raise UsageError(f"--counts {text!r}: each count must be in 1..2000")
    return values[0] if len(values) == 1 else values


def _writable_directory(directory: Path, flag: str, text: str) -> None:
    """Refuse (before any work) a directory that is missing, not a directory or not
    writable (read-only or immutable): a file is made and removed there to be sure."""
    import tempfile

    if not directory.exists():
        raise UsageError(f"{flag} {text!r}: directory {str(directory)!r} does not exist")
    if not directory.is_dir():
        raise UsageError(f"{flag} {text!r}: {str(directory)!r} is not a directory")
    try:
        with tempfile.NamedTemporaryFile(dir=directory, prefix=".pardesign-probe-"):
            pass
    except OSError as exc:
        raise UsageError(f"{flag} {text!r}: cannot write in {str(directory)!r} ({exc.strerror or exc})") from None


def output_file(text: str, flag: str = "--out", directory_store: bool = False) -> Path:
    """An output file (or a directory store such as ``.zarr`` with ``directory_store``)
    that can be written: its directory exists and is writable, and nothing of the other
    kind stands at its place."""
    out = Path(text)
    if out.exists():
        if directory_store and not out.is_dir():
            raise UsageError(f"{flag} {text!r} is a file; a {out.suffix or 'store'} store is a directory")
        if not directory_store and out.is_dir():
            raise UsageError(f"{flag} {text!r} is a directory; expected a file")
        if directory_store and any(out.iterdir()) and not (out / "zarr.json").is_file() and not (out / ".zgroup").is_file():
            # replacing it would delete whatever the user keeps there
            raise UsageError(f"{flag} {text!r} is a directory that is not a Zarr store; remove it or choose another name")
    _writable_directory(out.parent if str(out.parent) else Path("."), flag, text)
    return out


def output_directory(text: str, flag: str = "--out") -> Path:
    """``--out DIR``: an existing writable directory, or one that can be made in an
    existing writable directory."""
    if not text.strip():
        raise UsageError(f"{flag} '' is empty; give a directory")
    out = Path(text)
    if out.exists():
        if not out.is_dir():
            raise UsageError(f"{flag} {text!r} is not a directory")
        _writable_directory(out, flag, text)
    else:
        _writable_directory(out.parent if str(out.parent) else Path("."), flag, text)
    return out


def emit(result: Any, as_json: bool, printer: Callable[[Any], None]) -> int:
    """Print a command's result as one JSON document or as text."""
    if as_json:
        print(dumps(result), end="")
    else:
        printer(result)
    return 0

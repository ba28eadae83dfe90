"""Command line: ``python optimize.py COMMAND ...`` (installed as ``pardesign``).

A dispatch table of commands, one module each in ``pardesign.app.commands``. Bad input
exits with status 2 and one line on standard error naming the bad value and what is
allowed; no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from pathlib import Path
from types import ModuleType
from typing import Sequence

from pardesign.app import smoke
from pardesign.app.commands import COMMANDS
from pardesign.app.parser import Parser
from pardesign.version import __version__
from pardesign.errors import MechanismError, OutputWriteError, UsageError, did_you_mean


def command_module(name: str) -> ModuleType:
    """The module of command ``name`` (``add_arguments(parser)``, ``run(args) -> exit status``),
    imported when it runs."""
    return importlib.import_module(f"pardesign.app.commands.{COMMANDS[name][0]}")


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The argument parser (named after the launcher): every command of ``COMMANDS`` with
    its help, and the arguments of the one ``argv`` names (the others' modules are not
    imported: ``--help`` and ``list`` start in a fraction of the numerical imports)."""
    launcher = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    prog = "optimize.py" if launcher == "optimize.py" else "pardesign"
    parser = Parser(prog=prog, description="Optimal design of closed-chain (parallel) mechanisms.")
    parser.add_argument("--version", action="version", version=f"pardesign {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    chosen = next((a for a in argv if not a.startswith("-")), None)  # the command: the first positional argument
    if chosen is not None and chosen not in COMMANDS:
        raise UsageError(f"{prog}: unknown command {chosen!r}{did_you_mean(chosen, list(COMMANDS))}; allowed: {', '.join(COMMANDS)}")
    for name, (_, text) in COMMANDS.items():
        command = sub.add_parser(name, help=text)
        if name == chosen:
            command_module(name).add_arguments(command)
    return parser


NUMBER_LIST_OPTIONS = ("--pose", "--rotvec", "--wrench")
"""Options whose value is a comma-separated list of numbers, which may start with a minus."""


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """``--pose -0.1,0.2`` as ``--pose=-0.1,0.2``: argparse would read a value that starts
    with a minus sign as another option."""
    out: list[str] = []
    items = list(argv)
    i = 0
    while i < len(items):
        item = items[i]
        if item in NUMBER_LIST_OPTIONS and i + 1 < len(items) and items[i + 1].startswith("-") and not items[i + 1].startswith("--"):
            out.append(f"{item}={items[i + 1]}")
            i += 2
            continue
        out.append(item)
        i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; the exit status: 2 for bad input, 3 for an output that could
    not be written (disk full, I/O error), each with one line on standard error.

    Warnings raised on the way are held back: after a success each is shown once, as
    one ``warning:`` line; after an error only the error's line is, since a numpy warning about the
    overflow that the error names says nothing more."""
    with warnings.catch_warnings(record=True) as caught:
        status = _run(argv)
    if status == 0:
        shown: set[tuple[str, str]] = set()
        for w in caught:
            key = (w.category.__name__, str(w.message))
            if key not in shown:
                shown.add(key)
                print(f"warning: {w.message}", file=sys.stderr)  # one line, no source location
    return status


def _run(argv: Sequence[str] | None) -> int:
    try:
        items = join_negative_values(sys.argv[1:] if argv is None else argv)
        args = build_parser(items).parse_args(items)
        smoke.announce()
        return int(command_module(args.command).run(args))
    except OutputWriteError as e:
        print(f"error: {e}", file=sys.stderr)
        return 3
    except MechanismError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # output piped into a command that stopped reading
        return 0
    except OSError as e:  # what the project's readers and writers do not wrap: the system's word, in one line
        where = f" ({e.filename})" if getattr(e, "filename", None) else ""
        print(f"error: {e.strerror or e}{where}", file=sys.stderr)
        return 3

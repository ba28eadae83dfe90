"""The shell commands of the README, extracted as a user would copy them.

Three places hold commands: inline code spans that start with a launcher (``python
optimize.py``, ``pardesign``, ``python -m pardesign``) or with a command's name (``sweep
ankle_uprs ...``, the launcher implied), fenced blocks (their lines, joined
over trailing backslashes, comments dropped, ``&&`` chains split) and ``$``-prompted
lines of a fenced block, whose following lines are the output the README promises.
A command with a placeholder (``...``, a capitalised word standing for a name, as in
``check NAME``, or the brackets and bars of a synopsis, ``list [--json]``) is a template,
not a command to run.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAUNCHERS = (("python", "optimize.py"), ("python", "-m", "pardesign"), ("pardesign",))
PLACEHOLDER = re.compile(r"^(\.\.\.|[A-Z][A-Z_]+|FILE.*)$|^\[|\]$|\||NAME|MECH|path/to/")
NO_POSITIONAL = ("reproduce", "bench", "list")
"""Commands that take no positional argument: a span naming one is a command when it gives
an option and its value (``reproduce --only six_dof``); a bare option (``bench --sweep``)
is prose about that option."""


@dataclass
class ReadmeCommand:
    """One command of the README: where it is, its words, and what the README says it prints."""

    line: int  # [-] line of the README where it starts
    text: str  # as written (continuations joined)
    words: list[str]  # shell words after the launcher (``python optimize.py map ...`` -> ``map ...``)
    launcher: tuple[str, ...]  # as written; () for an implied one or a command that is not the project's
    expected_output: list[str] = field(default_factory=list)  # lines shown after a ``$`` prompt
    implied: bool = False  # a span that starts with the command's name

    @property
    def project(self) -> bool:
        """One of the project's commands (not pip or pytest)."""
        return bool(self.launcher) or self.implied

    @property
    def template(self) -> bool:
        return any(PLACEHOLDER.match(w) for w in self.words)

    @property
    def command(self) -> str:
        return self.words[0] if self.words else ""


def _split(text: str, line: int, expected: list[str] | None = None) -> list[ReadmeCommand]:
    """The commands of one shell line (``a && b`` gives two)."""
    out = []
    for part in re.split(r"\s&&\s", text):
        words = shlex.split(part, comments=True)
        if not words:
            continue
        launcher = next((lw for lw in LAUNCHERS if tuple(words[: len(lw)]) == lw), ())
        out.append(ReadmeCommand(line, part.strip(), words[len(launcher):] if launcher else words, launcher,
                                 list(expected or [])))
    return out


def _fenced(body: str, first_line: int) -> list[ReadmeCommand]:
    lines = body.splitlines()
    out: list[ReadmeCommand] = []
    i = 0
    while i < len(lines):
        raw = lines[i].strip()
        start = first_line + i
        if raw.startswith("$ "):  # a prompt: the lines up to the next prompt or blank are its output
            expected = []
            j = i + 1
            while j < len(lines) and lines[j].strip() and not lines[j].strip().startswith("$ "):
                expected.append(lines[j].strip())
                j += 1
            out += _split(raw[2:], start, expected)
            i = j
            continue
        text = raw
        while text.endswith("\\") and i + 1 < len(lines):
            i += 1
            text = text[:-1].rstrip() + " " + lines[i].strip()
        if text and any(text.startswith(" ".join(lw) + " ") for lw in LAUNCHERS) or text.startswith(("pip ", "python -m pytest")):
            out += _split(text, start)
        i += 1
    return out


def _whole_command(words: list[str]) -> bool:
    """A span that starts with a command's name and is a whole command (a positional
    argument after the name, or an option with its value for a command that takes none),
    not prose about an option (``map --numeric``)."""
    if len(words) < 2:
        return False
    return len(words) >= 3 if words[0] in NO_POSITIONAL else not words[1].startswith("-")


def readme_commands(readme: str | None = None, names: tuple[str, ...] | None = None) -> list[ReadmeCommand]:
    """Every shell command of the README, in the order it has them; ``names``: the
    project's command names (default: the command line's) for the spans without a launcher."""
    if names is None:
        from pardesign.app.commands import COMMANDS

        names = tuple(COMMANDS)
    text = (ROOT / "README.md").read_text() if readme is None else readme
    found: list[list[ReadmeCommand]] = []
    fences = list(re.finditer(r"^[ \t]*```(\w*)[ \t]*\n(.*?)^[ \t]*```", text, re.S | re.M))
    for m in fences:
        if m.group(1) in ("", "bash", "sh", "console"):
            found.append(_fenced(m.group(2), text[: m.start(2)].count("\n") + 1))
    # fenced blocks blanked (their line breaks kept): their backticks would pair with the spans'
    prose = re.sub(r"^[ \t]*```\w*[ \t]*\n.*?^[ \t]*```", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S | re.M)
    for m in re.finditer(r"`([^`]+)`", prose):
        span = " ".join(m.group(1).split())  # a span may wrap over lines
        line = prose[: m.start()].count("\n") + 1
        if any(span.startswith(" ".join(lw) + " ") for lw in LAUNCHERS):
            found.append(_split(span, line))
        elif span.split()[0] in names and _whole_command(span.split()):
            found.append([ReadmeCommand(line, span, shlex.split(span), (), implied=True)])
    return sorted((c for group in found for c in group), key=lambda c: c.line)


if __name__ == "__main__":  # a listing for the maintainer: python tests/readme_commands.py
    for c in readme_commands():
        kind = "template" if c.template else ("run" if c.project else "other")
        print(f"{c.line:5d} {kind:8s} {' '.join(c.words)}" + (f"   -> {c.expected_output}" if c.expected_output else ""))

"""Reading the files a user hands in (trajectories, mechanism files, result documents to
compare): regular files of bounded size only, read as bytes.

A FIFO would block the reader forever, a device such as ``/dev/zero`` (or a symbolic
link to one) would grow the read until memory runs out, and a file of gigabytes would
be parsed for minutes before any check. So the file is opened without blocking,
checked to be a regular file on its descriptor (no race between a check and the open),
and read up to its bound; messages name the file and the problem, never its contents.
"""

from __future__ import annotations

import os
import stat
from typing import Callable

from pardesign.errors import MechanismError

MAX_USER_FILE_BYTES = 64 * 1024 * 1024
"""Default bound on a user file [bytes] (64 MiB: a trajectory of about a million rows)."""


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def read_user_file(path: str | os.PathLike, what: str, error: Callable[[str], MechanismError],
                   max_bytes: int = MAX_USER_FILE_BYTES) -> bytes:
    """The bytes of the regular file ``path`` (``what`` names it in messages, e.g.
    "trajectory file"); ``error(message)`` is raised when it is missing, unreadable, not
    a regular file (after following links) or larger than ``max_bytes``."""
    name = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise error(f"cannot read {what} {name!r}: {exc.strerror or exc}") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise error(f"{what} {name!r} is {_kind(info.st_mode)}; give a regular file")
        if info.st_size > max_bytes:
            raise error(f"{what} {name!r} is {info.st_size:,} bytes; at most {max_bytes:,} are read")
        chunks: list[bytes] = []
        total = 0
        while True:  # a file that grows while it is read is cut at the bound, not followed
            block = os.read(fd, min(1 << 20, max_bytes + 1 - total))
            if not block:
                break
            chunks.append(block)
            total += len(block)
            if total > max_bytes:
                raise error(f"{what} {name!r} grew past {max_bytes:,} bytes while it was read")
    except OSError as exc:
        raise error(f"cannot read {what} {name!r}: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    return b"".join(chunks)


def read_user_text(path: str | os.PathLike, what: str, error: Callable[[str], MechanismError],
                   max_bytes: int = MAX_USER_FILE_BYTES, encoding: str = "utf-8") -> str:
    """``read_user_file`` decoded; a file that is not text in ``encoding`` is refused by
    name (its bytes are not shown)."""
    data = read_user_file(path, what, error, max_bytes)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise error(f"{what} {str(path)!r} is not {encoding.upper()} text (byte {exc.start})") from None

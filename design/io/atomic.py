"""Atomic writes: every file or store the project writes goes through here.

A result is written to a temporary name beside its target and renamed over it only when
complete, so a reader (or a user whose run was interrupted) sees either the old file or
the new one, never half of one. The temporary names start with a dot, carry the writer's process id
and end in ``.tmp`` (``.old`` for a directory being swapped out); a failed write removes
its temporary, and the next write of the same target removes those that a killed writer
left (its process is gone).
"""

from __future__ import annotations

import glob
import os
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from pardesign.errors import OutputWriteError


def temporary_sibling(path: Path, tag: str = "tmp") -> Path:
    """A unique hidden name in the directory of ``path`` (same file system: rename is
    atomic), with this process's id in it."""
    return path.with_name(f".{path.name}.{os.getpid()}-{uuid.uuid4().hex[:8]}.{tag}")


def process_alive(pid: int) -> bool:
    """Whether a process of this id runs (another user's counts as running)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process: alive
        return True
    return True


def visible_target(path: Path) -> Path:
    """The file a temporary of ``temporary_sibling`` stands for (``path`` itself if it is
    none): what a message names when writing the temporary fails."""
    name = path.name
    if name.startswith("."):
        stem, dot, tag = name[1:].rpartition(".")
        base, dot2, unique = stem.rpartition(".")
        pid, dash, _ = unique.partition("-")
        if dot and dot2 and dash and pid.isdigit() and tag in ("tmp", "old"):
            return path.with_name(base)
    return path


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove the temporaries of ``path`` left by writers that no longer run; the removed."""
    target = Path(path)
    removed: list[Path] = []
    if not target.parent.is_dir():
        return removed
    for tag in ("tmp", "old"):
        for tmp in target.parent.glob(f".{glob.escape(target.name)}.*-*.{tag}"):
            pid_text = tmp.name[len(target.name) + 2:].split("-", 1)[0]
            if pid_text.isdigit() and not process_alive(int(pid_text)):
                _remove(tmp)
                removed.append(tmp)
    return removed




def _remove(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    elif path.exists() or path.is_symlink():
        path.unlink()


@contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path to write ``path``'s content to (a file or a directory);
    on success it replaces ``path`` (a directory by a swap through a second temporary),
    on an exception it is removed and ``path`` is left as it was."""
    target = Path(path)
    remove_stale_temporaries(target)
    tmp = temporary_sibling(target)
    try:
        try:
            yield tmp
            if target.is_dir() and tmp.is_dir():
                old = temporary_sibling(target, "old")
                os.replace(target, old)
                os.replace(tmp, target)
                _remove(old)
            else:
                os.replace(tmp, target)
        except OSError as exc:  # a full disk, a quota, a file-size limit, a failing device
            shown = visible_target(target)
            raise OutputWriteError(f"cannot write {str(shown)!r}: {exc.strerror or exc}; "
                                   f"{'the previous one is unchanged' if shown.exists() else 'nothing was written'}") from None
    finally:
        _remove(tmp)


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` to ``path`` atomically."""
    target = Path(path)
    with atomic_output(target) as tmp:
        tmp.write_text(text)
    return target


def write_bytes(path: str | os.PathLike, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically."""
    target = Path(path)
    with atomic_output(target) as tmp:
        tmp.write_bytes(data)
    return target

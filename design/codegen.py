"""Compile CasADi functions to native code, with a cache and a fallback.

``compiled(f)`` generates C for ``f``, compiles it with the system C compiler into a
shared library kept in a cache directory (``$PARDESIGN_CACHE``, default
``~/.cache/pardesign``) under the hash of the generated source and the compiler flags,
and loads it with ``casadi.external``. The same source is compiled once per machine; a
library is written to a temporary name and renamed, so concurrent runs never load a
half-written file. With no compiler (or ``PARDESIGN_NO_COMPILE=1``) or a failed build,
the CasADi virtual machine runs ``f`` itself, with a warning for a failed build.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

FLAGS = ("-O3", "-fPIC", "-shared")


def cache_dir() -> Path:
    """Where compiled libraries are kept (``$PARDESIGN_CACHE`` or ``~/.cache/pardesign``)."""
    return Path(os.environ.get("PARDESIGN_CACHE", Path.home() / ".cache" / "pardesign"))


def compiler() -> str | None:
    """The C compiler command (``$CC``, else gcc, cc or clang), or None to use the VM."""
    if os.environ.get("PARDESIGN_NO_COMPILE", "") == "1":
        return None
    return os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc") or shutil.which("clang")


def compiled(f: ca.Function) -> tuple[ca.Function, bool]:
    """``(function, is_native)``: the compiled ``f`` if possible, else ``f`` itself."""
    cc = compiler()
    if cc is None:
        return f, False
    with tempfile.TemporaryDirectory() as tmp:
        name = f.name()
        c_file = Path(tmp) / f"{name}.c"
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        cg.add(f)
        cg.generate(tmp + os.sep)
        source = c_file.read_bytes()
    key = hashlib.sha256(source + " ".join((cc,) + FLAGS).encode()).hexdigest()[:20]
    lib = cache_dir() / f"{name}_{key}.so"
    if not lib.exists():
        lib.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory() as tmp:
            src = Path(tmp) / f"{name}.c"
            src.write_bytes(source)
            partial = lib.with_name(f"{lib.name}.{os.getpid()}.part")
            try:
                run = subprocess.run([*shlex.split(cc), *FLAGS, str(src), "-o", str(partial), "-lm"], capture_output=True, text=True)
                failure = "" if run.returncode == 0 else (run.stderr.strip()[:200] or f"exit status {run.returncode}")
            except OSError as exc:  # CC names no program
                failure = f"cannot run the C compiler {cc!r}: {exc}"
            if failure:
                warnings.warn(f"compiling {name} failed ({failure}); using the CasADi virtual machine", stacklevel=2)
                partial.unlink(missing_ok=True)
                return f, False
            os.replace(partial, lib)  # the compiler wrote partial: renamed whole, as io.atomic does
    return ca.external(f.name(), str(lib)), True

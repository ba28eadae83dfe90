"""Build and load the hand-written C peer of the Agile Eye's GCI (``agile_eye_gci.c``).

An independent peer of the toolkit (no ``pardesign`` import): ``build()`` compiles the C
file with the system compiler into a shared library in a cache directory (keyed by the
source, the compiler and the flags, so a changed file is rebuilt) and returns a callable
``gci(design, points, weights) -> float`` [-]; ``build(share=True)`` returns one giving
``(gci, feasible_share)``; ``variant`` picks the careful or the fast C function. ``design`` is a dict with ``alpha1``, ``alpha2`` [rad] or a
vector whose first two entries are those (the toolkit's parameter vector order);
``points`` is 3 x n (roll, pitch, yaw [rad]), ``weights`` n quadrature weights.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Callable

import numpy as np

SOURCE = Path(__file__).with_name("agile_eye_gci.c")
CFLAGS = ("-std=c99", "-O3", "-march=native", "-fPIC", "-shared")  # the toolkit's own flags (like for like); no -ffast-math
PORTABLE_CFLAGS = tuple(f for f in CFLAGS if f != "-march=native")  # where the compiler refuses -march=native
LIBS = ("-lm",)
COMPILERS = ("cc", "gcc")  # tried in this order ($CC first if set)


class NoCompilerError(RuntimeError):
    """No C compiler on PATH."""


def find_compiler() -> str:
    """The path of the C compiler: $CC, else cc, else gcc; ``NoCompilerError`` if none."""
    for name in ([os.environ["CC"]] if os.environ.get("CC") else []) + list(COMPILERS):
        path = shutil.which(name)
        if path:
            return path
    raise NoCompilerError(f"no C compiler found (looked for $CC, {', '.join(COMPILERS)} on PATH): "
                          "install one (e.g. apt-get install gcc) to build the C peer")


def compile_library(cache_dir: Path | None = None) -> Path:
    """Compile ``SOURCE`` (once per source, compiler and flags) and return the library's path."""
    cc = find_compiler()
    source = SOURCE.read_bytes()
    key = hashlib.sha256(source + repr((cc, CFLAGS, PORTABLE_CFLAGS, LIBS)).encode()).hexdigest()[:16]
    cache_dir = Path(cache_dir or Path(tempfile.gettempdir()) / "agile_eye_peer")
    cache_dir.mkdir(parents=True, exist_ok=True)
    lib = cache_dir / f"agile_eye_gci_{key}.so"
    if lib.exists():
        return lib
    # compiled under a unique name, then renamed: concurrent builds never load a partial file
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=cache_dir)
    os.close(fd)
    try:
        for flags in (CFLAGS, PORTABLE_CFLAGS):
            cmd = [cc, *flags, "-o", tmp, str(SOURCE), *LIBS]
            run = subprocess.run(cmd, capture_output=True, text=True)
            if run.returncode == 0:
                break
        if run.returncode != 0:
            raise RuntimeError(f"compiling the C peer failed ({' '.join(cmd)}):\n{run.stderr}")
        os.replace(tmp, lib)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return lib


def _alphas(design) -> np.ndarray:
    if hasattr(design, "keys"):
        return np.array([design["alpha1"], design["alpha2"]], dtype=float)
    return np.ascontiguousarray(np.asarray(design, dtype=float)[:2])


VARIANTS = {"careful": "agile_eye_gci", "fast": "agile_eye_gci_fast"}
"""The C functions: ``careful`` (Jacobi eigenvalues, atan/cos/sin) and ``fast`` (the
characteristic cubic's closed form, rational cosine and sine of the crank angle)."""


def build(cache_dir: Path | None = None, share: bool = False, variant: str = "fast") -> Callable:
    """The C peer as a Python callable (see the module docstring), ``variant`` one of ``VARIANTS``."""
    lib = ctypes.CDLL(str(compile_library(cache_dir)))
    f = getattr(lib, VARIANTS[variant])
    array = np.ctypeslib.ndpointer(dtype=np.float64, flags="C_CONTIGUOUS")
    f.argtypes = [array, ctypes.c_int, array, array, ctypes.POINTER(ctypes.c_double)]
    f.restype = ctypes.c_double

    def gci(design, points: np.ndarray, weights: np.ndarray):
        pts = np.ascontiguousarray(points, dtype=np.float64)  # no copy for a grid's (3, n) float array
        w = np.ascontiguousarray(weights, dtype=np.float64).ravel()
        if pts.ndim != 2 or pts.shape[0] != 3 or w.size != pts.shape[1]:
            raise ValueError(f"points must be 3 x n and weights n, got {pts.shape} and {w.shape}")
        out = ctypes.c_double()
        value = f(_alphas(design), pts.shape[1], pts, w, ctypes.byref(out))
        return (value, out.value) if share else value

    gci.library = lib  # keeps the library loaded as long as the callable lives
    return gci

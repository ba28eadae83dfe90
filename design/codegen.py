"""Compile CasADi functions to native code, with a cache and a fallback.

``compiled(f)`` generates C for ``f``, compiles it with the system C compiler into a
shared library kept in a cache directory (``$PARDESIGN_CACHE``, default
``~/.cache/pardesign``) under the hash of the generated source, the compiler flags and
the processor, and loads it with ``casadi.external``. Libraries are built for the
processor they run on (``-march=native`` where the compiler takes it: fused multiply-adds
and wider registers, about 10 % on the generic path's index functions), so a cache shared
between machines keeps one library per kind of processor. The same source is compiled once per machine; a
library is written to a temporary name and renamed, so concurrent runs never load a
half-written file. With no compiler (or ``PARDESIGN_NO_COMPILE=1``) or a failed build,
the CasADi virtual machine runs ``f`` itself, with a warning for a failed build.

``BufferedCall(f)`` calls a function on numpy arrays through buffers bound once
(``casadi.FunctionBuffer``): converting a 10,000-pose grid to and from ``DM`` costs
about as much as evaluating a compiled index on it.

``mapped_call`` / ``MappedCall`` evaluate a per-pose function over a grid of any size:
only the function and its map over ``BLOCK`` poses are compiled (``compiled_item``, one
library whatever the grid's size), CasADi's map loops over them in segments of at most
``MAX_CHUNK`` poses, and large calls are split between the cores (``threads``,
``thread_limit``). With ``hoist`` the parts of the per-pose function that depend on the
design alone are computed once per call (``HoistedCall``): fewer operations per pose,
and much less C to compile on the generic path. ``BackgroundBuild`` starts a build on a
thread of its own, so that two C compilers run at once.
"""

from __future__ import annotations

import contextlib
import functools
import glob
import hashlib
import os
import platform
import shlex
import shutil
import stat
import subprocess
import tempfile
import threading
import warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Iterator, Sequence

import casadi as ca
import numpy as np

FLAGS = ("-O3", "-fPIC", "-shared")
NATIVE = ("-march=native",)
"""Added to ``FLAGS`` when the compiler accepts them (``target_flags``)."""


@functools.lru_cache(maxsize=8)
def target_flags(cc: str) -> tuple[str, ...]:
    """``NATIVE`` if ``cc`` compiles a trivial program with them, else nothing."""
    try:
        run = subprocess.run([*shlex.split(cc), *NATIVE, "-x", "c", "-c", "-o", os.devnull, "-"],
                             input="int f(void) { return 0; }\n", capture_output=True, text=True, timeout=60)
    except (OSError, ValueError, subprocess.TimeoutExpired):
        return ()
    return NATIVE if run.returncode == 0 else ()


@functools.lru_cache(maxsize=1)
def processor_identity() -> str:
    """The processor's model and instruction-set features (Linux: ``/proc/cpuinfo``), or
    what ``platform`` knows: part of a library's cache key, as ``-march=native`` code may
    not run on another processor."""
    try:
        lines = Path("/proc/cpuinfo").read_text(errors="replace").splitlines()
    except OSError:
        lines = []
    keys = ("model name", "flags", "features", "cpu implementer", "cpu part")
    seen = {}
    for line in lines:
        key, _, value = line.partition(":")
        key = key.strip().lower()
        if key in keys and key not in seen:
            seen[key] = value.strip()
    return "|".join([platform.machine(), platform.processor()] + [seen[k] for k in keys if k in seen])


def cache_dir() -> Path:
    """Where compiled libraries are kept (``$PARDESIGN_CACHE`` or ``~/.cache/pardesign``)."""
    return Path(os.environ.get("PARDESIGN_CACHE", Path.home() / ".cache" / "pardesign"))


def compiler() -> str | None:
    """The C compiler command (``$CC``, else gcc, cc or clang), or None to use the VM."""
    if os.environ.get("PARDESIGN_NO_COMPILE", "") == "1":
        return None
    return os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc") or shutil.which("clang")


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def unsafe_reason(path: Path) -> str:
    """Why code at ``path`` (the cache directory or a file in it) must not be trusted, or
    '': a loaded library runs as this user's code, so whoever may write it, or its
    checksum beside it, may run code as this user. Owned by another user, or writable by
    group or others, is refused (POSIX; elsewhere nothing is checked)."""
    if not hasattr(os, "geteuid"):
        return ""
    try:
        info = path.lstat()
    except FileNotFoundError:
        return ""
    except OSError as exc:
        return f"cannot inspect it ({exc.strerror or exc})"
    if info.st_uid != os.geteuid():
        return f"it belongs to user id {info.st_uid}, not to this user ({os.geteuid()})"
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"it is writable by {'others' if info.st_mode & stat.S_IWOTH else 'its group'} (mode {stat.S_IMODE(info.st_mode):04o})"
    return ""


def _valid(lib: Path) -> bool:
    """A cached library is loaded only if it is a file whose SHA-256 is the one recorded
    beside it when it was built (a truncated, replaced or damaged file could crash the
    process on loading, e.g. with a bus error)."""
    record = lib.with_name(lib.name + ".sha256")
    try:
        return (lib.is_file() and not lib.is_symlink() and not unsafe_reason(lib) and not unsafe_reason(record)
                and record.read_text().strip() == _digest(lib))
    except OSError:
        return False


def _discard(lib: Path) -> None:
    """Remove a cache entry that failed validation (a file or a directory in its place)."""
    for entry in (lib, lib.with_name(lib.name + ".sha256")):
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)


def _build(name: str, source: bytes, cc: str, lib: Path) -> str:
    """Compile ``source`` into ``lib`` with its checksum beside it; the failure or ''."""
    try:
        return _build_into(name, source, cc, lib)
    except OSError as exc:  # a full disk or a read-only cache: the caller falls back to the virtual machine
        for part in lib.parent.glob(f"{glob.escape(lib.name)}*.{os.getpid()}.part"):
            part.unlink(missing_ok=True)
        return f"cannot write the compiled library beside {str(lib)!r}: {exc.strerror or exc}"


def _build_into(name: str, source: bytes, cc: str, lib: Path) -> str:
    with tempfile.TemporaryDirectory() as tmp:
        src = Path(tmp) / f"{name}.c"
        src.write_bytes(source)
        partial = lib.with_name(f"{lib.name}.{os.getpid()}.part")
        try:
            run = subprocess.run([*shlex.split(cc), *FLAGS, *target_flags(cc), str(src), "-o", str(partial), "-lm"],
                                 capture_output=True, text=True)
            failure = "" if run.returncode == 0 else (run.stderr.strip()[:200] or f"exit status {run.returncode}")
        except (OSError, ValueError) as exc:  # CC names no program, or cannot be split
            failure = f"cannot run the C compiler {cc!r}: {exc}"
        if failure:
            partial.unlink(missing_ok=True)
            return failure
        os.chmod(partial, 0o700)  # private whatever the umask: others' write access would fail unsafe_reason
        record = lib.with_name(f"{lib.name}.sha256.{os.getpid()}.part")
        record.write_text(_digest(partial))
        os.chmod(record, 0o600)
        os.replace(record, lib.with_name(lib.name + ".sha256"))  # the checksum first: a library is never without one
        os.replace(partial, lib)  # the compiler wrote partial: renamed whole, as io.atomic does
    return ""


def compiled(f: ca.Function) -> tuple[ca.Function, bool]:
    """``(function, is_native)``: the compiled ``f`` if possible, else ``f`` itself (with
    a warning when a build or the cache fails)."""
    functions, native = compiled_together([f])
    return functions[0], native


def compiled_together(functions: Sequence[ca.Function]) -> tuple[list[ca.Function], bool]:
    """``functions`` compiled into one library (a function and a map of it share the
    function's code), named after the first; or the functions themselves, as ``compiled``."""
    functions = list(functions)
    cc = compiler()
    if cc is None:
        return functions, False
    name = functions[0].name()
    directory = cache_dir()
    try:
        directory.mkdir(mode=0o700, parents=True, exist_ok=True)
    except OSError as exc:  # PARDESIGN_CACHE names a file, or cannot be made
        warnings.warn(f"the compiled-code cache {str(directory)!r} is not a usable directory ({exc.strerror or exc}); "
                      "using the CasADi virtual machine (set PARDESIGN_CACHE to a directory)", stacklevel=3)
        return functions, False
    unsafe = unsafe_reason(directory)
    if unsafe:  # a library planted there would run as this user's code
        warnings.warn(f"the compiled-code cache {str(directory)!r} is not private: {unsafe}; using the CasADi virtual "
                      "machine (make it yours and not writable by others, e.g. chmod go-w, or set PARDESIGN_CACHE)",
                      stacklevel=3)
        return functions, False
    with tempfile.TemporaryDirectory() as tmp:
        c_file = Path(tmp) / f"{name}.c"
        cg = ca.CodeGenerator(f"{name}.c", {"with_header": False})
        for f in functions:
            cg.add(f)
        cg.generate(tmp + os.sep)
        source = c_file.read_bytes()
    key = hashlib.sha256(source + " ".join((cc,) + FLAGS + target_flags(cc) + (processor_identity(),)).encode()).hexdigest()[:20]
    lib = directory / f"{name}_{key}.so"
    for attempt in range(2):
        if not _valid(lib):
            _discard(lib)  # damaged or foreign: rebuilt
            failure = _build(name, source, cc, lib)
            if failure:
                warnings.warn(f"compiling {name} failed ({failure}); using the CasADi virtual machine", stacklevel=3)
                return functions, False
        try:
            return [ca.external(f.name(), str(lib)) for f in functions], True
        except RuntimeError as exc:  # a valid file that still does not load: rebuild once
            _discard(lib)
            if attempt:
                warnings.warn(f"loading the compiled {name} failed ({str(exc).splitlines()[0][:200]}); using the CasADi virtual machine",
                              stacklevel=3)
    return functions, False


def mapped_call(per_item: ca.Function, name: str, size: int, shared_inputs: Sequence[int], summed_outputs: Sequence[int] = (),
                native: bool = True, hoist: int | None = None) -> tuple["MappedCall | HoistedCall", bool]:
    """``per_item`` evaluated at ``size`` items (a grid's poses, a trajectory's samples) in
    one call (``MappedCall``: its ``shared_inputs`` the same for every item, e.g. the
    design; its ``summed_outputs`` added over the items), compiled when ``native`` (else
    CasADi's virtual machine); and whether it runs compiled. What is compiled does not
    depend on ``size`` (``compiled_item``), so every size shares one library. ``hoist``:
    a shared input (the design) whose parts of the graph that depend on it alone are
    computed once per call, not at every item (``HoistedCall``)."""
    parametric = None
    if hoist is not None and per_item.is_a("SXFunction"):
        per_item, parametric = _hoisted(per_item, hoist)
        if parametric is not None:
            shared_inputs = list(shared_inputs) + [per_item.n_in() - 1]
    function, block, is_native = compiled_item(per_item, shared_inputs, summed_outputs) if native else (per_item, None, False)
    mapped = MappedCall(function, name, size, shared_inputs, summed_outputs, cost=instructions(per_item), block=block)
    if parametric is None:
        return mapped, is_native
    assert hoist is not None
    return HoistedCall(mapped, BufferedCall(parametric), hoist), is_native


def _hoisted(per_item: ca.Function, shared: int) -> tuple[ca.Function, "ca.Function | None"]:
    """``(item, parametric)``: ``per_item`` with its subexpressions that depend on input
    ``shared`` alone (CasADi's ``extract_parametric``: a design's geometry, its sines and
    cosines) as a new last input, and ``parametric``, that input from ``shared``; or
    ``(per_item, None)`` when there are none. The item keeps ``shared`` as an input (parts
    may still use it) and computes the same expressions: the results are unchanged."""
    inputs = per_item.sx_in()
    outputs = per_item.call(inputs)
    whole = ca.vertcat(*[ca.vec(o) for o in outputs])
    expressions, symbols, values = ca.extract_parametric(whole, inputs[shared])
    if not symbols:
        return per_item, None
    v, v_expr = ca.vertcat(*symbols), ca.vertcat(*values)
    cuts = [0]
    for o in outputs:
        cuts.append(cuts[-1] + o.numel())
    parts = ca.vertsplit(expressions, cuts)
    item = ca.Function(per_item.name(), [*inputs, v], [ca.reshape(e, o.shape) for e, o in zip(parts, outputs)],
                       per_item.name_in() + ["hoisted"], per_item.name_out(), {"cse": True})
    return item, ca.Function(f"{per_item.name()}_hoisted", [inputs[shared]], [v_expr], {"cse": True})


class HoistedCall:
    """A ``MappedCall`` whose last input (``hoisted``) is computed from its input
    ``parameter`` by ``parametric``, once per call (``mapped_call(..., hoist=...)``);
    called as the plain mapped function is."""

    def __init__(self, mapped: "MappedCall", parametric: BufferedCall, parameter: int):
        self.mapped, self.parametric, self.parameter = mapped, parametric, parameter

    @property
    def size(self) -> int:
        return self.mapped.size

    def __call__(self, *args: "np.ndarray | float") -> list[np.ndarray]:
        return self.mapped(*args, self.parametric(args[self.parameter])[0])


BLOCK = 256
"""Items of the compiled block map (``compiled_item``): CasADi's map calls a compiled
function through its runtime (about 0.3 us a call), so items go through it a block at a
time, a loop inside the compiled code."""


def compiled_item(per_item: ca.Function, shared_inputs: Sequence[int], summed_outputs: Sequence[int] = ()
                  ) -> tuple[ca.Function, "ca.Function | None", bool]:
    """``(item, block, is_native)``: ``per_item`` and its serial map over ``BLOCK`` items
    compiled into one library (the block None where it runs on the virtual machine)."""
    block = per_item.map(f"{per_item.name()}_block", "serial", BLOCK, list(shared_inputs), list(summed_outputs))
    (item_f, block_f), native = compiled_together([per_item, block])
    return item_f, (block_f if native else None), native


_BUILDS: ThreadPoolExecutor | None = None
_BUILDS_LOCK = threading.Lock()


def _build_pool() -> ThreadPoolExecutor:
    """Threads for builds started ahead (``BackgroundBuild``): one C compiler process per
    core runs at a time. Its tasks never wait on other tasks."""
    global _BUILDS
    with _BUILDS_LOCK:
        if _BUILDS is None:
            _BUILDS = ThreadPoolExecutor(max_workers=max(1, _available_threads()), thread_name_prefix="pardesign-build")
        return _BUILDS


class BackgroundBuild:
    """``compiled_item`` of a per-item function started on a build thread, so that its C
    compiler runs while the caller builds (and compiles) its next function: ``single``
    (one item, a ``BufferedCall``), ``mapped`` (the ``MappedCall`` over ``size`` items) and
    ``native`` wait for it."""

    def __init__(self, per_item: ca.Function, name: str, size: int, shared_inputs: Sequence[int],
                 summed_outputs: Sequence[int] = (), native: bool = True):
        self._spec = (per_item, name, size, list(shared_inputs), list(summed_outputs))
        self._future = _build_pool().submit(compiled_item, per_item, shared_inputs, summed_outputs) if native else None
        self._done: tuple[BufferedCall, MappedCall, bool] | None = None
        self._lock = threading.Lock()

    def _get(self) -> tuple["BufferedCall", "MappedCall", bool]:
        with self._lock:
            if self._done is None:
                per_item, name, size, shared, summed = self._spec
                item, block, native = self._future.result() if self._future is not None else (per_item, None, False)
                self._done = (BufferedCall(item), MappedCall(item, name, size, shared, summed, cost=instructions(per_item), block=block),
                              native)
            return self._done

    @property
    def single(self) -> "BufferedCall":
        return self._get()[0]

    @property
    def mapped(self) -> "MappedCall":
        return self._get()[1]

    @property
    def native(self) -> bool:
        return self._get()[2]


def instructions(f: ca.Function) -> int:
    """The number of operations of one evaluation of ``f`` where CasADi knows it (its
    algorithm's instructions), else a large number: what decides whether a call is worth
    splitting between threads."""
    try:
        return int(f.n_instructions())
    except RuntimeError:  # an external (compiled) function does not say
        return 1_000_000


_LIMITS = threading.local()  # this thread's ``thread_limit`` (a stack of them)


@contextlib.contextmanager
def thread_limit(n: int) -> Iterator[None]:
    """Mapped calls made from this thread inside the block use at most ``n`` threads (a
    benchmark's one-core baseline; a worker of a cluster that has one per core)."""
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ValueError(f"thread limit {n!r} must be a whole number >= 1")
    stack = _LIMITS.__dict__.setdefault("stack", [])
    stack.append(n)
    try:
        yield
    finally:
        stack.pop()


def threads() -> int:
    """Threads a mapped call may use: ``$PARDESIGN_THREADS`` (at least 1), else the cores
    this process may run on; at most this thread's ``thread_limit``s in force."""
    return min([_available_threads()] + list(_LIMITS.__dict__.get("stack", [])))


def _available_threads() -> int:
    text = os.environ.get("PARDESIGN_THREADS", "").strip()
    if text:
        try:
            return max(1, int(text))
        except ValueError:
            warnings.warn(f"PARDESIGN_THREADS={text!r} is not a whole number; using one thread", stacklevel=2)
            return 1
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


PARALLEL_MIN_WORK = 2_000_000
"""Operations (items x instructions per item) each part of a split call has at least:
smaller calls run in the calling thread alone, as handing a part to another thread costs
tens of microseconds."""

_POOL: tuple[ThreadPoolExecutor, int] | None = None  # the pool and its size
_POOL_LOCK = threading.Lock()


def _pool(workers: int) -> ThreadPoolExecutor:
    """The process's threads for the parts of mapped calls (grown to ``workers``). Its
    tasks never wait on others, so callers in any thread (a pool of its own included)
    cannot deadlock on it."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None or _POOL[1] < workers:
            _POOL = (ThreadPoolExecutor(max_workers=workers, thread_name_prefix="pardesign-map"), workers)
        return _POOL[0]


MAX_CHUNK = 16_384
"""Most items of one CasADi map: building a map costs about 2.5 us per item (its
sparsity patterns), so a large grid is run as chunks of this many items, whose maps are
built once, instead of one map of its size (2.5 s at 10^6 poses) with buffers as large."""


class MappedCall:
    """``f`` at ``size`` items as ``call(*arrays) -> [arrays]``, like a CasADi serial map of
    ``f`` behind a ``BufferedCall``: an item input of shape (r, c) is given as (r, c size)
    (any array of as many entries, read in that shape), a shared input as f's own; item
    outputs come back side by side, summed outputs added over the items. CasADi's own map
    loops over the items (over ``block``'s ``BLOCK`` items at a time where it is given:
    ``compiled_item``), so any size needs no new code. The items run in consecutive
    segments of at most ``MAX_CHUNK``; where the work is large enough
    (``PARALLEL_MIN_WORK``) the segments are shared between threads (``threads()``) in
    consecutive parts, and the partial sums are added in the segments' order: a result
    depends on the number of threads only through that order (at rounding), never on
    their timing."""

    def __init__(self, f: ca.Function, name: str, size: int, shared_inputs: Sequence[int],
                 summed_outputs: Sequence[int] = (), cost: int | None = None, block: "ca.Function | None" = None):
        if size < 1:
            raise ValueError(f"a mapped call needs at least one item, not {size}")
        self.function, self.name, self.size, self.block = f, name, size, block
        self.shared, self.summed = sorted(set(shared_inputs)), sorted(set(summed_outputs))
        self.cost = instructions(f) if cost is None else cost
        self._cols = [f.size2_in(i) for i in range(f.n_in())]
        self._rows = [f.size1_in(i) for i in range(f.n_in())]
        self._plans: dict[int, list[list[tuple[int, int, bool]]]] = {}
        self._calls: dict[tuple[int, bool], BufferedCall] = {}  # by segment length and kind
        self._lock = threading.Lock()

    def parts(self, workers: int) -> list[list[tuple[int, int, bool]]]:
        """Per thread (at most ``workers``), its segments in order: ``(first, end, blocked)``
        items, ``blocked`` where they go through the block map."""
        n = max(1, min(workers, self.size, (self.size * self.cost) // PARALLEL_MIN_WORK or 1))
        with self._lock:
            if n not in self._plans:
                bounds = [round(k * self.size / n) for k in range(n + 1)]
                self._plans[n] = [self._segments(a, b) for a, b in zip(bounds[:-1], bounds[1:])]
            return self._plans[n]

    def _segments(self, first: int, end: int) -> list[tuple[int, int, bool]]:
        size = BLOCK if self.block is not None else 1
        step = max(size, MAX_CHUNK // size * size)
        out = []
        for a in range(first, end, step):
            b = min(a + step, end)
            whole = a + (b - a) // size * size if self.block is not None else a
            out += [(a, whole, True)] if whole > a else []
            out += [(whole, b, False)] if b > whole else []
        return out

    def _call(self, items: int, blocked: bool) -> "BufferedCall":
        with self._lock:
            if (items, blocked) not in self._calls:
                f, count = (self.block, items // BLOCK) if blocked else (self.function, items)
                assert f is not None
                self._calls[items, blocked] = BufferedCall(f.map(f"{self.name}_{items}", "serial", count, self.shared, self.summed))
            return self._calls[items, blocked]

    def __call__(self, *args: "np.ndarray | float") -> list[np.ndarray]:
        if len(args) != len(self._cols):
            raise TypeError(f"{self.name} takes {len(self._cols)} inputs, got {len(args)}")
        parts = self.parts(threads())
        if len(parts) == 1 and len(parts[0]) == 1:
            return self._call(self.size, parts[0][0][2])(*args)
        items = []
        for i, a in enumerate(args):  # each item input as (rows, cols x size), sliced per segment below
            items.append(None if i in self.shared else np.asarray(a, dtype=float).reshape(self._rows[i], self._cols[i] * self.size))

        # item outputs written in place, each segment into its columns; summed ones added below
        f = self.function
        full = [None if k in self.summed else np.empty((f.size1_out(k), f.size2_out(k) * self.size)) for k in range(f.n_out())]
        widths = [f.size2_out(k) for k in range(f.n_out())]

        def run(segments: list[tuple[int, int, bool]]) -> list[list[np.ndarray]]:
            return [self._call(b - a, blocked).into(
                [arg if item is None else item[:, self._cols[i] * a:self._cols[i] * b] for i, (arg, item) in enumerate(zip(args, items))],
                [None if whole is None else whole[:, widths[k] * a:widths[k] * b] for k, whole in enumerate(full)])
                for a, b, blocked in segments]

        futures = [_pool(len(parts) - 1).submit(run, segments) for segments in parts[1:]]
        results = run(parts[0])  # the first part in this thread
        for future in futures:
            results += future.result()
        for k in self.summed:
            total = results[0][k].copy()
            for r in results[1:]:
                total += r[k]
            full[k] = total
        return full  # type: ignore[return-value]


class BufferedCall:
    """``f(*arrays) -> [arrays]`` through bound buffers: inputs are copied into them (any
    array with the input's number of entries, read in the input's shape), outputs come back as dense numpy arrays of
    the output's shape (new arrays, never views of the buffers). One set of buffers per
    thread, so threads may share the object."""

    def __init__(self, f: ca.Function):
        self.function = f
        self._local = threading.local()
        self._in_shapes = [(f.size1_in(i), f.size2_in(i)) for i in range(f.n_in())]
        for i in range(f.n_in()):
            if not f.sparsity_in(i).is_dense():
                raise ValueError(f"BufferedCall needs dense inputs; input {i} of {f.name()} is sparse")
        # outputs: nonzeros scattered into dense arrays
        self._out_shapes = [(f.size1_out(i), f.size2_out(i)) for i in range(f.n_out())]
        self._out_index = []
        for i in range(f.n_out()):
            sp = f.sparsity_out(i)
            rows, cols = sp.get_triplet()
            self._out_index.append((np.asarray(rows, dtype=int), np.asarray(cols, dtype=int), sp.is_dense()))

    def _buffers(self) -> tuple:
        local = self._local
        if not hasattr(local, "evaluate"):
            buffer, evaluate = self.function.buffer()
            ins = [np.zeros(r * c) for r, c in self._in_shapes]
            outs = [np.zeros(self.function.nnz_out(i)) for i in range(self.function.n_out())]
            # CasADi's stubs name a size argument that its Python binding takes from the buffer
            for i, a in enumerate(ins):
                buffer.set_arg(i, memoryview(a))  # type: ignore[call-arg, arg-type]
            for i, a in enumerate(outs):
                buffer.set_res(i, memoryview(a))  # type: ignore[call-arg, arg-type]
            local.buffer, local.evaluate, local.ins, local.outs = buffer, evaluate, ins, outs
        return local.buffer, local.evaluate, local.ins, local.outs

    def __call__(self, *args: "np.ndarray | float") -> list[np.ndarray]:
        return self.into(args, [None] * len(self._out_shapes))

    def into(self, args: Sequence["np.ndarray | float"], targets: Sequence["np.ndarray | None"]) -> list[np.ndarray]:
        """The call with output k written into ``targets[k]`` (an array of the output's
        shape, a view into a larger one) where it is not None, else into a new array."""
        buffer, evaluate, ins, outs = self._buffers()
        if len(args) != len(ins):
            raise TypeError(f"{self.function.name()} takes {len(ins)} inputs, got {len(args)}")
        for a, target, shape in zip(args, ins, self._in_shapes):
            # the buffer holds the input column-major; a view of that shape takes any layout
            np.copyto(target.reshape(shape, order="F"), np.asarray(a, dtype=float).reshape(shape))
        evaluate()
        if buffer.ret() != 0:
            raise RuntimeError(f"evaluating {self.function.name()} failed (return code {buffer.ret()})")
        results = []
        for out, shape, (rows, cols, dense), into in zip(outs, self._out_shapes, self._out_index, targets):
            if dense:
                if into is None:
                    into = out.reshape(shape, order="F").copy()
                else:
                    into[...] = out.reshape(shape, order="F")
            else:
                if into is None:
                    into = np.zeros(shape)
                else:
                    into[...] = 0.0
                into[rows, cols] = out
            results.append(into)
        return results


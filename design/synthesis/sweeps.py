"""Design sweeps at scale: N-D design grids on Dask, written chunk by chunk to Zarr,
resumable.

The store (xarray, Zarr) is laid out before any work: one variable per global index and
``coverage`` over the design dimensions, chunked along the first one, plus a boolean
``chunk_done`` per chunk. Tasks (one per chunk of the first dimension) run on a
``dask.distributed`` cluster (a local one by default, or ``scheduler`` = the address of an
existing one) and return their values; the client writes each chunk's region as it
arrives and only then sets its ``chunk_done`` flag and ``chunk_digest`` (a checksum of
the chunk's values as written). A sweep killed at any moment (SIGKILL included) and
started again reads every flagged chunk back, keeps those that decode to their checksum
and recomputes the others (unflagged, damaged or missing: a deleted chunk file would
read back as NaN, which looks like "infeasible"), so its final store equals an
uninterrupted run's. A worker that dies mid-task costs a retry of
that task (``retries``), not data. Each design is one compiled call over the whole
workspace grid (``pardesign.analysis.global_indices``); compiled code is shared through the cache.
"""

from __future__ import annotations

import hashlib
import itertools
import math
import os
import signal
import time
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import xarray as xr

from pardesign.caching import ValueCache
from pardesign.codegen import threads as threads_available
from pardesign.io.atomic import atomic_output
from pardesign.model.declaration import MechanismDeclaration
from pardesign.errors import InfeasibleDesignError, MechanismError, OutputWriteError, StoreError, SweepError
from pardesign.analysis.indices import LOCAL_INDICES, resolve_indices
from pardesign.analysis.maps import ProgressFactory


_EVALUATORS: ValueCache[Any] = ValueCache()  # per worker process: compiled global indices, reused by every chunk


def _evaluator(decl: MechanismDeclaration, base_design: dict, model, indices: list[str], counts: int, homes=None):
    from pardesign.analysis.global_indices import GlobalIndex
    from pardesign.analysis.workspace import box_grid

    key = (decl.cache_key(model.structural_of()), model.path, tuple(sorted(base_design.items())), tuple(indices), counts,
           homes.text if homes is not None else None)
    return _EVALUATORS.get(key, lambda: GlobalIndex(model, box_grid(decl, counts=counts, design=base_design), indices, gradient=False,
                                                     reference_design=base_design, homes=homes))


def _base_mode(decl: MechanismDeclaration, base_design: dict):
    """The base design's home mode (``modes.reference_mode``), one per worker process and sweep."""
    from pardesign.kinematics import modes
    from pardesign.model.mechanism import Mechanism

    key = ("base mode", decl.cache_key({}), tuple(sorted(base_design.items())))
    return _EVALUATORS.get(key, lambda: modes.reference_mode(Mechanism(decl, base_design)))


def _mode_homes(decl: MechanismDeclaration, base_design: dict, mode: str):
    """The asked mode's homes (``ModeHomes``), one per worker process and sweep."""
    from pardesign.kinematics.mode_homes import ModeHomes

    key = ("mode homes", decl.cache_key({}), tuple(sorted(base_design.items())), mode)
    return _EVALUATORS.get(key, lambda: ModeHomes(decl, base_design, mode))


# Fault injection for the resume tests, so that a kill lands at a known moment:
# "K:MARKER" makes the worker process that first evaluates chunk K create the file MARKER
# and kill itself (SIGKILL); "client:N" kills the client right after its N-th chunk flag.
FAULT_ENV = "PARDESIGN_SWEEP_FAULT"


def _inject_worker_fault(k: int) -> None:
    spec = os.environ.get(FAULT_ENV, "")
    head, _, marker = spec.partition(":")
    if head.isdigit() and int(head) == k and marker and not Path(marker).exists():
        Path(marker).touch()
        os.kill(os.getpid(), signal.SIGKILL)


def _inject_client_fault(written: int) -> None:
    head, _, tail = os.environ.get(FAULT_ENV, "").partition(":")
    if head == "client" and tail.isdigit() and int(tail) == written:
        os.kill(os.getpid(), signal.SIGKILL)


def _evaluate_chunk(decl: MechanismDeclaration, base: dict, vary: list[tuple[str, list[float]]], indices: list[str],
                    counts: int, first: tuple[int, int], k: int = -1, path: str | None = None,
                    mode: str | None = None, threads: int | None = None) -> dict[str, np.ndarray]:
    """``_chunk_values`` with each compiled call on at most ``threads`` threads (a local
    cluster's share of the cores per worker; None: as many as the worker's machine has)."""
    from pardesign.codegen import thread_limit

    if threads is None:
        return _chunk_values(decl, base, vary, indices, counts, first, k, path, mode)
    with thread_limit(threads):
        return _chunk_values(decl, base, vary, indices, counts, first, k, path, mode)


def _chunk_values(decl: MechanismDeclaration, base: dict, vary: list[tuple[str, list[float]]], indices: list[str],
                  counts: int, first: tuple[int, int], k: int = -1, path: str | None = None,
                  mode: str | None = None) -> dict[str, np.ndarray]:
    """Global indices of the designs whose first-dimension index is in [first[0], first[1])
    (chunk ``k``), each on the closed form where it agrees with the closure (or ``path``),
    a design whose home is in another mode than the base design's left NaN; with
    ``mode``, on the generic path in that mode, each design's home continued from
    the nearest one solved (a design it does not reach is left NaN, coverage 0)."""
    from pardesign.analysis.indices import index_model
    from pardesign.analysis.paths import choose_path
    from pardesign.errors import IndexSetupError

    _inject_worker_fault(k)

    from pardesign.kinematics.modes import home_in_mode

    base_design = decl.resolve_design(base)
    homes = _mode_homes(decl, base_design, mode) if mode is not None else None
    reference = _base_mode(decl, base_design) if homes is None else None
    shape = [first[1] - first[0]] + [len(v) for _, v in vary[1:]]
    out = {n: np.full(shape, np.nan) for n in indices}
    out["coverage"] = np.zeros(shape)
    for idx in itertools.product(*[range(s) for s in shape]):
        design = dict(base_design)
        design[vary[0][0]] = vary[0][1][first[0] + idx[0]]
        for (pname, values), i in zip(vary[1:], idx[1:]):
            design[pname] = values[i]
        design = decl.resolve_design(design)
        try:
            chosen, _ = choose_path(decl, path, design)
        except IndexSetupError:  # a forced closed form off the closure's branch: left NaN
            continue
        model = index_model(decl, design, path=chosen)
        if reference is not None and not home_in_mode(decl, design, reference):
            continue  # its home is in another mode than the base design's: left NaN, as in a design map
        try:
            if homes is not None:
                homes.at(design)  # the asked mode continued to this design (ModeChangeError if it does not)
            res = _evaluator(decl, base_design, model, indices, counts, homes).evaluate(design)
        except InfeasibleDesignError:  # no feasible pose, or (ModeChangeError) the design is in another mode
            continue
        for n, v in zip(indices, res.values):
            out[n][idx] = v
        out["coverage"][idx] = res.coverage
    return out


def _template(decl: MechanismDeclaration, vary: Sequence[tuple[str, np.ndarray]], indices: list[str], chunk: int, attrs: dict) -> xr.Dataset:
    shape = tuple(len(v) for _, v in vary)
    dims = [n for n, _ in vary]
    coords = {n: xr.Variable(n, np.asarray(v, dtype=float), {"units": decl.parameter(n).unit}) for n, v in vary}
    ds = xr.Dataset(coords=coords)
    for n in indices + ["coverage"]:
        info = LOCAL_INDICES.get(n)
        ds[n] = xr.Variable(dims, np.full(shape, np.nan), {"long_name": f"workspace mean of {n}" if info else "feasible share of the workspace"})
    nchunks = math.ceil(shape[0] / chunk)
    ds["chunk_done"] = xr.Variable("chunk", np.zeros(nchunks, dtype=bool), {"long_name": "chunk written (resume marker)"})
    ds["chunk_digest"] = xr.Variable("chunk", np.zeros(nchunks, dtype=np.uint64),
                                     {"long_name": "checksum of the chunk's values as written (0: none yet)"})
    ds.attrs.update(attrs)
    return ds


def run_sweep(decl: MechanismDeclaration, vary: Sequence[tuple[str, np.ndarray]], indices: Sequence[str], store: str | os.PathLike,
              base: Mapping[str, Any] | None = None, counts: int = 20, chunk: int = 1, workers: int = 2,
              scheduler: str | None = None, processes: bool = True, retries: int = 3, progress: ProgressFactory | None = None,
              path: str | None = None, mode: str | None = None) -> dict[str, Any]:
    """Run (or resume) a sweep of ``decl`` into ``store`` (a ``.zarr`` directory), every
    design in the base design's home mode (or in ``mode``, a signature: the generic path,
    each design's home continued from the nearest design solved)."""
    name = decl.name
    indices = resolve_indices(indices)
    from pardesign.analysis.indices import GENERIC_ONLY, available_paths
    from pardesign.analysis.paths import path_for_indices

    path = path_for_indices(path, indices)
    if path not in (None, "closed-form", "generic"):
        raise SweepError(f"path {path!r} unknown; allowed: closed-form, generic")
    if path == "closed-form" and "closed-form" not in available_paths(decl):
        raise SweepError(f"{name} has no closed-form inverse kinematics; it has the generic path only")
    if path == "closed-form" and any(i in GENERIC_ONLY for i in indices):
        raise SweepError(f"{', '.join(i for i in indices if i in GENERIC_ONLY)} needs the passive joints: the generic path")
    store = Path(store)
    if store.suffix != ".zarr":
        raise SweepError(f"sweep store {str(store)!r} must end in .zarr")
    if isinstance(chunk, bool) or not isinstance(chunk, (int, np.integer)) or chunk < 1:
        raise SweepError(f"chunk {chunk!r} must be an integer >= 1")
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or workers < 1:
        raise SweepError(f"workers {workers!r} must be an integer >= 1")
    if scheduler is None and workers > max_local_workers():
        raise SweepError(f"workers {workers} exceeds this machine's {os.cpu_count() or 1} cores; a local cluster takes at "
                         f"most {max_local_workers()} (more processes only share the same cores); for more, start a "
                         "cluster elsewhere and give its --scheduler")
    base_design = decl.resolve_design(base)
    if mode is not None:
        if path == "closed-form":
            raise SweepError(f"the closed form of {name} follows its home's branch; a sweep in mode {mode} takes the generic path")
        path = "generic"
        mode = _mode_homes(decl, base_design, mode).text  # checked here (SignatureError), before any work
    vary = [(n, np.asarray(v, dtype=float)) for n, v in vary]
    names = [n for n, _ in vary]
    if not names or len(set(names)) != len(names):
        raise SweepError(f"vary each design parameter once (got: {', '.join(names) or 'none'})")
    chunk = min(int(chunk), len(vary[0][1]))  # a chunk past the first axis holds no more designs (and no more memory)
    attrs = {"kind": "design sweep", "mechanism": name, "indices": ", ".join(indices), "workspace_counts": counts,
             "index_path": path or "auto",
             "chunk": chunk, "base_design": str(base_design), "assembly_mode_asked": mode or "none (the base design's home)",
             # every field of the declaration (a file's contents and import options, the prescribed
             # workspace, the characteristic length): a resume with another is refused
             "declaration": hashlib.sha256(repr(decl.cache_key({})).encode()).hexdigest()}
    client, cluster = _connect(scheduler, workers, processes)  # before the store: a bad address leaves nothing behind
    try:
        with _store_lock(store):
            done, flagged = _open_or_lay_out(decl, store, vary, indices, chunk, attrs)
            # a local cluster's workers share this machine's cores; a scheduler's workers have their own
            threads = None if scheduler is not None else max(1, threads_available() // workers)
            return _fill(decl, store, vary, indices, counts, chunk, base_design, path, done, flagged, client, progress, retries, name,
                         mode, threads)
    finally:
        _close_quietly(client, cluster)


SHUTDOWN_LOGGERS = ("distributed", "tornado", "asyncio")
"""Loggers silenced while a sweep's own local cluster shuts down: its scheduler, nannies
and client log each connection closed under them as an error with a traceback
(``CommClosedError``), though every result is in by then."""


def _silence_shutdown_logs() -> None:
    import logging

    for name in SHUTDOWN_LOGGERS:
        logging.getLogger(name).setLevel(logging.CRITICAL + 1)


def _close_quietly(client, cluster) -> None:
    """Close the client, then the local cluster it started (if any), with the shutdown's
    connection errors unlogged here and in the worker processes; an existing cluster
    (``--scheduler``) is left as it was, its logging too."""
    import logging

    if cluster is None:
        client.close()
        return
    try:
        client.run(_silence_shutdown_logs)
    except Exception:  # noqa: BLE001 - workers already gone: nothing of theirs left to print
        pass
    levels = {name: logging.getLogger(name).level for name in SHUTDOWN_LOGGERS}
    _silence_shutdown_logs()  # this process holds the scheduler and the nannies of a local cluster
    try:
        client.close()
        cluster.close()
    finally:
        for name, level in levels.items():
            logging.getLogger(name).setLevel(level)


def max_local_workers() -> int:
    """Most workers of a local cluster: twice the cores (each worker is a process that
    holds its own compiled functions, about 0.3 GB; more than the cores only queue)."""
    return 2 * (os.cpu_count() or 1)


def _connect(scheduler: str | None, workers: int, processes: bool):
    """A Dask client: a local cluster, or the scheduler at ``scheduler`` (``SweepError``
    for an address that is not one or a scheduler that does not answer in 10 s)."""
    from dask.distributed import Client, LocalCluster

    if scheduler is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=processes, dashboard_address=None)
        return Client(cluster), cluster
    from urllib.parse import urlsplit

    parts = urlsplit(scheduler)
    try:
        port = parts.port
    except ValueError:
        port = None
    if parts.scheme not in ("tcp", "tls", "inproc", "ucx", "ws", "wss") or not parts.hostname or port is None:
        raise SweepError(f"--scheduler {scheduler!r} is not a scheduler address; expected e.g. tcp://HOST:8786")
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        raise SweepError(f"--scheduler {scheduler!r}: no Dask scheduler answers there ({exc.__class__.__name__}: {exc})") from None


class _store_lock:
    """An exclusive lock on a sweep store (``.NAME.lock`` beside it, holding the owner's
    process id), so that two sweeps never lay out or fill the same store at once; a lock
    whose process is gone is taken over."""

    def __init__(self, store: Path):
        self.path = store.with_name(f".{store.name}.lock")

    def __enter__(self) -> "_store_lock":
        from pardesign.io.atomic import process_alive

        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                try:
                    owner = int(self.path.read_text().strip() or "0")
                except (OSError, ValueError):
                    owner = 0
                if owner and process_alive(owner):
                    raise SweepError(f"another sweep (process {owner}) is writing {self.path.name[1:-5]}; "
                                     "wait for it, or remove the lock file if it is gone") from None
                self.path.unlink(missing_ok=True)  # a killed sweep's lock
                continue
            except OSError as exc:
                raise SweepError(f"cannot lock the sweep store beside {str(self.path.parent)!r}: {exc}") from None
            with os.fdopen(fd, "w") as fh:
                fh.write(str(os.getpid()))
            return self
        raise SweepError(f"cannot take the lock {str(self.path)!r}")

    def __exit__(self, *exc: object) -> None:
        self.path.unlink(missing_ok=True)


def _open_or_lay_out(decl: MechanismDeclaration, store: Path, vary: list[tuple[str, np.ndarray]], indices: list[str],
                     chunk: int, attrs: dict) -> tuple[np.ndarray, np.ndarray]:
    """``(done, flagged)`` per chunk: the chunks that verify and those whose flag is set,
    of an existing store of the same sweep (same axes in the same order, values, indices
    and settings), or of a new one laid out atomically (none)."""
    if store.exists():
        if not store.is_dir():
            raise SweepError(f"--out {str(store)!r} is a file, not a sweep store")
        try:
            existing = xr.open_zarr(store, consolidated=False, chunks=None)  # no dask: read here, not on the cluster
            kind = existing.attrs.get("kind")
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise SweepError(f"--out {str(store)!r} exists but is not a sweep store ({exc.__class__.__name__}); remove it or choose another") from None
        if kind != "design sweep" or "chunk_done" not in existing:
            raise SweepError(f"--out {str(store)!r} is not a sweep store of pardesign; remove it or choose another")
        axes = [str(d) for d in existing["coverage"].dims] if "coverage" in existing else []
        names = [n for n, _ in vary]
        if axes != names:
            raise SweepError(f"{store} holds a sweep over ({', '.join(axes)}); this one is over ({', '.join(names)}): "
                             "give the same --vary axes in the same order, or another store")
        earlier = {"index_path": "auto", "assembly_mode_asked": "none (the base design's home)"}  # stores from before these keys
        differs = [key for key in ("indices", "mechanism", "index_path", "chunk", "workspace_counts", "base_design", "assembly_mode_asked")
                   if str(existing.attrs.get(key, earlier.get(key))) != str(attrs[key])]
        if "declaration" in existing.attrs and existing.attrs["declaration"] != attrs["declaration"]:  # earlier stores: unknown
            differs.append("the declaration (its workspace, characteristic length, or the file it was read from)")
        differs += [f"{n} values" for n, v in vary if not np.array_equal(existing[n].values, v)]
        if differs:
            raise SweepError(f"{store} holds a different sweep ({', '.join(differs)} differ); remove it or choose another store")
        ok, flagged = verified_chunks(existing, [n for n, _ in vary], indices, chunk)
        if "chunk_digest" not in existing:  # a store of an earlier release: checksums from now on
            digests = xr.Dataset({"chunk_digest": ("chunk", np.zeros(existing.sizes["chunk"], dtype=np.uint64))})
            try:
                digests.to_zarr(store, mode="a", consolidated=False, encoding={"chunk_digest": {"chunks": (1,)}})
            except OSError as exc:
                raise OutputWriteError(f"cannot add checksums to the sweep store {str(store)!r}: {exc.strerror or exc}") from None
        return ok, flagged
    import json

    from pardesign.provenance import provenance

    tmpl = _template(decl, vary, indices, chunk, attrs)
    tmpl.attrs["provenance"] = json.dumps(provenance())  # of the run that laid the store out
    encoding = {n: {"chunks": (chunk,) + tuple(len(v) for _, v in vary[1:])} for n in indices + ["coverage"]}
    # one flag and one checksum per storage chunk: damage to one costs one chunk's work, not the store
    encoding.update({n: {"chunks": (1,)} for n in ("chunk_done", "chunk_digest")})
    with atomic_output(store) as tmp:
        tmpl.to_zarr(tmp, mode="w", consolidated=False, encoding=encoding)
    return np.zeros(tmpl.sizes["chunk"], dtype=bool), np.zeros(tmpl.sizes["chunk"], dtype=bool)


def chunk_digest(values: Mapping[str, np.ndarray], names: Sequence[str]) -> int:
    """A 64-bit checksum (never 0) of a chunk's values: SHA-256 over their float64 bytes in
    the order of ``names``; equal exactly when every value reads back bit for bit."""
    import hashlib

    h = hashlib.sha256()
    for n in names:
        h.update(n.encode())
        h.update(np.ascontiguousarray(values[n], dtype=np.float64).tobytes())
    return int.from_bytes(h.digest()[:8], "little") or 1


def verified_chunks(existing: xr.Dataset, dims: Sequence[str], indices: Sequence[str], chunk: int) -> tuple[np.ndarray, np.ndarray]:
    """Per chunk of an existing store, whether it is done *and* reads back whole: its flag
    is set, its values decode, and their checksum is the one recorded when they were
    written. A chunk that fails (damaged, deleted, or from a store without checksums) is
    counted as not done, so the resume computes it again. Returns ``(verified, flagged)``
    (a flag that cannot be read counts as unset)."""
    names = list(indices) + ["coverage"]
    n_first = existing.sizes[dims[0]]
    nchunks = existing.sizes["chunk"]
    ok, flagged = np.zeros(nchunks, dtype=bool), np.zeros(nchunks, dtype=bool)
    has_digest = "chunk_digest" in existing
    for k in range(nchunks):
        try:  # a damaged chunk raises whatever its codec raises on bad bytes
            flagged[k] = bool(existing["chunk_done"].isel(chunk=k).values)
            if not flagged[k] or not has_digest:
                continue
            recorded = int(existing["chunk_digest"].isel(chunk=k).values)
            region = {dims[0]: slice(k * chunk, min(n_first, (k + 1) * chunk))}
            values = {n: existing[n].isel(region).values for n in names}
        except Exception:  # noqa: BLE001 - any failure to read back means: compute again
            continue
        ok[k] = recorded != 0 and chunk_digest(values, names) == recorded
    return ok, flagged


def _fill(decl: MechanismDeclaration, store: Path, vary: list[tuple[str, np.ndarray]], indices: list[str], counts: int, chunk: int,
          base_design: dict, path: str | None, done: np.ndarray, flagged: np.ndarray, client, progress, retries: int,
          name: str, mode: str | None = None, threads: int | None = None) -> dict[str, Any]:
    """Compute the chunks not done yet on ``client`` (each on at most ``threads`` threads)
    and write each into the store as it comes."""
    from dask.distributed import as_completed

    todo = [k for k in range(done.size) if not done[k]]
    n_first = len(vary[0][1])
    compute = 0.0
    if todo:
        client.run(_warm_up, decl)  # imports and model set-up on every worker, outside the timing
        started = time.perf_counter()
        plain_vary = [(n, v.tolist()) for n, v in vary]
        futures = {client.submit(_evaluate_chunk, decl, dict(base_design), plain_vary, indices, counts,
                                 (k * chunk, min(n_first, (k + 1) * chunk)), k, path, mode, threads, retries=retries, pure=False): k for k in todo}
        bar = progress(len(todo), f"{name} sweep", "chunk") if progress else None
        written = 0
        for fut in as_completed(futures):
            k = futures[fut]
            values = fut.result()
            region = {vary[0][0]: slice(k * chunk, min(n_first, (k + 1) * chunk))}
            part = xr.Dataset({n: ([nm for nm, _ in vary], values[n]) for n in indices + ["coverage"]})
            try:
                part.to_zarr(store, region=region, consolidated=False)
                flag = xr.Dataset({"chunk_done": ("chunk", np.array([True])),
                                   "chunk_digest": ("chunk", np.array([chunk_digest(values, indices + ["coverage"])], dtype=np.uint64))})
                flag.to_zarr(store, region={"chunk": slice(k, k + 1)}, consolidated=False)
            except OSError as exc:  # the flag is set only after its chunk: a resume recomputes this one
                raise OutputWriteError(f"cannot write chunk {k} of the sweep store {str(store)!r}: {exc.strerror or exc}; "
                                       f"the {written} chunks written before are kept: run the same sweep again to resume") from None
            written += 1
            _inject_client_fault(written)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        compute = time.perf_counter() - started
    return {"store": str(store), "chunks": int(done.size), "computed": len(todo), "resumed_from": int(done.sum()),
            "failed_verification": int(sum(1 for k in todo if flagged[k])),
            "designs": int(np.prod([len(v) for _, v in vary])), "compute_seconds": compute}


def _warm_up(decl: MechanismDeclaration) -> None:
    from pardesign.analysis.indices import index_model

    index_model(decl, decl.resolve_design())


def read_sweep(store: str | os.PathLike) -> xr.Dataset:
    """Load a sweep store into memory (a ``StoreError`` for one that does not read back:
    missing, not a store, or damaged; a resumed sweep repairs a damaged one)."""
    try:
        return xr.open_zarr(store, consolidated=False, chunks=None).load()
    except Exception as exc:  # noqa: BLE001 - zarr and its codecs raise many kinds on bad bytes
        raise StoreError(f"cannot read the sweep store {str(store)!r} ({exc.__class__.__name__}); if a sweep wrote it, "
                         "run the same sweep again: it recomputes the chunks that do not read back") from None

"""Compiled code and its fallbacks: no compiler, a failed build, a compiler that is not
there; in every case the same values, from the CasADi virtual machine."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from pardesign import codegen


def _function(tag: str) -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function(f"f_{tag}", [x], [ca.vertcat(ca.sin(x[0]) * x[1], ca.exp(x[2]) + x[0] ** 2)])


X = np.array([0.3, -1.2, 0.4])
EXPECTED = np.array([np.sin(0.3) * -1.2, np.exp(0.4) + 0.09])


def test_compiled_code_gives_the_same_values_and_is_cached(tmp_path, monkeypatch):
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    f, native = codegen.compiled(_function("native"))
    assert native
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)
    libraries = sorted(tmp_path.glob("f_native_*.so"))
    assert len(libraries) == 1
    stamp = libraries[0].stat().st_mtime_ns
    codegen.compiled(_function("native"))  # the same source: loaded, not built again
    assert libraries[0].stat().st_mtime_ns == stamp


def test_no_compiler_falls_back_to_the_virtual_machine(tmp_path, monkeypatch):
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    monkeypatch.setenv("PARDESIGN_NO_COMPILE", "1")
    f, native = codegen.compiled(_function("nocc"))
    assert not native and list(tmp_path.iterdir()) == []
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)


@pytest.mark.parametrize("cc, reason", [("false", "compiling f_failed"), ("/nonexistent/cc", "cannot run the C compiler")])
def test_a_failed_build_warns_and_falls_back(tmp_path, monkeypatch, cc, reason):
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", cc)
    with pytest.warns(UserWarning, match=reason):
        f, native = codegen.compiled(_function("failed"))
    assert not native
    assert not any(p.suffix == ".so" for p in tmp_path.iterdir())  # nothing half-built left to load
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)


def test_a_compiler_command_with_arguments_is_split(tmp_path, monkeypatch):
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", "gcc -g0")
    f, native = codegen.compiled(_function("split"))
    assert native
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)


def _matrix_function() -> ca.Function:
    """Matrix inputs, a repeated scalar, and a sparse output (structural zeros)."""
    A, b = ca.SX.sym("A", 2, 3), ca.SX.sym("b")
    sparse = ca.SX(3, 2)
    sparse[0, 1], sparse[2, 0] = A[0, 2] * b, ca.sin(A[1, 0])
    return ca.Function("g", [A, b], [ca.mtimes(A, A.T) * b, sparse])


@pytest.mark.parametrize("native", [False, True])
def test_buffered_call_equals_the_ordinary_call(native, tmp_path, monkeypatch):
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    f = _matrix_function()
    f = codegen.compiled(f)[0] if native else f
    call = codegen.BufferedCall(f)
    rng = np.random.default_rng(3)
    for _ in range(3):  # the buffers are reused: each call sees its own inputs
        A, b = rng.normal(size=(2, 3)), float(rng.normal())
        dense, sparse = call(A, b)
        expected = [np.asarray(ca.densify(v)) for v in f(A, b)]
        np.testing.assert_allclose(dense, expected[0], rtol=1e-15)
        np.testing.assert_allclose(sparse, expected[1], rtol=1e-15)
        assert sparse[1, 1] == 0 and sparse.shape == (3, 2)
    first = call(np.ones((2, 3)), 1.0)[0]
    first[0, 0] = 99.0  # results are copies: the next call is not affected by edits
    assert call(np.ones((2, 3)), 1.0)[0][0, 0] == 3.0


def test_buffered_call_gives_each_thread_its_own_buffers():
    from concurrent.futures import ThreadPoolExecutor

    call = codegen.BufferedCall(_matrix_function())
    inputs = [(np.full((2, 3), k + 1.0), 1.0) for k in range(8)]
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(lambda a: call(*a)[0], inputs))
    for (A, _), r in zip(inputs, results):
        np.testing.assert_allclose(r, A @ A.T, rtol=1e-15)


def test_buffered_call_refuses_a_wrong_number_of_inputs():
    with pytest.raises(TypeError, match="takes 2 inputs, got 1"):
        codegen.BufferedCall(_matrix_function())(np.ones((2, 3)))


@pytest.mark.parametrize("damage", ["truncated", "empty", "random bytes", "directory", "unrelated library", "no checksum"])
def test_a_damaged_cache_entry_is_rebuilt_not_loaded(damage, tmp_path, monkeypatch):
    """Each damage is made to the cached library of a function, then the function is
    compiled again in a fresh process-level call: the entry is rebuilt (or, for a
    checksum file alone missing, rebuilt too) and the values are right, where loading
    the damaged file could crash the process (a truncated one: a bus error)."""
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    codegen.compiled(_function("cached"))
    lib = next(tmp_path.glob("f_cached_*.so"))
    size = lib.stat().st_size
    if damage == "truncated":
        with open(lib, "r+b") as fh:
            fh.truncate(4096)
    elif damage == "empty":
        lib.write_bytes(b"")
    elif damage == "random bytes":
        lib.write_bytes(np.random.default_rng(0).bytes(size))
    elif damage == "directory":
        lib.unlink()
        lib.mkdir()
    elif damage == "unrelated library":
        codegen.compiled(_function("other"))
        lib.write_bytes(next(tmp_path.glob("f_other_*.so")).read_bytes())
    else:
        lib.with_name(lib.name + ".sha256").unlink()
    f, native = codegen.compiled(_function("cached"))
    assert native and lib.is_file() and lib.stat().st_size == size
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)


def test_a_cache_that_is_a_file_falls_back_to_the_virtual_machine(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    cache.write_text("not a directory")
    monkeypatch.setenv("PARDESIGN_CACHE", str(cache))
    with pytest.warns(UserWarning, match="is not a usable directory"):
        f, native = codegen.compiled(_function("filecache"))
    assert not native
    np.testing.assert_allclose(np.asarray(f(X)).ravel(), EXPECTED, rtol=1e-15)


def _item_function() -> ca.Function:
    """Per item: a (2 x 2) pose input, a shared design vector, an item output and a summed
    one (the weight times a nonlinear value)."""
    x, w, p = ca.SX.sym("x", 2, 2), ca.SX.sym("w"), ca.SX.sym("p", 3)
    value = ca.sin(x[0, 0] * p[0]) + x[1, 1] * ca.exp(p[1]) - x[0, 1] * x[1, 0] * p[2]
    return ca.Function("item", [x, w, p], [ca.vertcat(value, x[1, 0] ** 2), w * value])


@pytest.mark.parametrize("native", [False, True])
@pytest.mark.parametrize("size", [1, 7, 1001])
@pytest.mark.parametrize("chunk, block", [(3, 2), (20, 8), (codegen.MAX_CHUNK, codegen.BLOCK)])
def test_mapped_call_equals_casadis_own_map_at_any_size_and_thread_count(native, size, chunk, block, tmp_path, monkeypatch):
    """The items in segments (compiled: whole blocks through the block map, the rest item by
    item), split between threads (each part at least one item here), give what CasADi's
    map of the plain function gives on ``DM``: item outputs side by side, the summed output
    added over the items, in any number of parts and segments."""
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    monkeypatch.setattr(codegen, "PARALLEL_MIN_WORK", 1)
    monkeypatch.setattr(codegen, "MAX_CHUNK", chunk)
    monkeypatch.setattr(codegen, "BLOCK", block)
    f = _item_function()
    rng = np.random.default_rng(size)
    x, w, p = rng.normal(size=(2, 2 * size)), rng.uniform(size=(1, size)), rng.normal(size=3)
    expected = [np.asarray(v) for v in f.map(size, "serial")(x, w, p)]  # summed by hand below
    call, is_native = codegen.mapped_call(f, "items", size, [2], [1], native=native)
    assert is_native == native
    for threads in ["1", "3"]:
        monkeypatch.setenv("PARDESIGN_THREADS", threads)
        items, total = call(x, w, p)
        parts = call.parts(int(threads))
        segments = [s for part in parts for s in part]
        assert len(parts) == min(int(threads), size) and max(b - a for a, b, _ in segments) <= max(chunk, block)
        assert segments[0][0] == 0 and all(s[1] == t[0] for s, t in zip(segments, segments[1:])) and segments[-1][1] == size
        assert all((b - a) % block == 0 for a, b, blocked in segments if blocked) and native == any(s[2] for s in segments) or size < block
        np.testing.assert_allclose(items, expected[0], rtol=1e-14, atol=1e-14)
        np.testing.assert_allclose(total.ravel(), [expected[1].sum()], rtol=1e-13)


def test_mapped_call_keeps_small_work_in_one_part(monkeypatch):
    """Below ``PARALLEL_MIN_WORK`` per part the call is not split, whatever the threads."""
    monkeypatch.setenv("PARDESIGN_THREADS", "8")
    f = _item_function()
    call, _ = codegen.mapped_call(f, "items", 100, [2], [1], native=False)
    assert 100 * f.n_instructions() < codegen.PARALLEL_MIN_WORK and len(call.parts(8)) == 1
    assert call(np.ones((2, 200)), np.ones(100), np.zeros(3))[1].shape == (1, 1)


def test_a_new_grid_size_compiles_nothing(tmp_path, monkeypatch):
    """Only the per-pose functions are compiled: a second grid of another size finds every
    library it needs in the cache, and its global index is the mean over its own poses
    (the Pinocchio pose loop on that grid)."""
    from pardesign import mechanisms
    from pardesign.analysis.global_indices import GlobalIndex
    from pardesign.analysis.indices import index_model
    from pardesign.analysis.workspace import box_grid, numeric_feasibility
    from pardesign.model.mechanism import Mechanism

    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    decl = mechanisms.get("ankle_uprs")
    design = decl.resolve_design()
    model = index_model(decl, design, path="closed-form")
    GlobalIndex(model, box_grid(decl, counts=5, design=design), ["inv_kappa"])
    built = sorted(p.name for p in tmp_path.glob("*.so"))
    assert built
    grid = box_grid(decl, counts=9, design=design)
    value = GlobalIndex(model, grid, ["inv_kappa"]).evaluate(design)
    assert sorted(p.name for p in tmp_path.glob("*.so")) == built
    reasons, inv_kappa = numeric_feasibility(Mechanism(decl, design), grid)
    ok = reasons == 0
    np.testing.assert_allclose(value.values[0], np.average(inv_kappa[ok], weights=grid.weights[ok]), rtol=1e-9)


@pytest.mark.parametrize("native", [False, True])
def test_hoisting_computes_the_design_parts_once_and_changes_no_value(native, tmp_path, monkeypatch):
    """``hoist``: what depends on the shared design alone (here ``exp(p1)`` and
    ``p0 * p2``) leaves the per-item function, computed once per call; the values are
    CasADi's map of the plain function. A function with nothing to hoist stays a plain
    ``MappedCall``."""
    monkeypatch.setenv("PARDESIGN_CACHE", str(tmp_path))
    x, w, p = ca.SX.sym("x", 2), ca.SX.sym("w"), ca.SX.sym("p", 3)
    value = ca.sin(x[0] * p[0]) + x[1] * ca.exp(p[1]) - x[0] * p[0] * p[2]
    f = ca.Function("item", [x, w, p], [value, w * value])
    size = 301
    rng = np.random.default_rng(3)
    xs, ws, ps = rng.normal(size=(2, size)), rng.uniform(size=(1, size)), rng.normal(size=3)
    expected = [np.asarray(v) for v in f.map(size, "serial")(xs, ws, ps)]
    call, is_native = codegen.mapped_call(f, "hoisted_items", size, [2], [1], native=native, hoist=2)
    assert isinstance(call, codegen.HoistedCall) and is_native == native
    item = call.mapped.function if not native else codegen._hoisted(f, 2)[0]
    ops = [item.instruction_id(k) for k in range(item.n_instructions())]
    assert ca.OP_EXP not in ops and ca.OP_SIN in ops  # exp(p1) once per call, sin(x0 p0) per item
    items, total = call(xs, ws, ps)
    np.testing.assert_allclose(items, expected[0], rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(total.ravel(), [expected[1].sum()], rtol=1e-13)
    plain = ca.Function("plain", [x, w, p], [ca.sin(x[0] * p[0]) * w, w])
    assert isinstance(codegen.mapped_call(plain, "plain_items", size, [2], [1], native=False, hoist=2)[0], codegen.MappedCall)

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

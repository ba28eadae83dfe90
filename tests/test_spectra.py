"""Closed-form eigenvalues against LAPACK, including repeated eigenvalues."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from pardesign.model.spectra import eigenvalues


def _function(n: int) -> ca.Function:
    B = ca.SX.sym("B", n, n)
    return ca.Function("eig", [B], [ca.vertcat(*eigenvalues(B))])


@pytest.mark.parametrize("n", [2, 3])
def test_eigenvalues_of_products_of_spd_matrices(n, rng):
    f = _function(n)
    for _ in range(50):
        A, C = rng.normal(size=(n, n)), rng.normal(size=(n, n))
        G, M = A @ A.T + 1e-3 * np.eye(n), C @ C.T + 0.1 * np.eye(n)
        B = np.linalg.solve(M, G)
        ref = np.sort(np.linalg.eigvals(B).real)
        np.testing.assert_allclose(np.asarray(f(B)).ravel(), ref, rtol=1e-9, atol=1e-12 * ref.max())


@pytest.mark.parametrize("spectrum", [(1.0, 1.0, 3.0), (1.0, 3.0, 3.0), (2.0, 2.0, 2.0), (1.0, 1.0 + 1e-9, 2.0)])
def test_repeated_eigenvalues_stay_accurate_and_derivatives_finite(spectrum, rng):
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    B = Q @ np.diag(spectrum) @ Q.T
    f = _function(3)
    np.testing.assert_allclose(np.asarray(f(B)).ravel(), spectrum, rtol=1e-7)
    Bs = ca.SX.sym("B", 3, 3)
    grad = ca.Function("g", [Bs], [ca.jacobian(ca.vertcat(*eigenvalues(Bs)), ca.vec(Bs))])
    assert np.all(np.isfinite(np.asarray(grad(B))))


def test_wrong_size_is_refused():
    with pytest.raises(ValueError, match="2x2 or 3x3"):
        eigenvalues(ca.SX.sym("B", 4, 4))

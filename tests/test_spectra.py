"""Closed-form eigenvalues (up to 3x3) and Jacobi sweeps (beyond) against LAPACK, including
repeated eigenvalues, with derivatives against the first-order perturbation ``v^T dS v``."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from pardesign.model.spectra import eigenvalues, product_eigenvalues, symmetric_eigenvalues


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


@pytest.mark.parametrize("n", [4, 6])
def test_jacobi_sweeps_give_the_eigenvalues_of_products_of_spd_matrices(n, rng):
    """``P Q`` with ``P`` SPD and ``Q`` SPD of condition up to about 2e4: every eigenvalue
    (LAPACK's of the unsymmetric product) to 1e-9 relative of the largest."""
    P, Q = ca.SX.sym("P", n, n), ca.SX.sym("Q", n, n)
    f = ca.Function("eig", [P, Q], [ca.vertcat(*product_eigenvalues(P, Q))])
    for _ in range(40):
        C = rng.normal(size=(n, n))
        U, _ = np.linalg.qr(rng.normal(size=(n, n)))
        Qn = U @ np.diag(np.exp(rng.uniform(-5, 5, n))) @ U.T
        Pn = C @ C.T + 0.1 * np.eye(n)
        ref = np.sort(np.linalg.eigvals(Pn @ Qn).real)
        np.testing.assert_allclose(np.asarray(f(Pn, Qn)).ravel(), ref, rtol=1e-9, atol=1e-9 * ref.max())


@pytest.mark.parametrize("spectrum", [(0.5, 1.0, 2.0, 3.0, 4.0, 5.0), (1.0, 1.0, 2.0, 2.0, 3.0, 3.0), (2.0,) * 6])
def test_jacobi_derivatives_are_the_first_order_perturbation_and_finite_at_repeated_eigenvalues(spectrum, rng):
    """The derivative of a simple eigenvalue is ``v v^T`` (its eigenvector); at repeated
    eigenvalues the values stay exact and the derivatives finite. A diagonal matrix (no
    rotation needed: every rotation skipped) is exact too."""
    n = len(spectrum)
    U, _ = np.linalg.qr(rng.normal(size=(n, n)))
    S = U @ np.diag(spectrum) @ U.T
    Ss = ca.SX.sym("S", n, n)
    mu = ca.vertcat(*symmetric_eigenvalues(Ss))
    f = ca.Function("f", [Ss], [mu, ca.jacobian(mu, ca.vec(Ss))])
    values, grad = (np.asarray(v) for v in f(S))
    np.testing.assert_allclose(values.ravel(), spectrum, rtol=1e-12, atol=1e-12)
    assert np.all(np.isfinite(grad))
    for k in range(n):
        if spectrum.count(spectrum[k]) == 1:  # upper triangle read: d/dS_ij for i < j counts twice
            v = U[:, k]
            ref = np.triu(2 * np.outer(v, v), 1) + np.diag(v * v)
            np.testing.assert_allclose(grad[k].reshape(n, n, order="F"), ref, atol=1e-9)
    # two equal diagonal entries (the rotation of pi/4) with distinct eigenvalues: the same derivatives
    T = U @ np.diag(spectrum) @ U.T
    if len(set(spectrum)) == n:
        T[1, 1] = T[0, 0]
        lam, V = np.linalg.eigh(T)
        g = np.asarray(f(T)[1])
        for k in range(n):
            ref = np.triu(2 * np.outer(V[:, k], V[:, k]), 1) + np.diag(V[:, k] ** 2)
            np.testing.assert_allclose(g[k].reshape(n, n, order="F"), ref, atol=1e-9)
    diag = np.diag(spectrum[::-1])
    np.testing.assert_allclose(np.asarray(f(diag)[0]).ravel(), sorted(spectrum), rtol=0, atol=0)

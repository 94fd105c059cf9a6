"""The VAR fit behind ``tau`` (lessonkit.check.stats): every order's Yule-Walker fit takes the leading
blocks of one block Toeplitz matrix, and gives exactly what a matrix built for that order alone gives."""
from __future__ import annotations

import numpy as np

from lessonkit.check import stats


def _ar1(phi, n_steps, dim, seed):
    rng = np.random.default_rng(seed)
    w = rng.standard_normal((n_steps, dim))
    for t in range(1, n_steps):
        w[t] += phi * w[t - 1]
    return w * np.sqrt(1 - phi ** 2)


def test_each_order_from_the_shared_matrix_is_the_fit_of_its_own_matrix():
    w = _ar1(0.6, 400, 3, seed=7)
    G = stats._autocov(w - w.mean(axis=0), 8)
    shared = stats._block_toeplitz(G, 8)
    for p in range(1, 9):
        A_own, s_own = stats._yule_walker(G, p)
        A_shared, s_shared = stats._yule_walker(G, p, shared)
        np.testing.assert_array_equal(A_shared, A_own)
        np.testing.assert_array_equal(s_shared, s_own)
        # the normal equations hold: A [Gamma_{k-i}] = [Gamma_1 .. Gamma_p]
        big, rhs = stats._block_toeplitz(G, p)
        np.testing.assert_allclose(A_own @ big, rhs, atol=1e-12)


def test_tau_of_an_ar1_series_is_its_closed_form():
    phi = 0.5
    tau, order = stats.nees_autocorrelation_time(_ar1(phi, 20_000, 2, seed=3))
    assert order >= 1
    assert abs(tau - (1 + phi ** 2) / (1 - phi ** 2)) < 0.1   # 5/3 for phi = 0.5

"""solver="exact" is minimum-norm least squares with a relative rank cut-off (docs/design/lga_batch.md §4):
agreement with numpy.linalg.lstsq on nearly collinear and on one-hot designs, the cut-off itself, and
the ridge that spares the per-article and the constant feature's terms."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from test_regression import K_to_theta, design

from lga_cpp import BilinearRewardRegressor, QuadraticRewardRegressor, _core


def collinear_log(eps: float, N: int = 5000, seed: int = 0):
    """Contexts [1, x1, x2] with x2 = x1 + ε·noise, 2 actions, r = (x2 − x1)/ε on action 1 + 0.01 noise."""
    rng = np.random.default_rng(seed)
    x1 = rng.normal(size=N)
    x2 = x1 + eps * rng.normal(size=N)
    X = np.column_stack([np.ones(N), x1, x2])
    A = rng.integers(0, 2, size=N)
    r = np.where(A == 1, (x2 - x1) / eps, 0.0) + 0.01 * rng.normal(size=N)
    return X, A, r


def sse(pred, r) -> float:
    return float(np.sum((pred - r) ** 2))


@pytest.mark.parametrize("eps", [1e-2, 1e-3, 1e-4])
def test_bilinear_fit_on_a_collinear_design_is_least_squares(eps):
    X, A, r = collinear_log(eps)
    fit = BilinearRewardRegressor().fit(X, A, r)
    Z = design(X, A, 2, quadratic=False)
    ref = np.linalg.lstsq(Z, r, rcond=None)[0]
    got, want = sse(fit.predict(X, A), r), sse(Z @ ref, r)
    assert want == pytest.approx(0.5, abs=0.05)  # ≈ N·0.01² less the fitted dimensions
    assert abs(got - want) <= 1e-6 * want
    np.testing.assert_allclose(np.asarray(fit.B_).ravel(), ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max())


def test_quadratic_fit_on_a_collinear_design_is_least_squares():
    X, A, r = collinear_log(1e-2)
    fit = QuadraticRewardRegressor(gauge="minimum-norm").fit(X, A, r)
    Z = design(X, A, 2)
    ref = np.linalg.lstsq(Z, r, rcond=None)[0]
    got, want = sse(fit.predict(X, A), r), sse(Z @ ref, r)
    assert abs(got - want) <= 1e-6 * want


def one_hot_log(rng, N=3000, m=6):
    """Binary contexts with the R6B structure: a constant, a duplicate pair, a mutually exclusive pair."""
    B = (rng.random((N, 5)) < 0.4).astype(float)
    ex = (rng.random(N) < 0.5).astype(float)
    X = np.column_stack([np.ones(N), B, B[:, 0], ex, 1.0 - ex])  # column 6 duplicates 1; 7 and 8 exclude
    A = rng.integers(0, m, size=N)
    W = rng.normal(size=(X.shape[1], m)) * 0.1
    p = 1.0 / (1.0 + np.exp(-(-2.0 + np.sum(X * W[:, A].T, axis=1))))
    r = (rng.random(N) < p).astype(float)
    return X, A, r, m


@pytest.mark.parametrize("kind", ["quadratic", "bilinear"])
def test_one_hot_binary_design_gives_the_minimum_norm_least_squares_solution(rng, kind):
    X, A, r, m = one_hot_log(rng)
    Z = design(X, A, m, quadratic=(kind == "quadratic"))
    ref = np.linalg.lstsq(Z, r, rcond=None)[0]  # the minimum-norm least-squares solution
    if kind == "quadratic":
        fit = QuadraticRewardRegressor(gauge="minimum-norm").fit(sp.csr_matrix(X), A, r)
        theta = K_to_theta(fit.K_, X.shape[1], m)
    else:
        fit = BilinearRewardRegressor().fit(sp.csr_matrix(X), A, r)
        theta = np.asarray(fit.B_).ravel()
    assert np.linalg.matrix_rank(Z) < Z.shape[1]  # singular: the minimum-norm choice matters
    np.testing.assert_allclose(theta, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    assert abs(sse(Z @ theta, r) - sse(Z @ ref, r)) <= 1e-9 * sse(Z @ ref, r)


def test_relative_rank_cut_off():
    G = np.diag([1.0, 1e-9, 1e-12])
    b = np.array([2.0, 3e-9, 5e-12])
    # below rtol·max G_tt the direction is null (0), above it is solved, never shrunk
    np.testing.assert_allclose(_core.solve_min_norm(G, b), [2.0, 3.0, 0.0], rtol=1e-12)
    np.testing.assert_allclose(_core.solve_min_norm(G, b, rtol=1e-13), [2.0, 3.0, 5.0], rtol=1e-9)
    np.testing.assert_allclose(_core.solve_min_norm(G, b, rtol=1e-8), [2.0, 0.0, 0.0], rtol=1e-12)
    # an exact null direction: the solution is orthogonal to it (minimum norm)
    v = np.array([1.0, -1.0, 2.0]) / np.sqrt(6.0)
    rng = np.random.default_rng(3)
    Q = np.linalg.qr(np.column_stack([v, rng.normal(size=(3, 2))]))[0]
    G2 = Q @ np.diag([0.0, 4.0, 1.0]) @ Q.T
    b2 = G2 @ np.array([1.0, 2.0, 3.0])
    theta = _core.solve_min_norm(G2, b2)
    np.testing.assert_allclose(theta, np.linalg.pinv(G2) @ b2, atol=1e-12)
    assert abs(theta @ Q[:, 0]) < 1e-12
    with pytest.raises(ValueError, match=r"rtol must be a number in \(0, 1\), got 0"):
        _core.solve_min_norm(G, b, rtol=0.0)
    with pytest.raises(ValueError, match=r"penalty must have one entry per row of G \(3\), got 2"):
        _core.solve_min_norm(G, b, 1.0, np.ones(2))


def test_ridge_spares_the_per_article_and_constant_terms(rng):
    X, A, r, m = one_hot_log(rng)
    s = QuadraticRewardRegressor().fit(sp.csr_matrix(X), A, r).statistics_
    w = _core.ridge_penalty(s, 0)
    p = X.shape[1]
    # unpenalised: Kcc[0, i] (p), Kca[0, a] (m) and Kaa[a, a] (m)
    assert w.size == s.n_parameters and int(np.sum(w == 0)) == p + 2 * m
    assert w[s.cc_index(0, 3)] == 0 and w[s.ca_index(0, 2)] == 0 and w[s.aa_index(1, 1)] == 0
    assert w[s.cc_index(1, 3)] == 1 and w[s.ca_index(1, 2)] == 1
    # the ridge solution: the minimum-norm solution of (G + ridge·N·diag(w))θ = b
    G, b = np.asarray(s.gram), np.asarray(s.moment)
    fit = QuadraticRewardRegressor(ridge=0.1, gauge="minimum-norm").fit(sp.csr_matrix(X), A, r)
    ref = np.linalg.lstsq(G + 0.1 * len(r) * np.diag(w), b, rcond=None)[0]
    np.testing.assert_allclose(K_to_theta(fit.K_, p, m), ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    # a huge ridge leaves the bilinear model with its per-article terms B[0, a]: the articles' mean rewards
    big = BilinearRewardRegressor(ridge=1e6).fit(sp.csr_matrix(X), A, r)
    means = np.array([r[np.equal(A, a)].mean() for a in range(m)])
    np.testing.assert_allclose(np.asarray(big.B_)[0], means, atol=1e-4)
    np.testing.assert_allclose(np.asarray(big.B_)[1:], 0.0, atol=1e-4)


@pytest.mark.parametrize("kind", ["quadratic", "bilinear"])
@pytest.mark.parametrize("ridge", [0.0, 0.01])
def test_per_block_null_space_equals_the_whole_basis_one(rng, kind, ridge):
    # the null directions of the article blocks taken from each block alone (the default) against the
    # same directions solved on the whole basis (the reference): the same minimum-norm θ
    X, A, r, m = one_hot_log(rng)
    stats = _core.RewardStatistics(kind, X.shape[1], m, True)
    stats.accumulate(sp.csr_matrix(X), A.astype(np.int64), r)
    whole = _core.solve_statistics_min_norm(stats, ridge, 0, null_space="whole")
    block = _core.solve_statistics_min_norm(stats, ridge, 0)
    assert block["n_null_in_blocks"] == whole["n_null_in_blocks"]
    assert block["n_null_in_blocks"] > 0 or (ridge > 0 and kind == "bilinear")  # a ridge makes those blocks regular
    assert block["n_null_in_rest"] == whole["n_null_in_rest"] and block["rank"] == whole["rank"]
    a, b = np.asarray(whole["theta"]), np.asarray(block["theta"])
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-10 * np.abs(a).max())
    if ridge == 0.0:  # and both are numpy's minimum-norm least-squares solution
        Z = design(X, A, m, quadratic=(kind == "quadratic"))
        ref = np.linalg.lstsq(Z, r, rcond=None)[0]
        np.testing.assert_allclose(b, ref, rtol=0, atol=1e-9 * np.abs(ref).max())  # Z: the statistics' layout
    with pytest.raises(ValueError, match=r"null_space must be 'per-block' or 'whole', got 'all'"):
        _core.solve_statistics_min_norm(stats, ridge, 0, null_space="all")


def test_blocks_of_uncoupled_parameters_give_the_dense_solution(rng):
    # G = ZᵀZ = [[A, C1, C2], [C1ᵀ, B1, 0], [C2ᵀ, 0, B2]]: as with one-hot actions, no row of Z has
    # features of both groups, so the groups are uncoupled; a null direction inside the second one
    Z = rng.normal(size=(40, 9))
    Z[:20, 6:] = 0.0
    Z[20:, 3:6] = 0.0
    Z[:, 8] = Z[:, 6] - Z[:, 7]
    G = Z.T @ Z
    assert not G[np.ix_([3, 4, 5], [6, 7, 8])].any()
    b = G @ rng.normal(size=9)
    blocks = [np.array([3, 4, 5]), np.array([6, 7, 8])]
    dense = _core.solve_min_norm(G, b)
    np.testing.assert_allclose(_core.solve_min_norm(G, b, blocks=blocks), dense, rtol=0, atol=1e-10)
    np.testing.assert_allclose(dense, np.linalg.pinv(G) @ b, rtol=0, atol=1e-9)
    w = np.r_[np.zeros(3), np.ones(6)]
    np.testing.assert_allclose(
        _core.solve_min_norm(G, b, 0.5, w, blocks=blocks), _core.solve_min_norm(G, b, 0.5, w), rtol=0, atol=1e-10
    )
    coupled = G.copy()
    coupled[4, 7] = coupled[7, 4] = 0.25
    with pytest.raises(ValueError, match=r"blocks must be uncoupled in G: G\[7, 4\] = 0.25 joins blocks 1 and 0"):
        _core.solve_min_norm(coupled, b, blocks=blocks)
    with pytest.raises(ValueError, match=r"blocks must hold parameter indices in \[0, 9\), got 9"):
        _core.solve_min_norm(G, b, blocks=[np.array([9])])
    with pytest.raises(ValueError, match="blocks must be disjoint"):
        _core.solve_min_norm(G, b, blocks=[np.array([3, 4]), np.array([4, 5])])
    with pytest.raises(ValueError, match=r"blocks\[0\] must be a 1-D array"):
        _core.solve_min_norm(G, b, blocks=[np.array([[3, 4]])])

"""Reward regressions from sufficient statistics (docs/design/lga_batch.md §4-5): RewardStatistics,
QuadraticRewardRegressor, BilinearRewardRegressor, against plain NumPy references."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import scipy.sparse as sp
from sklearn.base import clone

from lga_cpp import BilinearRewardRegressor, NotFittedError, QuadraticRewardRegressor, RewardStatistics, _core


# ---- NumPy references ------------------------------------------------------------------------------
def design(X, A, m, quadratic=True, one_hot=True):
    """Z (N×q) in the layout of RewardStatistics: [Kcc upper, Kca, Kaa (diag if one-hot)] or vec(B)."""
    X = np.asarray(X, dtype=float)
    N, p = X.shape
    Pa = np.eye(m)[A] if one_hot else np.asarray(A, dtype=float)
    if not quadratic:
        return np.einsum("ni,nk->nik", X, Pa).reshape(N, -1)
    iu, ju = np.triu_indices(p)
    cc = np.where(iu == ju, 1.0, 2.0) * X[:, iu] * X[:, ju]
    ca = 2.0 * np.einsum("ni,nk->nik", X, Pa).reshape(N, -1)
    if one_hot:
        aa = Pa * Pa
    else:
        ku, lu = np.triu_indices(m)
        aa = np.where(ku == lu, 1.0, 2.0) * Pa[:, ku] * Pa[:, lu]
    return np.hstack([cc, ca, aa])


def theta_to_K(theta, p, m, one_hot=True):
    d = p + m
    K = np.zeros((d, d))
    iu, ju = np.triu_indices(p)
    n = len(iu)
    K[iu, ju] = theta[:n]
    K[ju, iu] = theta[:n]
    ca = theta[n : n + p * m].reshape(p, m)
    K[:p, p:] = ca
    K[p:, :p] = ca.T
    rest = theta[n + p * m :]
    if one_hot:
        K[p + np.arange(m), p + np.arange(m)] = rest
    else:
        ku, lu = np.triu_indices(m)
        K[p + ku, p + lu] = rest
        K[p + lu, p + ku] = rest
    return K


def K_to_theta(K, p, m, one_hot=True):
    iu, ju = np.triu_indices(p)
    parts = [K[iu, ju], K[:p, p:].ravel()]
    if one_hot:
        parts.append(np.diag(K[p:, p:]))
    else:
        ku, lu = np.triu_indices(m)
        parts.append(K[p + ku, p + lu])
    return np.concatenate(parts)


def click_log(rng, N=600, p=6, m=4, density=0.45):
    """Binary contexts with a constant column 0, one-hot actions, rewards from a hidden quadratic model."""
    X = (rng.random((N, p)) < density).astype(float)
    X[:, 0] = 1.0
    A = rng.integers(0, m, N)
    Ktrue = rng.normal(size=(p + m, p + m))
    Ktrue = Ktrue + Ktrue.T
    phi = np.hstack([X, np.eye(m)[A]])
    r = np.einsum("ni,ij,nj->n", phi, Ktrue, phi) + 0.1 * rng.normal(size=N)
    return X, A, r


def stats_of(X, A, r, m, design_name="quadratic", one_hot=True, n_threads=0):
    s = RewardStatistics(design_name, X.shape[1], m, one_hot)
    s.accumulate(X, A, r, n_threads)
    return s


# ---- statistics ------------------------------------------------------------------------------------
@pytest.mark.parametrize("design_name", ["quadratic", "bilinear"])
@pytest.mark.parametrize("kind", ["binary", "real", "dense-actions"])
def test_statistics_equal_numpy_design(rng, design_name, kind):
    X, A, r = click_log(rng, N=300)
    m = 4
    one_hot = kind != "dense-actions"
    if kind != "binary":
        X = X * rng.uniform(0.5, 1.5, size=X.shape)
        X[:, 0] = 1.0
    if not one_hot:
        A = rng.normal(size=(len(r), 3))
        m = 3
    s = stats_of(X, A, r, m, design_name, one_hot)
    Z = design(X, A, m, design_name == "quadratic", one_hot)
    assert s.n_parameters == Z.shape[1]
    np.testing.assert_allclose(s.gram, Z.T @ Z, rtol=1e-13, atol=1e-10)
    np.testing.assert_allclose(s.moment, Z.T @ r, rtol=1e-13, atol=1e-10)
    assert s.sum_squared_rewards == pytest.approx(r @ r, rel=1e-13)
    assert s.n_events == len(r)
    np.testing.assert_allclose(s.context_gram, X.T @ X, rtol=1e-13, atol=1e-10)
    np.testing.assert_allclose(s.context_sum, X.sum(0), rtol=1e-13)
    assert s.constant_feature == 0


@pytest.mark.parametrize("empty_rows", [False, True])
@pytest.mark.parametrize("design_name", ["quadratic", "bilinear"])
def test_binary_statistics_are_exact_on_repeated_contexts_and_any_thread_count(rng, design_name, empty_rows):
    """Click logs: contexts repeated (drawn from 30 distinct ones), a second feature on every visit
    (unless some visits have no feature at all), an article never shown, 0/1 clicks. Every statistic is a sum of
    integers, so it must equal the NumPy design exactly; with real rewards the threads must not change
    a bit."""
    N, p, m = 1500, 7, 5
    pool = (rng.random((30, p)) < 0.5).astype(float)
    pool[:, [0, 3]] = 1.0
    pool[:, p - 1] = 0.0
    X = pool[rng.integers(0, 30, N)]
    if empty_rows:
        X[::9] = 0.0
    A = rng.integers(0, m - 1, N)
    clicks = (rng.random(N) < 0.1).astype(float)
    Xs = sp.csr_matrix(X)
    Z = design(X, A, m, design_name == "quadratic")
    for n_threads in (1, 2):
        s = stats_of(Xs, A, clicks, m, design_name, n_threads=n_threads)
        np.testing.assert_array_equal(s.gram, Z.T @ Z)
        np.testing.assert_array_equal(s.moment, Z.T @ clicks)
        np.testing.assert_array_equal(s.context_gram, X.T @ X)
        np.testing.assert_array_equal(s.context_sum, X.sum(0))
        assert s.sum_rewards == clicks.sum() and s.n_events == N
    r = rng.normal(size=N)
    one, two = (stats_of(Xs, A, r, m, design_name, n_threads=t) for t in (1, 2))
    assert one.to_bytes() == two.to_bytes()
    np.testing.assert_allclose(one.moment, Z.T @ r, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("values", ["binary", "real"])
def test_sparse_and_dense_contexts_give_the_same_statistics(rng, values):
    X, A, r = click_log(rng, N=400, p=8)
    if values == "real":
        X = X * rng.uniform(0.5, 2.0, size=X.shape)
    dense = stats_of(X, A, r, 4)
    csr = stats_of(sp.csr_matrix(X), A, r, 4)
    np.testing.assert_allclose(csr.gram, dense.gram, rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(csr.moment, dense.moment, rtol=1e-14, atol=1e-12)
    np.testing.assert_allclose(csr.context_gram, dense.context_gram, rtol=1e-14)


@pytest.mark.parametrize("design_name", ["quadratic", "bilinear"])
def test_merged_shards_equal_the_whole(rng, design_name):
    X, A, r = click_log(rng, N=500)
    whole = stats_of(X, A, r, 4, design_name, n_threads=2)
    a = stats_of(X[:173], A[:173], r[:173], 4, design_name, n_threads=1)
    b = stats_of(sp.csr_matrix(X[173:]), A[173:], r[173:], 4, design_name)
    a.merge(b)
    assert a.n_events == whole.n_events
    np.testing.assert_allclose(a.gram, whole.gram, rtol=1e-14, atol=1e-11)
    np.testing.assert_allclose(a.moment, whole.moment, rtol=1e-13, atol=1e-11)
    assert a.sum_squared_rewards == pytest.approx(whole.sum_squared_rewards, rel=1e-13)
    # accumulate twice == merge of two
    c = stats_of(X[:173], A[:173], r[:173], 4, design_name)
    c.accumulate(X[173:], A[173:], r[173:])
    np.testing.assert_allclose(c.gram, whole.gram, rtol=1e-14, atol=1e-11)


def test_merge_rejects_other_dimensions(rng):
    X, A, r = click_log(rng, N=50)
    with pytest.raises(ValueError, match="same dimensions"):
        stats_of(X, A, r, 4).merge(stats_of(X, A, r, 5))
    with pytest.raises(ValueError, match="same design"):
        stats_of(X, A, r, 4).merge(stats_of(X, A, r, 4, "bilinear"))


def test_bytes_and_pickle_round_trip_and_corruption(rng):
    X, A, r = click_log(rng, N=100, p=4, m=3)
    s = stats_of(X, A, r, 3)
    buf = s.to_bytes()
    t = RewardStatistics.from_bytes(buf)
    np.testing.assert_array_equal(t.gram, s.gram)
    np.testing.assert_array_equal(t.moment, s.moment)
    assert (t.n_events, t.design, t.n_action_features) == (s.n_events, s.design, 3)
    u = pickle.loads(pickle.dumps(s))
    np.testing.assert_array_equal(u.gram, s.gram)
    np.testing.assert_array_equal(u.context_gram, s.context_gram)
    with pytest.raises(ValueError, match="truncated"):
        RewardStatistics.from_bytes(buf[:-9])
    with pytest.raises(ValueError, match="truncated"):
        RewardStatistics.from_bytes(buf[:20])
    corrupt = bytearray(buf)
    corrupt[len(buf) // 2] ^= 0x40
    with pytest.raises(ValueError, match="checksum"):
        RewardStatistics.from_bytes(bytes(corrupt))
    with pytest.raises(ValueError, match="magic"):
        RewardStatistics.from_bytes(b"not statistics at all")


# ---- the quadratic model -----------------------------------------------------------------------------
def test_quadratic_form_identity_and_min_norm_solution(rng):
    X, A, r = click_log(rng)
    m = 4
    reg = QuadraticRewardRegressor().fit(X, A, r)
    s = reg.statistics_
    Z = design(X, A, m)
    theta = K_to_theta(reg.K_, X.shape[1], m)
    phi = np.hstack([X, np.eye(m)[A]])
    # φᵀKφ = z·θ, and the model predicts exactly that
    np.testing.assert_allclose(np.einsum("ni,ij,nj->n", phi, reg.K_, phi), Z @ theta, rtol=1e-11, atol=1e-9)
    np.testing.assert_allclose(reg.predict(X, A), Z @ theta, rtol=1e-11, atol=1e-9)
    # minimum-norm least squares (NumPy pseudo-inverse)
    lstsq = np.linalg.lstsq(Z, r, rcond=None)[0]
    np.testing.assert_allclose(theta, lstsq, rtol=0, atol=1e-7 * np.abs(lstsq).max())
    assert reg.train_rmse_ == pytest.approx(np.sqrt(np.mean((Z @ lstsq - r) ** 2)), rel=1e-9)
    assert np.linalg.matrix_rank(Z) < Z.shape[1]  # the problem is rank deficient (gauge freedom)
    assert (reg.Kcc_.shape, reg.Kca_.shape, reg.Kaa_.shape) == ((6, 6), (6, 4), (4, 4))
    np.testing.assert_array_equal(reg.Kaa_ - np.diag(np.diag(reg.Kaa_)), 0.0)
    assert reg.n_context_features_ == 6 and reg.n_actions_ == 4 and reg.gauge_ == "minimum-norm"
    assert reg.solver_ == "exact" and reg.constant_feature_ == 0 and s.n_events == len(r)


def test_exact_solve_equals_long_run_gradient_descent_from_zero(rng):
    X, A, r = click_log(rng, N=400, p=4, m=3, density=0.5)
    reg = QuadraticRewardRegressor().fit(X, A, r)
    Z = design(X, A, 3)
    N = len(r)
    G, b = Z.T @ Z / N, Z.T @ r / N
    ev = np.linalg.eigvalsh(G)
    lmax, lmin = ev[-1], ev[ev > 1e-10 * ev[-1]].min()
    steps = int(np.log(1e-13) / np.log(1 - lmin / lmax)) + 1
    assert steps < 300_000
    theta = np.zeros(Z.shape[1])
    for _ in range(steps):  # plain gradient descent on (1/2N)‖Zθ − r‖² from zero
        theta -= (G @ theta - b) / lmax
    np.testing.assert_allclose(K_to_theta(reg.K_, 4, 3), theta, rtol=0, atol=1e-8 * np.abs(theta).max())


def test_paper_gradient_descent_on_statistics_equals_raw_events(rng):
    p, m, N = 4, 3, 300
    X = np.hstack([np.ones((N, 1)), rng.normal(size=(N, p - 1)) * [0.5, 1.0, 0.3] + [0.2, -0.1, 0.4]])
    A = rng.integers(0, m, N)
    r = rng.normal(size=N)
    epochs, step, wepochs, wstep = 300, 0.01, 200, 0.005
    reg = QuadraticRewardRegressor(
        solver="paper", epochs=epochs, step=step, whitened_epochs=wepochs, whitened_step=wstep
    ).fit(X, A, r)
    # the reference: gradient descent on the raw events
    Z = design(X, A, m)
    theta = np.zeros(Z.shape[1])
    for _ in range(epochs):
        theta -= step * Z.T @ (Z @ theta - r) / N
    T = reg.whitening_
    Xw = X @ T.T  # ψc' = Tψc
    np.testing.assert_allclose(Xw[:, 0], 1.0, atol=1e-12)
    np.testing.assert_allclose(Xw[:, 1:].mean(0), 0.0, atol=1e-10)
    np.testing.assert_allclose(np.cov(Xw[:, 1:].T, bias=True), np.eye(p - 1), atol=1e-10)
    Tt = np.eye(p + m)
    Tt[:p, :p] = T
    Ti = np.linalg.inv(Tt)
    Zw = design(Xw, A, m)
    thw = K_to_theta(Ti.T @ theta_to_K(theta, p, m) @ Ti, p, m)  # K' with φ'ᵀK'φ' = φᵀKφ
    for _ in range(wepochs):
        thw -= wstep * Zw.T @ (Zw @ thw - r) / N
    K = Tt.T @ theta_to_K(thw, p, m) @ Tt
    np.testing.assert_allclose(reg.K_, K, rtol=1e-9, atol=1e-11)
    assert len(reg.loss_history_) == epochs + wepochs
    assert np.all(np.diff(reg.loss_history_[:epochs]) <= 1e-15)


def test_paper_solver_reports_divergence(rng):
    X, A, r = click_log(rng, N=200)
    with pytest.raises(RuntimeError, match=r"step 0\.5 exceeds the stability bound 2/λmax"):
        QuadraticRewardRegressor(solver="paper", step=0.5, epochs=200).fit(X, A, r)
    with pytest.raises(RuntimeError, match="diverged"):
        BilinearRewardRegressor(solver="paper", step=5.0, epochs=200).fit(X, A, r)


def test_ranking_gauge_keeps_predictions_and_changes_Kca(rng):
    X, A, r = click_log(rng)
    mn = QuadraticRewardRegressor().fit(X, A, r)
    rk = QuadraticRewardRegressor(gauge="ranking").fit(X, A, r)
    m = 4
    for a in range(m):
        acts = np.full(len(r), a)
        np.testing.assert_allclose(rk.predict(X, acts), mn.predict(X, acts), rtol=0, atol=1e-9)
    assert np.abs(rk.Kca_ - mn.Kca_).max() > 1e-3
    np.testing.assert_array_equal(rk.Kca_[0], 0.0)  # constant row moved into Kaa
    np.testing.assert_allclose(rk.Kca_.sum(axis=1), 0.0, atol=1e-10)  # rows centred over actions
    assert rk.gauge_ == "ranking"
    # same ranking of actions, hence the same policy
    np.testing.assert_array_equal(rk.scores(X).argmax(1), mn.scores(X).argmax(1))


def test_scores_are_predictions_without_the_context_term(rng):
    X, A, r = click_log(rng)
    reg = QuadraticRewardRegressor().fit(sp.csr_matrix(X), A, r)
    S = reg.scores(X)
    assert S.shape == (len(r), 4)
    kcc = np.einsum("ni,ij,nj->n", X, reg.Kcc_, X)
    for a in range(4):
        np.testing.assert_allclose(S[:, a] + kcc, reg.predict(X, np.full(len(r), a)), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(reg.scores(sp.csr_matrix(X)), S, rtol=1e-14, atol=1e-12)


def test_dense_action_features(rng):
    N, p, m = 300, 4, 3
    X = np.hstack([np.ones((N, 1)), rng.normal(size=(N, p - 1))])
    Af = rng.normal(size=(N, m))
    r = rng.normal(size=N)
    reg = QuadraticRewardRegressor().fit(X, Af, r)
    Z = design(X, Af, m, one_hot=False)
    lstsq = np.linalg.lstsq(Z, r, rcond=None)[0]
    np.testing.assert_allclose(reg.predict(X, Af), Z @ lstsq, rtol=1e-8, atol=1e-8)
    assert reg.n_actions_ is None and reg.n_action_features_ == m
    with pytest.raises(ValueError, match="one-hot"):
        reg.scores(X)


def test_partial_fit_and_fit_statistics_match_fit(rng):
    X, A, r = click_log(rng)
    whole = QuadraticRewardRegressor().fit(X, A, r)
    inc = QuadraticRewardRegressor()
    inc.partial_fit(X[:200], A[:200], r[:200], n_actions=4, refit=False)
    assert not hasattr(inc, "K_")
    inc.partial_fit(X[200:], A[200:], r[200:])
    np.testing.assert_allclose(inc.K_, whole.K_, rtol=1e-7, atol=1e-7)
    s1 = stats_of(X[:300], A[:300], r[:300], 4)
    s1.merge(stats_of(X[300:], A[300:], r[300:], 4))
    dist = QuadraticRewardRegressor().fit_statistics(s1)
    np.testing.assert_allclose(dist.predict(X, A), whole.predict(X, A), rtol=1e-9, atol=1e-9)


def test_bilinear_regressor(rng):
    X, A, r = click_log(rng)
    reg = BilinearRewardRegressor().fit(sp.csr_matrix(X), A, r, n_actions=4)
    Z = design(X, A, 4, quadratic=False)
    lstsq = np.linalg.lstsq(Z, r, rcond=None)[0]
    np.testing.assert_allclose(reg.B_.ravel(), lstsq, rtol=0, atol=1e-8 * np.abs(lstsq).max())
    np.testing.assert_allclose(reg.predict(X, A), np.einsum("ni,ik,nk->n", X, reg.B_, np.eye(4)[A]), atol=1e-10)
    np.testing.assert_allclose(reg.scores(X), X @ reg.B_, rtol=1e-13, atol=1e-12)
    assert reg.gauge_ == "minimum-norm" and reg.n_actions_ == 4
    with pytest.raises(ValueError, match="design 'bilinear'"):
        reg.fit_statistics(stats_of(X, A, r, 4))


def test_bilinear_paper_solver_on_statistics_equals_raw_events(rng):
    N, p, m = 200, 3, 2
    X = np.hstack([np.ones((N, 1)), rng.normal(size=(N, p - 1)) + 0.3])
    A = rng.integers(0, m, N)
    r = rng.normal(size=N)
    reg = BilinearRewardRegressor(solver="paper", epochs=200, whitened_epochs=100, whitened_step=0.01).fit(X, A, r)
    Z = design(X, A, m, quadratic=False)
    th = np.zeros(p * m)
    for _ in range(200):
        th -= 0.01 * Z.T @ (Z @ th - r) / N
    T = reg.whitening_
    Zw = design(X @ T.T, A, m, quadratic=False)
    Bw = np.linalg.solve(T.T, th.reshape(p, m))  # B = TᵀB'
    thw = Bw.ravel()
    for _ in range(100):
        thw -= 0.01 * Zw.T @ (Zw @ thw - r) / N
    np.testing.assert_allclose(reg.B_, T.T @ thw.reshape(p, m), rtol=1e-9, atol=1e-11)


def test_estimator_contract(rng):
    X, A, r = click_log(rng, N=200)
    reg = QuadraticRewardRegressor(ridge=0.1, gauge="ranking")
    assert reg.get_params()["gauge"] == "ranking"
    c = clone(reg)
    assert c.get_params() == reg.get_params()
    assert reg.fit(X, A, r) is reg
    again = pickle.loads(pickle.dumps(reg))
    np.testing.assert_array_equal(again.predict(X, A), reg.predict(X, A))
    assert again.statistics_.n_events == 200
    # ridge > 0 is the minimum-norm ridge solution of (G + ridge·N·diag(w))θ = b, w sparing the
    # per-article and the constant feature's terms (docs/design/lga_batch.md §4)
    s = reg.statistics_
    G, b = np.asarray(s.gram), np.asarray(s.moment)
    w = _core.ridge_penalty(s, s.constant_feature)
    theta = np.linalg.lstsq(G + 0.1 * 200 * np.diag(w), b, rcond=None)[0]
    mn = QuadraticRewardRegressor(ridge=0.1, gauge="minimum-norm").fit(X, A, r)
    np.testing.assert_allclose(K_to_theta(mn.K_, 6, 4), theta, rtol=0, atol=1e-9 * np.abs(theta).max())


# ---- errors ------------------------------------------------------------------------------------------
def test_not_fitted():
    for reg in (QuadraticRewardRegressor(), BilinearRewardRegressor()):
        with pytest.raises(NotFittedError, match="not fitted"):
            reg.predict(np.ones((2, 3)), np.zeros(2, dtype=int))
        with pytest.raises(NotFittedError):
            reg.scores(np.ones((2, 3)))
        with pytest.raises(NotFittedError):
            reg.refit()
    with pytest.raises(NotFittedError, match="not fitted"):
        _ = _core.QuadraticRewardModel().K


def test_bad_inputs_name_the_argument(rng):
    X, A, r = click_log(rng, N=50)
    reg = QuadraticRewardRegressor()
    Xn = X.copy()
    Xn[3, 2] = np.nan
    with pytest.raises(ValueError, match=r"contexts contains a non-finite value \(nan\) at \[3, 2\]"):
        reg.fit(Xn, A, r)
    rn = r.copy()
    rn[7] = np.inf
    with pytest.raises(ValueError, match=r"rewards contains a non-finite value \(inf\) at \[7\]"):
        reg.fit(X, A, rn)
    with pytest.raises(ValueError, match="rewards must have one entry per event"):
        reg.fit(X, A, r[:-1])
    with pytest.raises(ValueError, match="actions must have one entry per event"):
        reg.fit(X, A[:-1], r)
    with pytest.raises(ValueError, match="contexts must be a 2-D array"):
        reg.fit(X[:, 0], A, r)
    with pytest.raises(ValueError, match="actions as integer indices must be 1-D"):
        reg.fit(X, A[:, None], r)
    with pytest.raises(ValueError, match="float array with 1 dimension"):
        reg.fit(X, A.astype(float), r)
    with pytest.raises(IndexError, match=r"actions\[0\] = 9 is out of range \[0, 4\)"):
        reg.fit(X, np.r_[9, A[1:]], r, n_actions=4)
    with pytest.raises(IndexError, match="out of range"):
        reg.fit(X, np.r_[-1, A[1:]], r, n_actions=4)
    with pytest.raises(ValueError, match="at least one"):
        reg.fit(X[:0], A[:0], r[:0], n_actions=4)
    with pytest.raises(ValueError, match="solver must be 'exact' or 'paper', got 'sgd'"):
        QuadraticRewardRegressor(solver="sgd").fit(X, A, r)
    with pytest.raises(ValueError, match="gauge must be 'minimum-norm' or 'ranking', got 'pretty'"):
        QuadraticRewardRegressor(gauge="pretty").fit(X, A, r)
    with pytest.raises(ValueError, match="ridge must be a finite number >= 0"):
        QuadraticRewardRegressor(ridge=-1.0).fit(X, A, r)
    with pytest.raises(ValueError, match="needs a constant context feature"):
        QuadraticRewardRegressor(gauge="ranking").fit(X[:, 1:], A, r)
    with pytest.raises(ValueError, match="constant_feature = 2 is not 1 in every event"):
        QuadraticRewardRegressor(constant_feature=2).fit(X, A, r)
    fitted = QuadraticRewardRegressor().fit(X, A, r)
    with pytest.raises(ValueError, match="contexts must have 6 feature columns"):
        fitted.predict(X[:, :5], A)
    with pytest.raises(IndexError, match="out of range"):
        fitted.predict(X, np.full(len(r), 4))
    with pytest.raises(ValueError, match="design must be 'quadratic' or 'bilinear'"):
        RewardStatistics("cubic", 3, 2, True)


def test_bad_csr_inputs(rng):
    s = RewardStatistics("quadratic", 4, 2, True)
    A, r = np.array([0, 1]), np.array([1.0, 0.0])
    unsorted = sp.csr_matrix((np.ones(3), np.array([2, 1, 0]), np.array([0, 2, 3])), shape=(2, 4))
    assert not unsorted.has_sorted_indices
    with pytest.raises(ValueError, match="strictly increasing within a row"):
        s.accumulate(unsorted, A, r)
    bad = sp.csr_matrix((np.ones(2), np.array([0, 1]), np.array([0, 1, 2])), shape=(2, 4))
    bad.indices[1] = 7
    with pytest.raises(ValueError, match=r"contexts.indices\[1\] = 7 is out of range \[0, 4\)"):
        s.accumulate(bad, A, r)
    nan = sp.csr_matrix((np.array([1.0, np.nan]), np.array([0, 1]), np.array([0, 1, 2])), shape=(2, 4))
    with pytest.raises(ValueError, match="contexts.data contains a non-finite value"):
        s.accumulate(nan, A, r)
    with pytest.raises(ValueError, match="format 'csc'"):
        s.accumulate(sp.csc_matrix(np.ones((2, 4))), A, r)
    with pytest.raises(ValueError, match="contexts must have 4 feature columns"):
        s.accumulate(np.ones((2, 3)), A, r)
    with pytest.raises(ValueError, match="integer indices"):
        s.accumulate(np.ones((2, 4)), np.ones((2, 2)), r)
    # the estimator sorts unsorted CSR indices itself (and accepts non-binary values)
    reg = QuadraticRewardRegressor().fit(unsorted * 2.0, A, r, n_actions=2)
    np.testing.assert_allclose(reg.predict(unsorted.toarray() * 2.0, A), reg.predict(unsorted * 2.0, A), atol=1e-12)
    assert s.n_events == 0


@pytest.mark.parametrize("cls", [QuadraticRewardRegressor, BilinearRewardRegressor])
def test_unseen_actions_get_zero_parameters(rng, cls):
    X, A, r = click_log(rng, N=200, m=3)
    reg = cls().fit(sp.csr_matrix(X), A, r, n_actions=5)  # actions 3 and 4 never logged
    assert reg.n_actions_ == 5
    S = reg.scores(X)
    assert S.shape == (200, 5) and np.all(np.isfinite(S))
    np.testing.assert_array_equal(S[:, 3:], 0.0)
    small = cls().fit(X, A, r, n_actions=3)
    np.testing.assert_allclose(reg.predict(X, A), small.predict(X, A), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("values", ["binary", "real"])
def test_bilinear_part_of_quadratic_statistics(rng, values):
    X, A, r = click_log(rng, N=700, p=8)
    if values == "real":
        X = X * rng.uniform(0.5, 2.0, size=X.shape)
    quad = stats_of(sp.csr_matrix(X), A, r, 4, "quadratic")
    quad.accumulate(sp.csr_matrix(X[:100]), A[:100], r[:100])  # two batches
    direct = stats_of(sp.csr_matrix(X), A, r, 4, "bilinear")
    direct.accumulate(sp.csr_matrix(X[:100]), A[:100], r[:100])
    part = quad.bilinear_part()
    assert part.design == "bilinear" and part.n_parameters == direct.n_parameters
    assert part.n_events == direct.n_events and part.sum_squared_rewards == direct.sum_squared_rewards
    if values == "binary":  # integer counts scaled by powers of two: bit-identical
        np.testing.assert_array_equal(part.gram, direct.gram)
        np.testing.assert_array_equal(part.moment, direct.moment)
    else:
        np.testing.assert_allclose(part.gram, direct.gram, rtol=1e-13, atol=1e-12)
        np.testing.assert_allclose(part.moment, direct.moment, rtol=1e-13, atol=1e-12)
    np.testing.assert_array_equal(part.context_gram, direct.context_gram)
    with pytest.raises(ValueError, match="bilinear_part needs quadratic statistics"):
        direct.bilinear_part()


# ---- re-gauging, the dense solve, scikit-learn conventions --------------------------------------------
def test_with_gauge_is_a_fresh_ranking_fit_and_leaves_the_original(rng):
    X, A, r = click_log(rng)
    mn = QuadraticRewardRegressor().fit(X, A, r)
    K_before = np.array(mn.K_)
    rk = mn.with_gauge("ranking")
    fresh = QuadraticRewardRegressor(gauge="ranking").fit(X, A, r)
    assert rk is not mn and rk.gauge == rk.gauge_ == "ranking"
    np.testing.assert_allclose(rk.K_, fresh.K_, rtol=0, atol=1e-12 * np.abs(fresh.K_).max())
    np.testing.assert_array_equal(rk.Kca_, rk.K_[:6, 6:])
    np.testing.assert_allclose(rk.predict(X, A), mn.predict(X, A), rtol=0, atol=1e-9)
    assert rk.statistics_ is mn.statistics_ and rk.train_rmse_ == mn.train_rmse_
    # the original is unchanged
    assert mn.gauge == mn.gauge_ == "minimum-norm"
    np.testing.assert_array_equal(mn.K_, K_before)
    with pytest.raises(ValueError, match="cannot re-gauge a 'ranking' fit to 'minimum-norm'"):
        fresh.with_gauge("minimum-norm")
    with pytest.raises(ValueError, match="gauge must be 'minimum-norm' or 'ranking', got 'centred'"):
        mn.with_gauge("centred")
    with pytest.raises(NotFittedError):
        QuadraticRewardRegressor().with_gauge("ranking")
    no_constant = QuadraticRewardRegressor().fit(X[:, 1:], A, r)
    with pytest.raises(ValueError, match="needs a constant context feature"):
        no_constant.with_gauge("ranking")


def test_dense_min_norm_solve_equals_the_statistics_solve(rng):
    X, A, r = click_log(rng)
    reg = QuadraticRewardRegressor().fit(X, A, r)
    s = reg.statistics_
    G, b = np.asarray(s.gram), np.asarray(s.moment)
    theta = _core.solve_min_norm(G, b)  # dense: no block elimination of the actions
    ref = K_to_theta(reg.K_, 6, 4)
    # (the dense solve pivots without the block elimination of the actions: the same solution)
    np.testing.assert_allclose(theta, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    lstsq = np.linalg.lstsq(design(X, A, 4), r, rcond=None)[0]
    np.testing.assert_allclose(theta, lstsq, rtol=0, atol=1e-9 * np.abs(lstsq).max())
    # a ridge in units of G (the statistics path passes ridge·N and the penalty weights)
    ridge = QuadraticRewardRegressor(ridge=0.1, gauge="minimum-norm").fit(X, A, r)
    w = _core.ridge_penalty(s, s.constant_feature)
    np.testing.assert_allclose(
        _core.solve_min_norm(G, b, 0.1 * len(r), w),
        K_to_theta(ridge.K_, 6, 4),
        rtol=0,
        atol=1e-9 * np.abs(ridge.K_).max(),
    )
    # parameters invisible to the data (G_tt = 0) are 0
    G0, b0 = np.zeros((3, 3)), np.zeros(3)
    G0[0, 0], b0[0] = 2.0, 4.0
    np.testing.assert_allclose(_core.solve_min_norm(G0, b0), [2.0, 0.0, 0.0], rtol=1e-7)


def test_dense_min_norm_solve_names_bad_arguments():
    G, b = np.eye(3), np.ones(3)
    with pytest.raises(ValueError, match="G must be a 2-D array"):
        _core.solve_min_norm(np.ones(3), b)
    with pytest.raises(ValueError, match="G must be square, got 3x2"):
        _core.solve_min_norm(np.ones((3, 2)), b)
    with pytest.raises(ValueError, match=r"b must have one entry per row of G \(3\), got 2"):
        _core.solve_min_norm(G, np.ones(2))
    with pytest.raises(ValueError, match="ridge must be a finite number >= 0, got -1"):
        _core.solve_min_norm(G, b, -1.0)
    with pytest.raises(ValueError, match="G contains a non-finite value"):
        _core.solve_min_norm(np.diag([1.0, np.nan, 1.0]), b)
    with pytest.raises(ValueError, match="b contains a non-finite value"):
        _core.solve_min_norm(G, np.array([1.0, np.inf, 0.0]))
    with pytest.raises(ValueError, match="G must be symmetric"):
        _core.solve_min_norm(np.triu(np.ones((3, 3))) + np.eye(3), b)


def test_numerical_rank_is_the_rank_latent_goal_analysis_checks(rng):
    from lga_cpp import LatentGoalAnalysis, numerical_rank

    X, A, r = click_log(rng)
    K = QuadraticRewardRegressor(gauge="ranking").fit(X, A, r).K_
    lga = LatentGoalAnalysis(n_components=0).fit(K, 6)
    assert numerical_rank(K[:6, 6:]) == lga.rank_ == 3  # ranking gauge: Kca's rows centred over 4 actions
    low = rng.normal(size=(8, 2)) @ rng.normal(size=(2, 5))
    assert numerical_rank(low) == 2 == np.linalg.matrix_rank(low)
    assert numerical_rank(np.zeros((3, 4))) == 0 and numerical_rank(np.zeros((0, 4))) == 0
    assert numerical_rank(np.diag([1.0, 1e-11])) == 1 and numerical_rank(np.diag([1.0, 1e-11]), rtol=1e-12) == 2
    with pytest.raises(ValueError, match="A must be a 2-D array"):
        numerical_rank(np.ones(3))
    with pytest.raises(ValueError, match="rtol must be a finite number >= 0, got -1"):
        numerical_rank(np.eye(2), rtol=-1.0)
    with pytest.raises(ValueError, match="A contains a non-finite value"):
        numerical_rank(np.array([[1.0, np.nan]]))


@pytest.mark.parametrize("cls", [QuadraticRewardRegressor, BilinearRewardRegressor])
def test_n_features_in_and_sparse_input_tag(rng, cls):
    from sklearn.utils import get_tags

    X, A, r = click_log(rng)
    dense = cls().fit(X, A, r)
    sparse = cls().fit(sp.csr_matrix(X), A, r)
    assert dense.n_features_in_ == sparse.n_features_in_ == X.shape[1] == dense.n_context_features_
    np.testing.assert_allclose(sparse.predict(sp.csr_matrix(X), A), dense.predict(X, A), rtol=1e-12, atol=1e-12)
    assert not hasattr(cls(), "n_features_in_")
    assert get_tags(cls()).input_tags.sparse is True

"""The methods of Fig. 3: identities between them, invariances, agreement with the regressions."""

from __future__ import annotations

import numpy as np
import pytest
from _recommend_data import tiny_log

from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend, oracle_policy, split_log
from lga_cpp.recommend import _regression as reg
from lga_cpp.recommend.evaluation import expected_nctr
from lga_cpp.recommend.methods import _prefix_solve, active_columns, lga_affine
from lga_cpp.regression import BilinearRewardRegressor, QuadraticRewardRegressor


@pytest.fixture(scope="module")
def data():
    log, P = tiny_log(n=12000, p=10, m=6, pool=4, seed=7)
    return log, P


def _choices(pol, log):
    return model_recommend(pol, log.pool_indptr, log.pool_indices, contexts=log.contexts)


def test_lga_at_full_rank_equals_the_quadratic_model(data):
    log, _ = data
    model = RecommenderMethods(n_components=10, methods=("lga",), gauges=("minimum-norm", "ranking")).fit(log)
    full = QuadraticRewardRegressor(solver="exact").fit(log.contexts, log.displayed, log.clicks, log.n_articles)
    ref = model_recommend(full.scores(log.contexts), log.pool_indptr, log.pool_indices)
    for gauge in ("minimum-norm", "ranking"):
        rank = model.ranks_[(gauge, "exact")]
        assert 1 <= rank <= log.n_articles
        pol = model.policies_[("lga", gauge, "exact", rank)]
        ch = _choices(pol, log)
        np.testing.assert_array_equal(ch, ref)
        assert log_nctr(log, ch).nctr == log_nctr(log, ref).nctr
        # beyond the rank nothing is fitted, and it is reported
        assert ("lga", gauge, "exact", rank + 1) not in model.policies_
        assert any(s[3] == rank + 1 for s in model.skipped_)


def test_lga_policy_is_independent_of_v_s_but_the_no_cost_variant_is_not(data, rng):
    log, _ = data
    cols = active_columns(log.contexts)
    X = log.contexts[:, cols]
    stats = reg.statistics("quadratic", X, log.displayed, log.clicks, log.n_articles)
    K = np.asarray(reg.fit_quadratic(stats, gauge="ranking").K_)
    p = X.shape[1]
    lga = reg.fit_lga(K, p, 3)
    Kaa = np.diag(K)[p:]
    before = {c: lga_affine(lga, Kaa, c) for c in (True, False)}
    v, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    lga.set_latent_basis(v, np.array([0.2, 3.0, 11.0]))
    after = {c: lga_affine(lga, Kaa, c) for c in (True, False)}

    def pick(Wb):
        return model_recommend(X @ Wb[0] + Wb[1], log.pool_indptr, log.pool_indices)

    np.testing.assert_array_equal(pick(before[True]), pick(after[True]))
    np.testing.assert_allclose(before[True][0], after[True][0], atol=1e-10)
    np.testing.assert_allclose(before[True][1], after[True][1], atol=1e-10)
    assert np.mean(pick(before[False]) != pick(after[False])) > 0.01


def test_oracle_beats_every_method_held_out(data):
    log, P = data
    fit, ev = split_log(log, "held-out")
    model = RecommenderMethods(n_components=3).fit(fit)
    order = np.argsort(log.timestamps, kind="stable")
    Pev = P[order][len(fit) :]
    och = oracle_policy(ev, Pev)
    oracle = expected_nctr(Pev, och, ev.pool_indptr, ev.pool_indices)
    assert model.policies_
    values = {
        key: expected_nctr(Pev, _choices(pol, ev), ev.pool_indptr, ev.pool_indices)
        for key, pol in model.policies_.items()
    }
    for key, v in values.items():
        assert v <= oracle + 1e-12, key
    assert max(values.values()) > 1.5  # the methods do learn something (the random policy scores 1)
    # the replay estimate of the oracle covers its true value
    r = log_nctr(ev, och)
    assert r.ci_low <= oracle <= r.ci_high


def test_pca_prefix_statistics_equal_a_direct_fit(data):
    log, _ = data
    rng = np.random.default_rng(1)
    x = np.hstack([np.ones((len(log), 1)), rng.normal(size=(len(log), 4))])
    m = log.n_articles
    for kind in ("quadratic", "bilinear"):
        stats = reg.statistics(kind, x, log.displayed, log.clicks, m)
        for k in (1, 3, 5):
            lin, b = _prefix_solve(stats, kind, k, m)
            xs = np.ascontiguousarray(x[:, :k])
            if kind == "quadratic":
                direct = QuadraticRewardRegressor().fit(xs, log.displayed, log.clicks, m).scores(xs)
            else:
                direct = BilinearRewardRegressor().fit(xs, log.displayed, log.clicks, m).scores(xs)
            mine = xs @ lin + b
            # scores agree up to a per-visit constant (the Kcc term, constant over the articles)
            d = (mine - mine.mean(1, keepdims=True)) - (direct - direct.mean(1, keepdims=True))
            assert np.abs(d).max() < 1e-8 * max(1.0, np.abs(direct).max()), (kind, k)


def test_blr_svd_at_full_rank_equals_the_bilinear_model(data):
    log, _ = data
    model = RecommenderMethods(n_components=[log.n_articles], methods=("blr-svd",)).fit(log)
    bl = BilinearRewardRegressor().fit(log.contexts, log.displayed, log.clicks, log.n_articles)
    ref = model_recommend(bl.scores(log.contexts), log.pool_indptr, log.pool_indices)
    np.testing.assert_array_equal(_choices(model.policies_[("blr-svd", None, "exact", log.n_articles)], log), ref)


def test_pca_methods_fit_every_n_and_n0_is_context_free(data):
    log, _ = data
    model = RecommenderMethods(n_components=4, methods=("pca-qr", "pca-blr")).fit(log)
    for mm in ("pca-qr", "pca-blr"):
        assert sorted(n for (m_, _, _, n) in model.policies_ if m_ == mm) == [0, 1, 2, 3, 4]
        assert not model.policies_[(mm, None, "exact", 0)].W_.any()  # n = 0: x = [1], a bias per article


def test_bad_methods_solvers_gauges(data):
    log, _ = data
    with pytest.raises(ValueError, match="unknown method 'svd'"):
        RecommenderMethods(methods=("svd",)).fit(log)
    with pytest.raises(ValueError, match="unknown solver 'sgd'"):
        RecommenderMethods(solvers=("sgd",)).fit(log)
    with pytest.raises(ValueError, match="unknown gauge 'centred'"):
        RecommenderMethods(gauges=("centred",)).fit(log)
    with pytest.raises(ValueError, match="n_components must be >= 0"):
        RecommenderMethods(n_components=-1).fit(log)
    bad = log.subset(np.arange(10))
    bad.contexts = bad.contexts.tolil()
    bad.contexts[3, 0] = 0
    bad.contexts = bad.contexts.tocsr()
    bad.contexts.eliminate_zeros()
    with pytest.raises(ValueError, match="constant feature"):
        RecommenderMethods().fit(bad)


def test_paper_solver_agrees_with_the_exact_one(data):
    log, _ = data
    small = log.subset(np.arange(4000))
    model = RecommenderMethods(
        n_components=[1], methods=("lga", "blr-svd"), solvers=("exact", "paper"), gauges=("ranking",)
    ).fit(small)
    for method, gauge in (("lga", "ranking"), ("blr-svd", None)):
        a = _choices(model.policies_[(method, gauge, "exact", 1)], small)
        b = _choices(model.policies_[(method, gauge, "paper", 1)], small)
        assert np.mean(a == b) > 0.95, method


def test_second_gauge_is_a_regauge_of_one_solve(data):
    log, _ = data
    cols = active_columns(log.contexts)
    stats = reg.statistics("quadratic", log.contexts[:, cols], log.displayed, log.clicks, log.n_articles)
    mn = reg.fit_quadratic(stats, gauge="minimum-norm")
    direct = reg.fit_quadratic(stats, gauge="ranking")
    re = mn.with_gauge("ranking")
    assert re.gauge_ == "ranking" and mn.gauge_ == "minimum-norm"  # the source is not modified
    np.testing.assert_allclose(re.K_, direct.K_, rtol=0, atol=1e-12 * np.abs(direct.K_).max())
    same = mn.with_gauge("minimum-norm")  # the same gauge: K unchanged (an equal new estimator)
    assert same is not mn and same.gauge_ == "minimum-norm" and np.array_equal(same.K_, mn.K_)
    with pytest.raises(ValueError, match="cannot re-gauge a 'ranking' fit"):
        direct.with_gauge("minimum-norm")
    # RecommenderMethods with both gauges: one solve, both policies as with one gauge each
    both = RecommenderMethods(n_components=2, methods=("lga",), gauges=("ranking", "minimum-norm")).fit(log)
    for g in ("ranking", "minimum-norm"):
        one = RecommenderMethods(n_components=2, methods=("lga",), gauges=(g,)).fit(log)
        for n in (0, 1, 2):
            a, b = both.policies_[("lga", g, "exact", n)], one.policies_[("lga", g, "exact", n)]
            np.testing.assert_array_equal(_choices(a, log), _choices(b, log))


def test_pca_from_the_statistics_gram_is_sklearns_pca_bit_for_bit(data):
    from sklearn.decomposition import PCA

    from lga_cpp.recommend.methods import pca_covariance_eigh

    log, _ = data
    X = log.contexts[:, 1:].tocsr()  # binary, the constant feature set aside
    gram = (X.T @ X).toarray()  # exact counts (what the statistics hold)
    for k in (1, 4, X.shape[1]):
        ref = PCA(n_components=k, svd_solver="covariance_eigh").fit(X)
        W, mu = pca_covariance_eigh(X, k, gram)
        np.testing.assert_array_equal(W, ref.components_.T)
        assert W.strides == ref.components_.T.strides  # products with it (BLAS) round alike
        np.testing.assert_array_equal(mu, ref.mean_)
    # and the fitted PCA methods do not depend on whether the statistics of the fit or a pass over the
    # events gave XᵀX and the column counts (both exact: the means are counts / N)
    with_stats = RecommenderMethods(
        n_components=3, methods=("lga", "pca-qr", "pca-blr"), gauges=("ranking",), pca_statistics="accumulated"
    ).fit(log)
    assert with_stats.pca_statistics_ == {"pca-qr": "accumulated", "pca-blr": "accumulated"}
    alone = RecommenderMethods(n_components=3, methods=("pca-qr", "pca-blr")).fit(log)
    for key, pol in alone.policies_.items():
        np.testing.assert_array_equal(pol.W_, with_stats.policies_[key].W_)
        np.testing.assert_array_equal(pol.bias_, with_stats.policies_[key].bias_)


def test_pca_without_the_copy_of_x_equals_the_formula_on_the_copy(data, rng):
    from lga_cpp.recommend.methods import pca_coordinates, pca_covariance_eigh

    log, _ = data
    X = log.contexts
    rest = np.arange(1, X.shape[1])
    Xr = X[:, rest].tocsr()  # the copy the coordinates are computed without
    gram = (Xr.T @ Xr).toarray()
    W, mu = pca_covariance_eigh(Xr, 4, gram)
    W2, mu2 = pca_covariance_eigh(None, 4, gram, n_rows=X.shape[0], mean=np.asarray(X.mean(axis=0)).ravel()[rest])
    np.testing.assert_array_equal(W, W2)
    np.testing.assert_array_equal(mu, mu2)
    with pytest.raises(ValueError, match="both n_rows and mean"):
        pca_covariance_eigh(None, 4, gram, n_rows=X.shape[0])
    x = pca_coordinates(X, rest, W, mu, chunk=777)  # chunks that do not divide N
    np.testing.assert_array_equal(x[:, 0], 1.0)
    np.testing.assert_array_equal(x[:, 1:], np.asarray(Xr @ W) - mu @ W)
    # valued contexts (negative entries too): adding 1·0.0 for the constant column changes no sum
    Xv = X.copy()
    Xv.data = rng.normal(size=Xv.nnz)
    Xv[:, 0] = 1.0
    Xv = Xv.tocsr()
    np.testing.assert_array_equal(pca_coordinates(Xv, rest, W, mu)[:, 1:], np.asarray(Xv[:, rest].tocsr() @ W) - mu @ W)


def test_select_columns_equals_scipys_selection_and_shares_the_values(data):
    import scipy.sparse as sp

    from lga_cpp.recommend.methods import select_columns

    log, _ = data
    X = log.contexts.copy()
    X.data = np.arange(1.0, X.nnz + 1.0)  # distinct values: any reordering would show
    X = X[:, :8].tocsr()
    spread = np.array([0, 1, 2, 4, 5, 7, 8, 9])  # columns 3 and 6 of a 10-column log never active
    X = sp.csr_matrix((X.data, spread[X.indices], X.indptr), shape=(X.shape[0], 10))
    cols = active_columns(X)
    np.testing.assert_array_equal(cols, spread)
    ref = X[:, cols].tocsr()
    out = select_columns(X, cols)
    for name in ("data", "indices", "indptr"):
        np.testing.assert_array_equal(getattr(out, name), getattr(ref, name))
    assert out.shape == ref.shape and np.shares_memory(out.data, X.data)
    out.sort_indices()  # already sorted: the shared values stay where they are
    np.testing.assert_array_equal(out.data, ref.data)
    # columns that drop stored entries: scipy's selection (a copy)
    few = np.array([0, 2, 5])
    sel = select_columns(X, few)
    assert (sel != X[:, few]).nnz == 0 and not np.shares_memory(sel.data, X.data)
    # rows with a duplicate entry (not canonical): a copy too, so summing it leaves X alone
    dup = sp.csr_matrix((np.ones(3), np.array([1, 1, 4]), np.array([0, 2, 3])), shape=(2, 5))
    sel = select_columns(dup, np.arange(5))
    sel.sum_duplicates()
    np.testing.assert_array_equal(dup.indices, [1, 1, 4])
    assert sel[0, 1] == 2.0


def test_statistics_and_active_columns_computed_once_give_the_fit_on_the_log(data):
    from lga_cpp.recommend.distributed import methods_statistics
    from lga_cpp.recommend.methods import statistics_kinds

    log, _ = data
    methods = ("lga", "blr-svd")
    assert statistics_kinds(methods) == ("quadratic", "bilinear") and statistics_kinds(("pca-qr",)) == ()
    columns, stats = methods_statistics(log, methods, n_shards=3)
    np.testing.assert_array_equal(columns, active_columns(log.contexts))
    assert set(stats) == {"quadratic"}  # binary contexts: blr-svd reads its statistics off the quadratic ones
    given = RecommenderMethods(n_components=2, methods=methods, gauges=("ranking",))
    given.fit(log, statistics=stats, active_columns=columns)
    alone = RecommenderMethods(n_components=2, methods=methods, gauges=("ranking",)).fit(log)
    assert given.statistics_ is stats
    np.testing.assert_array_equal(given.active_columns_, alone.active_columns_)
    assert given.policies_.keys() == alone.policies_.keys() and given.ranks_ == alone.ranks_
    for key, pol in alone.policies_.items():
        np.testing.assert_array_equal(_choices(given.policies_[key], log), _choices(pol, log))
    assert given.n_features_in_ == alone.n_features_in_ == log.n_features
    from sklearn.utils import get_tags

    assert get_tags(given).input_tags.sparse is True  # the contexts of a ClickLog are CSR
    assert methods_statistics(log, ("pca-qr",))[1] is None
    model = RecommenderMethods(n_components=1, methods=("lga",))
    with pytest.raises(ValueError, match=r"active_columns must be sorted distinct column indices in \[0, 10\)"):
        model.fit(log, active_columns=[0, 3, 2])
    with pytest.raises(ValueError, match="active_columns must include the constant feature 0"):
        model.fit(log, active_columns=[1, 2])
    with pytest.raises(ValueError, match="quadratic statistics have 10 context features"):
        model.fit(log, statistics={"quadratic": stats["quadratic"]}, active_columns=columns[:-1])


def test_the_bilinear_statistics_of_binary_contexts_are_read_off_the_quadratic_ones(data):
    from lga_cpp.recommend import _regression as reg
    from lga_cpp.recommend.methods import (
        accumulate_statistics,
        accumulated_kinds,
        bilinear_statistics,
        select_columns,
    )

    log, _ = data
    cols = active_columns(log.contexts)
    X = select_columns(log.contexts, cols)
    kinds = ("quadratic", "bilinear")
    assert accumulated_kinds(kinds, X) == ("quadratic",) and accumulated_kinds(("bilinear",), X) == ("bilinear",)
    valued = X.copy()
    valued.data = valued.data * 0.5
    assert accumulated_kinds(kinds, valued) == kinds  # valued contexts: accumulated on their own
    st = accumulate_statistics(log, X, kinds)
    assert set(st) == {"quadratic"}
    direct = reg.statistics("bilinear", X, log.displayed, log.clicks, log.n_articles)
    derived = bilinear_statistics(st, X)
    np.testing.assert_array_equal(np.asarray(derived.gram), np.asarray(direct.gram))
    np.testing.assert_array_equal(np.asarray(derived.moment), np.asarray(direct.moment))

    # blr-svd fitted on given bilinear statistics and on those read off: the same policies, bit for bit
    def fit(statistics):
        model = RecommenderMethods(n_components=2, methods=("lga", "blr-svd"), gauges=("ranking",))
        return model.fit(log, statistics=statistics, active_columns=cols)

    a, b = fit({"quadratic": st["quadratic"], "bilinear": direct}), fit(st)
    for key, pol in a.policies_.items():
        np.testing.assert_array_equal(b.policies_[key].W_, pol.W_)
        np.testing.assert_array_equal(b.policies_[key].bias_, pol.bias_)
    with pytest.raises(ValueError, match=r"blr-svd needs bilinear statistics .*got \['quadratic'\] on non-binary"):
        bilinear_statistics(st, valued)
    with pytest.raises(ValueError, match=r"the statistics given lack \['quadratic'\]"):
        fit({"bilinear": direct})

"""The statistics of the PCA baselines read off those of the contexts (projected_statistics)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from _recommend_data import tiny_log

from lga_cpp.recommend import RecommenderMethods, log_nctr, model_recommend
from lga_cpp.recommend import _regression as reg
from lga_cpp.recommend.methods import active_columns, pca_coordinates, pca_covariance_eigh, select_columns
from lga_cpp.recommend.projected_statistics import ProjectedStatistics, pca_map, project_statistics
from lga_cpp.regression import RewardStatistics


def _relative(a, b):
    return np.abs(np.asarray(a) - np.asarray(b)).max() / max(np.abs(np.asarray(b)).max(), 1e-300)


@pytest.mark.parametrize("valued", [False, True])
def test_projected_statistics_equal_those_accumulated_on_the_mapped_contexts(rng, valued):
    log, _ = tiny_log(n=4000, p=9, m=5, pool=3, seed=11)
    X = log.contexts.toarray()
    if valued:  # the identity holds for any contexts, not only binary ones
        X = X * rng.uniform(0.5, 2.0, size=X.shape)
    L = rng.normal(size=(4, X.shape[1]))
    x = X @ L.T
    m = log.n_articles
    psi = {
        kind: reg.statistics(kind, sp.csr_matrix(X), log.displayed, log.clicks, m) for kind in ("quadratic", "bilinear")
    }
    for design, source in (("quadratic", "quadratic"), ("bilinear", "quadratic"), ("bilinear", "bilinear")):
        direct = reg.statistics(design, x, log.displayed, log.clicks, m)
        mine = project_statistics(psi[source], L, design)
        assert mine.gram.shape == np.asarray(direct.gram).shape
        assert _relative(mine.gram, direct.gram) < 1e-12, (design, source)
        assert _relative(mine.moment, direct.moment) < 1e-12, (design, source)
        assert mine.n_events == direct.n_events == len(log)


def test_projected_statistics_have_the_layout_of_reward_statistics():
    for design in ("quadratic", "bilinear"):
        ref = reg.new_statistics(design, 4, 3)
        mine = ProjectedStatistics(design, 4, 3, np.zeros((1, 1)), np.zeros(1), 0)
        for i in range(4):
            for a in range(3):
                assert mine.ca_index(i, a) == ref.ca_index(i, a)
        if design == "quadratic":
            assert [mine.cc_index(i, j) for i in range(4) for j in range(i, 4)] == [
                ref.cc_index(i, j) for i in range(4) for j in range(i, 4)
            ]
            assert [mine.aa_index(a, a) for a in range(3)] == [ref.aa_index(a, a) for a in range(3)]
            with pytest.raises(ValueError, match="only diagonal"):
                mine.aa_index(0, 1)


def test_pca_map_gives_the_principal_coordinates():
    log, _ = tiny_log(n=3000, p=8, m=4, pool=3, seed=5)
    X = log.contexts
    rest = np.arange(1, X.shape[1])
    Xr = X[:, rest].tocsr()
    W, mu = pca_covariance_eigh(Xr, 3, (Xr.T @ Xr).toarray())
    L = pca_map(W, mu, rest, 0, X.shape[1])
    np.testing.assert_allclose(X @ L.T, pca_coordinates(X, rest, W, mu), rtol=0, atol=1e-14)


def test_project_statistics_errors_name_the_argument(rng):
    log, _ = tiny_log(n=500, p=5, m=3, pool=2, seed=1)
    q = reg.statistics("quadratic", log.contexts, log.displayed, log.clicks, log.n_articles)
    b = reg.statistics("bilinear", log.contexts, log.displayed, log.clicks, log.n_articles)
    with pytest.raises(ValueError, match="L must have 5 columns"):
        project_statistics(q, rng.normal(size=(2, 4)), "quadratic")
    with pytest.raises(ValueError, match="design must be"):
        project_statistics(q, rng.normal(size=(2, 5)), "cubic")
    with pytest.raises(ValueError, match="need quadratic statistics"):
        project_statistics(b, rng.normal(size=(2, 5)), "quadratic")
    dense_actions = RewardStatistics("quadratic", 5, 3, False)
    with pytest.raises(ValueError, match="one-hot actions"):
        project_statistics(dense_actions, rng.normal(size=(2, 5)), "quadratic")


@pytest.mark.parametrize("seed", [3, 21])
def test_projected_and_accumulated_pca_fits_agree(seed):
    log, _ = tiny_log(n=10000, p=12, m=7, pool=4, seed=seed)
    fits = {
        how: RecommenderMethods(
            n_components=6, methods=("lga", "blr-svd", "pca-qr", "pca-blr"), gauges=("ranking",), pca_statistics=how
        ).fit(log)
        for how in ("projected", "accumulated")
    }
    assert fits["projected"].pca_statistics_ == {"pca-qr": "projected", "pca-blr": "projected"}
    assert fits["accumulated"].pca_statistics_ == {"pca-qr": "accumulated", "pca-blr": "accumulated"}
    keys = [k for k in fits["accumulated"].policies_ if k[0] in ("pca-qr", "pca-blr")]
    assert len(keys) == 14
    agree = total = 0
    for key in keys:
        a, b = fits["projected"].policies_[key], fits["accumulated"].policies_[key]
        scale = max(np.abs(b.W_).max(), np.abs(b.bias_).max(), 1e-12)
        assert np.abs(a.W_ - b.W_).max() < 1e-8 * scale, key
        assert np.abs(a.bias_ - b.bias_).max() < 1e-8 * scale, key
        ca = model_recommend(a, log.pool_indptr, log.pool_indices, contexts=log.contexts)
        cb = model_recommend(b, log.pool_indptr, log.pool_indices, contexts=log.contexts)
        agree += int(np.sum(ca == cb))
        total += ca.shape[0]
        assert abs(log_nctr(log, ca).nctr - log_nctr(log, cb).nctr) <= 1e-3, key
    assert agree >= 0.999 * total
    # the other methods do not depend on it
    for key, pol in fits["accumulated"].policies_.items():
        if key[0] not in ("pca-qr", "pca-blr"):
            np.testing.assert_array_equal(pol.W_, fits["projected"].policies_[key].W_)


def test_pca_statistics_without_the_contexts_statistics_are_accumulated():
    log, _ = tiny_log(n=3000, p=8, m=4, pool=3, seed=2)
    only_pca = RecommenderMethods(n_components=2, methods=("pca-qr", "pca-blr")).fit(log)
    assert only_pca.pca_statistics_ == {"pca-qr": "accumulated", "pca-blr": "accumulated"}
    with_blr = RecommenderMethods(n_components=2, methods=("blr-svd", "pca-qr", "pca-blr")).fit(log)
    assert with_blr.pca_statistics_ == {"pca-qr": "accumulated", "pca-blr": "projected"}
    with pytest.raises(ValueError, match="pca_statistics must be one of"):
        RecommenderMethods(pca_statistics="cached").fit(log)


def test_projected_statistics_of_the_fit_columns(rng):
    # the fit's statistics are on the active columns only: the map is built on those
    log, _ = tiny_log(n=3000, p=10, m=4, pool=3, seed=9)
    X = log.contexts.tolil()
    X[:, 4] = 0.0  # a column never active
    log = type(log)(
        log.timestamps,
        log.displayed,
        log.clicks,
        sp.csr_matrix(X),
        log.pool_indptr,
        log.pool_indices,
        log.n_articles,
        log.article_names,
    )
    cols = active_columns(log.contexts)
    assert 4 not in cols
    fit = RecommenderMethods(n_components=3, methods=("lga", "pca-qr"), gauges=("ranking",)).fit(log)
    ref = RecommenderMethods(
        n_components=3, methods=("lga", "pca-qr"), gauges=("ranking",), pca_statistics="accumulated"
    ).fit(log)
    for n in range(4):
        key = ("pca-qr", None, "exact", n)
        np.testing.assert_allclose(fit.policies_[key].W_, ref.policies_[key].W_, rtol=1e-8, atol=1e-12)
        assert not fit.policies_[key].W_[4].any()
    assert select_columns(log.contexts, cols).shape[1] == cols.shape[0]

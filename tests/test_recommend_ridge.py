"""One λ for every method of Fig. 3, and ridge="auto" on a time-ordered validation split."""

from __future__ import annotations

import numpy as np
import pytest
from _recommend_data import tiny_log

from lga_cpp.recommend import RecommenderMethods
from lga_cpp.recommend.methods import accumulate_statistics, active_columns, statistics_kinds

NS = [0, 1, 2]


@pytest.fixture(scope="module")
def log():
    return tiny_log(n=8000, p=10, m=6, pool=4, seed=3)[0]


def _fit(log, **kw):
    return RecommenderMethods(n_components=NS, gauges=("ranking",), **kw).fit(log)


def test_the_ridge_reaches_every_method(log):
    plain, ridged = _fit(log, ridge=0.0), _fit(log, ridge=1.0)
    assert plain.ridge_ == 0.0 and ridged.ridge_ == 1.0 and ridged.ridge_search_ is None
    methods = {key[0] for key in plain.policies_}
    assert methods == {"lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr"}
    for method in methods:
        key = next(k for k in plain.policies_ if k[0] == method and k[3] == 2)
        a, b = plain.policies_[key], ridged.policies_[key]
        assert not np.allclose(a.W_, b.W_, rtol=1e-3, atol=1e-6), method


def test_a_huge_ridge_keeps_the_per_article_terms(log):
    # every interaction shrinks to 0; what is left of BLR-SVD and pca-blr at any n is the per-article
    # mean reward (the unpenalised B[0, a]): popularity's ranking
    big = _fit(log, ridge=1e8)
    pop = big.popularity_.bias_
    for key in (("blr-svd", None, "exact", 2), ("pca-blr", None, "exact", 2)):
        pol = big.policies_[key]
        np.testing.assert_allclose(pol.W_, 0.0, atol=1e-6)
        np.testing.assert_allclose(pol.bias_, pop, atol=1e-6)


def test_auto_ridge_picks_the_best_validation_lambda_and_refits_on_everything(log):
    grid = (0.0, 1e-3, 1e-1, 10.0)
    auto = _fit(log, ridge="auto", ridge_grid=grid)
    search = auto.ridge_search_
    assert search["grid"] == list(grid) and search["chosen"] == auto.ridge_
    assert search["n_train_events"] + search["n_validation_events"] == len(log)
    assert search["n_validation_events"] == round(0.25 * len(log))
    means = [e["mean_nctr"] for e in search["validation"]]
    assert [e["ridge"] for e in search["validation"]] == list(grid)
    assert auto.ridge_ == grid[int(np.argmax(means))]
    assert set(search["validation"][0]["mean_nctr_by_method"]) == {"lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr"}
    # the final fit is the fit with the chosen λ on the whole log (merged statistics: exact counts)
    direct = _fit(log, ridge=auto.ridge_)
    assert direct.policies_.keys() == auto.policies_.keys()
    for key, pol in direct.policies_.items():
        np.testing.assert_allclose(auto.policies_[key].W_, pol.W_, rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(auto.policies_[key].bias_, pol.bias_, rtol=1e-9, atol=1e-12)
    # given the statistics of the two parts, no event is accumulated again: the same choice
    methods = ("lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr")
    cols = active_columns(log.contexts, 0)
    k = search["n_train_events"]
    parts = [log.subset(np.arange(0, k)), log.subset(np.arange(k, len(log)))]
    st = tuple(accumulate_statistics(p, p.contexts[:, cols].tocsr(), statistics_kinds(methods)) for p in parts)
    given = RecommenderMethods(n_components=NS, gauges=("ranking",), ridge="auto", ridge_grid=grid).fit(
        log, statistics=st, active_columns=cols
    )
    assert given.ridge_search_["validation"] == search["validation"]


def test_bad_ridges_are_named(log):
    with pytest.raises(ValueError, match="ridge must be None, a number >= 0 or 'auto', got 'best'"):
        _fit(log, ridge="best")
    with pytest.raises(ValueError, match="ridge must be None, a number >= 0 or 'auto', got -1"):
        _fit(log, ridge=-1.0)
    with pytest.raises(ValueError, match="ridge_grid must be a non-empty list of numbers >= 0"):
        _fit(log, ridge="auto", ridge_grid=())
    with pytest.raises(ValueError, match="validation_fraction must leave both parts"):
        _fit(log, ridge="auto", validation_fraction=1.0)
    with pytest.raises(ValueError, match="ridge='auto' takes statistics=None"):
        RecommenderMethods(ridge="auto").fit(log, statistics={})

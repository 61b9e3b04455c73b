"""nCTR, confidence intervals, protocols, the batched greedy policy."""

from __future__ import annotations

import numpy as np
import pytest
from _recommend_data import tiny_log

from lga_cpp.recommend import (
    AffinePolicy,
    ClickLog,
    RecommenderMethods,
    log_nctr,
    model_recommend,
    model_recommend_many,
    nctr,
    oracle_policy,
    random_policy,
    split_log,
)
from lga_cpp.recommend.evaluation import SMALL_COUNT_CLICKS
from lga_cpp.recommend.methods import blr_svd_affine, popularity_affine


def test_nctr_known_value_and_interval():
    # 4 visits, pools of 2 and 4; clicks on visits 0, 1, 3; policy matches visits 0 and 2 — repeated
    # 10 times, so that the 10 matched clicks take the delta-method interval.
    chosen = np.tile([1, 0, 2, 1], 10)
    displayed = np.tile([1, 2, 2, 3], 10)
    clicks = np.tile([1.0, 1.0, 0.0, 1.0], 10)
    sizes = np.tile([2, 4, 2, 4], 10)
    r = nctr(chosen, displayed, clicks, sizes)
    assert r.matched_clicks == 10 == SMALL_COUNT_CLICKS
    assert r.expected_random_clicks == pytest.approx(10 * (0.5 + 0.25 + 0.25))
    assert r.nctr == pytest.approx(1.0)
    # delta method: Σ (x − R y)² / (Σy)² with x = (1, 0, 0, 0), y = (.5, .25, 0, .25) per block
    var = 10 * (0.5**2 + 0.25**2 + 0.25**2) / 10.0**2
    assert r.ci_high - r.nctr == pytest.approx(1.959963984540054 * np.sqrt(var))
    assert r.nctr - r.ci_low == pytest.approx(1.959963984540054 * np.sqrt(var))


def test_few_matched_clicks_take_the_exact_poisson_interval():
    # one block of the visits above: C = 1 matched click, ΣY = 1; Garwood's 95% interval of a
    # Poisson count of 1 is [0.0253, 5.5716], of 0 it is [0, 3.6889] (not the delta method's [0, 0])
    chosen, displayed = np.array([1, 0, 2, 1]), np.array([1, 2, 2, 3])
    clicks, sizes = np.array([1.0, 1.0, 0.0, 1.0]), np.array([2, 4, 2, 4])
    r = nctr(chosen, displayed, clicks, sizes)
    assert r.matched_clicks == 1 and r.nctr == pytest.approx(1.0)
    assert (r.ci_low, r.ci_high) == pytest.approx((0.025318, 5.571643), rel=1e-5)
    r0 = nctr(np.array([0, 0, 0, 0]), displayed, clicks, sizes)
    assert r0.matched_clicks == 0 and r0.nctr == 0.0
    assert (r0.ci_low, r0.ci_high) == pytest.approx((0.0, 3.688879), rel=1e-5)


def test_random_policy_scores_one_within_its_interval():
    log, _ = tiny_log(n=20000, seed=3)
    r = log_nctr(log, random_policy(log, seed=5))
    assert r.ci_low <= 1.0 <= r.ci_high
    assert abs(r.nctr - 1.0) < 0.25


def test_oracle_beats_popularity_and_random():
    log, P = tiny_log(n=20000, seed=4)
    oracle = log_nctr(log, oracle_policy(log, P))
    pop = popularity_affine(log)
    popr = log_nctr(
        log,
        model_recommend(AffinePolicy("popularity", 0, *pop), log.pool_indptr, log.pool_indices, contexts=log.contexts),
    )
    assert oracle.nctr > popr.nctr > 1.0
    # the callable form (chunks) gives the same choices
    rows = {"k": 0}

    def fn(part):
        a = rows["k"]
        rows["k"] += len(part)
        return P[a : a + len(part)]

    np.testing.assert_array_equal(oracle_policy(log, fn, chunk=3000), oracle_policy(log, P))


def test_model_recommend_affine_equals_dense_scores(rng):
    log, _ = tiny_log(n=500, seed=1)
    W = rng.normal(size=(log.n_features, log.n_articles))
    b = rng.normal(size=log.n_articles)
    pol = AffinePolicy("x", 1, W, b)
    dense = log.contexts @ W + b
    np.testing.assert_array_equal(
        model_recommend(pol, log.pool_indptr, log.pool_indices, contexts=log.contexts),
        model_recommend(dense, log.pool_indptr, log.pool_indices),
    )
    # the argmax is over the pool only
    ch = pol.recommend(log.contexts, log.pool_indptr, log.pool_indices)
    for t in range(0, 500, 37):
        pool = log.pool_indices[log.pool_indptr[t] : log.pool_indptr[t + 1]]
        assert ch[t] in pool
        assert dense[t, ch[t]] == pytest.approx(dense[t, pool].max())


def test_held_out_split_is_time_ordered():
    log, _ = tiny_log(n=900, seed=2)
    rng = np.random.default_rng(0)
    shuffled = log.subset(rng.permutation(len(log)))
    fit, ev = split_log(shuffled, "held-out", 2.0 / 3.0)
    assert len(fit) == 600 and len(ev) == 300
    assert fit.timestamps.max() <= ev.timestamps.min()
    assert np.all(np.diff(fit.timestamps) >= 0) and np.all(np.diff(ev.timestamps) >= 0)
    # pools travel with their visits
    t = int(np.argmin(shuffled.timestamps))
    np.testing.assert_array_equal(
        fit.pool_indices[:5], shuffled.pool_indices[shuffled.pool_indptr[t] : shuffled.pool_indptr[t + 1]]
    )
    a, b = split_log(log, "in-sample")
    assert a is log and b is log


def _assert_same_log(a, b):
    for name in ("timestamps", "displayed", "clicks", "pool_indptr", "pool_indices"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert getattr(a, name).dtype == getattr(b, name).dtype
    assert (a.contexts != b.contexts).nnz == 0 and a.contexts.shape == b.contexts.shape
    np.testing.assert_array_equal(a.contexts.indptr, b.contexts.indptr)
    np.testing.assert_array_equal(a.contexts.indices, b.contexts.indices)
    assert a.n_articles == b.n_articles and a.article_names == b.article_names


def test_slice_equals_subset_and_shares_the_events():
    log, _ = tiny_log(n=900, seed=3)
    for lo, hi in ((0, 900), (0, 1), (250, 700), (899, 900), (400, 400)):
        part = log.slice(lo, hi)
        _assert_same_log(part, log.subset(np.arange(lo, hi)))
        if hi > lo:  # views of the log's arrays, not copies
            assert np.shares_memory(part.pool_indices, log.pool_indices)
            assert np.shares_memory(part.displayed, log.displayed)
    with pytest.raises(ValueError, match="slice needs 0 <= start <= stop <= 900"):
        log.slice(5, 901)
    with pytest.raises(ValueError, match="slice needs"):
        log.slice(6, 5)


def test_held_out_split_of_a_time_ordered_log_is_views_equal_to_the_copies():
    log, _ = tiny_log(n=900, seed=2)
    fit, ev = split_log(log, "held-out", 2.0 / 3.0)
    _assert_same_log(fit, log.subset(np.arange(600)))
    _assert_same_log(ev, log.subset(np.arange(600, 900)))
    assert np.shares_memory(ev.pool_indices, log.pool_indices)
    assert np.shares_memory(fit.contexts.indices, log.contexts.indices)  # more than half: not copied by scipy


def test_blr_svd_keeps_the_bias_row(rng):
    B = rng.normal(size=(6, 5))
    W0, b0 = blr_svd_affine(B, 0)
    np.testing.assert_array_equal(b0, B[0])
    assert not W0.any()
    Wf, bf = blr_svd_affine(B, 5)
    np.testing.assert_allclose(Wf[1:], B[1:], atol=1e-12)
    W1, _ = blr_svd_affine(B, 1)
    assert np.linalg.matrix_rank(W1) == 1


def test_bad_inputs_raise_clear_errors():
    log, _ = tiny_log(n=50, seed=0)
    with pytest.raises(ValueError, match="protocol must be one of"):
        split_log(log, "cross-validated")
    with pytest.raises(ValueError, match="fit_fraction"):
        split_log(log, "held-out", 1.5)
    with pytest.raises(ValueError, match="pool of visit 1 has 0"):
        ClickLog(
            log.timestamps[:2],
            log.displayed[:2],
            log.clicks[:2],
            log.contexts[:2],
            np.array([0, 3, 3]),
            log.pool_indices[:3],
            log.n_articles,
        )
    with pytest.raises(ValueError, match="clicks must have length"):
        ClickLog(
            log.timestamps,
            log.displayed,
            log.clicks[:-1],
            log.contexts,
            log.pool_indptr,
            log.pool_indices,
            log.n_articles,
        )
    with pytest.raises(ValueError, match="chosen must have the length"):
        nctr(np.zeros(3), np.zeros(4), np.ones(4), np.ones(4))
    with pytest.raises(ValueError, match="without clicks"):
        nctr(np.zeros(2), np.zeros(2), np.zeros(2), np.ones(2))
    with pytest.raises(ValueError, match="empty"):
        model_recommend(np.zeros((2, 3)), np.array([0, 1, 1]), np.array([0]))
    with pytest.raises(IndexError, match="not an article index"):
        model_recommend(np.zeros((1, 3)), np.array([0, 1]), np.array([7]))
    with pytest.raises(ValueError, match="contexts are required"):
        model_recommend(AffinePolicy("x", 0, np.zeros((3, 2)), np.zeros(2)), np.array([0, 1]), np.array([0]))
    with pytest.raises(ValueError, match="probabilities must have shape"):
        oracle_policy(log, np.zeros((3, 3)))


def test_model_recommend_many_equals_per_policy_exactly():
    # the fitted policies of every method (as the benchmark evaluates them), on a log with many
    # anonymous visits (context = the constant feature only) so that the deduplication matters
    log = _anonymous_log(n=4000, p=8, m=6, pool=4, seed=3)
    model = RecommenderMethods(n_components=3).fit(log)
    pols = list(model.policies_.values()) + [model.popularity_]
    ref = np.stack([model_recommend(p, log.pool_indptr, log.pool_indices, contexts=log.contexts) for p in pols])
    for dedup in (True, False):
        for threads in (0, 1, 2):
            got = model_recommend_many(
                pols,
                log.pool_indptr,
                log.pool_indices,
                log.contexts,
                n_threads=threads,
                deduplicate=dedup,
                low_rank=False,
            )
            assert got.shape == ref.shape
            np.testing.assert_array_equal(got, ref)
    for k in range(0, len(pols), 7):
        assert log_nctr(log, got[k]).nctr == log_nctr(log, ref[k]).nctr


def test_model_recommend_many_ties_valued_contexts_and_errors(rng):
    log, _ = tiny_log(n=600, seed=2)
    p, m = log.n_features, log.n_articles
    # integer-valued weights and contexts with values: frequent exact ties, non-binary data path
    Wv = [rng.integers(-2, 3, size=(p, m)) * 0.5 for _ in range(3)]
    pols = [AffinePolicy("x", 1, W, rng.integers(0, 2, size=m) * 0.25) for W in Wv]
    C = log.contexts.copy()
    C.data = rng.integers(1, 4, size=C.nnz) * 0.5
    ref = np.stack([model_recommend(q, log.pool_indptr, log.pool_indices, contexts=C) for q in pols])
    np.testing.assert_array_equal(model_recommend_many(pols, log.pool_indptr, log.pool_indices, C), ref)
    with pytest.raises(ValueError, match="at least one fitted policy"):
        model_recommend_many([], log.pool_indptr, log.pool_indices, C)
    with pytest.raises(ValueError, match=r"models\[1\] is not a fitted affine policy"):
        model_recommend_many([pols[0], object()], log.pool_indptr, log.pool_indices, C)
    with pytest.raises(ValueError, match=r"models\[1\] has \(3, 8\)"):
        model_recommend_many(
            [pols[0], AffinePolicy("y", 1, np.zeros((3, m)), np.zeros(m))], log.pool_indptr, log.pool_indices, C
        )
    bad = AffinePolicy("z", 1, np.full((p, m), np.nan), np.zeros(m))
    with pytest.raises(ValueError, match="W_stacked"):
        model_recommend_many([bad], log.pool_indptr, log.pool_indices, C)
    with pytest.raises(IndexError, match="pool_indices"):
        model_recommend_many(pols, log.pool_indptr, log.pool_indices + m, C)


def test_log_nctr_many_in_chunks_equals_log_nctr_of_the_whole_log():
    from lga_cpp.recommend.evaluation import log_nctr_many

    log, _ = tiny_log(n=3000, p=8, m=6, pool=4, seed=4)
    model = RecommenderMethods(n_components=2, methods=("lga", "blr-svd")).fit(log)
    pols = list(model.policies_.values()) + [model.popularity_]
    ref = [log_nctr(log, model_recommend(p, log.pool_indptr, log.pool_indices, contexts=log.contexts)) for p in pols]
    small = log.subset(np.arange(40))  # few matched clicks: the exact Poisson interval in both paths
    ref_small = [
        log_nctr(small, model_recommend(p, small.pool_indptr, small.pool_indices, contexts=small.contexts))
        for p in pols
    ]
    assert min(r.matched_clicks for r in ref_small) < SMALL_COUNT_CLICKS
    for g, r in zip(log_nctr_many(pols, small, chunk=16, low_rank=False), ref_small):
        assert (g.ci_low, g.ci_high) == pytest.approx((r.ci_low, r.ci_high), rel=1e-9)
    for chunk in (1000, 777, 5000):
        got = log_nctr_many(pols, log, chunk=chunk, low_rank=False)
        assert len(got) == len(ref)
        for g, r in zip(got, ref):
            assert g.matched_clicks == r.matched_clicks and g.n_events == r.n_events
            assert g.nctr == pytest.approx(r.nctr, rel=1e-12)
            assert g.ci_low == pytest.approx(r.ci_low, rel=1e-9)
            assert g.ci_high == pytest.approx(r.ci_high, rel=1e-9)
    with pytest.raises(ValueError, match="chunk"):
        log_nctr_many(pols, log, chunk=0)


def _anonymous_log(n, p, m, pool, seed, every=3):
    """tiny_log with every `every`-th visit anonymous (the constant feature only)."""
    log, _ = tiny_log(n=n, p=p, m=m, pool=pool, seed=seed)
    X = log.contexts.tolil()
    for t in range(0, len(log), every):
        X.rows[t], X.data[t] = [0], [1.0]
    return ClickLog(
        log.timestamps,
        log.displayed,
        log.clicks,
        X.tocsr(),
        log.pool_indptr,
        log.pool_indices,
        log.n_articles,
        log.article_names,
    )


def test_low_rank_scoring_of_the_nested_families_agrees_with_the_exact_path():
    from lga_cpp.recommend.evaluation import log_nctr_many, relative_score_gaps

    log = _anonymous_log(n=30000, p=16, m=12, pool=6, seed=8)
    model = RecommenderMethods(n_components=8, gauges=("ranking", "minimum-norm")).fit(log)
    items = sorted(model.policies_.items(), key=lambda kv: (kv[0][0], kv[0][1] or "", kv[0][3]))
    pols = [p for _, p in items] + [model.popularity_]
    # the factored form: LGA and LGA without ê_a of one gauge share one family, BLR-SVD has its own,
    # the PCA methods and popularity none; W_ = U[:, :rank] V[:rank] to rounding
    fam = {}
    for (method, gauge, _, n), pol in items:
        if method in ("pca-qr", "pca-blr"):
            assert pol.factors is None
            continue
        assert pol.factors is not None and pol.rank == n
        fam.setdefault(gauge if method != "blr-svd" else "blr", set()).add(id(pol.factors))
        W = pol.factors.weights(pol.rank)
        assert np.abs(W - pol.W_).max() <= 1e-10 * max(np.abs(pol.W_).max(), 1.0)
    assert sorted(fam) == ["blr", "minimum-norm", "ranking"] and all(len(v) == 1 for v in fam.values())
    assert model.popularity_.factors is None

    exact = model_recommend_many(pols, log.pool_indptr, log.pool_indices, log.contexts, low_rank=False)
    got = model_recommend_many(pols, log.pool_indptr, log.pool_indices, log.contexts)
    assert got.shape == exact.shape == (len(pols), len(log))
    assert got.dtype == np.int32
    for dedup in (True, False):
        for threads in (1, 2):
            again = model_recommend_many(
                pols, log.pool_indptr, log.pool_indices, log.contexts, n_threads=threads, deduplicate=dedup
            )
            np.testing.assert_array_equal(again, got)
    # the policies without factors take the exact path: identical
    plain = [k for k, p in enumerate(pols) if getattr(p, "factors", None) is None]
    np.testing.assert_array_equal(got[plain], exact[plain])
    # agreement, and every disagreement an exact tie of the exact scores to rounding
    differ = got != exact
    assert differ.mean() <= 1e-3
    for k in np.flatnonzero(differ.any(axis=1)):
        t = np.flatnonzero(differ[k])
        gaps = relative_score_gaps(pols[k], log.contexts, log.pool_indptr, log.pool_indices, t, exact[k, t], got[k, t])
        assert np.all(np.abs(gaps) <= 1e-12)
    # nCTR within 0.001 (chunks of the log_nctr_many path included)
    a = log_nctr_many(pols, log, chunk=7000)
    b = log_nctr_many(pols, log, chunk=7000, low_rank=False)
    assert max(abs(x.nctr - y.nctr) for x, y in zip(a, b)) <= 1e-3
    for x, k in zip(a, range(len(pols))):
        assert x.nctr == pytest.approx(log_nctr(log, got[k]).nctr, rel=1e-12)


def test_low_rank_factors_are_checked():
    from lga_cpp.recommend.methods import LowRankFactors

    log = _anonymous_log(n=2000, p=8, m=6, pool=4, seed=1)
    p, m = log.n_features, log.n_articles
    f = LowRankFactors(np.ones((p - 1, 2)), np.ones((2, m)))
    pol = AffinePolicy("x", 1, np.zeros((p, m)), np.zeros(m), factors=f, rank=1)
    with pytest.raises(ValueError, match=r"models\[0\]\.factors must have U with 8 rows"):
        model_recommend_many([pol], log.pool_indptr, log.pool_indices, log.contexts)
    with pytest.raises(ValueError, match="rank must be in"):
        AffinePolicy(
            "x", 3, np.zeros((p, m)), np.zeros(m), factors=LowRankFactors(np.ones((p, 2)), np.ones((2, m))), rank=3
        )
    with pytest.raises(ValueError, match="the same R"):
        LowRankFactors(np.ones((p, 2)), np.ones((3, m)))
    bad = AffinePolicy(
        "x", 1, np.zeros((p, m)), np.zeros(m), factors=LowRankFactors(np.full((p, 1), np.nan), np.ones((1, m))), rank=1
    )
    with pytest.raises(ValueError, match="U"):
        model_recommend_many([bad], log.pool_indptr, log.pool_indices, log.contexts)
    from lga_cpp import _core

    c = log.contexts
    plan = _core.VisitPlan(c.indptr, c.indices, np.empty(0), log.pool_indptr, log.pool_indices, p, m)
    assert (plan.n_visits, plan.n_features, plan.n_articles) == (len(log), p, m)
    # int32 index arrays are read where they lie, others converted: the same plan and the same choices
    gen = np.random.default_rng(5)
    W1, b1 = gen.integers(-2, 3, size=(p, m)) * 0.25, gen.integers(0, 3, size=(1, m)) * 0.125
    ref = plan.recommend_linear(W1, b1)
    for dtype in (np.int32, np.int64, np.uint16):
        other = _core.VisitPlan(
            c.indptr.astype(dtype),
            c.indices.astype(dtype),
            np.empty(0),
            log.pool_indptr.astype(dtype),
            log.pool_indices.astype(dtype),
            p,
            m,
        )
        assert (other.n_pools, other.n_pool_entries) == (plan.n_pools, plan.n_pool_entries)
        np.testing.assert_array_equal(other.recommend_linear(W1, b1), ref)
    with pytest.raises(ValueError, match="pool_indices must be 1-D, got 2 dimensions"):
        _core.VisitPlan(c.indptr, c.indices, np.empty(0), log.pool_indptr, log.pool_indices.reshape(1, -1), p, m)
    with pytest.raises(IndexError, match=r"pool_indices\[0\] = -1 is not an article index"):
        _core.VisitPlan(c.indptr, c.indices, np.empty(0), log.pool_indptr, np.full_like(log.pool_indices, -1), p, m)
    for out in (
        np.empty((len(log), 2), np.int64),
        np.empty((len(log), 2), np.int32)[:, ::2],
        np.empty(len(log), np.int32),
    ):
        with pytest.raises(ValueError, match="out must be a writable C-contiguous int32"):
            plan.recommend_linear_into(np.zeros((p, m)), np.zeros((1, m)), out, np.array([0]))
    with pytest.raises(IndexError, match="columns"):
        plan.recommend_linear_into(np.zeros((p, m)), np.zeros((1, m)), np.empty((len(log), 2), np.int32), np.array([2]))
    # exactly the affine path on dyadic factors (all sums exact), ties included
    rng = np.random.default_rng(0)
    U = rng.integers(-2, 3, size=(p, 3)) * 0.25
    V = rng.integers(-1, 2, size=(3, m)) * 0.5
    fam = LowRankFactors(U, V)
    pols = [
        AffinePolicy("x", r, U[:, :r] @ V[:r], rng.integers(0, 2, size=m) * 0.125, factors=fam, rank=r)
        for r in (0, 1, 2, 3)
    ]
    C = log.contexts.copy()
    C.data = rng.integers(1, 4, size=C.nnz) * 0.5
    np.testing.assert_array_equal(
        model_recommend_many(pols, log.pool_indptr, log.pool_indices, C),
        model_recommend_many(pols, log.pool_indptr, log.pool_indices, C, low_rank=False),
    )


def test_low_rank_families_fall_back_to_the_affine_pass_for_too_many_pools(monkeypatch):
    from lga_cpp.recommend import evaluation
    from lga_cpp.recommend.methods import LowRankFactors

    log = _anonymous_log(n=3000, p=8, m=6, pool=4, seed=5)
    rng = np.random.default_rng(3)
    p, m = log.n_features, log.n_articles
    # factors deliberately unlike W_: the two passes choose differently, so the test sees which one ran
    fam = LowRankFactors(rng.normal(size=(p, 2)), rng.normal(size=(2, m)))
    pols = [AffinePolicy("x", r, rng.normal(size=(p, m)), np.zeros(m), factors=fam, rank=r) for r in (1, 2)]
    args = (log.pool_indptr, log.pool_indices, log.contexts)
    exact = model_recommend_many(pols, *args, low_rank=False)
    assert np.any(model_recommend_many(pols, *args) != exact)
    monkeypatch.setattr(evaluation, "LOW_RANK_POOL_BYTES", 0)
    np.testing.assert_array_equal(model_recommend_many(pols, *args), exact)


def test_articles_unseen_in_the_fit_tie_exactly_and_both_paths_agree():
    # articles never displayed in the fit part have identical parameters (0, plus the ranking gauge's
    # common context term); their columns of W, their biases and their entries of the factors are made
    # bit-identical, so their scores tie exactly and both paths give the tie to the lowest index
    from lga_cpp.recommend.methods import identical_articles

    log = _anonymous_log(n=9000, p=16, m=12, pool=6, seed=9)
    k_fit = 6000
    shown = log.displayed.copy()
    unseen = (10, 11)
    for t in range(k_fit):
        if shown[t] in unseen:
            pool = log.pool_indices[log.pool_indptr[t] : log.pool_indptr[t + 1]]
            shown[t] = next(a for a in pool if a not in unseen)
    log = ClickLog(
        log.timestamps,
        shown,
        log.clicks,
        log.contexts,
        log.pool_indptr,
        log.pool_indices,
        log.n_articles,
        log.article_names,
    )
    fit, ev = log.slice(0, k_fit), log.slice(k_fit, len(log))
    assert not np.isin(fit.displayed, unseen).any() and np.isin(ev.displayed, unseen).any()
    model = RecommenderMethods(n_components=6, methods=("lga", "lga-no-cost", "blr-svd")).fit(fit)
    K = np.asarray(model.models_[("quadratic", "ranking", "exact")].K_)
    pa = model.active_columns_.shape[0]
    rep = identical_articles(np.vstack([K[:pa, pa:], np.diag(K)[pa:]]))
    np.testing.assert_array_equal(rep, [a if a not in unseen else min(unseen) for a in range(log.n_articles)])
    pols = list(model.policies_.values())
    a, b = unseen
    for pol in pols:
        np.testing.assert_array_equal(pol.W_[:, a], pol.W_[:, b])
        assert pol.bias_[a] == pol.bias_[b] and pol.factors is not None, (pol.method, pol.n)
        np.testing.assert_array_equal(pol.factors.V[:, a], pol.factors.V[:, b])
    args = (ev.pool_indptr, ev.pool_indices, ev.contexts)
    got = model_recommend_many(pols, *args)
    exact = model_recommend_many(pols, *args, low_rank=False)
    chose_unseen = np.isin(exact, unseen)
    assert chose_unseen.any()  # the ties are exercised
    np.testing.assert_array_equal(got, exact)
    # of two tied unseen articles in one pool, the lower index is chosen
    both = np.array(
        [set(unseen) <= set(ev.pool_indices[ev.pool_indptr[t] : ev.pool_indptr[t + 1]]) for t in range(len(ev))]
    )
    assert not np.any(exact[:, both] == max(unseen))

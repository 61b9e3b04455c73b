"""The R6B simulator: each statistic of the design (docs/design/recommender.md §2)
asserted on a generated day of 200k events; nCTR bounds from the true probabilities of the sidecar."""

from __future__ import annotations

import gzip
import json
import os

import numpy as np
import pytest
import scipy.sparse as sp

from lga_cpp import SimulatorTruth, read_r6b, simulate_r6b
from lga_cpp.cli import main
from lga_cpp.recommend.simulator import generate_events, make_truth, sidecar_path

N = 200_000
START = 1317513291


@pytest.fixture(scope="module")
def day():
    truth = make_truth(seed=0)
    ev = list(generate_events(truth, N))

    def cat(k):
        return np.concatenate([e[k] for e in ev])

    X = sp.vstack(
        [
            sp.csr_matrix(
                (np.ones(e["feature_indices"].size), e["feature_indices"], e["feature_indptr"]),
                shape=(e["timestamps"].size, 136),
            )
            for e in ev
        ],
        format="csr",
    )
    sizes = np.concatenate([np.diff(e["pool_indptr"]) for e in ev])
    indptr = np.zeros(N + 1, np.int64)
    np.cumsum(sizes, out=indptr[1:])
    return truth, {k: cat(k) for k in ("timestamps", "displayed", "clicks", "pool_indices", "probabilities")}, X, indptr


def test_clock(day):
    _, ev, _, _ = day
    t = ev["timestamps"]
    assert t[0] == START and t.size == N
    assert np.all(np.diff(t) >= 0)
    assert t[-1] - START < 86_400 and t[-1] - START > 86_000


def test_users(day):
    truth, _, X, _ = day
    cnt = X.getnnz(axis=1)
    assert np.all(X[:, 0].toarray().ravel() == 1)  # feature 1 on every line
    logged = cnt > 1
    assert 0.61 < logged.mean() < 0.63  # ~62% logged in
    assert 14.0 <= cnt[logged].mean() <= 17.0  # ~14-17 active features
    D = X.toarray().astype(bool)
    np.testing.assert_array_equal(D[:, 12], D[:, 13])  # 13 and 14 always together
    np.testing.assert_array_equal(D[:, 20], D[:, 21])  # 21 and 22
    assert not np.any(D[:, 10] & D[:, 11])  # 11 xor 12
    np.testing.assert_array_equal(D[logged, 10] ^ D[logged, 11], True)
    sup = D[logged].mean(axis=0)
    common = truth.common_ids - 1
    assert np.all((sup[common] >= 0.10) & (sup[common] <= 0.64))
    assert 110 <= np.count_nonzero(sup) <= 120  # ~116 distinct ids in a day
    rare = truth.rare_ids - 1
    assert sup[rare].max() < 0.01
    # segments: about 10, and they matter (feature probabilities differ between segments)
    assert truth.P.shape[0] == 10 and np.ptp(truth.P, axis=0).mean() > 0.2


def test_pool(day):
    truth, ev, _, indptr = day
    assert len(truth.articles) == 49
    nums = [int(a[3:]) for a in truth.articles]
    assert nums == sorted(nums) and all(500_000 <= n < 600_000 for n in nums)
    assert np.all(np.diff(truth.publish) >= 0)  # ids increase with publication
    assert truth.live([START]).sum() == 26
    sizes = np.diff(indptr)
    assert sizes.min() >= 20 and sizes.max() <= 30
    assert np.unique(ev["pool_indices"]).size == 49  # every article is shown during the day
    # the displayed article is uniform over the pool: its position in the pool is uniform
    rows = np.repeat(np.arange(N), sizes)
    pos = np.flatnonzero(ev["pool_indices"] == ev["displayed"][rows]) - indptr[:-1]
    chi2, dof = 0.0, 0
    for s in np.unique(sizes):
        counts = np.bincount(pos[sizes == s], minlength=s)
        expected = counts.sum() / s
        chi2 += ((counts - expected) ** 2 / expected).sum()
        dof += s - 1
    assert chi2 < dof + 5 * np.sqrt(2 * dof)  # chi2(dof) far tail


def test_click_rates(day):
    truth, ev, X, _ = day
    assert 0.033 < ev["clicks"].mean() < 0.039  # overall CTR ~ 3.6%
    assert abs(ev["probabilities"].mean() - 0.036) < 0.0015
    # the sidecar's model gives the same probabilities as the generator
    p = truth.click_probabilities(X[:5000], ev["displayed"][:5000], ev["timestamps"][:5000])
    np.testing.assert_allclose(p, ev["probabilities"][:5000], rtol=1e-12)
    ctr = np.bincount(ev["displayed"], weights=ev["probabilities"]) / np.bincount(ev["displayed"])
    assert 0.011 <= ctr.min() <= 0.016 and 0.060 <= ctr.max() <= 0.078  # ~1.3% .. 6.9%
    assert truth.V.shape[1] in (3, 4, 5) and np.linalg.matrix_rank(truth.W) == truth.V.shape[1]


def test_policy_bounds(day):
    truth, ev, X, indptr = day
    v = truth.policy_values(X, indptr, ev["pool_indices"], ev["timestamps"])
    assert 1.6 <= v["nctr_context_free"] <= 1.9
    lift = v["nctr_oracle"] / v["nctr_context_free"]
    assert 1.10 <= lift <= 1.25
    assert v["oracle"] >= v["context_free"] >= v["random"]


def test_interest_is_low_rank_and_normalised(day):
    truth, _, X, _ = day
    U = truth.interests(X[:1000])
    x = X[:1000].toarray()
    np.testing.assert_allclose(U, x @ truth.W / np.sqrt(x.sum(axis=1))[:, None])


def test_file_sidecar_and_determinism(tmp_path):
    a, b, c = tmp_path / "a.txt", tmp_path / "b.txt.gz", tmp_path / "c.txt"
    ta = simulate_r6b(a, n_events=3000, seed=5)
    simulate_r6b(b, n_events=3000, seed=5)
    simulate_r6b(c, n_events=3000, seed=6)
    with gzip.open(b, "rb") as f:
        assert f.read() == a.read_bytes()  # same seed -> same log, plain or gz
    assert a.read_bytes() != c.read_bytes()
    side = json.loads((tmp_path / "a.txt.json").read_text())
    assert side["seed"] == 5 and sidecar_path(a) == str(a) + ".json"
    tl = SimulatorTruth.load(a)
    assert tl.articles == ta.articles and tl.gamma == ta.gamma
    np.testing.assert_array_equal(tl.W, ta.W)
    batch, _ = read_r6b(str(a), articles=tl.articles)
    p = tl.click_probabilities(batch.contexts, (batch.pool_indptr, batch.pool_indices), batch.timestamps)
    assert p.shape == batch.pool_indices.shape and np.all((p > 0) & (p < 1))
    full = tl.click_probabilities(batch.contexts, None, batch.timestamps)
    rows = np.repeat(np.arange(len(batch)), batch.pool_sizes)
    np.testing.assert_allclose(full[rows, batch.pool_indices], p)
    with pytest.raises(ValueError, match="n_events must be >= 1, got 0"):
        simulate_r6b(tmp_path / "z.txt", n_events=0)
    with pytest.raises(ValueError, match="is not an lga_cpp simulator sidecar"):
        (tmp_path / "bad.json").write_text("{}")
        SimulatorTruth.load(tmp_path / "bad.json")


def test_cli(tmp_path, capsys):
    out = tmp_path / "x.gz"
    assert main(["simulate-r6b", "--events", "500", "--out", str(out), "--seed", "2"]) == 0
    assert out.read_bytes()[:2] == b"\x1f\x8b" and (tmp_path / "x.gz.json").exists()
    batch, _ = read_r6b(str(out))
    assert len(batch) == 500
    assert "wrote 500 events" in capsys.readouterr().out


def _visitor_ctr(truth, n=20000):
    """Contexts of n visitors, their propensity term and their CTR averaged over the noon pool."""
    from lga_cpp.recommend.simulator import _draw_contexts

    X, logged = _draw_contexts(truth, n, np.random.default_rng(42))
    noon = START + 43_200
    live = truth.live([noon])[0]
    ctr = truth.click_probabilities(X, None, np.full(n, noon))[:, live].mean(axis=1)
    return X, logged, truth.user_propensity(X), ctr


def _tenths_ratio(ctr):
    lo, hi = np.quantile(ctr, [0.1, 0.9])
    return ctr[ctr >= hi].mean() / ctr[ctr <= lo].mean()


def test_user_propensity_spread():
    truth = make_truth(seed=0)
    X, logged, prop, ctr = _visitor_ctr(truth)
    # logged-in visitors: mean 0, standard deviation user_propensity = 0.45 logit units
    assert abs(prop[logged].mean()) < 0.03 and abs(prop[logged].std() - 0.45) < 0.03
    # anonymous visitors (feature 1 only): their own level 0.45 * -0.5
    np.testing.assert_allclose(prop[~logged], -0.225, atol=1e-12)
    # the most active tenth of visitors clicks ~3.5x as often as the least active tenth
    assert 3.0 <= _tenths_ratio(ctr) <= 4.2
    # and the calibration still hits the day's CTR and the article spread
    assert abs(ctr.mean() - 0.036) < 0.004


def test_zero_user_propensity_restores_the_model_without_it(tmp_path):
    from lga_cpp.recommend.simulator import SimulatorConfig, _sigmoid

    truth = make_truth(seed=0, config=SimulatorConfig(user_propensity=0.0))
    assert not np.any(truth.propensity)
    X, logged, prop, ctr = _visitor_ctr(truth)
    assert not np.any(prop) and _tenths_ratio(ctr) < 2.5  # only the interests spread the visitors
    ts = np.full(X.shape[0], START + 3600)
    a = np.arange(truth.n_articles)
    want = _sigmoid(
        truth.b0
        + truth.pop[None, :]
        + truth.freshness(a[None, :], ts[:, None])
        + truth.gamma * (truth.interests(X) @ truth.V.T)
    )
    np.testing.assert_array_equal(truth.click_probabilities(X, None, ts), want)
    # the sidecar holds the term (the oracle is exact); a sidecar without it loads with none
    on = make_truth(seed=0)
    on.save(tmp_path / "t.json")
    np.testing.assert_array_equal(SimulatorTruth.load(tmp_path / "t.json").propensity, on.propensity)
    d = json.loads((tmp_path / "t.json").read_text())
    del d["propensity"]
    (tmp_path / "old.json").write_text(json.dumps(d))
    assert not np.any(SimulatorTruth.load(tmp_path / "old.json").propensity)


def test_simulated_day_is_written_once_and_atomically(tmp_path):
    from lga_cpp.recommend.log import read_log
    from lga_cpp.recommend.simulator import simulated_day

    path = simulated_day(tmp_path / "days", 300, seed=2)
    assert path.endswith("sim_seed2_300.txt") and os.path.exists(sidecar_path(path))
    assert not [p for p in os.listdir(tmp_path / "days") if p.endswith(".partial") or ".partial." in p]
    stamp = os.stat(path).st_mtime_ns
    assert simulated_day(tmp_path / "days", 300, seed=2) == path and os.stat(path).st_mtime_ns == stamp
    assert len(read_log(path)) == 300
    with pytest.raises(ValueError, match="n_events"):
        simulated_day(tmp_path / "bad", 0)

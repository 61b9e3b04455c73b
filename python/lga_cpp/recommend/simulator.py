"""A click-log simulator that writes the Yahoo! R6B format (docs/design/recommender.md §2).

``simulate_r6b(path, n_events, seed)`` writes one simulated day (plain or gzip) and a sidecar JSON
``<path>.json`` (e.g. ``day1.txt.gz.json``) with the true parameters and the seed;
``SimulatorTruth.load(sidecar)`` gives back the click model so that the oracle policy and the best
context-free policy can be scored. Everything is deterministic per seed.

The model (symbols of docs/design/recommender.md §2):
  users     62% logged in; a logged-in visitor draws a latent segment s (10 segments) and switches
            the common features on with segment-specific probabilities P[s, j] (weighted mean = the
            feature's marginal m_j in 12..60% of logged-in lines); 13 = 14 and 21 = 22 always;
            exactly one of 11 and 12; ~73 rare ids with probabilities 1e-4..3e-3; 20 ids never.
  pool      49 articles, ids id-5xxxxx increasing with publication; 26 live at the start; each
            new article replaces the oldest live one with probability ``p_replace``, the pool size
            kept in [20, 30]; the displayed article a_t is uniform over A(t).
  clicks    logit p = b0 + pop_a + fresh(age_a) + prop(x) + gamma * u(x)^T v_a,
            u(x) = W^T x / sqrt(|x|) (rank r = 4, W tied to the segments), fresh(age) = phi exp(-age/tau),
            prop(x) = omega^T x the user propensity: a context-only term tied to the segments (over
            logged-in visitors mean 0 and standard deviation ``user_propensity`` logit units) with its
            own level ``user_propensity * anonymous_propensity`` for anonymous visitors (feature 1 only);
            ``user_propensity = 0`` is the model without it (the same bytes as before it existed).
            pop_a is solved per article so that its mean CTR over its displays hits a target
            spread evenly from 1.3% to 6.9% (shape chosen so that the display-weighted mean is 3.6%),
            gamma by bisection so that the oracle beats the best context-free policy by
            ``oracle_lift`` (default 17%), all on a calibration sample drawn from the same seed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.sparse as sp

from .. import _core
from .r6b import n_features

__all__ = [
    "SimulatorConfig",
    "SimulatorTruth",
    "simulate_r6b",
    "simulated_day",
    "generate_events",
    "make_truth",
    "sidecar_path",
    "log_probabilities",
]

_CHUNK = 100_000  # events generated per chunk (fixed: part of the determinism contract)


@dataclass
class SimulatorConfig:
    """Knobs of the simulator; the defaults reproduce the statistics of R6B day 1."""

    n_events: int = 1_607_525
    start: int = 1317513291  # first timestamp (2011-10-02 00:54:51 UTC)
    span: int = 86_400  # seconds covered by the day
    p_logged_in: float = 0.62
    n_segments: int = 10
    rank: int = 4  # r, the rank of u(x)^T v_a
    n_other_common: int = 31  # common features besides 1, 11/12, 13=14, 21=22
    n_never: int = 20  # feature ids that never fire (136 - 20 = 116 appear)
    common_support: tuple = (0.12, 0.60)  # marginal support range of a common feature (logged-in lines)
    rare_support: tuple = (1e-4, 3e-3)
    n_articles: int = 49
    n_live_start: int = 26
    pool_min: int = 20
    pool_max: int = 30
    p_replace: float = 0.75
    target_ctr: float = 0.036
    ctr_min: float = 0.013
    ctr_max: float = 0.069
    oracle_lift: float = 1.17  # oracle nCTR / best context-free nCTR
    fresh_phi: float = 0.4  # freshness bonus at age 0 (logit units)
    fresh_tau: float = 6 * 3600.0  # its decay time (s)
    n_calibration: int = 8_000
    hot_rank: float = 5.0
    # prop(x): its standard deviation over logged-in visitors (logit units; 0: no propensity) and the
    # anonymous visitors' level in units of it. 0.45 puts the mean CTR of the most active tenth of
    # visitors about 3.5x that of the least active tenth (docs/design/recommender.md §2).
    user_propensity: float = 0.45
    anonymous_propensity: float = -0.5


def sidecar_path(path: str | os.PathLike) -> str:
    """The sidecar JSON of a simulated log: the log's path with ``.json`` appended."""
    return os.fspath(path) + ".json"


def _sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))


@dataclass
class SimulatorTruth:
    """The true parameters of a simulated log (article index = publication order = ``articles``)."""

    seed: int
    config: dict
    articles: list  # "id-5xxxxx", index = article index
    publish: np.ndarray  # publication time of each article (unix s)
    retire: np.ndarray  # time it leaves the pool (unix s; > end of day: never)
    common_ids: np.ndarray  # feature ids of the independent common features (incl. 13, 21)
    segment_probs: np.ndarray  # pi_s
    P: np.ndarray  # n_segments x len(common_ids): P[s, j]
    p11: np.ndarray  # P(feature 11 | s); otherwise feature 12
    rare_ids: np.ndarray
    rare_probs: np.ndarray
    W: np.ndarray  # 136 x r (row k-1 for feature id k)
    V: np.ndarray  # n_articles x r (v_a)
    pop: np.ndarray  # popularity_a (b0 folded in separately)
    b0: float
    gamma: float
    target_article_ctr: np.ndarray = field(default_factory=lambda: np.zeros(0))
    propensity: np.ndarray = field(default_factory=lambda: np.zeros(n_features))  # omega (row k-1: id k)

    # ---- persistence -------------------------------------------------------------------------
    def to_json(self) -> dict:
        d = {}
        for k, v in asdict(self).items():
            d[k] = v.tolist() if isinstance(v, np.ndarray) else v
        d["format"] = "lga_cpp.simulator/1"
        d["click_model"] = (
            "logit p = b0 + pop[a] + fresh_phi*exp(-(t-publish[a])/fresh_tau) + propensity^T x"
            " + gamma*(W^T x/sqrt|x|)^T V[a]"
        )
        return d

    def save(self, path: str | os.PathLike) -> None:
        with open(path, "w") as f:
            json.dump(self.to_json(), f, indent=1)

    @classmethod
    def load(cls, path: str | os.PathLike) -> SimulatorTruth:
        """Load a sidecar JSON (pass the log's path or the sidecar's)."""
        p = os.fspath(path)
        if not p.endswith(".json") and os.path.exists(sidecar_path(p)):
            p = sidecar_path(p)
        with open(p) as f:
            d = json.load(f)
        if d.get("format") != "lga_cpp.simulator/1":
            raise ValueError(f"path: {p!r} is not an lga_cpp simulator sidecar")
        arrays = {
            "publish",
            "retire",
            "common_ids",
            "segment_probs",
            "P",
            "p11",
            "rare_ids",
            "rare_probs",
            "W",
            "V",
            "pop",
            "target_article_ctr",
            "propensity",
        }
        kw = {}
        for k in cls.__dataclass_fields__:
            if k == "propensity" and k not in d:  # a sidecar written before the term existed
                continue
            v = d[k]
            kw[k] = np.asarray(v) if k in arrays else v
        return cls(**kw)

    # ---- the click model ---------------------------------------------------------------------
    @property
    def n_articles(self) -> int:
        return len(self.articles)

    @property
    def cfg(self) -> SimulatorConfig:
        return SimulatorConfig(**{k: (tuple(v) if isinstance(v, list) else v) for k, v in self.config.items()})

    def interests(self, contexts) -> np.ndarray:
        """u(x) = W^T x / sqrt(|x|) for each row x of ``contexts`` (N x 136, sparse or dense)."""
        X = sp.csr_matrix(contexts) if not sp.issparse(contexts) else contexts.tocsr()
        if X.shape[1] != n_features:
            raise ValueError(f"contexts must have {n_features} columns, got {X.shape[1]}")
        cnt = np.asarray(X.getnnz(axis=1), dtype=float)
        return np.asarray(X @ self.W) / np.sqrt(np.maximum(cnt, 1.0))[:, None]

    def user_propensity(self, contexts) -> np.ndarray:
        """prop(x) = omega^T x, the context-only logit term, for each row x of ``contexts``."""
        X = sp.csr_matrix(contexts) if not sp.issparse(contexts) else contexts.tocsr()
        if X.shape[1] != n_features:
            raise ValueError(f"contexts must have {n_features} columns, got {X.shape[1]}")
        return np.asarray(X @ self.propensity).reshape(-1)

    def freshness(self, articles, timestamps) -> np.ndarray:
        cfg = self.cfg
        age = np.maximum(np.asarray(timestamps, float) - self.publish[articles], 0.0)
        return cfg.fresh_phi * np.exp(-age / cfg.fresh_tau)

    def click_probabilities(self, contexts, articles=None, timestamps=None) -> np.ndarray:
        """True click probability p(x_t, a, t).

        ``articles``: None -> N x n_articles matrix (every article, live or not); a 1-D int array of
        length N -> the probability of that article per event; a pair ``(pool_indptr,
        pool_indices)`` -> a flat array aligned with ``pool_indices`` (the pools A(t)).
        Article indices are the truth's (``articles``; read the log with ``articles=truth.articles``
        to get the same indices).
        """
        U = self.interests(contexts)
        prop = self.user_propensity(contexts)
        n = U.shape[0]
        ts = np.broadcast_to(np.asarray(timestamps if timestamps is not None else self.cfg.start, np.int64), (n,))
        if articles is None:
            a = np.arange(self.n_articles)
            z = (
                self.b0
                + self.pop[None, :]
                + self.freshness(a[None, :], ts[:, None])
                + prop[:, None]
                + self.gamma * (U @ self.V.T)
            )
            return _sigmoid(z)
        if isinstance(articles, tuple):
            indptr, idx = (np.asarray(x, np.int64) for x in articles)
            if indptr.shape[0] != n + 1:
                raise ValueError(f"pool_indptr must have {n + 1} entries, got {indptr.shape[0]}")
            rows = np.repeat(np.arange(n), np.diff(indptr))
        else:
            idx = np.asarray(articles, np.int64)
            if idx.shape != (n,):
                raise ValueError(f"articles must have shape ({n},), got {idx.shape}")
            rows = np.arange(n)
        if idx.size and (idx.min() < 0 or idx.max() >= self.n_articles):
            raise IndexError(f"article indices must be in [0, {self.n_articles}), got {idx.min()}..{idx.max()}")
        z = (
            self.b0
            + self.pop[idx]
            + self.freshness(idx, ts[rows])
            + prop[rows]
            + self.gamma * np.einsum("ij,ij->i", U[rows], self.V[idx])
        )
        return _sigmoid(z)

    def live(self, timestamps) -> np.ndarray:
        """N x n_articles boolean: article a is in the pool at time t."""
        t = np.asarray(timestamps, np.int64)[:, None]
        return (self.publish[None, :] <= t) & (t < self.retire[None, :])

    def expected_article_ctr(self, timestamps, n_contexts: int = 4000, seed: int = 1) -> np.ndarray:
        """E_x p(x, a, t) for every article (N x n_articles), over contexts drawn from the user model."""
        X = _draw_contexts(self, n_contexts, np.random.default_rng([self.seed, 99, seed]))[0]
        U = self.interests(X)
        ts = np.asarray(timestamps, np.int64)
        uniq, inv = np.unique(ts, return_inverse=True)
        a = np.arange(self.n_articles)
        out = np.empty((uniq.shape[0], self.n_articles))
        inter = self.gamma * (U @ self.V.T) + self.user_propensity(X)[:, None]
        for i, t in enumerate(uniq):
            out[i] = _sigmoid(self.b0 + self.pop + self.freshness(a, t) + inter).mean(axis=0)
        return out[inv]

    def policy_values(self, contexts, pool_indptr, pool_indices, timestamps) -> dict:
        """Expected clicks per event of the oracle (argmax_a p over A(t)), the best context-free
        policy (argmax_a E_x p(x,a,t)) and the uniform random policy; nCTR = value / random."""
        ind = np.asarray(pool_indptr, np.int64)
        idx = np.asarray(pool_indices, np.int64)
        n = ind.shape[0] - 1
        p = self.click_probabilities(contexts, (ind, idx), timestamps)
        rows = np.repeat(np.arange(n), np.diff(ind))
        oracle = np.maximum.reduceat(p, ind[:-1]) if n else np.zeros(0)
        rand = np.add.reduceat(p, ind[:-1]) / np.diff(ind) if n else np.zeros(0)
        # context-free: expected CTR on a time grid of 15 minutes (freshness varies slowly)
        ts = np.asarray(timestamps, np.int64)
        grid = (ts // 900) * 900 + 450
        ectr = self.expected_article_ctr(grid)
        s = ectr[rows, idx]
        best = np.maximum.reduceat(s, ind[:-1]) if n else np.zeros(0)
        first = np.full(n, -1, np.int64)
        hit = np.flatnonzero(s == best[rows])
        r_hit = rows[hit]
        first_pos = np.unique(r_hit, return_index=True)[1]
        first[r_hit[first_pos]] = hit[first_pos]
        cf = p[first]
        return {
            "oracle": oracle.mean(),
            "context_free": cf.mean(),
            "random": rand.mean(),
            "nctr_oracle": oracle.sum() / rand.sum(),
            "nctr_context_free": cf.sum() / rand.sum(),
        }


# ---- construction of the truth -----------------------------------------------------------------
def _feature_layout(cfg: SimulatorConfig, rng: np.random.Generator):
    special = {1, 11, 12, 13, 14, 21, 22}
    rest = np.array([k for k in range(2, n_features + 1) if k not in special])
    # common ids mostly among the low ids (as in R6B), rare ids the rest, the top ids never fire
    low = rest[rest <= 80]
    others = np.sort(rng.choice(low, cfg.n_other_common, replace=False))
    remaining = np.array([k for k in rest if k not in set(others.tolist())])
    never = np.sort(rng.choice(remaining[remaining > 60], cfg.n_never, replace=False))
    rare = np.array([k for k in remaining if k not in set(never.tolist())])
    common = np.concatenate([[13, 21], others])  # 14 copies 13, 22 copies 21
    return common.astype(np.int64), rare.astype(np.int64), never.astype(np.int64)


def _build_truth(cfg: SimulatorConfig, seed: int) -> SimulatorTruth:
    rng = np.random.default_rng([seed, 1])
    common, rare, never = _feature_layout(cfg, rng)
    S = cfg.n_segments
    pi = rng.dirichlet(np.full(S, 4.0))
    m = rng.uniform(*cfg.common_support, size=common.shape[0])
    m[:2] = rng.uniform(0.3, 0.5, size=2)  # 13=14 and 21=22
    Z = rng.standard_normal((S, common.shape[0]))
    Z -= pi @ Z  # pi-weighted mean zero -> marginal exactly m_j
    lim = np.minimum(m - 0.01, 0.99 - m) / np.maximum(np.abs(Z).max(axis=0), 1e-9)
    P = m[None, :] + Z * np.minimum(0.9 * m, lim)[None, :]
    z11 = rng.standard_normal(S)
    z11 -= pi @ z11
    p11 = 0.55 + z11 * (0.3 / max(np.abs(z11).max(), 1e-9))
    rare_probs = np.exp(rng.uniform(np.log(cfg.rare_support[0]), np.log(cfg.rare_support[1]), rare.shape[0]))
    # W tied to the segments: feature j points to sum_s (P[s,j] - m_j) mu_s, plus noise
    r = cfg.rank
    mu = rng.standard_normal((S, r))
    W = np.zeros((n_features, r))
    Wc = (P - m[None, :]).T @ mu / np.maximum(np.sqrt(m * (1 - m)), 1e-3)[:, None] + 0.3 * rng.standard_normal(
        (common.shape[0], r)
    )
    W[common - 1] = Wc
    W[13] = W[12]  # id 14 duplicates id 13
    W[21] = W[20]  # id 22 duplicates id 21
    W[10] = mu.T @ (p11 - p11.mean()) + 0.3 * rng.standard_normal(r)
    W[11] = -W[10]
    W[rare - 1] = 0.5 * rng.standard_normal((rare.shape[0], r))
    V = rng.standard_normal((cfg.n_articles, r))
    # articles and the pool schedule
    nA, n0 = cfg.n_articles, cfg.n_live_start
    end = cfg.start + cfg.span
    pub = np.empty(nA, np.int64)
    pub[:n0] = np.sort(cfg.start - rng.integers(600, 16 * 3600, n0))
    pub[n0:] = np.sort(cfg.start + rng.integers(1800, cfg.span - 1800, nA - n0))
    retire = np.full(nA, end + 10 * 86_400, np.int64)
    live = list(range(n0))
    for k in range(n0, nA):
        live.append(k)
        if len(live) > cfg.pool_max or (len(live) > cfg.pool_min and rng.random() < cfg.p_replace):
            old = live.pop(0)
            retire[old] = pub[k]
    nums = np.sort(rng.choice(np.arange(550_000, 570_000), nA, replace=False))
    articles = [f"id-{n}" for n in nums]
    truth = SimulatorTruth(
        seed=int(seed),
        config=asdict(cfg),
        articles=articles,
        publish=pub,
        retire=retire,
        common_ids=common,
        segment_probs=pi,
        P=P,
        p11=p11,
        rare_ids=rare,
        rare_probs=rare_probs,
        W=W,
        V=V,
        pop=np.zeros(nA),
        b0=float(np.log(cfg.target_ctr / (1 - cfg.target_ctr))),
        gamma=0.0,
    )
    # normalise W so that the logged-in interests have unit variance per dimension
    X, logged = _draw_contexts(truth, 4000, np.random.default_rng([seed, 2]))
    U = truth.interests(X)[logged]
    truth.W = W / max(float(U.std(axis=0).mean()), 1e-9)
    if cfg.user_propensity != 0.0:
        truth.propensity = _propensity(truth, cfg, mu, np.random.default_rng([seed, 4]))
    _calibrate(truth, cfg, np.random.default_rng([seed, 3]))
    return truth


def _propensity(truth: SimulatorTruth, cfg: SimulatorConfig, mu: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """omega of prop(x) = omega^T x: each segment s has a propensity level rho_s; feature j weighs
    sum_s (P[s,j] - m_j) rho_s (plus noise), as W does for the interests. Scaled and shifted (through
    features 11 and 12, one of which every logged-in line carries) to mean 0 and standard deviation
    ``user_propensity`` over logged-in visitors; omega[0] (feature 1, the only one of anonymous lines)
    is the anonymous level."""
    common, P, pi = truth.common_ids, truth.P, truth.segment_probs
    m = pi @ P
    rho = rng.standard_normal(P.shape[0])
    z = np.zeros(n_features)
    z[common - 1] = (P - m[None, :]).T @ rho / np.maximum(np.sqrt(m * (1 - m)), 1e-3) + 0.3 * rng.standard_normal(
        common.shape[0]
    )
    z[13], z[21] = z[12], z[20]  # the duplicated ids
    z[10] = (truth.p11 - truth.p11.mean()) @ rho
    z[truth.rare_ids - 1] = 0.5 * rng.standard_normal(truth.rare_ids.shape[0])
    X, logged = _draw_contexts(truth, 4000, np.random.default_rng([truth.seed, 5]))
    s = np.asarray(X[logged] @ z).reshape(-1)
    z *= cfg.user_propensity / max(float(s.std()), 1e-12)
    shift = float(np.mean(X[logged] @ z))
    z[10] -= shift  # exactly one of 11, 12 on every logged-in line: the logged-in mean -> 0
    z[11] -= shift
    omega = z.copy()
    omega[0] = cfg.user_propensity * cfg.anonymous_propensity
    omega[10] -= omega[0]  # feature 1 is on for logged-in lines too: keep their mean at 0
    omega[11] -= omega[0]
    return omega


def _calibrate(truth: SimulatorTruth, cfg: SimulatorConfig, rng: np.random.Generator) -> None:
    """Solve pop_a (per-article CTR targets) and gamma (oracle lift) on a calibration sample."""
    nA = truth.n_articles
    n = cfg.n_calibration
    X, _ = _draw_contexts(truth, n, rng)
    U = truth.interests(X)
    ts = np.sort(rng.integers(cfg.start, cfg.start + cfg.span, n))
    live = truth.live(ts)
    size = live.sum(axis=1)
    # display weight of article a at event t: 1/|A(t)| -> expected displays per article
    wdisp = live / size[:, None]
    n_disp = wdisp.sum(axis=0)
    # CTR rank of each article: short-lived articles tend to be the more popular ones ("hot news";
    # hot_rank = the weight of the live time against noise), which keeps the best article out of
    # most pools and sets the best context-free nCTR
    end = cfg.start + cfg.span
    life = (np.minimum(truth.retire, end) - np.maximum(truth.publish, cfg.start)) / cfg.span
    score = -cfg.hot_rank * life + rng.standard_normal(nA)
    q = np.empty(nA)
    q[np.argsort(score)] = np.linspace(0.0, 1.0, nA)

    def targets(kappa):
        return cfg.ctr_min + (cfg.ctr_max - cfg.ctr_min) * q**kappa

    lo, hi = 0.2, 8.0  # kappa: display-weighted mean CTR = target_ctr
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if (targets(mid) * n_disp).sum() / n_disp.sum() > cfg.target_ctr:
            lo = mid
        else:
            hi = mid
    tgt = targets(0.5 * (lo + hi))
    truth.target_article_ctr = tgt
    a = np.arange(nA)
    fresh = truth.freshness(a[None, :], ts[:, None]) + truth.user_propensity(X)[:, None]
    inter_unit = U @ truth.V.T

    def solve_pop(gamma, pop0, iters=5):
        # Newton per article on mean_t w_ta p(x_t, a, t) = target_a (warm-started)
        base = truth.b0 + fresh + gamma * inter_unit
        pop = pop0.copy()
        for _ in range(iters):
            pr = _sigmoid(base + pop[None, :])
            ctr = (wdisp * pr).sum(axis=0) / n_disp
            d = (wdisp * pr * (1 - pr)).sum(axis=0) / n_disp
            pop = pop - np.clip((ctr - tgt) / np.maximum(d, 1e-12), -2.0, 2.0)
        return pop, _sigmoid(base + pop[None, :])

    rows = np.arange(n)
    hour = (ts - ts[0]) // 3600
    _, hinv, hcnt = np.unique(hour, return_inverse=True, return_counts=True)
    warm = [solve_pop(0.0, np.log(tgt / (1 - tgt)) - truth.b0, iters=10)[0]]

    def lift(gamma, iters=5):
        pop, p = solve_pop(gamma, warm[0], iters)
        warm[0] = pop
        oracle = np.where(live, p, -1.0).max(axis=1).sum()
        sums = np.zeros((hcnt.shape[0], nA))
        np.add.at(sums, hinv, p)
        ectr = np.where(live, (sums / hcnt[:, None])[hinv], -1.0)  # E_x p per hour: context-free
        cf = p[rows, ectr.argmax(axis=1)].sum()
        return oracle / cf, pop

    glo, ghi = 0.0, 4.0
    for _ in range(18):
        g = 0.5 * (glo + ghi)
        if lift(g)[0] < cfg.oracle_lift:
            glo = g
        else:
            ghi = g
    truth.gamma = float(0.5 * (glo + ghi))
    truth.pop = lift(truth.gamma, iters=10)[1]


def _draw_contexts(truth: SimulatorTruth, n: int, rng: np.random.Generator):
    """n contexts from the user model: (CSR n x 136 of ones with sorted columns, logged-in mask)."""
    logged = rng.random(n) < truth.cfg.p_logged_in
    seg = rng.choice(truth.segment_probs.shape[0], size=n, p=truth.segment_probs / truth.segment_probs.sum())
    X = np.zeros((n, n_features), dtype=bool)
    X[:, 0] = True
    C = rng.random((n, truth.common_ids.shape[0])) < truth.P[seg]
    X[:, truth.common_ids - 1] = C
    X[:, 13] = X[:, 12]  # 14 == 13
    X[:, 21] = X[:, 20]  # 22 == 21
    is11 = rng.random(n) < truth.p11[seg]
    X[:, 10] = is11
    X[:, 11] = ~is11  # 11 xor 12
    X[:, truth.rare_ids - 1] = rng.random((n, truth.rare_ids.shape[0])) < truth.rare_probs[None, :]
    X[~logged, 1:] = False  # anonymous visitors carry feature 1 only
    rows, cols = np.nonzero(X)
    indptr = np.zeros(n + 1, np.int32)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    Xs = sp.csr_matrix((np.ones(cols.shape[0]), cols.astype(np.int32), indptr), shape=(n, n_features))
    return Xs, logged


def generate_events(truth: SimulatorTruth, n_events: int) -> Iterator[dict]:
    """The simulated events in chunks of 100,000 (dicts of arrays, article indices of the truth):
    timestamps, displayed, clicks, feature_indptr, feature_indices, pool_indptr, pool_indices,
    probabilities (true p of the displayed article). Deterministic per (truth.seed, n_events)."""
    cfg = truth.cfg
    n_events = int(n_events)
    if n_events < 1:
        raise ValueError(f"n_events must be >= 1, got {n_events}")
    rng_t = np.random.default_rng([truth.seed, 10])
    ts_all = cfg.start + np.sort(rng_t.integers(0, cfg.span, n_events))
    ts_all[0] = cfg.start
    # pool schedule: constant between consecutive publication / retirement times
    changes = np.unique(np.concatenate([[cfg.start], truth.publish, truth.retire]))
    changes = changes[(changes >= cfg.start) & (changes < cfg.start + cfg.span)]
    pools = [np.flatnonzero(truth.live([c])[0]).astype(np.int32) for c in changes]
    seg_of = np.searchsorted(changes, ts_all, side="right") - 1
    rng = np.random.default_rng([truth.seed, 11])
    for lo in range(0, n_events, _CHUNK):
        hi = min(lo + _CHUNK, n_events)
        n = hi - lo
        ts = ts_all[lo:hi]
        X, _ = _draw_contexts(truth, n, rng)
        sizes = np.array([pools[s].shape[0] for s in seg_of[lo:hi]], np.int32)
        pool_indptr = np.zeros(n + 1, np.int32)
        np.cumsum(sizes, out=pool_indptr[1:])
        uniq, start_idx = np.unique(seg_of[lo:hi], return_index=True)
        ends = np.append(start_idx[1:], n)
        pool_indices = np.concatenate([np.tile(pools[s], e - b) for s, b, e in zip(uniq, start_idx, ends)])
        pick = (rng.random(n) * sizes).astype(np.int64)  # a_t uniform over A(t)
        displayed = pool_indices[pool_indptr[:-1] + pick]
        p = truth.click_probabilities(X, displayed, ts)
        clicks = (rng.random(n) < p).astype(np.uint8)
        yield {
            "timestamps": ts.astype(np.int64),
            "displayed": displayed.astype(np.int32),
            "clicks": clicks,
            "feature_indptr": X.indptr.astype(np.int32),
            "feature_indices": X.indices.astype(np.int32),
            "pool_indptr": pool_indptr,
            "pool_indices": pool_indices.astype(np.int32),
            "probabilities": p,
        }


def make_truth(seed: int = 0, config: SimulatorConfig | None = None) -> SimulatorTruth:
    """The true parameters for a seed (what simulate_r6b stores in the sidecar)."""
    return _build_truth(config or SimulatorConfig(), int(seed))


def simulate_r6b(
    path: str | os.PathLike,
    n_events: int = 200_000,
    seed: int = 0,
    gzip: bool | None = None,
    config: SimulatorConfig | None = None,
    gzip_level: int = 6,
) -> SimulatorTruth:
    """Write a simulated R6B day to ``path`` (gzip if ``gzip`` or, when None, if the name ends in
    ``.gz``) and its truth to ``sidecar_path(path)`` = ``path + ".json"``; returns the truth."""
    path = os.fspath(path)
    cfg = SimulatorConfig(**{**asdict(config or SimulatorConfig()), "n_events": int(n_events)})
    if int(n_events) < 1:
        raise ValueError(f"n_events must be >= 1, got {n_events}")
    if gzip is None:
        gzip = path.endswith(".gz")
    truth = _build_truth(cfg, int(seed))
    w = _core.R6BWriter(path, truth.articles, gzip_level=int(gzip_level) if gzip else 0)
    for ev in generate_events(truth, cfg.n_events):
        w.write(
            ev["timestamps"],
            ev["displayed"],
            ev["clicks"],
            ev["feature_indptr"],
            ev["feature_indices"],
            ev["pool_indptr"],
            ev["pool_indices"],
        )
    w.close()
    truth.save(sidecar_path(path))
    return truth


def simulated_day(directory: str | os.PathLike, n_events: int = 200_000, seed: int = 0) -> str:
    """The path of the seeded simulated day ``directory/sim_seed{seed}_{n_events}.txt`` (the default
    simulator configuration), simulated there first if it is not yet there (or lacks its sidecar).
    The file is written under a temporary name and renamed, so an interrupted run leaves no partial
    day behind. Used by the benchmarks and studies that take ``--data`` or simulate a day."""
    os.makedirs(directory, exist_ok=True)
    path = os.path.join(os.fspath(directory), f"sim_seed{int(seed)}_{int(n_events)}.txt")
    if not (os.path.exists(path) and os.path.exists(sidecar_path(path))):
        tmp = path + ".partial"
        simulate_r6b(tmp, n_events, seed=seed, gzip=False)
        os.replace(sidecar_path(tmp), sidecar_path(path))
        os.replace(tmp, path)
    return path


def log_probabilities(truth: SimulatorTruth, log):
    """A callable ``chunk -> (len(chunk), m)`` of the true click probabilities P(r = 1 | c_t, a, t)
    in the article indices of the click log ``log`` (matched by article id): the oracle's input."""
    index = {name: k for k, name in enumerate(truth.articles)}
    try:
        cols = np.array([index[name] for name in log.article_names], dtype=np.int64)
    except KeyError as e:
        raise ValueError(f"article {e.args[0]!r} of the log is not an article of the simulator truth") from None
    if cols.shape[0] != log.n_articles:
        raise ValueError(f"the log names {cols.shape[0]} articles but has n_articles = {log.n_articles}")

    def fn(part) -> np.ndarray:
        P = truth.click_probabilities(part.contexts, None, part.timestamps)
        return P[:, cols]

    return fn

"""Offline evaluation of recommendation policies by replay (paper Sec. IV; docs/design/recommender.md).

Under uniform logging (a_t drawn uniformly from the pool A(t)) the replay estimator is unbiased.
The figure of the paper is the click lift over the random policy,

    nCTR = |{t : r_t = 1 and a_t = π(c_t)}| / Σ_t r_t / |A(t)|,

i.e. the matched clicks divided by the expected matched clicks of the uniform random policy (which
therefore scores 1). Confidence interval: the delta method for the ratio of the two sums,
X_t = r_t·1[a_t = π(c_t)], Y_t = r_t / |A(t)|, R = ΣX / ΣY,
Var(R) ≈ Σ_t (X_t − R·Y_t)² / (ΣY)², CI = R ± z·√Var (z = 1.96 for 95%). It treats visits as
independent draws, like a bootstrap over events, at no cost. With fewer than
`SMALL_COUNT_CLICKS` matched clicks the normal approximation fails (at 0 matched clicks it gives
the empty interval [0, 0]); there the interval is the exact Poisson (Garwood) interval of the
matched-click count C, divided by ΣY: [χ²_{α/2}(2C)/2, χ²_{1−α/2}(2C+2)/2] / ΣY, with the log's
clicks (ΣY) taken as given.

Protocols: "in-sample" (the paper: fit and score the same log) and "held-out" (fit on the first
`fit_fraction` of the time-ordered log, score on the rest).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _core
from .log import ClickLog

PROTOCOLS = ("in-sample", "held-out")
SMALL_COUNT_CLICKS = 10  # matched clicks below which the interval is the exact Poisson one
LOW_RANK_POOL_BYTES = 1 << 30  # the largest gathered pools of a low-rank pass (else the family is scored from W_)


def _interval(R: float, half: float, matched: float, sy: float, z: float) -> tuple[float, float]:
    """(low, high) of nCTR = C / ΣY: delta method R ± half, or Garwood's exact Poisson interval of
    the matched-click count C (divided by ΣY) when C < SMALL_COUNT_CLICKS."""
    c = int(round(matched))
    if c >= SMALL_COUNT_CLICKS:
        return R - half, R + half
    from scipy.stats import chi2, norm

    alpha = 2.0 * float(norm.sf(z))
    low = 0.0 if c == 0 else 0.5 * float(chi2.ppf(alpha / 2, 2 * c))
    high = 0.5 * float(chi2.ppf(1 - alpha / 2, 2 * c + 2))
    return low / sy, high / sy


@dataclass(frozen=True)
class NCTR:
    """nCTR with its confidence interval and the counts it comes from."""

    nctr: float
    ci_low: float
    ci_high: float
    matched_clicks: int
    expected_random_clicks: float
    n_events: int

    def as_dict(self) -> dict:
        return {
            "nctr": self.nctr,
            "ci_low": self.ci_low,
            "ci_high": self.ci_high,
            "matched_clicks": self.matched_clicks,
            "expected_random_clicks": self.expected_random_clicks,
            "n_events": self.n_events,
        }


def nctr(chosen, displayed, clicks, pool_sizes, z: float = 1.959963984540054) -> NCTR:
    """nCTR of the policy that chose `chosen[t]` at visit t (replay against `displayed`, `clicks`),
    with a delta-method confidence interval (z = 1.96: 95%)."""
    chosen = np.asarray(chosen)
    displayed = np.asarray(displayed)
    clicks = np.asarray(clicks, dtype=np.float64)
    pool_sizes = np.asarray(pool_sizes, dtype=np.float64)
    n = displayed.shape[0]
    for name, arr in (("chosen", chosen), ("clicks", clicks), ("pool_sizes", pool_sizes)):
        if arr.shape != (n,):
            raise ValueError(f"{name} must have the length of displayed ({n}), got shape {arr.shape}")
    if n == 0:
        raise ValueError("nctr needs at least one visit, got 0")
    if np.any(pool_sizes < 1):
        raise ValueError("pool_sizes must be >= 1 (every visit has a non-empty pool)")
    x = clicks * (chosen == displayed)  # X_t = r_t·1[a_t = π(c_t)]
    y = clicks / pool_sizes  # Y_t = r_t / |A(t)|
    sy = float(y.sum())
    if sy <= 0:
        raise ValueError("nctr is undefined on a log without clicks (Σ r_t = 0)")
    r = float(x.sum()) / sy
    half = z * float(np.sqrt(np.sum((x - r * y) ** 2))) / sy
    return NCTR(r, *_interval(r, half, float(x.sum()), sy, z), int(x.sum()), sy, n)


def log_nctr(log: ClickLog, chosen) -> NCTR:
    """nCTR of `chosen` (one article per visit) on `log`."""
    return nctr(chosen, log.displayed, log.clicks, log.pool_sizes)


def check_protocol(protocol: str) -> str:
    if protocol not in PROTOCOLS:
        raise ValueError(f"unknown protocol {protocol!r}: the protocol must be one of {PROTOCOLS}")
    return protocol


def split_log(log, protocol: str = "held-out", fit_fraction: float = 2.0 / 3.0):
    """(fit part, evaluation part) of a protocol. "in-sample": both are the whole log.
    "held-out": the log ordered by time (stable), the first `fit_fraction` of the visits to fit,
    the rest to evaluate. `log`: a ClickLog, or a :class:`~lga_cpp.recommend.stream.LogStream`
    (whose parts are read pass by pass; it must be time-ordered, as the R6B files are)."""
    check_protocol(protocol)
    streamed = not isinstance(log, ClickLog)
    if protocol == "in-sample":
        return (log.part(0, len(log)),) * 2 if streamed else (log, log)
    if not 0.0 < fit_fraction < 1.0:
        raise ValueError(f"fit_fraction must be in (0, 1), got {fit_fraction!r}")
    k = int(round(fit_fraction * len(log)))
    if k < 1 or k >= len(log):
        raise ValueError(f"fit_fraction = {fit_fraction} leaves an empty part of a log of {len(log)} visits")
    if streamed:
        if not log.summary.time_ordered:
            raise ValueError(
                "the held-out split of a streamed log needs its events in time order; read it into memory "
                "(read_log), which sorts them"
            )
        return log.part(0, k), log.part(k, len(log))
    order = np.argsort(log.timestamps, kind="stable")
    if np.all(order == np.arange(len(log))):  # already time-ordered (the R6B files are): views, no copies
        return log.slice(0, k), log.slice(k, len(log))
    return log.subset(order[:k]), log.subset(order[k:])


def random_policy(log, seed: int = 0, rng=None) -> np.ndarray:
    """The uniform random policy: an article drawn uniformly from each pool (seeded; or drawn from
    `rng`, a numpy Generator, so that consecutive batches draw as one log would)."""
    rng = np.random.default_rng(seed) if rng is None else rng
    sizes = log.pool_sizes
    pick = np.minimum((rng.random(len(log)) * sizes).astype(np.int64), sizes - 1)
    return log.pool_indices[log.pool_indptr[:-1] + pick]


def _index_array(a, name: str) -> np.ndarray:
    """A 1-D int64 copy/view of integer indices (floats are refused, not truncated)."""
    arr = np.asarray(a)
    if arr.size and arr.dtype.kind not in "iu":
        raise ValueError(f"{name} must be integer indices, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _plan_indices(a, name: str) -> np.ndarray:
    """Integer indices for a VisitPlan: int32 or int64 as they are (contiguous), other integer
    types as int64; floats are refused, not truncated."""
    arr = np.asarray(a)
    if arr.size and arr.dtype.kind not in "iu":
        raise ValueError(f"{name} must be integer indices, got dtype {arr.dtype}")
    if arr.dtype in (np.int32, np.int64):
        return np.ascontiguousarray(arr)
    return np.ascontiguousarray(arr, dtype=np.int64)


def _check_weights(W, contexts, name: str = "W_") -> None:
    if W.ndim != 2 or W.shape[0] != contexts.shape[1]:
        raise ValueError(f"{name} must have one row per context column ({contexts.shape[1]}), got shape {W.shape}")


def model_recommend(scores_or_model, pool_indptr, pool_indices, contexts=None) -> np.ndarray:
    """π(c_t) = argmax over the pool A(t) of the score, batched in C++ (ties to the lowest index).

    `scores_or_model` is either an (N, m) score matrix, or a fitted policy with an affine score
    (an object with ``W_`` (p', m) and ``bias_`` (m,), e.g. :class:`AffinePolicy`), in which case
    `contexts` (an (N, p') CSR matrix) is required and no N×m matrix is formed."""
    pool_indptr = _index_array(pool_indptr, "pool_indptr")
    pool_indices = _index_array(pool_indices, "pool_indices")
    if hasattr(scores_or_model, "W_") and hasattr(scores_or_model, "bias_"):
        if contexts is None:
            raise ValueError("contexts are required to recommend from a fitted model (got contexts=None)")
        import scipy.sparse as sp

        c = sp.csr_matrix(contexts)
        _check_weights(np.asarray(scores_or_model.W_), c)
        data = c.data if not np.all(c.data == 1.0) else np.empty(0)
        return _core.recommend_linear(
            c.indptr, c.indices, data, scores_or_model.W_, scores_or_model.bias_, pool_indptr, pool_indices
        )
    scores = np.asarray(scores_or_model, dtype=np.float64)
    if scores.ndim != 2:
        raise ValueError(f"scores must be an (N, m) matrix or a fitted policy, got an array of shape {scores.shape}")
    return _core.recommend_from_scores(scores, pool_indptr, pool_indices)


def model_recommend_many(
    models, pool_indptr, pool_indices, contexts, n_threads: int = 0, deduplicate: bool = True, low_rank: bool = True
) -> np.ndarray:
    """The greedy choices of several fitted affine policies (objects with ``W_`` (p', m) and
    ``bias_`` (m,)) on the same visits, in shared C++ passes. Returns an int32 array of article
    indices of shape (len(models), N) (a transposed view of an (N, len(models)) array; int32 halves
    the memory of N·len(models) choices).

    Every pass is shared: visits with the same context and pool (e.g. anonymous visits) are scored
    once, consecutive contexts (sorted) share the sums of their common prefix of features, on
    n_threads threads (≤ 0: OpenMP default; the result does not depend on it).

    - Policies that carry ``factors`` (:class:`~lga_cpp.recommend.methods.LowRankFactors`, the
      truncations of a nested family: LGA, LGA without ê_a, BLR-SVD) and ``rank``, with
      ``low_rank=True``: all policies of one family (the same ``factors`` object) in one pass of
      ``_core.recommend_low_rank_many``, one projection u = Uᵀψc per distinct visit and one running
      sum over the components per pool article. The scores equal those of W_ up to rounding, so a
      choice can differ from the exact one where two articles' exact scores tie to rounding.
    - The others (and all with ``low_rank=False``): ``_core.recommend_linear_many`` on W_ and bias_,
      policies in cache-sized blocks; row k equals
      ``model_recommend(models[k], pool_indptr, pool_indices, contexts=contexts)`` exactly."""
    import scipy.sparse as sp

    models = list(models)
    if not models:
        raise ValueError("models must hold at least one fitted policy, got none")
    for k, mdl in enumerate(models):
        if not (hasattr(mdl, "W_") and hasattr(mdl, "bias_")):
            raise ValueError(
                f"models[{k}] is not a fitted affine policy (needs W_ and bias_), got {type(mdl).__name__}"
            )
    Ws = [np.asarray(mdl.W_, dtype=np.float64) for mdl in models]
    bs = [np.asarray(mdl.bias_, dtype=np.float64).reshape(-1) for mdl in models]
    shape = Ws[0].shape
    for k, (W, b) in enumerate(zip(Ws, bs)):
        if W.ndim != 2 or W.shape != shape or b.shape != (shape[1],):
            raise ValueError(
                f"every policy needs W_ of shape {shape} and bias_ of shape ({shape[1]},) like models[0]; "
                f"models[{k}] has {W.shape} and {b.shape}"
            )
    c = sp.csr_matrix(contexts)
    _check_weights(Ws[0], c, "models[0].W_")
    data = c.data if not np.all(c.data == 1.0) else np.empty(0)
    # the visits sorted and deduplicated once, for every pass below
    # int32 index arrays (SciPy's, the log's pools) are read where they lie: a widened copy of a day's
    # is 0.56 GB of fresh memory, about a second of page faults
    plan = _core.VisitPlan(
        _plan_indices(c.indptr, "context_indptr"),
        _plan_indices(c.indices, "context_indices"),
        data,
        _plan_indices(pool_indptr, "pool_indptr"),
        _plan_indices(pool_indices, "pool_indices"),
        int(shape[0]),
        int(shape[1]),
        int(n_threads),
        bool(deduplicate),
    )
    families: dict[int, list[int]] = {}  # id(factors) -> the models of that family
    linear = []
    for k, mdl in enumerate(models):
        f = getattr(mdl, "factors", None) if low_rank else None
        (families.setdefault(id(f), []) if f is not None else linear).append(k)
    for key, ks in list(families.items()):
        # the low-rank pass gathers each distinct pool's V columns and biases: with very many distinct
        # pools (e.g. the same articles in ever new orders) that is too large, and the family is affine
        f = models[ks[0]].factors
        if 8.0 * (f.V.shape[0] + len(ks)) * (plan.n_pool_entries + 3 * plan.n_pools) > LOW_RANK_POOL_BYTES:
            linear += families.pop(key)
    linear.sort()
    if not families:  # one pass: its (N, P) result as it is
        return plan.recommend_linear(np.concatenate(Ws, axis=0), np.stack(bs)).T
    # every pass writes its policies' columns of one (N, P) array: no copies of the choices
    out = np.empty((c.shape[0], len(models)), dtype=np.int32)
    if linear:
        plan.recommend_linear_into(
            np.concatenate([Ws[k] for k in linear], axis=0),
            np.stack([bs[k] for k in linear]),
            out,
            np.array(linear, dtype=np.int64),
        )
    for ks in families.values():
        f = models[ks[0]].factors
        if f.U.shape[0] != shape[0] or f.V.shape[1] != shape[1]:
            raise ValueError(
                f"models[{ks[0]}].factors must have U with {shape[0]} rows and V with {shape[1]} columns "
                f"(the shape of W_), got U {f.U.shape} and V {f.V.shape}"
            )
        plan.recommend_low_rank_into(
            f.U,
            f.V,
            np.stack([bs[k] for k in ks]),
            np.array([int(models[k].rank) for k in ks], dtype=np.int64),
            out,
            np.array(ks, dtype=np.int64),
        )
    return out.T


def relative_score_gaps(model, contexts, pool_indptr, pool_indices, visits, best, other) -> np.ndarray:
    """(s(t, best[i]) − s(t, other[i])) / max(1, max_{a ∈ A(t)} |s(t, a)|) for t = visits[i], with the
    exact affine score s = ψcᵀ W_ + bias_ of `model`: how far `other` is from the maximum that `best`
    attains (a disagreement of two scorings of the same policy that is a tie to rounding has a gap of
    order 1e-16)."""
    import scipy.sparse as sp

    visits = _index_array(visits, "visits")
    ptr = _index_array(pool_indptr, "pool_indptr")
    idx = _index_array(pool_indices, "pool_indices")
    S = np.asarray(sp.csr_matrix(contexts)[visits] @ np.asarray(model.W_)) + np.asarray(model.bias_)
    rows = np.arange(visits.shape[0])
    scale = np.array([max(1.0, np.abs(S[i, idx[ptr[t] : ptr[t + 1]]]).max()) for i, t in enumerate(visits)])
    return (S[rows, np.asarray(best)] - S[rows, np.asarray(other)]) / scale


class ReplaySums:
    """The sums of the replay estimator of P policies (ΣX = ΣX², ΣXY per policy, ΣY, ΣY²),
    accumulated batch by batch (:meth:`add`), so that no P × N matrix of choices is held. The nCTR
    of :meth:`results` equals :func:`log_nctr` of the whole log's choices up to the rounding of ΣY
    (summed per batch); the interval uses Σ(X − R·Y)² = ΣX² − 2RΣXY + R²ΣY²."""

    def __init__(self, n_policies: int):
        self.sx, self.sxy = np.zeros(int(n_policies)), np.zeros(int(n_policies))  # ΣX² = ΣX: X_t ∈ {0, 1}
        self.sy = self.syy = 0.0
        self.n = 0

    def add(self, chosen, batch) -> None:
        """Add the visits of `batch` (a ClickLog) at which policy k chose ``chosen[k]`` (P × len(batch))."""
        chosen = np.asarray(chosen)
        if chosen.shape != (self.sx.shape[0], len(batch)):
            raise ValueError(f"chosen must have shape {(self.sx.shape[0], len(batch))}, got {chosen.shape}")
        r = batch.clicks
        y = r / np.diff(batch.pool_indptr)  # Y_t = r_t / |A(t)|
        x = (chosen == batch.displayed) * r  # X_t = r_t·1[a_t = π(c_t)], one row per policy
        self.sx += x.sum(axis=1)
        self.sxy += x @ y
        self.sy += float(y.sum())
        self.syy += float(y @ y)
        self.n += len(batch)

    def results(self, z: float = 1.959963984540054) -> list[NCTR]:
        if self.n == 0:
            raise ValueError("nctr needs at least one visit, got 0")
        if self.sy <= 0:
            raise ValueError("nctr is undefined on a log without clicks (Σ r_t = 0)")
        out = []
        for k in range(self.sx.shape[0]):
            R = float(self.sx[k]) / self.sy
            ss = max(float(self.sx[k]) - 2.0 * R * float(self.sxy[k]) + R * R * self.syy, 0.0)
            half = z * float(np.sqrt(ss)) / self.sy
            out.append(
                NCTR(R, *_interval(R, half, float(self.sx[k]), self.sy, z), int(round(self.sx[k])), self.sy, self.n)
            )
        return out


def log_nctr_many(
    models,
    log,
    chunk: int = 250_000,
    z: float = 1.959963984540054,
    low_rank: bool = True,
    extra_choices=None,
) -> list[NCTR]:
    """nCTR of several fitted affine policies on `log` (a ClickLog or a streamed part), scored chunk
    by chunk: the choices of :func:`model_recommend_many` (with `low_rank`: the nested families
    scored from their factors) on at most `chunk` visits at a time, reduced at once to the sums of
    :class:`ReplaySums`. `extra_choices`: a callable ``batch -> [choices, ...]`` of further policies
    (e.g. the references), scored in the same pass; their nCTRs follow those of `models`."""
    models = list(models)
    if int(chunk) < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk}")
    if len(log) == 0:
        raise ValueError("nctr needs at least one visit, got 0")
    sums = None
    for b in log.batches(int(chunk)):
        chosen = model_recommend_many(models, b.pool_indptr, b.pool_indices, b.contexts, low_rank=low_rank)
        if extra_choices is not None:
            more = [np.asarray(c, dtype=chosen.dtype).reshape(1, -1) for c in extra_choices(b)]
            chosen = np.vstack([chosen.reshape(len(models), len(b)), *more]) if more else chosen
        sums = ReplaySums(chosen.shape[0]) if sums is None else sums
        sums.add(chosen, b)
        del chosen
    return sums.results(z)


def expected_nctr(probabilities, chosen, pool_indptr, pool_indices) -> float:
    """Noise-free nCTR of a policy when the true click probabilities are known (simulated data):
    Σ_t P[t, π(c_t)] / Σ_t mean_{a ∈ A(t)} P[t, a] (what the replay estimate estimates)."""
    P = np.asarray(probabilities, dtype=np.float64)
    chosen = np.asarray(chosen, dtype=np.int64)
    indptr = np.asarray(pool_indptr, dtype=np.int64)
    idx = np.asarray(pool_indices, dtype=np.int64)
    n = chosen.shape[0]
    if P.ndim != 2 or P.shape[0] != n or indptr.shape != (n + 1,):
        raise ValueError(f"probabilities must be (N, m) and pool_indptr (N+1,) for N = len(chosen) = {n}")
    rows = np.repeat(np.arange(n), np.diff(indptr))
    rand = np.add.reduceat(P[rows, idx], indptr[:-1]) / np.diff(indptr)
    return float(P[np.arange(n), chosen].sum() / rand.sum())

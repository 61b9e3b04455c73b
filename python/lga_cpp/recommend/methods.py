"""The methods of the news experiment (paper Fig. 3), each for n = 0 … N components.

Every method here has one-hot actions ψa = e_a and a score that is affine in the context features,
score(c, a) = ψcᵀ W[:, a] + bias[a] (terms constant over the actions are dropped: they cannot change
an argmax). That is what makes serving cheap and what :func:`model_recommend` evaluates in C++
without forming an N×m score matrix.

- ``lga``: quadratic regression K = [[Kcc, Kca], [Kcaᵀ, Kaa]] fitted once, then LGA with n
  components; policy π(c) = argmax_a r̂_n(c, a). For one-hot actions (docs/design/lga_batch.md §2, fact 2)
  r̂_n = ψcᵀKccψc + 2ψcᵀHᵀM e_a − ‖M e_a‖² + Ra[a,a] = const + 2ψcᵀU'S'V'ᵀe_a + Kaa[a,a]:
  W = 2HᵀM, bias = diag(Ra) − ‖M e_a‖² (= diag Kaa; independent of v, s).
- ``lga-no-cost``: drop the action cost ê_a = ψaᵀRaψa, i.e. π(c) = argmax −‖ĥ(c) − f̂(a)‖²
  = argmin_a ‖Hψc − M e_a‖ (the context cost ê_c is constant over a). What remains:
  W = 2HᵀM (the same goal/outcome alignment) and bias = −‖M e_a‖² (the outcome's squared length,
  which depends on v, s) instead of Kaa[a,a].
- ``blr-svd``: bilinear regression r = ψcᵀBψa; the constant feature's row B[0, :] is the per-action
  bias and is kept exactly (never truncated); the SVD truncation to rank n acts on the remaining
  rows B[1:, :] (so n = 0 is the per-article bias alone, a context-free policy).
- ``pca-qr`` / ``pca-blr``: PCA of the contexts with the constant feature set aside, x = [1; Wᵀ(ψc − μ)]
  (W: the first n principal axes, sklearn PCA, covariance eigen-solver, sparse input), then the
  quadratic or bilinear regression on (x, e_a); mapped back to ψc-space for serving. x is linear in
  ψc, so the exact fits read the statistics of (x, e_a) off those of (ψc, e_a) when the fit has them
  (``projected_statistics``) instead of projecting every visit.
- ``popularity`` (best context-free): argmax of the per-article CTR on the fit part (articles never
  displayed there get the overall CTR of the fit part).
- ``random`` (in evaluation.py) and ``oracle`` (true click probabilities of the simulator).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_info, threadpool_limits

from ..regression import SparseInputEstimator
from . import _regression as reg
from .evaluation import model_recommend
from .events import LogSummary, summarize
from .log import ClickLog
from .projected_statistics import pca_map, project_statistics

METHODS = ("lga", "lga-no-cost", "blr-svd", "pca-qr", "pca-blr")
# ridge="auto": the λ tried on the validation split (the last quarter of the time-ordered fit part)
RIDGE_GRID = (0.0, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1)
VALIDATION_FRACTION = 0.25
# where the exact PCA&QR / PCA&BLR fits take the statistics of the principal coordinates from
PCA_STATISTICS = ("projected", "accumulated")
REFERENCES = ("random", "popularity", "oracle")
LGA_METHODS = ("lga", "lga-no-cost")


@dataclass(eq=False)
class LowRankFactors:
    """The factored form of a nested family of affine policies: the policy of rank r has
    W_ = U[:, :r] @ V[:r] (up to rounding) and its own bias_. U: (p', R) (left singular vectors,
    one row per context column), V: (R, m) (the singular values and constant factors folded in).
    Shared (the same object) by every truncation of the family: LGA and LGA without ê_a of one
    (gauge, solver) share U and V (W = 2HᵀM = 2U'S'V'ᵀ), BLR-SVD has its own."""

    U: np.ndarray
    V: np.ndarray

    def __post_init__(self) -> None:
        self.U = np.ascontiguousarray(self.U, dtype=np.float64)
        self.V = np.ascontiguousarray(self.V, dtype=np.float64)
        if self.U.ndim != 2 or self.V.ndim != 2 or self.U.shape[1] != self.V.shape[0]:
            raise ValueError(
                f"LowRankFactors needs U (p', R) and V (R, m) with the same R, got {self.U.shape} and {self.V.shape}"
            )

    @property
    def n_components(self) -> int:
        return int(self.V.shape[0])

    def weights(self, rank: int) -> np.ndarray:
        """U[:, :rank] @ V[:rank] (p', m): W_ of the rank-`rank` truncation, up to rounding."""
        return self.U[:, :rank] @ self.V[:rank]


@dataclass
class AffinePolicy:
    """A fitted greedy policy with the score ψcᵀ W_[:, a] + bias_[a] (one-hot actions).

    A truncation of a nested family also carries the family's ``factors`` (:class:`LowRankFactors`)
    and its ``rank`` (W_ = factors.weights(rank) up to rounding), which the batched evaluation
    (:func:`model_recommend_many`) uses to score all truncations of a family together."""

    method: str
    n: int
    W_: np.ndarray  # (p', m)
    bias_: np.ndarray  # (m,)
    gauge: str | None = None
    solver: str | None = None
    info: dict = field(default_factory=dict)
    factors: LowRankFactors | None = None
    rank: int = 0

    def __post_init__(self) -> None:
        self.W_ = np.ascontiguousarray(self.W_, dtype=np.float64)
        self.bias_ = np.ascontiguousarray(self.bias_, dtype=np.float64).reshape(-1)
        if self.factors is not None and not 0 <= int(self.rank) <= self.factors.n_components:
            raise ValueError(
                f"rank must be in [0, {self.factors.n_components}] (the components of factors), got {self.rank!r}"
            )

    def scores(self, contexts) -> np.ndarray:
        """(N, m) scores (up to per-visit constants)."""
        return np.asarray(sp.csr_matrix(contexts) @ self.W_) + self.bias_

    def recommend(self, contexts, pool_indptr, pool_indices) -> np.ndarray:
        return model_recommend(self, pool_indptr, pool_indices, contexts=contexts)


def check_methods(methods: Iterable[str]) -> tuple[str, ...]:
    methods = tuple(methods)
    for m in methods:
        if m not in METHODS:
            raise ValueError(f"unknown method {m!r}: choose from {METHODS}")
    if not methods:
        raise ValueError("methods must name at least one method")
    return methods


def _components(n_components) -> list[int]:
    if np.isscalar(n_components):
        n_max = int(n_components)
        if n_max < 0:
            raise ValueError(f"n_components must be >= 0, got {n_components!r}")
        return list(range(n_max + 1))
    ns = sorted({int(n) for n in n_components})
    if not ns or ns[0] < 0:
        raise ValueError(f"n_components must be a non-negative int or a non-empty list of them, got {n_components!r}")
    return ns


def constant_column(contexts: sp.csr_matrix, constant_feature: int) -> None:
    """Check that column `constant_feature` is the constant 1 of every visit (R6B feature 1)."""
    col = contexts[:, constant_feature]
    if col.nnz != contexts.shape[0] or not np.all(col.data == 1.0):
        raise ValueError(
            f"context column {constant_feature} must be the constant feature (1 on every visit); "
            f"it is non-zero on {col.nnz} of {contexts.shape[0]} visits"
        )


def lga_affine(model, Kaa_diag: np.ndarray, with_action_cost: bool) -> tuple[np.ndarray, np.ndarray]:
    """(W, bias) of a fitted LatentGoalAnalysis for one-hot actions (see the module doc)."""
    H = np.asarray(model.H_)  # goal-detection matrix (n×p')
    M = np.asarray(model.M_)  # outcome matrix (n×m')
    W = 2.0 * H.T @ M  # 2HᵀM = 2U'S'V'ᵀ
    outcome_sq = np.sum(M * M, axis=0)  # ‖f̂(a)‖² = ‖M e_a‖²
    if with_action_cost:
        bias = np.diag(np.asarray(model.Ra_)) - outcome_sq  # ê_a − ‖f̂(a)‖² = Kaa[a,a]
    else:
        bias = -outcome_sq
    return W, bias


def _blr_svd(B: np.ndarray, constant_feature: int):
    """(rest, U, s, Vt): the SVD of B without the constant feature's row (rows `rest`)."""
    rest = np.delete(np.arange(B.shape[0]), constant_feature)
    U, s, Vt = np.linalg.svd(B[rest], full_matrices=False)
    return rest, U, s, Vt


def blr_svd_affine(B: np.ndarray, n: int, constant_feature: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(W, bias) of BLR-SVD: bias = B[constant, :] (kept), the other rows truncated to rank n."""
    B = np.asarray(B, dtype=np.float64)
    bias = B[constant_feature].copy()
    W = np.zeros_like(B)
    if n > 0:
        rest, U, s, Vt = _blr_svd(B, constant_feature)
        k = min(n, s.shape[0])
        W[rest] = (U[:, :k] * s[:k]) @ Vt[:k]
    return W, bias


def blr_svd_factors(B: np.ndarray, n_max: int, constant_feature: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(U, V) of BLR-SVD's truncations n = 0..n_max: W of :func:`blr_svd_affine` at n is
    U[:, :min(n, R)] @ V[:min(n, R)] up to rounding (U: B's rows, zero at the constant feature;
    V = S Vᵀ; R = min(n_max, rank of the SVD))."""
    B = np.asarray(B, dtype=np.float64)
    rest, Ur, s, Vt = _blr_svd(B, constant_feature)
    k = min(int(n_max), s.shape[0])
    U = np.zeros((B.shape[0], k))
    U[rest] = Ur[:, :k]
    return U, s[:k, None] * Vt[:k]


def lga_factors(model, n_max: int) -> tuple[np.ndarray, np.ndarray]:
    """(U, V) of the LGA truncations n = 0..n_max of one K: W = 2HᵀM of :func:`lga_affine` at n is
    U[:, :n] @ V[:n] up to rounding, U = U' (Kca's left singular vectors), V = 2 S' V'ᵀ (the latent
    basis v, s of each n cancels in HᵀM = U'ₙS'ₙV'ₙᵀ)."""
    k = int(n_max)
    U = np.asarray(model.U_)[:, :k]
    sv = np.asarray(model.singular_values_)[:k]
    return U, 2.0 * sv[:, None] * np.asarray(model.V_)[:, :k].T


def identical_articles(action_parameters: np.ndarray) -> np.ndarray:
    """rep[a]: the lowest article index whose parameters (column of `action_parameters`: Kca over
    Kaa's diagonal, or B) equal those of article a exactly. Articles never displayed in the fitted
    events have identical parameters: the exact solver leaves what no event moves at 0, and the
    ranking gauge adds the same context term to every article. In exact arithmetic their columns
    of W, their biases and their entries of the singular vectors are then identical too, and their
    scores tie; the SVD spreads different rounding (≈ 1e-17) into each, so which one wins would
    depend on the order of the additions. :func:`tie_identical` makes them bit-identical, so that
    every scorer (the affine W path and the low-rank one) gives the tie to the lowest index."""
    A = np.ascontiguousarray(np.asarray(action_parameters, dtype=np.float64).T)
    _, first, inverse = np.unique(A, axis=0, return_index=True, return_inverse=True)
    return first[inverse.reshape(-1)]


def tie_identical(rep: np.ndarray, W: np.ndarray, bias: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(W, bias) with every article's column and bias those of rep[article] (:func:`identical_articles`)."""
    return np.ascontiguousarray(W[:, rep]), np.ascontiguousarray(bias[rep])


def popularity_affine(log) -> tuple[np.ndarray, np.ndarray]:
    """Per-article CTR on `log` (a ClickLog, an event source, or their LogSummary; unseen articles:
    the overall CTR), as a context-free policy."""
    s = log if isinstance(log, LogSummary) else summarize(log, contexts=False)
    shows = s.shows.astype(np.float64)
    clicks = s.article_clicks.astype(np.float64)
    overall = s.n_clicks / s.n_events if s.n_events else 0.0
    ctr = np.where(shows > 0, clicks / np.maximum(shows, 1.0), overall)
    return np.zeros((s.n_features, shows.shape[0])), ctr


def statistics_kinds(methods: Iterable[str]) -> tuple[str, ...]:
    """The regression statistics that `methods` fit on: "quadratic" (K, for the LGA methods) and/or
    "bilinear" (B, for blr-svd). The PCA methods accumulate their own (of the reduced contexts)."""
    methods = tuple(methods)
    kinds = ("quadratic",) if any(m in LGA_METHODS for m in methods) else ()
    return kinds + (("bilinear",) if "blr-svd" in methods else ())


def _binary(X) -> bool:
    return bool(X.nnz) and bool(np.all(X.data == 1.0))


def accumulated_kinds(kinds, X) -> tuple[str, ...]:
    """The kinds of `kinds` whose statistics are accumulated from the events of X (or X: whether the
    contexts are binary). With "quadratic" among them and binary contexts, "bilinear" is not: its
    statistics are a scaled sub-block of the quadratic ones (``bilinear_part``, bit-identical to
    accumulating them), read off when blr-svd is fitted (:func:`bilinear_statistics`). That saves a
    pass over the events, and the bilinear G (0.26 GB for a full R6B day) is not held beside the
    quadratic one while that is solved."""
    kinds = tuple(kinds)
    if "bilinear" in kinds and "quadratic" in kinds and _is_binary(X):
        return tuple(k for k in kinds if k != "bilinear")
    return kinds


def _is_binary(X) -> bool:
    return X if isinstance(X, bool) else _binary(X)


def bilinear_statistics(statistics: dict | None, X):
    """The bilinear statistics of X (or X: whether the contexts are binary):
    ``statistics["bilinear"]``, or, for binary contexts, read off ``statistics["quadratic"]``
    (G[ca, ca]/4, b[ca]/2: bit-identical to accumulating them)."""
    statistics = statistics or {}
    binary = _is_binary(X)
    if "bilinear" in statistics:
        return statistics["bilinear"]
    if "quadratic" in statistics and binary:
        return statistics["quadratic"].bilinear_part()
    raise ValueError(
        "blr-svd needs bilinear statistics (statistics['bilinear']), or quadratic ones on binary contexts; "
        f"got {sorted(statistics) or 'none'}" + ("" if binary else " on non-binary contexts")
    )


def accumulate_statistics(log, X, kinds) -> dict:
    """{kind: statistics} on (X, the log's displayed articles and clicks) for the kinds of
    :func:`accumulated_kinds` (the bilinear ones of binary contexts come from
    :func:`bilinear_statistics`)."""
    m = log.n_articles
    return {kind: reg.statistics(kind, X, log.displayed, log.clicks, m) for kind in accumulated_kinds(kinds, X)}


def source_active_columns(log, constant_feature: int = 0) -> np.ndarray:
    """:func:`active_columns` of an event source: of the contexts of a ClickLog, from the stream's
    summary for a streamed part (or one pass over it)."""
    if isinstance(log, ClickLog):
        return active_columns(log.contexts, constant_feature)
    cols = log.active_columns(constant_feature)
    return cols if cols is not None else summarize(log).active_columns(constant_feature)


def check_constant_column(log, constant_feature: int) -> None:
    """:func:`constant_column` of an event source (a streamed part: from its stream's summary)."""
    if isinstance(log, ClickLog):
        constant_column(log.contexts, constant_feature)
        return
    s = log.stream.summary
    if s.column_counts[constant_feature] != s.n_events or not s.binary:
        raise ValueError(
            f"context column {constant_feature} must be the constant feature (1 on every visit); "
            f"it is non-zero on {int(s.column_counts[constant_feature])} of {s.n_events} visits"
        )


def _policy_key(k):
    method, gauge, solver, n = k
    return (method, gauge or "", solver or "", n)


class RecommenderMethods(SparseInputEstimator):  # the contexts of the log are CSR
    """Fit every method of Fig. 3 for every n on one click log (fit K once, reuse it for all n).

    Parameters: n_components (N: n = 0..N, or a list of n), methods, solvers (regression solvers,
    "exact" default, "paper" optional), gauges (of the quadratic regression, used by LGA; the
    other methods' predictions do not depend on it), ridge (λ of every method's regression, None or 0:
    minimum-norm least squares; the penalty spares the per-article and the constant feature's terms,
    docs/design/lga_batch.md §4; "auto": chosen from `ridge_grid` by the mean nCTR of all policies
    on a time-ordered validation split, the last `validation_fraction` of the log, then refitted on all
    of it from the merged statistics), lga_norm / lga_solver (LGA's search for v, s), constant_feature
    (the context column that is 1 on every visit), random_state, pca_statistics ("projected": the
    exact PCA&QR and PCA&BLR fits read the statistics of the principal coordinates off the quadratic
    (or bilinear) statistics of ψc that the other methods fit on, with no pass over the events;
    "accumulated": project every visit and accumulate them, as the "paper" solver always does; the
    two agree up to rounding).

    ``fit(log, statistics=None, active_columns=None)``: `statistics` ({kind: RewardStatistics}, see
    :func:`statistics_kinds`) accumulated elsewhere (e.g. sharded on a cluster) on the context columns
    `active_columns` (default: :func:`active_columns` of the log).

    After fit: ``policies_`` {(method, gauge, solver, n): AffinePolicy}, ``popularity_``,
    ``ranks_`` {(gauge, solver): rank of Kca}, ``skipped_`` (n beyond a rank, with the reason),
    ``warnings_`` (messages of the LGA search, recorded instead of raised), ``active_columns_`` (the
    context columns fitted), ``statistics_``, ``models_`` (the fitted regressors), ``timings_``,
    ``n_features_in_`` (context columns of the log), ``n_articles_``, ``ridge_`` (the λ used),
    ``ridge_search_`` (ridge="auto": the grid, the validation nCTR per λ and the choice; else None),
    ``pca_statistics_`` ({PCA method: "projected" or "accumulated"}, what the exact fit used).
    """

    def __init__(
        self,
        n_components=20,
        methods=METHODS,
        solvers=("exact",),
        gauges=None,
        ridge=None,
        lga_norm="squared-frobenius",
        lga_solver="lbfgs",
        constant_feature=0,
        random_state=0,
        progress=False,
        ridge_grid=RIDGE_GRID,
        validation_fraction=VALIDATION_FRACTION,
        pca_statistics="projected",
    ):
        self.n_components = n_components
        self.methods = methods
        self.solvers = solvers
        self.gauges = gauges
        self.ridge = ridge
        self.lga_norm = lga_norm
        self.lga_solver = lga_solver
        self.constant_feature = constant_feature
        self.random_state = random_state
        self.progress = progress
        self.ridge_grid = ridge_grid
        self.validation_fraction = validation_fraction
        self.pca_statistics = pca_statistics

    def fit(self, log: ClickLog, statistics=None, active_columns=None):
        # The BLAS calls of the fit are small (SVDs of p'×m' matrices, the PCA of the contexts): one
        # BLAS thread is faster than OpenBLAS's pool, whose busy-waiting threads compete with the
        # OpenMP threads of the C++ core on a shared machine (a BLAS Cholesky of 1.3k took 0.25 s instead of
        # 8 ms, 2 cores under load). The large solves are the C++ core's (OpenMP).
        # the BLAS threads allowed outside the fit: for the one large GEMM of the PCA statistics
        self._gemm_threads = max([i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"] or [1])
        with threadpool_limits(limits=1, user_api="blas"):
            if isinstance(self.ridge, str):
                if self.ridge != "auto":
                    raise ValueError(f"ridge must be None, a number >= 0 or 'auto', got {self.ridge!r}")
                return self._fit_auto(log, statistics, active_columns)
            if self.ridge is not None and not (np.isfinite(float(self.ridge)) and float(self.ridge) >= 0):
                raise ValueError(f"ridge must be None, a number >= 0 or 'auto', got {self.ridge!r}")
            self.ridge_, self.ridge_search_ = self._ridge_value(), None
            return self._fit(log, statistics, active_columns)

    def _fit_auto(self, log: ClickLog, statistics, columns):
        """ridge="auto": fit every λ of the grid on the first part of the log, score all policies on the
        rest (nCTR), pick the λ with the best mean; refit on the whole log from the merged statistics."""
        from sklearn.base import clone

        from .evaluation import log_nctr, model_recommend_many

        if statistics is not None and not (isinstance(statistics, tuple) and len(statistics) == 2):
            raise ValueError(
                "ridge='auto' takes statistics=None (it accumulates its validation split itself) or the pair "
                "(statistics of the first part, statistics of the last part) of the time-ordered log"
            )
        grid = [float(g) for g in self.ridge_grid]
        if not grid or any(not (np.isfinite(g) and g >= 0) for g in grid):
            raise ValueError(f"ridge_grid must be a non-empty list of numbers >= 0, got {self.ridge_grid!r}")
        f = float(self.validation_fraction)
        n_val = int(round(len(log) * f)) if 0 < f < 1 else 0
        if statistics is not None:  # the split is the one of the given statistics
            given = [st for part in statistics for st in (part or {}).values()]
            n_val = next(iter(statistics[1].values())).n_events if given else n_val
            if columns is None:
                raise ValueError("ridge='auto' with given statistics needs their active_columns")
        if n_val < 1 or n_val >= len(log):
            raise ValueError(
                f"validation_fraction must leave both parts of the {len(log)} events non-empty, got {self.validation_fraction!r}"
            )
        methods = check_methods(self.methods)
        constant_column(log.contexts, self.constant_feature)
        cols = (
            active_columns(log.contexts, self.constant_feature)
            if columns is None
            else _check_columns(columns, log.n_features, self.constant_feature)
        )
        train = log.slice(0, len(log) - n_val)
        val = log.slice(len(log) - n_val, len(log))
        kinds = statistics_kinds(methods)
        if statistics is not None and kinds:
            st_train, st_val = statistics
        else:
            st_train = accumulate_statistics(train, select_columns(train.contexts, cols), kinds)
            st_val = accumulate_statistics(val, select_columns(val.contexts, cols), kinds)
        search = []
        for lam in grid:
            sub = clone(self).set_params(ridge=lam, progress=False)
            sub.fit(train, statistics=st_train, active_columns=cols)
            items = sorted(sub.policies_.items(), key=lambda kv: _policy_key(kv[0]))
            chosen = model_recommend_many([p for _, p in items], val.pool_indptr, val.pool_indices, val.contexts)
            by_method: dict[str, list[float]] = {}
            for k, (key, _) in enumerate(items):
                by_method.setdefault(key[0], []).append(log_nctr(val, chosen[k]).nctr)
            scores = [x for v in by_method.values() for x in v]
            search.append(
                {
                    "ridge": lam,
                    "mean_nctr": float(np.mean(scores)) if scores else float("nan"),
                    "mean_nctr_by_method": {mm: float(np.mean(v)) for mm, v in by_method.items()},
                }
            )
        best = max(search, key=lambda e: (np.nan_to_num(e["mean_nctr"], nan=-np.inf), -e["ridge"]))
        self.ridge_ = best["ridge"]
        self.ridge_search_ = {
            "grid": grid,
            "validation_fraction": f,
            "n_train_events": len(train),
            "n_validation_events": len(val),
            "criterion": "mean validation nCTR over every fitted policy (method, gauge, solver, n)",
            "validation": search,
            "chosen": self.ridge_,
        }
        merged = {k: reg.merge(st_train[k], st_val[k]) for k in st_train}
        return self._fit(log, merged or None, cols)

    def _fit(self, log, statistics, columns):
        """The fit on an event source (a ClickLog, or a streamed part read batch by batch)."""
        methods, ns, solvers, gauges = self._check_params()
        cols, c0 = self._context_design(log, columns)
        binary = _binary(select_columns(log.contexts, cols)) if isinstance(log, ClickLog) else log.binary
        self.timings_: dict[str, float] = {}
        self.policies_: dict[tuple, AffinePolicy] = {}
        self.ranks_: dict[tuple, int] = {}
        self.skipped_: list[tuple] = []
        self.warnings_: list[str] = []
        self.models_: dict[tuple, object] = {}
        bar = _bar(self.progress, total=self._n_steps(methods, ns, solvers, gauges), desc="fitting")
        kinds = statistics_kinds(methods)
        self.statistics_, summary = self._statistics(log, cols, binary, kinds, statistics)
        self.popularity_ = AffinePolicy("popularity", 0, *popularity_affine(summary))
        if "quadratic" in kinds:
            self._fit_lga(methods, ns, solvers, gauges, bar)
        if "bilinear" in kinds:
            self._fit_blr_svd(binary, ns, solvers, c0, bar)
        pca_methods = [mm for mm in ("pca-qr", "pca-blr") if mm in methods]
        if pca_methods:
            self._fit_pca(log, binary, c0, ns, solvers, pca_methods, bar)
        bar.close()
        return self

    def _ridge_value(self) -> float:
        """The λ of the fit (None: 0; "auto": the chosen one)."""
        if isinstance(self.ridge, str):
            return float(self.ridge_)
        return 0.0 if self.ridge is None else float(self.ridge)

    def _check_params(self):
        """(methods, the n, solvers, gauges), each checked."""
        methods = check_methods(self.methods)
        ns = _components(self.n_components)
        solvers = tuple(reg.check_solver(s) for s in self.solvers)
        gauges = tuple(reg.check_gauge(g) for g in (self.gauges if self.gauges is not None else reg.GAUGES))
        if self.pca_statistics not in PCA_STATISTICS:
            raise ValueError(f"pca_statistics must be one of {PCA_STATISTICS}, got {self.pca_statistics!r}")
        return methods, ns, solvers, gauges

    def _context_design(self, log, columns):
        """(columns, c0): the fitted context columns (``active_columns_``) and the position of the
        constant feature among them. Features never active in the fit part carry no information
        (their parameters are 0 in the minimum-norm solution): fit on the active columns only, serve
        with zero rows."""
        if len(log) == 0:
            raise ValueError("cannot fit on an empty log")
        check_constant_column(log, self.constant_feature)
        if columns is None:
            cols = source_active_columns(log, self.constant_feature)
        else:
            cols = _check_columns(columns, log.n_features, self.constant_feature)
        self.active_columns_ = cols
        self.n_features_in_ = log.n_features
        self.n_articles_ = log.n_articles
        return cols, int(np.searchsorted(cols, self.constant_feature))  # the constant feature among them

    def _expand(self, W: np.ndarray) -> np.ndarray:
        """Rows of the fitted columns -> rows of every context column (zero where not fitted)."""
        out = np.zeros((self.n_features_in_, W.shape[1]))
        out[self.active_columns_] = W
        return out

    def _statistics(self, log, cols, binary: bool, kinds, statistics):
        """(statistics, summary): the given statistics (checked against the columns) or those of
        `kinds` accumulated batch by batch on the contexts' columns `cols`, and the LogSummary of the
        fit part (from the same pass)."""
        t0 = time.perf_counter()
        m, pa = log.n_articles, cols.shape[0]
        summary = LogSummary(log.n_features)
        if kinds and statistics is None:
            statistics = {kind: reg.new_statistics(kind, pa, m) for kind in accumulated_kinds(kinds, binary)}
            for b in log.batches():
                X = select_columns(b.contexts, cols)
                for st in statistics.values():
                    reg.accumulate(st, X, b.displayed, b.clicks)
                summary.add(b, contexts=False)
        else:
            summary = summarize(log, contexts=False)
        summary.cover_articles(m)
        for kind, st in (statistics or {}).items():
            if st.n_context_features != pa or st.n_action_features != m:
                raise ValueError(
                    f"{kind} statistics have {st.n_context_features} context features and "
                    f"{st.n_action_features} actions; this log needs {pa} (its active columns) and {m}"
                )
        missing = [k for k in accumulated_kinds(kinds, binary) if k not in (statistics or {})]
        if missing:
            raise ValueError(
                f"the statistics given lack {missing} (the methods {self.methods!r} fit on {list(kinds)}); "
                f"got {sorted(statistics or {}) or 'none'}"
            )
        self.timings_["statistics"] = time.perf_counter() - t0
        return statistics, summary

    def _fit_lga(self, methods, ns, solvers, gauges, bar) -> None:
        """The quadratic regression (one solve per solver, every gauge a re-parametrisation of it),
        then LGA for every n up to the rank of Kca: the policies of lga and lga-no-cost."""
        pa = self.active_columns_.shape[0]
        for solver in solvers:
            # With several gauges the minimum-norm one is solved and "ranking" is applied to its K
            # (with_gauge), never a second solve.
            solved = None
            for gauge in gauges:
                t0 = time.perf_counter()
                if solved is None:
                    solved = reg.fit_quadratic(
                        self.statistics_["quadratic"],
                        solver=solver,
                        gauge=gauge if len(set(gauges)) == 1 else "minimum-norm",
                        ridge=self._ridge_value(),
                    )
                q = solved.with_gauge(gauge)
                self.timings_[f"quadratic[{solver},{gauge}]"] = time.perf_counter() - t0
                self.models_[("quadratic", gauge, solver)] = q
                K = np.asarray(q.K_)
                rank = reg.numerical_rank(K[:pa, pa:])  # the rank LatentGoalAnalysis checks n against
                self.ranks_[(gauge, solver)] = rank
                t0 = time.perf_counter()
                largest = None  # the LGA of the largest n: its U', V' hold every n's leading columns
                rep = identical_articles(np.vstack([K[:pa, pa:], np.diag(K)[pa:]]))
                for n in ns:
                    if n > rank:
                        self.skipped_.append(("lga", gauge, solver, n, f"n > rank(Kca) = {rank}"))
                    else:
                        largest = self._fit_lga_n(K, pa, n, gauge, solver, methods, rep), n
                    bar.update(1)
                if largest is not None:  # the SVD of Kca is the same for every n: one family
                    U, V = lga_factors(*largest)
                    V = V[:, rep]
                    factors = LowRankFactors(self._expand(U), V)
                    for mm in LGA_METHODS:
                        for n in ns:
                            pol = self.policies_.get((mm, gauge, solver, n))
                            if pol is not None:
                                pol.factors, pol.rank = factors, n
                self.timings_[f"lga[{solver},{gauge}]"] = time.perf_counter() - t0

    def _fit_lga_n(self, K, pa, n, gauge, solver, methods, rep):
        """LGA with n components of K: the policies of lga and lga-no-cost; returns the fitted LGA."""
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            lga = reg.fit_lga(K, pa, n, norm=self.lga_norm, solver=self.lga_solver, seed=self.random_state)
        for w in caught:  # e.g. "E is flat to machine precision": recorded, not raised
            self.warnings_.append(f"lga[{gauge},{solver},n={n}]: {w.message}")
        Kaa_diag = np.diag(K)[pa:]
        for mm in LGA_METHODS:
            if mm in methods:
                W, b = tie_identical(rep, *lga_affine(lga, Kaa_diag, with_action_cost=(mm == "lga")))
                self.policies_[(mm, gauge, solver, n)] = AffinePolicy(mm, n, self._expand(W), b, gauge, solver)
        return lga

    def _fit_blr_svd(self, binary: bool, ns, solvers, c0, bar) -> None:
        """The bilinear regression B once per solver, truncated to every n."""
        for solver in solvers:
            t0 = time.perf_counter()
            bl = reg.fit_bilinear(
                bilinear_statistics(self.statistics_, binary), solver=solver, ridge=self._ridge_value()
            )
            self.models_[("bilinear", None, solver)] = bl
            B = np.asarray(bl.B_)
            rep = identical_articles(B)
            U, V = blr_svd_factors(B, max(ns), c0)
            V = V[:, rep]
            factors = LowRankFactors(self._expand(U), V)
            for n in ns:
                W, b = tie_identical(rep, *blr_svd_affine(B, n, c0))
                self.policies_[("blr-svd", None, solver, n)] = AffinePolicy(
                    "blr-svd", n, self._expand(W), b, None, solver, factors=factors, rank=min(n, V.shape[0])
                )
                bar.update(1)
            self.timings_[f"blr-svd[{solver}]"] = time.perf_counter() - t0

    def _n_steps(self, methods, ns, solvers, gauges) -> int:
        k = 0
        if any(mm in LGA_METHODS for mm in methods):
            k += len(ns) * len(solvers) * len(gauges)
        k += len(ns) * len(solvers) * sum(mm in methods for mm in ("blr-svd", "pca-qr", "pca-blr"))
        return k

    def _fit_pca(self, log, binary: bool, c, ns, solvers, pca_methods, bar) -> None:
        """PCA of the contexts (constant feature set aside), then the quadratic (pca-qr) or bilinear
        (pca-blr) regression on the first n principal coordinates, for every n."""
        cols = self.active_columns_
        p, m, N = cols.shape[0], log.n_articles, len(log)
        rest = np.delete(np.arange(p), c)  # ψc with the constant feature set aside (column c is 1 on every visit)
        n_max = min(max(ns), rest.shape[0], max(N - 1, 0))
        t0 = time.perf_counter()
        axes, mu = self._pca_axes(log, cols, c, rest, n_max, binary)
        self.pca_axes_, self.pca_mean_ = axes, mu
        self.timings_["pca"] = time.perf_counter() - t0
        # x for n is the prefix [1, first n coordinates] of x for n_max, so the regression features
        # z of n are a subset of those of n_max: one accumulation at n_max, then the statistics of
        # every n are sub-blocks (G[idx, idx], b[idx]) -- exact, no re-reading. The paper's gradient
        # descent needs its own statistics (and whitening) per n: accumulated in the same pass.
        kinds = {mm: "quadratic" if mm == "pca-qr" else "bilinear" for mm in pca_methods}
        exact = "exact" in solvers
        paper_ns = [n for n in ns if n <= n_max] if any(s != "exact" for s in solvers) else []
        # The exact fits need the statistics of x = [1; first n_max coordinates] only: read off those
        # of ψc (projected_statistics) where the fit has them, else accumulated from the projected visits.
        spent = dict.fromkeys(pca_methods, 0.0)
        sources = self._pca_sources(pca_methods, kinds, N) if exact else {}
        self.pca_statistics_ = {mm: "projected" if mm in sources else "accumulated" for mm in pca_methods}
        stats_max = {}
        if sources:
            L = pca_map(axes, mu, rest, c, p)
            with threadpool_limits(limits=self._gemm_threads, user_api="blas"):
                for mm, src in sources.items():
                    t1 = time.perf_counter()
                    stats_max[mm] = project_statistics(src, L, kinds[mm])
                    spent[mm] += time.perf_counter() - t1
        stats_max.update(
            {mm: reg.new_statistics(kinds[mm], n_max + 1, m) for mm in pca_methods if exact and mm not in sources}
        )
        stats_n = {(mm, n): reg.new_statistics(kinds[mm], n + 1, m) for mm in pca_methods for n in paper_ns}
        to_accumulate = [mm for mm in pca_methods if (exact and mm not in sources) or paper_ns]
        if to_accumulate:
            for b in log.batches():
                t1 = time.perf_counter()
                x_max = pca_coordinates(select_columns(b.contexts, cols), rest, axes, mu)  # x = [1; Wᵀ(ψc − μ)]
                self.timings_["pca"] += time.perf_counter() - t1
                for mm in to_accumulate:
                    t1 = time.perf_counter()
                    if exact and mm not in sources:
                        reg.accumulate(stats_max[mm], x_max, b.displayed, b.clicks)
                    for n in paper_ns:
                        reg.accumulate(stats_n[(mm, n)], np.ascontiguousarray(x_max[:, : n + 1]), b.displayed, b.clicks)
                    spent[mm] += time.perf_counter() - t1
                del x_max
        for mm in pca_methods:
            kind = kinds[mm]
            t0 = time.perf_counter()
            for n in ns:
                if n > n_max:
                    for solver in solvers:
                        self.skipped_.append((mm, None, solver, n, f"n > {n_max} principal axes"))
                        bar.update(1)
                    continue
                Wn = axes[:, :n]
                for solver in solvers:
                    if solver == "exact":
                        lin, b = _prefix_solve(stats_max[mm], kind, n + 1, m, self._ridge_value())
                    elif kind == "quadratic":
                        K = np.asarray(reg.fit_quadratic(stats_n[(mm, n)], solver=solver, ridge=self._ridge_value()).K_)
                        lin, b = 2.0 * K[: n + 1, n + 1 :], np.diag(K)[n + 1 :].copy()
                    else:
                        lin = np.asarray(
                            reg.fit_bilinear(stats_n[(mm, n)], solver=solver, ridge=self._ridge_value()).B_
                        )
                        b = np.zeros(m)
                    # back to ψc-space: x = [1; Wᵀ(ψc − μ)] → bias += lin[0] − μᵀW lin[1:], W_ψ = W lin[1:]
                    W = np.zeros((p, m))
                    W[rest] = Wn @ lin[1:]
                    bias = b + lin[0] - mu @ W[rest]
                    self.policies_[(mm, None, solver, n)] = AffinePolicy(mm, n, self._expand(W), bias, None, solver)
                    bar.update(1)
            self.timings_[mm] = spent[mm] + time.perf_counter() - t0

    def _pca_sources(self, pca_methods, kinds, n_events: int) -> dict:
        """{method: the fit's statistics of ψc its exact statistics are read off} (pca_statistics=
        "projected"): the quadratic ones (either design) or, for PCA&BLR, the bilinear ones, of one-hot
        actions and the whole fit part."""
        if self.pca_statistics != "projected":
            return {}
        have = {
            kind: st for kind, st in (self.statistics_ or {}).items() if st.n_events == n_events and st.one_hot_actions
        }
        out = {}
        for mm in pca_methods:
            src = have.get("quadratic")
            if src is None and kinds[mm] == "bilinear":
                src = have.get("bilinear")
            if src is not None:
                out[mm] = src
        return out

    def _pca_axes(self, log, cols, c, rest, n_max: int, binary: bool):
        """(W, μ): the first n_max principal axes of the contexts' columns `cols` without the constant
        one (position c), and their means, by scikit-learn's covariance solver
        (:func:`pca_covariance_eigh`). For binary contexts XᵀX holds exact counts and its row c the
        column counts, so the statistics of the fit give both (means = counts / N, exactly rounded)
        without reading the events; without those statistics XᵀX and the column sums are accumulated
        batch by batch (the same numbers). Non-binary contexts of an in-memory log: scikit-learn's PCA."""
        from sklearn.decomposition import PCA

        N = len(log)
        stats = (self.statistics_ or {}).get("quadratic") or (self.statistics_ or {}).get("bilinear")
        if n_max > 0 and stats is not None and stats.n_events == N and binary:
            gram = np.asarray(stats.context_gram)
            return pca_covariance_eigh(None, n_max, gram[np.ix_(rest, rest)], n_rows=N, mean=gram[c, rest] / N)
        if isinstance(log, ClickLog) and not binary and n_max > 0:
            X = select_columns(log.contexts, cols)
            pca = PCA(n_components=n_max, svd_solver="covariance_eigh", random_state=self.random_state)
            pca.fit(X[:, rest].tocsr())
            return pca.components_.T, pca.mean_  # W (p'−1 × n_max), μ
        gram, sums = np.zeros((rest.shape[0], rest.shape[0])), np.zeros(rest.shape[0])
        for b in log.batches():
            Xr = select_columns(b.contexts, cols)[:, rest]
            gram += (Xr.T @ Xr).toarray()
            sums += np.asarray(Xr.sum(axis=0)).ravel()
        if n_max == 0:
            return np.zeros((rest.shape[0], 0)), sums / N
        return pca_covariance_eigh(None, n_max, gram, n_rows=N, mean=sums / N)


def pca_coordinates(X, rest, axes, mu, chunk: int = 65_536) -> np.ndarray:
    """x = [1; Wᵀ(ψc[rest] − μ)] of every row of the CSR `X` (N × (1 + n) float64), equal to
    ``[1, X[:, rest] @ W − μᵀW]`` without the copy X[:, rest] nor an N × n temporary: X times W
    with zero rows outside `rest` (adding 1·0.0 changes no sum), chunk by chunk of rows."""
    p, n = X.shape[1], axes.shape[1]
    W = np.zeros((p, n))
    W[rest] = axes
    shift = mu @ axes  # μᵀW
    x = np.empty((X.shape[0], n + 1))
    x[:, 0] = 1.0
    for a in range(0, X.shape[0], chunk):
        b = min(a + chunk, X.shape[0])
        np.subtract(X[a:b] @ W, shift, out=x[a:b, 1:])
    return x


def pca_covariance_eigh(
    X, n_components: int, gram, n_rows: int | None = None, mean=None
) -> tuple[np.ndarray, np.ndarray]:
    """(axes W (p × n_components), mean μ) of ``sklearn.decomposition.PCA(n_components,
    svd_solver="covariance_eigh").fit(X)`` with XᵀX given as `gram`: the same operations as
    scikit-learn's solver (C = XᵀX − N μμᵀ, C /= N − 1, eigh, descending, sign flip of each axis
    so that its largest-magnitude entry is positive), without the sparse product XᵀX. For binary
    X the counts XᵀX are exact, so the axes are bit-identical to scikit-learn's (checked by a test).
    With `n_rows` and `mean` (X's row count and column means) X itself is not needed (None)."""
    if (n_rows is None) != (mean is None):
        raise ValueError("pca_covariance_eigh takes both n_rows and mean, or neither (then X gives them)")
    if n_rows is None:
        n = X.shape[0]
        mean = np.asarray(X.mean(axis=0)).reshape(-1)  # as sklearn: xp.mean(X, axis=0)
    else:
        n, mean = int(n_rows), np.asarray(mean, dtype=np.float64).reshape(-1)
    C = np.array(gram, dtype=np.float64)
    C -= n * mean.reshape(-1, 1) * mean.reshape(1, -1)
    C /= n - 1
    _, V = np.linalg.eigh(C)
    Vt = np.flip(V, axis=1).T  # eigenvectors by decreasing eigenvalue, as rows (a view, as in sklearn)
    signs = np.sign(Vt[np.arange(Vt.shape[0]), np.argmax(np.abs(Vt), axis=1)])  # svd_flip(u_based_decision=False)
    Vt *= signs[:, np.newaxis]
    # the memory layout of sklearn's components_ too (BLAS products with it round alike)
    return np.asarray(Vt[:n_components, :], copy=True).T, mean


def _prefix_solve(stats, kind: str, k: int, m: int, ridge: float = 0.0):
    """Exact fit on the first k context features of `stats` (feature 0 the constant): the
    minimum-norm least-squares solution, or with `ridge` the ridge solution whose penalty spares the
    per-article and the constant feature's terms, as the regressors' (docs/design/lga_batch.md §4).
    Returns (lin, bias) with the score xᵀ lin[:, a] + bias[a]: quadratic 2xᵀKca e_a + Kaa[a,a],
    bilinear xᵀB e_a."""
    ca = np.array([[stats.ca_index(i, a) for a in range(m)] for i in range(k)], dtype=np.int64)
    if kind == "quadratic":
        cc = np.array([stats.cc_index(i, j) for i in range(k) for j in range(i, k)], dtype=np.int64)
        aa = np.array([stats.aa_index(a, a) for a in range(m)], dtype=np.int64)
        idx = np.concatenate([cc, ca.ravel(), aa])
    else:
        idx = ca.ravel()
    G = np.asarray(stats.gram)[np.ix_(idx, idx)]
    b = np.asarray(stats.moment)[idx]
    theta = np.zeros(np.asarray(stats.moment).shape[0])
    penalty = np.ones(idx.size)  # w = 0: Kcc[0, j], Kca[0, a] (B[0, a]), Kaa[a, a]
    penalty[np.isin(idx, ca[0])] = 0.0
    if kind == "quadratic":
        penalty[np.isin(idx, cc[:k])] = 0.0  # cc_index(0, j) are the first k entries of cc
        penalty[np.isin(idx, aa)] = 0.0
    # one article per visit: each article's parameters (its Kca column and Kaa[a,a]; B[:, a]) meet no
    # other article's in G, so they are factored per article and only the Kcc ones are dense
    start = idx.size - k * m - m if kind == "quadratic" else 0  # where the Kca (B) entries start in idx
    ca_pos = start + np.arange(k * m).reshape(k, m)
    own = [[start + k * m + a] if kind == "quadratic" else [] for a in range(m)]
    blocks = [np.concatenate([ca_pos[:, a], own[a]]).astype(np.int64) for a in range(m)]
    if not getattr(stats, "one_hot_actions", True):
        blocks = None
    theta[idx] = reg.solve_min_norm(G, b, ridge * stats.n_events, penalty, blocks=blocks)
    if kind == "quadratic":
        return 2.0 * theta[ca], theta[aa]  # θ of Kca, Kaa entries (z_ij = 2φiφj off the diagonal)
    return theta[ca], np.zeros(m)


def active_columns(contexts, constant_feature: int = 0) -> np.ndarray:
    """Sorted indices of the context columns that are non-zero on some visit (always including
    the constant feature)."""
    c = sp.csr_matrix(contexts)
    nz = np.bincount(c.indices, minlength=c.shape[1]) > 0
    nz[constant_feature] = True
    return np.flatnonzero(nz)


def select_columns(contexts, columns) -> sp.csr_matrix:
    """``contexts[:, columns].tocsr()`` for sorted distinct `columns` (e.g. :func:`active_columns`),
    without its copies when every stored entry lies in `columns`: the entries keep their order, so
    only the column indices are renumbered (a new array) and the values and row offsets are shared
    with `contexts` (whose rows must be in canonical format, sorted without duplicates, so that no
    in-place canonicalisation of the result can rewrite the shared arrays). Otherwise (entries outside
    `columns`, rows not canonical) the scipy selection."""
    c = sp.csr_matrix(contexts)
    cols = np.asarray(columns, dtype=np.int64)
    remap = np.full(c.shape[1], -1, dtype=c.indices.dtype)
    remap[cols] = np.arange(cols.shape[0], dtype=c.indices.dtype)
    indices = remap[c.indices]
    if not c.has_canonical_format or (indices.size and indices.min() < 0):
        return c[:, cols].tocsr()
    out = sp.csr_matrix((c.data, indices, c.indptr), shape=(c.shape[0], cols.shape[0]), copy=False)
    out.has_canonical_format = True  # a monotone renumbering of canonical rows
    return out


def _check_columns(columns, p: int, constant_feature: int) -> np.ndarray:
    """`columns` as sorted distinct int64 column indices in [0, p) that include the constant feature."""
    cols = np.asarray(columns)
    if cols.ndim != 1 or (cols.size and cols.dtype.kind not in "iu"):
        raise ValueError(
            f"active_columns must be a 1-D array of column indices, got {cols.dtype} of shape {cols.shape}"
        )
    cols = cols.astype(np.int64)
    if cols.size and (cols[0] < 0 or cols[-1] >= p or np.any(np.diff(cols) <= 0)):
        raise ValueError(f"active_columns must be sorted distinct column indices in [0, {p})")
    if constant_feature not in cols:
        raise ValueError(f"active_columns must include the constant feature {constant_feature}")
    return cols


class _NoBar:
    def update(self, k=1):
        pass

    def close(self):
        pass


def _bar(progress: bool, total: int, desc: str):
    if not progress:
        return _NoBar()
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, leave=False)


def oracle_policy(log: ClickLog, probabilities, chunk: int = 100_000) -> np.ndarray:
    """The oracle: argmax over the pool of the true click probability (simulated data only).

    `probabilities` is an (N, m) array of P(r = 1 | c_t, a), or a callable taking a ClickLog (a
    chunk of `log`, in order) and returning that chunk's (len(chunk), m) array. Chunks bound the
    memory of the N×m matrix."""
    if callable(probabilities):
        out = []
        for a in range(0, len(log), chunk):
            part = log.slice(a, min(a + chunk, len(log)))
            P = np.asarray(probabilities(part), dtype=np.float64)
            if P.shape != (len(part), log.n_articles):
                raise ValueError(f"probabilities returned shape {P.shape}, expected {(len(part), log.n_articles)}")
            out.append(model_recommend(P, part.pool_indptr, part.pool_indices))
        return np.concatenate(out) if out else np.zeros(0, np.int64)
    P = np.asarray(probabilities, dtype=np.float64)
    if P.shape != (len(log), log.n_articles):
        raise ValueError(f"probabilities must have shape {(len(log), log.n_articles)}, got {P.shape}")
    return model_recommend(P, log.pool_indptr, log.pool_indices)

"""The one place where the news experiment calls the reward regressions and LGA of the core
(the batch regressions and the decomposition): statistics, exact/paper solves, gauges, the decomposition."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

SOLVERS = ("exact", "paper")
GAUGES = ("ranking", "minimum-norm")
DEFAULT_GAUGE = "ranking"


def check_solver(solver: str) -> str:
    if solver not in SOLVERS:
        raise ValueError(f"unknown solver {solver!r}: choose from {SOLVERS}")
    return solver


def check_gauge(gauge: str) -> str:
    if gauge not in GAUGES:
        raise ValueError(f"unknown gauge {gauge!r}: choose from {GAUGES}")
    return gauge


def statistics(kind: str, contexts, actions, rewards, n_actions: int):
    """Sufficient statistics (C++ RewardStatistics) of the `kind` ("quadratic" or "bilinear")
    regression of the rewards on (ψc = contexts (CSR or dense), ψa = e_actions)."""
    from ..regression import RewardStatistics

    if sp.issparse(contexts):
        contexts = sp.csr_matrix(contexts)
        if not contexts.has_sorted_indices:
            contexts = contexts.copy()
            contexts.sort_indices()
    else:
        contexts = np.ascontiguousarray(contexts, dtype=np.float64)
    s = RewardStatistics(kind, int(contexts.shape[1]), int(n_actions), True)
    s.accumulate(
        contexts, np.ascontiguousarray(actions, dtype=np.int64), np.ascontiguousarray(rewards, dtype=np.float64)
    )
    return s


def merge(a, b):
    """a + b as new statistics (neither argument is modified)."""
    import copy

    out = copy.copy(a)
    out.merge(b)
    return out


def fit_quadratic(stats, solver: str = "exact", gauge: str = DEFAULT_GAUGE, ridge=None):
    from ..regression import QuadraticRewardRegressor

    kw = {} if ridge is None else {"ridge": float(ridge)}
    return QuadraticRewardRegressor(solver=solver, gauge=gauge, **kw).fit_statistics(stats)


def regauge_quadratic(fitted, gauge: str):
    """A copy of a fitted QuadraticRewardRegressor in another gauge, without solving again: every
    gauge of the quadratic model is a re-parametrisation of one solution θ with identical
    predictions (docs/design/lga_batch.md §4). "ranking" is applied to the "minimum-norm" K; the way back
    is not unique, so a "ranking" fit cannot be re-gauged to "minimum-norm" (ValueError)."""
    import copy

    from .. import _core

    check_gauge(gauge)
    if fitted.gauge_ == gauge:
        return fitted
    if fitted.gauge_ != "minimum-norm" or gauge != "ranking":
        raise ValueError(f"cannot re-gauge a {fitted.gauge_!r} fit to {gauge!r}: fit 'minimum-norm' first")
    c0 = fitted.constant_feature_
    if c0 is None:
        raise ValueError(
            "gauge='ranking' needs a constant context feature (a column equal to 1 in every event); none was found"
        )
    p = fitted.n_context_features_
    K = np.asarray(_core.QuadraticRewardModel.apply_ranking_gauge(np.asarray(fitted.K_), p, int(c0)))
    out = copy.copy(fitted)
    out.gauge = gauge
    out.K_, out.Kcc_, out.Kca_, out.Kaa_ = K, K[:p, :p], K[:p, p:], K[p:, p:]
    out.gauge_ = gauge
    return out


def fit_bilinear(stats, solver: str = "exact", ridge=None):
    from ..regression import BilinearRewardRegressor

    kw = {} if ridge is None else {"ridge": float(ridge)}
    return BilinearRewardRegressor(solver=solver, **kw).fit_statistics(stats)


def fit_lga(K, n_context_features: int, n: int, norm: str = "squared-frobenius", solver: str = "lbfgs", seed: int = 0):
    from ..lga import LatentGoalAnalysis

    return LatentGoalAnalysis(n_components=n, norm=norm, solver=solver, random_state=seed).fit(
        np.asarray(K), n_context_features
    )

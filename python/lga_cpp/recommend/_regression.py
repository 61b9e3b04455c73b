"""The one place where the news experiment calls the reward regressions and LGA of the core
(the batch regressions and the decomposition): statistics, exact/paper solves (also on dense (G, b):
``solve_min_norm``), gauges, the decomposition and the rank check of Kca (``numerical_rank``).
A second gauge of a fitted quadratic regression is ``fitted.with_gauge(gauge)`` (no second solve)."""

from __future__ import annotations

import numpy as np

from ..regression import numerical_rank, solve_min_norm  # noqa: F401  (re-exported for the methods)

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


def new_statistics(kind: str, n_context_features: int, n_actions: int):
    """Empty sufficient statistics (C++ RewardStatistics) of the `kind` ("quadratic" or "bilinear")
    regression on (ψc with n_context_features entries, ψa = e_a of n_actions)."""
    from ..regression import RewardStatistics

    return RewardStatistics(kind, int(n_context_features), int(n_actions), True)


def accumulate(stats, contexts, actions, rewards):
    """Add the events (ψc = rows of `contexts` (CSR or dense), ψa = e_actions, rewards) to `stats`."""
    from ..regression import _as_contexts

    stats.accumulate(
        _as_contexts(contexts),
        np.ascontiguousarray(actions, dtype=np.int64),
        np.ascontiguousarray(rewards, dtype=np.float64),
    )
    return stats


def statistics(kind: str, contexts, actions, rewards, n_actions: int):
    """Sufficient statistics (C++ RewardStatistics) of the `kind` ("quadratic" or "bilinear")
    regression of the rewards on (ψc = contexts (CSR or dense), ψa = e_actions)."""
    from ..regression import _as_contexts

    contexts = _as_contexts(contexts)
    return accumulate(new_statistics(kind, contexts.shape[1], n_actions), contexts, actions, rewards)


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


def fit_bilinear(stats, solver: str = "exact", ridge=None):
    from ..regression import BilinearRewardRegressor

    kw = {} if ridge is None else {"ridge": float(ridge)}
    return BilinearRewardRegressor(solver=solver, **kw).fit_statistics(stats)


def fit_lga(K, n_context_features: int, n: int, norm: str = "squared-frobenius", solver: str = "lbfgs", seed: int = 0):
    from ..lga import LatentGoalAnalysis

    return LatentGoalAnalysis(n_components=n, norm=norm, solver=solver, random_state=seed).fit(
        np.asarray(K), n_context_features
    )

"""Reward regressions of batch LGA from sufficient statistics (paper Sec. III, docs/design/lga_batch.md §4-5).

``QuadraticRewardRegressor`` fits r = φᵀKφ (φ = [ψc; ψa]) and ``BilinearRewardRegressor`` fits
r = ψcᵀBψa. Both accumulate the sufficient statistics (G = ZᵀZ, b = Zᵀr, Σr², N) of the data in one pass
in C++ (``RewardStatistics``) and solve on them: ``solver="exact"`` is the minimum-norm least-squares
solution, ``solver="paper"`` the paper's batch gradient descent (10000 epochs, step 0.01, from zero; then
whitened contexts, 1000 epochs, step 0.0001), each epoch O(q²) on G, never O(events).

Contexts: a dense float array (N×p') or a scipy.sparse CSR matrix; binary CSR (the active-feature lists
of click logs) with one-hot actions takes the fast path. Actions: integer indices (one-hot, m' =
``n_actions``) or a dense float array (N×m').
"""

from __future__ import annotations

import numbers

import numpy as np
from sklearn.base import BaseEstimator, clone

from . import _core
from .exceptions import NotFittedError

RewardStatistics = _core.RewardStatistics
solve_min_norm = _core.solve_min_norm  # the solve of solver="exact" on dense (G, b)
numerical_rank = _core.numerical_rank  # σ_i > rtol·σ₁: LatentGoalAnalysis's check on Kca

__all__ = [
    "BilinearRewardRegressor",
    "QuadraticRewardRegressor",
    "RewardStatistics",
    "numerical_rank",
    "solve_min_norm",
]


def _as_contexts(contexts):
    """A float64 C-ordered 2-D array, or a CSR matrix with sorted indices (a copy only if needed)."""
    try:
        import scipy.sparse as sp
    except ImportError:  # pragma: no cover - scipy is a dependency
        sp = None
    if sp is not None and sp.issparse(contexts):
        csr = contexts.tocsr() if contexts.format != "csr" else contexts
        if not csr.has_sorted_indices:
            csr = csr.copy()
            csr.sort_indices()
        return csr
    arr = np.asarray(contexts)
    if arr.dtype.kind not in "fiub":
        raise ValueError(f"contexts must be a numeric array or a CSR sparse matrix, got dtype {arr.dtype}")
    if arr.ndim != 2:
        raise ValueError(f"contexts must be a 2-D array (N x p'), got {arr.ndim} dimension(s)")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _as_actions(actions):
    """(array, one_hot): int64 indices (one-hot) or a float64 2-D array."""
    arr = np.asarray(actions)
    if arr.dtype.kind in "iu":
        if arr.ndim != 1:
            raise ValueError(f"actions as integer indices must be 1-D, got {arr.ndim} dimension(s)")
        return np.ascontiguousarray(arr, dtype=np.int64), True
    if arr.dtype.kind == "f":
        if arr.ndim != 2:
            raise ValueError(
                f"actions must be 1-D integer indices (one-hot) or a 2-D float array (N x m'), got a float array "
                f"with {arr.ndim} dimension(s)"
            )
        return np.ascontiguousarray(arr, dtype=np.float64), False
    raise ValueError(f"actions must be integer indices (one-hot) or a 2-D float array, got dtype {arr.dtype}")


def _n_action_features(actions, one_hot, n_actions):
    if not one_hot:
        if n_actions is not None and n_actions != actions.shape[1]:
            raise ValueError(f"n_actions = {n_actions} does not match the {actions.shape[1]} action feature columns")
        return actions.shape[1]
    if n_actions is None:
        if actions.size == 0:
            raise ValueError("actions must contain at least one event, got 0")
        return int(actions.max()) + 1
    if not isinstance(n_actions, numbers.Integral) or isinstance(n_actions, bool):
        raise ValueError(f"n_actions must be an integer, got {n_actions!r}")
    n_actions = int(n_actions)
    if n_actions < 1:
        raise ValueError(f"n_actions must be >= 1, got {n_actions}")
    return n_actions


def _as_rewards(rewards):
    raw = np.asarray(rewards)
    if raw.dtype.kind not in "biuf":  # strings, complex numbers, objects: not rewards
        raise ValueError(f"rewards must be real numbers, got dtype {raw.dtype}")
    r = np.ascontiguousarray(raw, dtype=np.float64)
    if r.ndim != 1:
        raise ValueError(f"rewards must be a 1-D array, got {r.ndim} dimension(s)")
    return r


class SparseInputEstimator(BaseEstimator):
    """A scikit-learn estimator whose data (the contexts) may be a scipy.sparse CSR matrix, as its
    input tags say."""

    def __sklearn_tags__(self):  # scikit-learn >= 1.6
        tags = super().__sklearn_tags__()
        tags.input_tags.sparse = True
        return tags

    def _more_tags(self):  # scikit-learn < 1.6
        return {"X_types": ["2darray", "sparse"]}


class _RewardRegressor(SparseInputEstimator):
    _design = ""
    _model_class = None

    # -- data -> statistics ------------------------------------------------------------------------
    def _new_statistics(self, contexts, actions, one_hot, n_actions):
        p = contexts.shape[1]
        return RewardStatistics(self._design, p, _n_action_features(actions, one_hot, n_actions), one_hot)

    def fit(self, contexts, actions, rewards, n_actions=None):
        """Accumulates the statistics of (contexts, actions, rewards) in one pass and solves; returns self.

        n_actions: number of actions for integer actions (default: max index + 1).
        """
        contexts, (actions, one_hot), rewards = _as_contexts(contexts), _as_actions(actions), _as_rewards(rewards)
        stats = self._new_statistics(contexts, actions, one_hot, n_actions)
        stats.accumulate(contexts, actions, rewards, self.n_threads)
        return self.fit_statistics(stats)

    def partial_fit(self, contexts, actions, rewards, n_actions=None, refit=True):
        """Adds a batch to ``statistics_``; with ``refit=True`` (default) solves again at once.

        With ``refit=False`` only the statistics grow (cheap: O(batch)); the learned attributes keep
        describing the previous solve until ``refit()`` (or a later ``partial_fit(refit=True)``).
        For integer actions pass ``n_actions`` on the first call (later batches may not contain every
        action). Returns self.
        """
        contexts, (actions, one_hot), rewards = _as_contexts(contexts), _as_actions(actions), _as_rewards(rewards)
        if getattr(self, "statistics_", None) is None:
            self.statistics_ = self._new_statistics(contexts, actions, one_hot, n_actions)
        elif n_actions is not None and one_hot and n_actions != self.statistics_.n_action_features:
            raise ValueError(
                f"n_actions = {n_actions} differs from the {self.statistics_.n_action_features} of the statistics so far"
            )
        self.statistics_.accumulate(contexts, actions, rewards, self.n_threads)
        if refit:
            self.refit()
        return self

    def refit(self):
        """Solves again on the current ``statistics_`` (after ``partial_fit(..., refit=False)``)."""
        stats = getattr(self, "statistics_", None)
        if stats is None:
            raise NotFittedError(f"{type(self).__name__} has no statistics yet; call fit or partial_fit first")
        return self.fit_statistics(stats)

    def fit_statistics(self, statistics):
        """Fits from an already accumulated (possibly merged) RewardStatistics; returns self."""
        if not isinstance(statistics, RewardStatistics):
            raise ValueError(f"statistics must be a RewardStatistics, got {type(statistics).__name__}")
        if statistics.design != self._design:
            raise ValueError(f"statistics must be of design '{self._design}', got '{statistics.design}'")
        model = self._model_class()
        model.fit(statistics, **self._fit_kwargs())
        self.statistics_ = statistics
        self._set_attributes(model)
        self.n_context_features_ = model.n_context_features
        self.n_features_in_ = model.n_context_features  # the columns of the contexts (ψc)
        self.n_action_features_ = model.n_action_features
        self.n_actions_ = model.n_action_features if model.one_hot_actions else None
        self.one_hot_actions_ = model.one_hot_actions
        self.solver_ = model.solver
        self.constant_feature_ = model.constant_feature
        self.train_rmse_ = model.train_rmse
        self.n_events_ = statistics.n_events
        self.ridge_lambda_ = model.ridge_lambda
        self.loss_history_ = np.asarray(model.loss_history)
        self.whitening_ = model.whitening if self.solver == "paper" else None
        return self

    def _fit_kwargs(self):
        return dict(
            solver=self.solver,
            ridge=float(self.ridge),
            constant_feature=self.constant_feature,
            step=float(self.step),
            epochs=int(self.epochs),
            whitened_step=float(self.whitened_step),
            whitened_epochs=int(self.whitened_epochs),
        )

    # -- prediction ----------------------------------------------------------------------------------
    def _check_fitted(self, what):
        if not hasattr(self, "train_rmse_"):
            raise NotFittedError(f"This {type(self).__name__} instance is not fitted yet; call fit before {what}")

    def predict(self, contexts, actions):
        """Predicted rewards r̂ (N) for the given contexts and actions."""
        self._check_fitted("predict")
        contexts, (actions, _one_hot) = _as_contexts(contexts), _as_actions(actions)
        return self._model().predict(contexts, actions)

    def scores(self, contexts):
        """Policy scores (N×m) of every action for one-hot models (argmax = the greedy policy)."""
        self._check_fitted("scores")
        return self._model().scores(_as_contexts(contexts))


class QuadraticRewardRegressor(_RewardRegressor):
    """r(c, a) = φᵀKφ = ψcᵀKccψc + 2ψcᵀKcaψa + ψaᵀKaaψa fitted by least squares on sufficient statistics.

    Parameters
    ----------
    solver : "exact" (minimum-norm least squares; with ``ridge`` > 0 the ridge solution) or "paper"
        (batch gradient descent: ``epochs`` × ``step`` from K = 0, then whitened contexts,
        ``whitened_epochs`` × ``whitened_step``; divergence raises RuntimeError).
    ridge : (ridge/2)‖θ‖² added to (1/2N)‖Zθ − r‖².
    gauge : "minimum-norm" (default) or "ranking" (one-hot actions and a constant context feature:
        Kaa off-diagonals 0, constant row of Kca moved into Kaa's diagonal, Kca centred over actions
        with the row means moved into Kcc[c0, i]; every prediction unchanged).
    constant_feature : column of ψc equal to 1 (None: detected from the statistics, -1: none).
    n_threads : OpenMP threads of the accumulation (0: default).

    Attributes
    ----------
    K_, Kcc_, Kca_, Kaa_, n_context_features_ (= n_features_in_), n_actions_ (None for dense actions),
    n_action_features_, gauge_, solver_, statistics_, train_rmse_, constant_feature_, loss_history_
    (solver="paper"), whitening_ (solver="paper": T with ψc' = Tψc). ``with_gauge(g)``: the same fit in
    another gauge.
    """

    _design = "quadratic"
    _model_class = _core.QuadraticRewardModel

    def __init__(
        self,
        solver="exact",
        ridge=0.0,
        gauge="minimum-norm",
        constant_feature=None,
        step=0.01,
        epochs=10000,
        whitened_step=1e-4,
        whitened_epochs=1000,
        n_threads=0,
    ):
        self.solver = solver
        self.ridge = ridge
        self.gauge = gauge
        self.constant_feature = constant_feature
        self.step = step
        self.epochs = epochs
        self.whitened_step = whitened_step
        self.whitened_epochs = whitened_epochs
        self.n_threads = n_threads

    def _fit_kwargs(self):
        kw = super()._fit_kwargs()
        kw["gauge"] = self.gauge
        return kw

    def _set_attributes(self, model):
        self.K_ = model.K
        self.Kcc_ = model.Kcc
        self.Kca_ = model.Kca
        self.Kaa_ = model.Kaa
        self.gauge_ = model.gauge

    def _model(self):
        return _core.QuadraticRewardModel.from_matrix(
            self.K_, self.n_context_features_, self.one_hot_actions_, self.solver_, self.gauge_
        )

    def with_gauge(self, gauge):
        """A new fitted estimator in ``gauge``, without solving again: the same statistics and solution θ,
        K re-parametrised (every gauge has the same predictions, docs/design/lga_batch.md §4).

        "minimum-norm" → "ranking" applies the ranking gauge to K; the way back is not unique, so a
        "ranking" fit cannot be re-gauged to "minimum-norm" (ValueError). The same gauge gives an equal
        copy. This estimator is not modified; the new one shares its ``statistics_`` (a later
        ``partial_fit`` of either adds to both).
        """
        self._check_fitted("with_gauge")
        if gauge not in ("minimum-norm", "ranking"):
            raise ValueError(f"gauge must be 'minimum-norm' or 'ranking', got {gauge!r}")
        K = np.asarray(self.K_)
        if gauge != self.gauge_:
            if self.gauge_ != "minimum-norm":
                raise ValueError(f"cannot re-gauge a {self.gauge_!r} fit to {gauge!r}: fit 'minimum-norm' first")
            if not self.one_hot_actions_:
                raise ValueError("gauge='ranking' needs one-hot actions (integer action indices)")
            if self.constant_feature_ is None:
                raise ValueError(
                    "gauge='ranking' needs a constant context feature (a column equal to 1 in every event); "
                    "none was found"
                )
            K = np.asarray(
                _core.QuadraticRewardModel.apply_ranking_gauge(K, self.n_context_features_, int(self.constant_feature_))
            )
        out = clone(self).set_params(gauge=gauge)
        out.__dict__.update({k: v for k, v in vars(self).items() if k.endswith("_") and not k.startswith("_")})
        p = self.n_context_features_
        out.K_, out.Kcc_, out.Kca_, out.Kaa_ = K, K[:p, :p], K[:p, p:], K[p:, p:]
        out.gauge_ = gauge
        return out


class BilinearRewardRegressor(_RewardRegressor):
    """r(c, a) = ψcᵀBψa fitted by least squares on sufficient statistics (baseline of docs/design/lga_batch.md §5).

    Same parameters as QuadraticRewardRegressor except ``gauge`` (only the minimum-norm solution: the
    bilinear model has no context-only term that could absorb a re-gauging of B). Attributes: ``B_`` and
    the common ones (``n_context_features_`` = ``n_features_in_``, ``n_actions_``, ``solver_``,
    ``statistics_``, ``train_rmse_``, ``gauge_`` = "minimum-norm").
    """

    _design = "bilinear"
    _model_class = _core.BilinearRewardModel

    def __init__(
        self,
        solver="exact",
        ridge=0.0,
        constant_feature=None,
        step=0.01,
        epochs=10000,
        whitened_step=1e-4,
        whitened_epochs=1000,
        n_threads=0,
    ):
        self.solver = solver
        self.ridge = ridge
        self.constant_feature = constant_feature
        self.step = step
        self.epochs = epochs
        self.whitened_step = whitened_step
        self.whitened_epochs = whitened_epochs
        self.n_threads = n_threads

    def _set_attributes(self, model):
        self.B_ = model.B
        self.gauge_ = "minimum-norm"

    def _model(self):
        return _core.BilinearRewardModel.from_matrix(self.B_, self.one_hot_actions_, self.solver_)

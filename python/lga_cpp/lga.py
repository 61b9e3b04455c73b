"""Latent Goal Analysis (Rolf & Asada, Sec. III): the SVD decomposition of a quadratic reward model and
the constrained gradient search for the latent basis (``docs/design/lga_batch.md`` §1–3, §5).

A reward ``r(c, a) = φᵀKφ`` with ``φ = [ψ_c; ψ_a]`` is rewritten as::

    r̂ = −‖Hψ_c − Mψ_a‖² + ψ_cᵀRcψ_c + ψ_aᵀRaψ_a

with the goal ``ĥ(c) = Hψ_c``, the outcome ``f̂(a) = Mψ_a``, the context cost ``ê_c`` and the action
cost ``ê_a``. See ``docs/lga.md``.
"""

from __future__ import annotations

import numbers
import warnings

import numpy as np
import scipy.sparse as sp
from sklearn.base import BaseEstimator
from sklearn.exceptions import ConvergenceWarning

from . import _core
from .exceptions import NotFittedError

__all__ = ["LatentGoalAnalysis", "GoalSpaceProblem", "solve_goal_space_lbfgs", "solve_goal_space_paper"]

GoalSpaceProblem = _core.GoalSpaceProblem
solve_goal_space_lbfgs = _core.solve_goal_space_lbfgs
solve_goal_space_paper = _core.solve_goal_space_paper

_NORMS = ("squared-frobenius", "frobenius")
_SOLVERS = ("lbfgs", "paper")
_SCOPES = ("projected", "full")


def _as_dense(x, name: str) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if a.ndim == 1:
        a = a[None, :]
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array (samples x features), got {a.ndim} dimension(s)")
    return np.ascontiguousarray(a)


def _as_context(x, name: str = "psi_c"):
    """Dense C-contiguous float64, or CSR float64 for scipy.sparse input (its index arrays checked:
    scipy's constructor accepts out-of-range ones, and the core reads through them)."""
    if sp.issparse(x):
        c = sp.csr_matrix(x, dtype=np.float64)
        indptr, indices = c.indptr, c.indices
        if indptr.shape != (c.shape[0] + 1,) or indptr[0] != 0 or indptr[-1] != indices.size:
            raise ValueError(f"{name} has inconsistent row pointers (indptr) for {indices.size} stored entries")
        if np.any(np.diff(indptr) < 0):
            raise ValueError(f"{name} has decreasing row pointers (indptr)")
        if c.data.size != indices.size:
            raise ValueError(f"{name} has {c.data.size} values but {indices.size} column indices")
        if indices.size and (indices.min() < 0 or indices.max() >= c.shape[1]):
            bad = indices[(indices < 0) | (indices >= c.shape[1])][0]
            raise IndexError(f"{name} has a column index {bad} outside 0..{c.shape[1] - 1}")
        return c
    return _as_dense(x, name)


class LatentGoalAnalysis(BaseEstimator):
    """Decompose a quadratic reward model ``K`` into goal detection and self detection.

    Parameters
    ----------
    n_components : int, default=1
        Dimension ``n`` of the latent goal space (0 allowed: only the cost terms remain). At most
        the numerical rank of ``Kca`` (σ_n > 1e-10·σ₁).
    norm : {"squared-frobenius", "frobenius"}, default="squared-frobenius"
        Size of the cost matrices that the search for ``v, s`` minimises.
    solver : {"lbfgs", "paper"}, default="lbfgs"
        ``"lbfgs"``: scale-normalised L-BFGS over ``X = LLᵀ`` from ``X₀ = D̂`` (plus ``n_restarts``
        seeded random SPD starts when A and B are both indefinite). ``"paper"``: ``v = s = I``,
        fixed step ``paper_step``, polar re-orthonormalisation of ``v``, stop when E stops changing;
        divergence raises a ``ConvergenceWarning`` and keeps the last finite iterate.
    n_restarts : int, default=4
        Extra random starts of the L-BFGS solver in the indefinite case.
    random_state : int, default=0
        Seed of the random starts and of the self-check samples.
    max_iter : int or None, default=None
        Iterations per start (None: 1000 for "lbfgs", 10⁶ for "paper").
    tol : float or None, default=None
        Stopping tolerance (None: relative ‖∇_X E‖ ≤ 1e-10 for "lbfgs", relative change of E ≤ 1e-12
        for "paper").
    scope : {"projected", "full"}, default="projected"
        Whether the norm measures the n-dim projections Rc⁽ⁿ⁾, Ra⁽ⁿ⁾ (the paper's E_R⁽ⁿ⁾) or the full
        Rc, Ra. The same minimiser under the squared Frobenius norm; different under "frobenius".
    paper_step : float, default=1e-3
        The fixed step of ``solver="paper"``.
    """

    def __init__(
        self,
        n_components=1,
        norm="squared-frobenius",
        solver="lbfgs",
        n_restarts=4,
        random_state=0,
        max_iter=None,
        tol=None,
        scope="projected",
        paper_step=1e-3,
    ):
        self.n_components = n_components
        self.norm = norm
        self.solver = solver
        self.n_restarts = n_restarts
        self.random_state = random_state
        self.max_iter = max_iter
        self.tol = tol
        self.scope = scope
        self.paper_step = paper_step

    # ------------------------------------------------------------------ fitting
    def _validate_params(self):
        if not isinstance(self.n_components, numbers.Integral) or isinstance(self.n_components, bool):
            raise ValueError(f"n_components must be an integer, got {self.n_components!r}")
        if self.n_components < 0:
            raise ValueError(f"n_components must be >= 0, got {self.n_components}")
        if self.norm not in _NORMS:
            raise ValueError(f"norm must be one of {_NORMS}, got {self.norm!r}")
        if self.solver not in _SOLVERS:
            raise ValueError(f"solver must be one of {_SOLVERS}, got {self.solver!r}")
        if self.scope not in _SCOPES:
            raise ValueError(f"scope must be one of {_SCOPES}, got {self.scope!r}")
        if not isinstance(self.n_restarts, numbers.Integral) or self.n_restarts < 0:
            raise ValueError(f"n_restarts must be an integer >= 0, got {self.n_restarts!r}")
        if self.max_iter is not None and (not isinstance(self.max_iter, numbers.Integral) or self.max_iter < 0):
            raise ValueError(f"max_iter must be None or an integer >= 0, got {self.max_iter!r}")
        if self.tol is not None and not (np.isfinite(self.tol) and self.tol >= 0):
            raise ValueError(f"tol must be None or a finite number >= 0, got {self.tol!r}")
        seed = self.random_state
        if seed is None:
            seed = 0
        if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or not 0 <= seed < 2**64:
            raise ValueError(f"random_state must be an integer in 0..2**64-1, got {self.random_state!r}")
        return int(seed)

    def fit(self, K, n_context_features):
        """Decompose ``K`` ((p'+m')×(p'+m'), symmetric) with the first ``n_context_features`` rows
        belonging to the context. Returns self."""
        seed = self._validate_params()
        K = np.asarray(K, dtype=np.float64)
        if K.ndim != 2 or K.shape[0] != K.shape[1]:
            raise ValueError(f"K must be a square 2-D array, got shape {K.shape}")
        if not isinstance(n_context_features, numbers.Integral) or isinstance(n_context_features, bool):
            raise ValueError(f"n_context_features must be an integer, got {n_context_features!r}")
        core = _core._LatentGoalAnalysis(
            n_components=int(self.n_components),
            norm=self.norm,
            scope=self.scope,
            solver=self.solver,
            n_restarts=int(self.n_restarts),
            seed=seed,
            max_iter=-1 if self.max_iter is None else int(self.max_iter),
            tol=-1.0 if self.tol is None else float(self.tol),
            paper_step=float(self.paper_step),
        )
        core.fit(np.ascontiguousarray(K), int(n_context_features))
        self._core = core
        self._copy_attributes()
        sol = self.solution_
        if sol["diverged"]:
            warnings.warn(
                f"LatentGoalAnalysis(solver={self.solver!r}): {sol['message']}; keeping the last "
                "finite iterate (r̂ is exact for any v, s)",
                ConvergenceWarning,
                stacklevel=2,
            )
        elif not sol["converged"] and (self.solver == "paper" or not sol["relative_gradient"] <= 1e-8):
            # (a stall between 1e-10 and 1e-8 is round-off, recorded in solution_ but not warned about)
            warnings.warn(
                f"LatentGoalAnalysis(solver={self.solver!r}) did not converge: {sol['message']}",
                ConvergenceWarning,
                stacklevel=2,
            )
        check = self.self_check_
        if not (check["factorization"] <= 1e-10 and check["reward"] <= 1e-10):
            warnings.warn(f"LatentGoalAnalysis self-check failed: {check}", RuntimeWarning, stacklevel=2)
        return self

    def _copy_attributes(self):
        c = self._core
        self.K_ = c.K
        self.Kcc_ = c.Kcc
        self.Kca_ = c.Kca
        self.Kaa_ = c.Kaa
        self.n_context_features_ = c.n_context_features
        self.n_features_in_ = c.n_context_features  # the columns of ψc that goals/predict take
        self.n_action_features_ = c.n_action_features
        self.singular_values_ = c.singular_values
        self.U_ = c.U
        self.V_ = c.V
        self.rank_ = c.rank
        self._copy_basis()

    def _copy_basis(self):
        c = self._core
        self.H_ = c.H  # goal-detection matrix H (n×p')
        self.M_ = c.M  # outcome matrix M (n×m')
        self.Rc_ = c.Rc  # Rc = Kcc + HᵀH
        self.Ra_ = c.Ra  # Ra = Kaa + MᵀM
        self.X_ = c.X  # X = v s² vᵀ
        self.v_ = c.v
        self.s_ = c.s
        sol = c.solution
        self.solution_ = sol
        self.objective_ = sol["objective"]
        self.n_iter_ = sol["n_iter"]
        self.gradient_norm_ = sol["gradient_norm"]
        self.best_start_ = sol["best_start"]
        self.self_check_ = c.self_check

    def set_latent_basis(self, v, s):
        """Use the latent basis ``v`` (orthonormal n×n), ``s`` (positive, length n) instead of the
        solver's: H, M, Rc, Ra and ``self_check_`` are recomputed (the rank-n reward r̂ is not changed).
        Returns self."""
        self._check_fitted()
        self._core.set_latent_basis(
            np.ascontiguousarray(v, dtype=np.float64), np.ascontiguousarray(s, dtype=np.float64).ravel()
        )
        objective, n_iter = self.objective_, self.n_iter_
        self._copy_basis()
        self.objective_, self.n_iter_ = objective, n_iter
        return self

    # ------------------------------------------------------------------ use
    def _check_fitted(self):
        if not hasattr(self, "_core"):
            raise NotFittedError(f"this {type(self).__name__} is not fitted yet: call fit(K, n_context_features) first")

    def goals(self, psi_c):
        """The goals ĥ(c) = Hψ_c, one row per context (N×n). Accepts scipy.sparse."""
        self._check_fitted()
        c = _as_context(psi_c)
        return self._core.goals_sparse(c) if sp.issparse(c) else self._core.goals(c)

    def outcomes(self, psi_a):
        """The outcomes f̂(a) = Mψ_a, one row per action (N×n)."""
        self._check_fitted()
        return self._core.outcomes(_as_dense(psi_a, "psi_a"))

    def context_cost(self, psi_c):
        """The context cost ê_c = ψ_cᵀRcψ_c per row. Accepts scipy.sparse."""
        self._check_fitted()
        c = _as_context(psi_c)
        return self._core.context_cost_sparse(c) if sp.issparse(c) else self._core.context_cost(c)

    def action_cost(self, psi_a):
        """The action cost ê_a = ψ_aᵀRaψ_a per row."""
        self._check_fitted()
        return self._core.action_cost(_as_dense(psi_a, "psi_a"))

    def reward(self, psi_c, psi_a):
        """r̂ = −‖ĥ − f̂‖² + ê_c + ê_a for row-wise pairs (ψ_c[i], ψ_a[i])."""
        self._check_fitted()
        c = _as_context(psi_c)
        a = _as_dense(psi_a, "psi_a")
        return self._core.reward_sparse(c, a) if sp.issparse(c) else self._core.reward(c, a)

    def policy_scores(self, psi_c, psi_a=None, with_action_cost=True):
        """Scores (N×m) of every context against every action (rows of ``psi_a``; default the
        identity: one-hot actions). With the action cost: r̂(c, a); without it: −‖ĥ − f̂‖² + ê_c
        (the policy argmin_a ‖ĥ(c) − f̂(a)‖). The policy is the argmax of each row."""
        self._check_fitted()
        c = _as_context(psi_c)
        a = np.eye(self.n_action_features_) if psi_a is None else _as_dense(psi_a, "psi_a")
        f = self._core.policy_scores_sparse if sp.issparse(c) else self._core.policy_scores
        return f(c, a, bool(with_action_cost))

    def predict(self, psi_c, psi_a=None, with_action_cost=True):
        """The greedy policy: index of the best action per context (ties to the lowest index)."""
        return np.argmax(self.policy_scores(psi_c, psi_a, with_action_cost), axis=1)

    def cost_split(self, psi_c, psi_a):
        """Means over the row-wise pairs of the goal term −‖ĥ − f̂‖², ê_c, ê_a and r̂ (a dict)."""
        self._check_fitted()
        c = _as_context(psi_c)
        a = _as_dense(psi_a, "psi_a")
        if c.shape[0] != a.shape[0]:
            raise ValueError(f"psi_c and psi_a must have the same number of rows, got {c.shape[0]} and {a.shape[0]}")
        goal = -np.sum((self.goals(c) - self.outcomes(a)) ** 2, axis=1)
        ec = self.context_cost(c)
        ea = self.action_cost(a)
        return {
            "goal": float(np.mean(goal)),
            "context_cost": float(np.mean(ec)),
            "action_cost": float(np.mean(ea)),
            "reward": float(np.mean(goal + ec + ea)),
        }

    def truncated_reward(self, psi_c, psi_a):
        """φᵀK_nφ = ψ_cᵀKccψ_c + 2ψ_cᵀU'S'V'ᵀψ_a + ψ_aᵀKaaψ_a (equals ``reward`` for every v, s)."""
        self._check_fitted()
        return self._core.truncated_reward(_as_dense(psi_c, "psi_c"), _as_dense(psi_a, "psi_a"))

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_core", None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)
        if "K_" in state:  # rebuild the C++ core from K (same params, same seed), then the same basis
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ConvergenceWarning)
                self.fit(self.K_, self.n_context_features_)
            if self.X_.size:
                self._core.set_latent_basis(np.ascontiguousarray(state["v_"]), np.ascontiguousarray(state["s_"]))
            self.__dict__.update(state)

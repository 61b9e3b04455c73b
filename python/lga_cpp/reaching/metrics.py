"""Evaluation of the reaching experiment, every epoch (paper Sec. V "Results"; spec reaching.md
"Evaluation, every epoch").

* Self-detection: the best linear fit L (with bias, least squares) from the internal outcome
  x̂_t = f̂(a_t) to the true hand position x_t over the epoch;
  NRMSE = sqrt(E||L(x̂) − x||²) / sqrt(E||x − x̄||²)  (paper: sqrt(E[||L_x(x̂)−x||²]) / sqrt(Var[x])).
* Goal-detection: the same from x̂*_t = ĥ(c_t) to the object position o_t.
* PC1 (top-down) variants: project x̂ (resp. x̂*) on its first principal component (sklearn PCA) and
  fit the top-down coordinate y of x (resp. o) alone; NRMSE relative to Var(y).
* Reaching: hand- and arm-contact rates of the noise-free action g(ĥ(c)), mean reward, model counts.

0 means the actual variable is a linear function of the internal one; about 1 means it is not
encoded at all.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

__all__ = ["linear_fit_nrmse", "pc1_nrmse", "epoch_metrics", "EPOCH_KEYS"]

#: The keys of one epoch record of results.json, in order.
EPOCH_KEYS = ("epoch", "samples", "self_nrmse", "goal_nrmse", "self_pc1_nrmse", "goal_pc1_nrmse",
              "hand_contact", "arm_contact", "mean_reward", "models")


def _as_2d(a, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 1-D or 2-D array, got {a.ndim} dimension(s)")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


def linear_fit_nrmse(internal, actual) -> float:
    """NRMSE of the best affine fit from ``internal`` (N×n) to ``actual`` (N×m).

    Least squares with a bias column; the error is normalised by the total variance of ``actual``
    (sum over its coordinates). Returns NaN when ``actual`` is constant.
    """
    X = _as_2d(internal, "internal")
    Y = _as_2d(actual, "actual")
    if X.shape[0] != Y.shape[0]:
        raise ValueError(f"internal and actual must have the same number of rows, got {X.shape[0]} and {Y.shape[0]}")
    if X.shape[0] < 2:
        raise ValueError(f"need at least 2 samples, got {X.shape[0]}")
    Yc = Y - Y.mean(axis=0)
    denom = float(np.mean(np.sum(Yc * Yc, axis=1)))
    if denom <= 0.0:
        return float("nan")
    # Centre X too (the bias absorbs the means); lstsq on centred data is the fit with bias.
    Xc = X - X.mean(axis=0)
    W, *_ = np.linalg.lstsq(Xc, Yc, rcond=None)
    R = Yc - Xc @ W  # L(x̂) − x
    num = float(np.mean(np.sum(R * R, axis=1)))
    return float(np.sqrt(max(num, 0.0) / denom))


def pc1_nrmse(internal, actual_y) -> float:
    """NRMSE of the top-down coordinate ``actual_y`` (N) predicted from the projection of
    ``internal`` (N×n) on its first principal component (sklearn PCA), relative to Var(y)."""
    from sklearn.decomposition import PCA

    X = _as_2d(internal, "internal")
    y = _as_2d(actual_y, "actual_y")
    if y.shape[1] != 1:
        raise ValueError(f"actual_y must be one coordinate, got {y.shape[1]} columns")
    if X.shape[0] != y.shape[0]:
        raise ValueError(f"internal and actual_y must have the same number of rows, got {X.shape[0]} and {y.shape[0]}")
    if np.all(X == X[0]):
        p = np.zeros((X.shape[0], 1))  # no principal direction: the projection carries nothing
    else:
        p = PCA(n_components=1, svd_solver="full").fit_transform(X)
    return linear_fit_nrmse(p, y)


def epoch_metrics(epoch: int, samples: int, record: Mapping[str, np.ndarray]) -> dict:
    """One epoch record of results.json from the arrays the C++ loop returns for that epoch.

    ``record`` holds ``hand`` (x_t, N×2), ``outcome`` (x̂_t = f̂(a_t), N×2), ``object`` (o_t, N×2),
    ``goal`` (x̂*_t = ĥ(c_t), N×2), ``hand_contact``/``arm_contact`` (N, of g(ĥ(c_t))), ``reward``
    (N) and ``models`` (dict name -> count).
    """
    hand = np.asarray(record["hand"])
    obj = np.asarray(record["object"])
    out = {
        "epoch": int(epoch),
        "samples": int(samples),
        "self_nrmse": linear_fit_nrmse(record["outcome"], hand),
        "goal_nrmse": linear_fit_nrmse(record["goal"], obj),
        "self_pc1_nrmse": pc1_nrmse(record["outcome"], hand[:, 1]),
        "goal_pc1_nrmse": pc1_nrmse(record["goal"], obj[:, 1]),
        "hand_contact": float(np.mean(np.asarray(record["hand_contact"], dtype=np.float64))),
        "arm_contact": float(np.mean(np.asarray(record["arm_contact"], dtype=np.float64))),
        "mean_reward": float(np.mean(np.asarray(record["reward"], dtype=np.float64))),
        "models": {str(k): int(v) for k, v in dict(record["models"]).items()},
    }
    return out

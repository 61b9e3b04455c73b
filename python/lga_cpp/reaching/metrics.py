"""Evaluation of the reaching experiment, every epoch (paper Sec. V "Results"; docs/design/reaching.md
"Evaluation, every epoch").

* Self-detection: the best linear fit L (with bias, least squares) from the internal outcome
  x̂_t = f̂(a_t) to the true hand position x_t over the epoch;
  NRMSE = sqrt(E||L(x̂) − x||²) / sqrt(E||x − x̄||²)  (paper: sqrt(E[||L_x(x̂)−x||²]) / sqrt(Var[x])).
* Goal-detection: the same from x̂*_t = ĥ(c_t) to the object position o_t.
* PC1 (top-down) variants: project x̂ (resp. x̂*) on its first principal component (sklearn PCA) and
  fit the top-down coordinate y of x (resp. o) alone; NRMSE relative to Var(y).
  The top-down coordinate is the image's vertical axis, y; in the default scene it is also the
  long axis of the object region (docs/design/reaching.md §1).
* Reaching: hand- and arm-contact rates of the noise-free action g(ĥ(c)), mean reward, model counts.
  The hand-contact rate is the paper's, weighted by where the object spends its time; it is also
  given per sector of the object region (six equal angle sectors) with its minimum over the
  sectors, so an end of the region that the object visits rarely cannot hide.
* Clipped share: the fraction of executed actions a_t with some joint at its limit (clip(·) of
  goal babbling was active).

0 means the actual variable is a linear function of the internal one; about 1 means it is not
encoded at all.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

__all__ = [
    "linear_fit_nrmse",
    "linear_fit_residuals",
    "pc1_nrmse",
    "goal_nrmse_parts",
    "epoch_metrics",
    "object_sectors",
    "sector_edges_deg",
    "contact_by_sector",
    "clipped_share",
    "N_SECTORS",
    "EPOCH_KEYS",
    "METRIC_KEYS",
]

#: The keys of one epoch record of results.json, in order.
EPOCH_KEYS = (
    "epoch",
    "samples",
    "self_nrmse",
    "goal_nrmse",
    "self_pc1_nrmse",
    "goal_pc1_nrmse",
    "hand_contact",
    "hand_contact_sector_min",
    "arm_contact",
    "clipped_share",
    "mean_reward",
    "sector_samples",
    "sector_hand_contacts",
    "models",
)

#: The scalar metrics among them (what a trial summary reports), in the same order.
METRIC_KEYS = tuple(
    k for k in EPOCH_KEYS if k not in ("epoch", "samples", "models", "sector_samples", "sector_hand_contacts")
)

#: Sectors of the object region in the per-sector hand contact (30° each over a 180° region).
N_SECTORS = 6


def _as_2d(a, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 1-D or 2-D array, got {a.ndim} dimension(s)")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains non-finite values")
    return a


def _affine_fit(internal, actual):
    """The residuals R = actual − L(internal) (N×m) of the least-squares affine fit L and the
    centred actual values."""
    X = _as_2d(internal, "internal")
    Y = _as_2d(actual, "actual")
    if X.shape[0] != Y.shape[0]:
        raise ValueError(f"internal and actual must have the same number of rows, got {X.shape[0]} and {Y.shape[0]}")
    if X.shape[0] < 2:
        raise ValueError(f"need at least 2 samples, got {X.shape[0]}")
    Yc = Y - Y.mean(axis=0)
    # Centre X too (the bias absorbs the means); lstsq on centred data is the fit with bias.
    Xc = X - X.mean(axis=0)
    W, *_ = np.linalg.lstsq(Xc, Yc, rcond=None)
    return Yc - Xc @ W, Yc


def linear_fit_nrmse(internal, actual) -> float:
    """NRMSE of the best affine fit from ``internal`` (N×n) to ``actual`` (N×m).

    Least squares with a bias column; the error is normalised by the total variance of ``actual``
    (sum over its coordinates). Returns NaN when ``actual`` is constant.
    """
    R, Yc = _affine_fit(internal, actual)  # R = x − L(x̂)
    denom = float(np.mean(np.sum(Yc * Yc, axis=1)))
    if denom <= 0.0:
        return float("nan")
    num = float(np.mean(np.sum(R * R, axis=1)))
    return float(np.sqrt(max(num, 0.0) / denom))


def linear_fit_residuals(internal, actual) -> np.ndarray:
    """Per sample ‖L(internal_t) − actual_t‖ of the same best affine fit L as linear_fit_nrmse."""
    R, _ = _affine_fit(internal, actual)
    return np.linalg.norm(R, axis=1)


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
    if np.all(X[0] == X):
        p = np.zeros((X.shape[0], 1))  # no principal direction: the projection carries nothing
    else:
        p = PCA(n_components=1, svd_solver="full").fit_transform(X)
    return linear_fit_nrmse(p, y)


def goal_nrmse_parts(goal, actual, context_rest) -> dict:
    """What the goal NRMSE (the best affine fit x̂* → o) is made of, as NRMSEs of richer fits of o.

    ``goal`` (N×n) is x̂* = ĥ(c), ``actual`` (N×2) the object position o and ``context_rest``
    (N×k) the rest of the context, c = (o; x_{t−1}; ε) without o. Returns
    ``linear`` (the paper's NRMSE), ``with_rest`` (affine in (x̂*, x_{t−1}, ε): what remains once
    ĥ's use of the previous hand position and the noise is accounted for), ``cubic`` (a cubic
    polynomial of x̂*: what remains once x̂* may be a curved image of o) and ``cubic_with_rest``
    (both). ``linear − cubic`` is the share of a curved but faithful goal map, ``linear −
    with_rest`` the share of the previous hand position (the trap of docs/design/reaching.md §8, §13).
    """
    from sklearn.preprocessing import PolynomialFeatures

    g = _as_2d(goal, "goal")
    rest = _as_2d(context_rest, "context_rest")
    if rest.shape[0] != g.shape[0]:
        raise ValueError(
            f"goal and context_rest must have the same number of rows, got {g.shape[0]} and {rest.shape[0]}"
        )
    cubic = PolynomialFeatures(3, include_bias=False).fit_transform(g)
    return {
        "linear": linear_fit_nrmse(g, actual),
        "with_rest": linear_fit_nrmse(np.c_[g, rest], actual),
        "cubic": linear_fit_nrmse(cubic, actual),
        "cubic_with_rest": linear_fit_nrmse(np.c_[cubic, rest], actual),
    }


def clipped_share(actions, lower, upper) -> float:
    """Fraction of the executed actions (N×d) with some joint exactly at its limit: clip(·) maps
    every action outside [lower, upper] onto the bound, and an unclipped action lies on it with
    probability 0."""
    a = _as_2d(actions, "actions")
    lo, hi = np.asarray(lower, dtype=np.float64).ravel(), np.asarray(upper, dtype=np.float64).ravel()
    if lo.shape != (a.shape[1],) or hi.shape != (a.shape[1],):
        raise ValueError(f"lower and upper must have {a.shape[1]} entries, got {lo.size} and {hi.size}")
    return float(np.mean(np.any((a <= lo) | (a >= hi), axis=1)))


def epoch_metrics(
    epoch: int,
    samples: int,
    record: Mapping[str, np.ndarray],
    angle_range: tuple = (0.0, np.pi),
    limits: tuple | None = None,
) -> dict:
    """One epoch record of results.json from the arrays the C++ loop returns for that epoch.

    ``record`` holds ``hand`` (x_t, N×2), ``outcome`` (x̂_t = f̂(a_t), N×2), ``object`` (o_t, N×2),
    ``goal`` (x̂*_t = ĥ(c_t), N×2), ``hand_contact``/``arm_contact`` (N, of g(ĥ(c_t))), ``reward``
    (N), ``models`` (dict name -> count) and, with ``limits = (lower, upper)``, ``action`` (a_t,
    N×3). ``angle_range`` (radians) is the object region's, cut into N_SECTORS sectors:
    ``sector_samples`` and ``sector_hand_contacts`` count the samples and hand contacts per sector,
    ``hand_contact_sector_min`` is the smallest rate of a non-empty sector. ``clipped_share`` is
    NaN without ``limits``.
    """
    hand = np.asarray(record["hand"])
    obj = np.asarray(record["object"])
    hc = np.asarray(record["hand_contact"], dtype=bool).ravel()
    sector = object_sectors(obj, N_SECTORS, *angle_range)
    n_sec = np.bincount(sector, minlength=N_SECTORS)
    hit_sec = np.bincount(sector, weights=hc.astype(np.float64), minlength=N_SECTORS)
    clipped = clipped_share(record["action"], *limits) if limits is not None else float("nan")
    out = {
        "epoch": int(epoch),
        "samples": int(samples),
        "self_nrmse": linear_fit_nrmse(record["outcome"], hand),
        "goal_nrmse": linear_fit_nrmse(record["goal"], obj),
        "self_pc1_nrmse": pc1_nrmse(record["outcome"], hand[:, 1]),
        "goal_pc1_nrmse": pc1_nrmse(record["goal"], obj[:, 1]),
        "hand_contact": float(np.mean(hc)),
        "hand_contact_sector_min": sector_minimum(n_sec, hit_sec),
        "arm_contact": float(np.mean(np.asarray(record["arm_contact"], dtype=np.float64))),
        "clipped_share": clipped,
        "mean_reward": float(np.mean(np.asarray(record["reward"], dtype=np.float64))),
        "sector_samples": [int(v) for v in n_sec],
        "sector_hand_contacts": [int(round(v)) for v in hit_sec],
        "models": {str(k): int(v) for k, v in dict(record["models"]).items()},
    }
    return out


def sector_minimum(n, hits) -> float:
    """The smallest hand-contact rate hits/n over the sectors with n > 0 (NaN if all are empty)."""
    n, hits = np.asarray(n, dtype=np.float64), np.asarray(hits, dtype=np.float64)
    m = n > 0
    return float(np.min(hits[m] / n[m])) if m.any() else float("nan")


def _sector_edges(n_sectors, angle_min, angle_max) -> np.ndarray:
    if int(n_sectors) != n_sectors or n_sectors < 1:
        raise ValueError(f"n_sectors must be a positive integer, got {n_sectors!r}")
    if not (np.isfinite(angle_min) and np.isfinite(angle_max) and angle_max > angle_min):
        raise ValueError(f"the angle range must satisfy angle_min < angle_max, got {angle_min} .. {angle_max}")
    return np.linspace(float(angle_min), float(angle_max), int(n_sectors) + 1)


def sector_edges_deg(n_sectors: int = N_SECTORS, angle_min: float = 0.0, angle_max: float = np.pi) -> np.ndarray:
    """The n_sectors + 1 edges (degrees) of the equal angle sectors of [angle_min, angle_max]
    (radians): the sectors of object_sectors."""
    return np.round(np.degrees(_sector_edges(n_sectors, angle_min, angle_max)), 9)


def object_sectors(objects, n_sectors: int = N_SECTORS, angle_min: float = 0.0, angle_max: float = np.pi) -> np.ndarray:
    """Index (0 … n_sectors−1) of the angle sector of atan2(o_y, o_x) ∈ [angle_min, angle_max]
    (radians, the object region's; default the upper half-annulus) of each object (N, 2): the
    sectors of contact_by_sector. Angles are taken modulo 2π from angle_min."""
    o = _as_2d(objects, "objects")
    edges = _sector_edges(n_sectors, angle_min, angle_max)
    tol = 1e-9
    ang = np.arctan2(o[:, 1], o[:, 0])
    ang = angle_min - tol + np.mod(ang - angle_min + tol, 2 * np.pi)
    return np.clip(np.searchsorted(edges, ang, side="right") - 1, 0, int(n_sectors) - 1)


def contact_by_sector(
    objects,
    hand_contact,
    inverse_hand=None,
    n_sectors: int = N_SECTORS,
    angle_min: float = 0.0,
    angle_max: float = np.pi,
) -> list:
    """Where reaching fails: the hand-contact rate of g(ĥ(c)) per object-angle sector.

    objects (N, 2) are the object positions o_t, hand_contact (N,) the booleans of the epoch record,
    inverse_hand (N, 2) optionally the hand positions of the noise-free actions (then the mean
    distance ‖hand − o‖ per sector is reported too). The object region's angle range (radians,
    default the upper half-annulus) is cut into n_sectors equal sectors. Returns one dict per sector:
    {"from_deg", "to_deg", "n", "hand_contact" (NaN when empty), "hand_error" (if inverse_hand)}.
    """
    o = _as_2d(objects, "objects")
    if o.shape[1] != 2:
        raise ValueError(f"objects must have 2 columns (x, y), got {o.shape[1]}")
    hc = np.asarray(hand_contact, dtype=bool).ravel()
    if hc.shape[0] != o.shape[0]:
        raise ValueError(f"hand_contact has {hc.shape[0]} entries for {o.shape[0]} objects")
    idx = object_sectors(o, n_sectors, angle_min, angle_max)
    err = None
    if inverse_hand is not None:
        ih = _as_2d(inverse_hand, "inverse_hand")
        if ih.shape != o.shape:
            raise ValueError(f"inverse_hand must have the shape of objects {o.shape}, got {ih.shape}")
        err = np.linalg.norm(ih - o, axis=1)
    edges = sector_edges_deg(n_sectors, angle_min, angle_max)
    rows = []
    for k in range(int(n_sectors)):
        m = idx == k
        row = {
            "from_deg": float(edges[k]),
            "to_deg": float(edges[k + 1]),
            "n": int(m.sum()),
            "hand_contact": float(hc[m].mean()) if m.any() else float("nan"),
        }
        if err is not None:
            row["hand_error"] = float(err[m].mean()) if m.any() else float("nan")
        rows.append(row)
    return rows

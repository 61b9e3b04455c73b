"""Is the saliency reward flat where reaching fails? (``lga reach-diagnose --reward-gap``)

Per object-angle sector, for evenly spaced samples of an epoch: the reward of the noise-free reach
g(ĥ(c)) against the best reward the arm could get with its hand on the object, the best of the
random postures (a fixed pool uniform in the joint limits) whose hand lies within 0.05 of o. Also
hand contact and the share of reaches that touch the object with the arm but not the hand
("arm only").
"""

from __future__ import annotations

import warnings

import numpy as np

from ..metrics import sector_edges_deg
from .trials import N_SECTORS, NEAR, sector_samples

__all__ = ["format_reward_gap", "reward_gap"]


def reward_gap(record: dict, params, pool: tuple, per_sector: int = 40) -> list[dict]:
    """One epoch record (``run_epoch()``), the experiment's ``params`` (its reward: hand intensity,
    normaliser C and saliency σ) and the posture pool ``(Q, H)`` of :func:`random_postures`; per non-empty sector of
    the object angle, ``per_sector`` evenly spaced samples: {"sector", "from_deg", "to_deg", "n", "hand", "arm_only",
    "r_reach" (mean reward of g(ĥ(c))), "gap" (mean best hand-on-object reward minus it)}."""
    from ..perception import experiment_reward

    if per_sector < 1:
        raise ValueError(f"per_sector must be >= 1, got {per_sector}")
    pool_q, pool_hand = pool
    sal = experiment_reward(params)
    o, q0 = record["object"], record["inverse_action"]
    hc, ac = record["hand_contact"] > 0, record["arm_contact"] > 0
    rows = []
    angle_range = (params.object_angle_min, params.object_angle_max)
    edges = sector_edges_deg(N_SECTORS, *angle_range)
    for k, idx in sector_samples(o, per_sector, angle_range=angle_range):
        r_reach = sal.rewards(q0[idx], o[idx])
        best = np.full(len(idx), np.nan)
        for j, i in enumerate(idx):
            near = np.flatnonzero(np.linalg.norm(pool_hand - o[i], axis=1) < NEAR)
            if len(near):
                best[j] = sal.rewards(pool_q[near], np.repeat(o[i][None], len(near), axis=0)).max()
        with warnings.catch_warnings():  # no pool hand near any of the objects: NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            gap = np.nanmean(best - r_reach)
        rows.append(
            {
                "sector": k,
                "from_deg": float(edges[k]),
                "to_deg": float(edges[k + 1]),
                "n": len(idx),
                "hand": float(hc[idx].mean()),
                "arm_only": float((ac & ~hc)[idx].mean()),
                "r_reach": float(r_reach.mean()),
                "gap": float(gap),
            }
        )
    return rows


def format_reward_gap(trial: str, rows: list) -> str:
    """The text of one trial's :func:`reward_gap` rows."""
    lines = [
        f"{trial}: reward of the noise-free reach and the best hand-on-object reward minus it",
        "   object angle   reaches  hand contact  arm only  reward(reach)  best - reward(reach)",
    ]
    for r in rows:
        lines.append(
            f"   {r['from_deg']:4.0f}-{r['to_deg']:3.0f} deg   {r['n']:7d}  {r['hand']:12.2f}  {r['arm_only']:8.2f}"
            f"  {r['r_reach']:13.3f}  {r['gap']:19.3f}"
        )
    return "\n".join(lines) + "\n"

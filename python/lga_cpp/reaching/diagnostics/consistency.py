"""Where reaching misses: is it g's fault or the learned model's? (``lga reach-diagnose --consistency``)

Per object-angle sector, for evenly spaced contexts c of an epoch:
  d_inv  = ‖f̂(g(ĥ(c))) − ĥ(c)‖: how far g misses the learned goal by the learned self-detection;
  d_true = min ‖f̂(a) − ĥ(c)‖ over the random postures a (a fixed pool uniform in the joint
           limits) whose hand lies within 0.05 of the object: how far the learned model puts a
           true reach from the learned goal;
  d_any  = the same minimum over the whole pool (is the goal inside f̂'s image at all?),
all in latent units, beside the latent spread √(mean ‖ĥ(c) − mean‖²). Small d_true with large
d_inv: g fails to invert a consistent model; large d_true: ĥ and f̂ disagree there.
"""

from __future__ import annotations

import warnings

import numpy as np

from ..metrics import sector_edges_deg
from .trials import N_SECTORS, NEAR, sector_samples

__all__ = ["format_latent_consistency", "latent_consistency"]


def latent_consistency(experiment, record: dict, pool: tuple, per_sector: int = 60) -> dict:
    """``experiment`` in the state right after the epoch of ``record`` (its f̂ is the one probed),
    the posture pool ``(Q, H)`` of :func:`random_postures`: {"spread", "rows": per non-empty sector
    {"sector", "from_deg", "to_deg", "n", "d_inv", "d_true", "d_any", "hand"}}."""
    if per_sector < 1:
        raise ValueError(f"per_sector must be >= 1, got {per_sector}")
    pool_q, pool_hand = pool
    goal, o = record["goal"], record["object"]  # x̂* = ĥ(c), o
    lga = experiment.lga
    x_inv = lga.outcomes(record["inverse_action"])  # f̂(g(ĥ(c)))
    x_pool = lga.outcomes(pool_q)  # f̂(a) over the pool
    spread = float(np.sqrt(((goal - goal.mean(0)) ** 2).sum(1).mean()))
    rows = []
    prm = experiment.params
    angle_range = (prm.object_angle_min, prm.object_angle_max)
    edges = sector_edges_deg(N_SECTORS, *angle_range)
    for k, idx in sector_samples(o, per_sector, angle_range=angle_range):
        d_true, d_any = [], []
        for i in idx:
            dist = np.linalg.norm(x_pool - goal[i], axis=1)
            near = np.linalg.norm(pool_hand - o[i], axis=1) < NEAR
            d_true.append(dist[near].min() if near.any() else np.nan)
            d_any.append(dist.min())
        with warnings.catch_warnings():  # no true reach in the pool for any of them: NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            mean_true = float(np.nanmean(d_true))
        rows.append(
            {
                "sector": k,
                "from_deg": float(edges[k]),
                "to_deg": float(edges[k + 1]),
                "n": len(idx),
                "d_inv": float(np.linalg.norm(x_inv[idx] - goal[idx], axis=1).mean()),
                "d_true": mean_true,
                "d_any": float(np.mean(d_any)),
                "hand": float(record["hand_contact"][idx].mean()),
            }
        )
    return {"spread": spread, "rows": rows}


def format_latent_consistency(trial: str, epoch: int, result: dict) -> str:
    """The text of one trial's :func:`latent_consistency` (``epoch``: the probed epoch)."""
    lines = [
        f"{trial}: epoch {epoch}, latent spread {result['spread']:.3f}",
        "   object angle  contexts  hand contact   d_inv  d_true   d_any",
    ]
    for r in result["rows"]:
        lines.append(
            f"   {r['from_deg']:4.0f}-{r['to_deg']:3.0f} deg  {r['n']:8d}  {r['hand']:12.2f}  {r['d_inv']:6.3f}"
            f"  {r['d_true']:6.3f}  {r['d_any']:6.3f}"
        )
    return "\n".join(lines) + "\n"

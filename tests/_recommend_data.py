"""A tiny seeded click log with uniform logging for the recommend tests (not a simulator: just
events with a known click model, so that tests have an oracle)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from lga_cpp.recommend import ClickLog


def tiny_log(n=6000, p=12, m=8, pool=5, seed=0, rank=2, scale=2.0):
    """Binary contexts with a constant column 0, pools of `pool` of `m` articles, the displayed
    article uniform in the pool, clicks from a logistic model with a rank-`rank` interaction.
    Returns (log, P) with P (n, m) the true click probabilities."""
    rng = np.random.default_rng(seed)
    X = (rng.random((n, p)) < 0.3).astype(float)
    X[:, 0] = 1.0
    U = rng.normal(size=(p, rank))
    V = rng.normal(size=(rank, m))
    pop = rng.normal(scale=0.5, size=m)
    logits = -3.0 + pop + scale * (X @ U @ V) / np.sqrt(X.sum(1, keepdims=True))
    P = 1.0 / (1.0 + np.exp(-logits))
    pools = np.stack([rng.choice(m, size=pool, replace=False) for _ in range(n)])
    shown = pools[np.arange(n), rng.integers(0, pool, size=n)]
    clicks = (rng.random(n) < P[np.arange(n), shown]).astype(float)
    ts = 1317513291 + np.sort(rng.integers(0, 86400, size=n))
    log = ClickLog(
        ts,
        shown,
        clicks,
        sp.csr_matrix(X),
        np.arange(0, n * pool + 1, pool),
        pools.ravel(),
        m,
        [f"id-{560000 + a}" for a in range(m)],
    )
    return log, P

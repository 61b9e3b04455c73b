"""The simulated day (branch r6b's ``lga_cpp.simulator``) as the experiment's embedded default data:
write it, and map its true click probabilities onto a log's article indices (the oracle)."""

from __future__ import annotations

import os

import numpy as np

from .log import ClickLog


def simulate(path: str, n_events: int, seed: int):
    """Write a seeded simulated R6B day (and its sidecar) to `path`; returns (path, truth)."""
    from ..simulator import simulate_r6b

    truth = simulate_r6b(path, int(n_events), seed=int(seed))
    return os.fspath(path), truth


def load_truth(path: str):
    from ..simulator import SimulatorTruth

    return SimulatorTruth.load(path)


def probabilities_fn(truth, log: ClickLog):
    """A callable chunk -> (len(chunk), m) true click probabilities P(r = 1 | c_t, a, t) in the
    article indices of `log` (matched by article id)."""
    index = {name: k for k, name in enumerate(truth.articles)}
    try:
        cols = np.array([index[name] for name in log.article_names], dtype=np.int64)
    except KeyError as e:
        raise ValueError(f"article {e.args[0]!r} of the log is not an article of the simulator truth") from None
    if cols.shape[0] != log.n_articles:
        raise ValueError(f"the log names {cols.shape[0]} articles but has n_articles = {log.n_articles}")

    def fn(part: ClickLog) -> np.ndarray:
        P = truth.click_probabilities(part.contexts, None, part.timestamps)
        return P[:, cols]

    return fn

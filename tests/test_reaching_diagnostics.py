"""lga_cpp.reaching.diagnostics: the reward landscape peaks at the object, unreachable cells are
NaN, the chosen samples, and the three figures are written."""

from __future__ import annotations

import numpy as np
import pytest

import lga_cpp
from lga_cpp.reaching.config import ReachingConfig, make_params
from lga_cpp.reaching.diagnostics import (
    pick_contexts,
    plot_goal_map,
    plot_model_counts,
    plot_reward_landscape,
    reward_landscape,
)


def test_reward_landscape_peaks_at_the_object():
    objects = np.array([[0.6, 0.3], [-0.2, 0.7]])
    L, edges = reward_landscape(objects, ReachingConfig().reward_normaliser, n_postures=30_000, grid=20, seed=1)
    assert L.shape == (2, 20, 20) and edges[0] == -1.0 and edges[-1] == 1.0
    centres = 0.5 * (edges[:-1] + edges[1:])
    for land, o in zip(L, objects):
        row, col = np.unravel_index(np.nanargmax(land), land.shape)
        best = np.array([centres[col], centres[::-1][row]])  # row 0 is the top (largest y)
        assert np.linalg.norm(best - o) < 0.15, (best, o)
        assert np.nanmin(land) >= 0.0 and np.nanmax(land) <= 1.1
    assert np.isnan(L[0, 0, 0]) and np.isnan(L[0, 10, 10])  # corner (|hand| > 1) and shoulder (< 1/3)
    with pytest.raises(ValueError, match="n_postures must be >= 1"):
        reward_landscape(objects, 0.6, n_postures=0)


def test_figures_of_a_short_run(tmp_path):
    cfg = ReachingConfig(epoch_samples=250, replay_size=500, replay_passes=1)
    exp = lga_cpp.ReachingExperiment(make_params(cfg), seed=3)
    recs = [exp.run_epoch() for _ in range(3)]
    rec = recs[-1]
    worst, best = pick_contexts(rec)
    miss = np.linalg.norm(rec["inverse_hand"] - rec["object"], axis=1)
    assert miss[worst] >= miss[best]
    p1 = plot_reward_landscape(rec, tmp_path / "land.png", cfg.reward_normaliser, n_postures=5000, grid=16)
    p2 = plot_goal_map(rec, tmp_path / "goal.png")
    data = {
        "config": {"epoch_samples": 250},
        "trials": [{"seed": 3, "epochs": [{"epoch": r["epoch"], "models": dict(r["models"])} for r in recs]}],
    }
    p3 = plot_model_counts(data, tmp_path / "models.png")
    for p in (p1, p2, p3):
        b = p.read_bytes()
        assert b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) > 5000, p

"""A tiny checkpointed reaching run for the diagnostics tests: 2 trials x 6 epochs of 500 samples
with a reduced consolidation, checkpointed every epoch, with its results.json."""

from __future__ import annotations

from lga_cpp.experiments.reaching import run_reaching
from lga_cpp.reaching.config import ReachingConfig

TINY = dict(samples=3000, epoch_samples=500, replay_size=2000, replay_passes=2)


def tiny_run(out, trials: int = 2, seed: int = 0, results: bool = True, **changes):
    """Run it into ``out`` (checkpoints/seed-S/ per trial, results.json unless ``results=False``)."""
    res = run_reaching(ReachingConfig(trials=trials, **TINY, **changes), seed=seed, out=out, checkpoint_every=1)
    if results:
        res.write(out, figures=False)
    return res

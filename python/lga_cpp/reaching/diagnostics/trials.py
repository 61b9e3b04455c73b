"""The trials of a run directory, continued from their checkpoints, and what the probes share.

A run directory is the ``--out`` of ``lga reach ... --checkpoint-every K``: one
``checkpoints/seed-S/`` per trial, and ``results.json`` once the run finished.
:func:`continued_trials` is the one loop over it: each trial's newest valid checkpoint continued
for a few epochs (:func:`continue_trial`; nothing is written back). :func:`epoch_records` reads
the per-epoch metrics without continuing anything. :func:`random_postures` is the posture pool of
the reward-gap and consistency probes and of the reward landscape, :func:`evenly_spaced` their
choice of samples.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..metrics import object_sectors

__all__ = [
    "ContinuedTrial",
    "continue_trial",
    "continued_trials",
    "epoch_records",
    "evenly_spaced",
    "random_postures",
    "trial_dirs",
]


def continue_trial(trial_dir, epochs: int = 1) -> tuple:
    """The experiment of a trial directory (``OUT/checkpoints/seed-S`` of ``lga reach
    --checkpoint-every K``) continued from its newest valid checkpoint for ``epochs`` epochs, nothing
    written back: returns (experiment, [epoch records], checkpoint). Raises ValueError naming the
    directory if it holds no valid checkpoint."""
    from ... import _core
    from ..checkpoint import latest_checkpoint

    ck, rejected = latest_checkpoint(trial_dir)
    if ck is None:
        raise ValueError(f"{trial_dir}: no valid checkpoint ({rejected or 'none written'})")
    exp = _core.ReachingExperiment.from_bytes(ck.state)
    return exp, [exp.run_epoch() for _ in range(epochs)], ck


@dataclass
class ContinuedTrial:
    """One trial of a run directory continued from its newest valid checkpoint.

    ``experiment`` is the state right after the last of ``records`` (one ``run_epoch()`` dict per
    continued epoch); ``checkpoint`` is the checkpoint it started from. A trial without a valid
    checkpoint has ``error`` (the reason) and nothing else."""

    directory: Path
    checkpoint: Any = None
    experiment: Any = None
    records: list = field(default_factory=list)
    error: str | None = None

    @property
    def name(self) -> str:
        return self.directory.name

    @property
    def epoch(self) -> int:
        """The epoch of the checkpoint (the continued epochs are epoch + 1, epoch + 2, ...)."""
        return self.checkpoint.epoch

    def require(self) -> ContinuedTrial:
        """This trial; ValueError (naming the directory) if it has no valid checkpoint."""
        if self.error is not None:
            raise ValueError(self.error)
        return self

    @classmethod
    def load(cls, trial_dir, epochs: int = 1) -> ContinuedTrial:
        """``trial_dir`` continued from its newest valid checkpoint for ``epochs`` epochs
        (:func:`continue_trial`); without a valid checkpoint, ``error`` says why."""
        trial_dir = Path(trial_dir)
        try:
            exp, recs, ck = continue_trial(trial_dir, epochs)
        except ValueError as exc:
            return cls(trial_dir, error=str(exc))
        return cls(trial_dir, ck, exp, recs)

    def advance(self, epochs: int) -> list:
        """Continue until ``epochs`` epochs have run since the checkpoint; returns their records."""
        self.require()
        while len(self.records) < epochs:
            self.records.append(self.experiment.run_epoch())
        return self.records[:epochs]


def trial_dirs(run_dir) -> list[Path]:
    """The trial directories ``run_dir/checkpoints/seed-*`` in name order; ValueError naming
    ``run_dir`` when it is not a directory or holds none."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise ValueError(f"RUN_DIR {run_dir}: no such directory")
    dirs = sorted((run_dir / "checkpoints").glob("seed-*"))
    if not dirs:
        raise ValueError(
            f"RUN_DIR {run_dir}: no checkpoints/seed-*/ (run `lga reach ... --checkpoint-every K --out {run_dir}`)"
        )
    return dirs


def continued_trials(run_dir, epochs: int = 1) -> Iterator[ContinuedTrial]:
    """Each trial of ``run_dir`` (:func:`trial_dirs`) continued from its newest valid checkpoint for
    ``epochs`` epochs, one at a time; a trial without a valid checkpoint comes with ``error`` set."""
    if epochs < 1:
        raise ValueError(f"epochs must be >= 1, got {epochs}")
    for d in trial_dirs(run_dir):
        yield ContinuedTrial.load(d, epochs)


def epoch_records(path) -> dict:
    """seed -> the per-epoch metrics of a run: ``path`` is a results.json, or a run directory whose
    results.json is read if the run finished, else the records of its newest checkpoints (a run
    stopped early). Ordered as in the file, or by trial directory name. ValueError naming ``path``
    when there is neither."""
    path = Path(path)
    res = path if path.is_file() else path / "results.json"
    if res.is_file():
        return {t["seed"]: t["epochs"] for t in json.loads(res.read_text())["trials"]}
    if not path.is_dir():
        raise ValueError(f"{path}: no such results.json or run directory")
    from ..checkpoint import latest_checkpoint

    runs = {}
    for d in sorted((path / "checkpoints").glob("seed-*")):
        ck, _ = latest_checkpoint(d)
        if ck is not None:
            runs[int(ck.meta["seed"])] = ck.meta["epochs"]
    if not runs:
        raise ValueError(f"{path}: neither results.json nor checkpoints/seed-*/ with a valid checkpoint")
    return runs


def random_postures(n: int, seed: int = 0, joint_limits=None) -> tuple[np.ndarray, np.ndarray]:
    """``n`` postures uniform in the joint limits (seeded) and their hand positions: (Q, H).

    joint_limits: the (lower, upper) pair of a run (``ReachingExperiment.joint_limits``), so the pool
    covers what that run's arm can do; default: the limits of today's defaults (q1 ∈ [−π, π],
    q2, q3 ∈ [−distal_limit, distal_limit], docs/design/reaching.md §1)."""
    from ... import PlanarArm
    from ..config import ReachingConfig

    if n < 1:
        raise ValueError(f"n (postures) must be >= 1, got {n}")
    if joint_limits is None:
        d = ReachingConfig().distal_limit
        joint_limits = ([-np.pi, -d, -d], [np.pi, d, d])
    lower, upper = (np.asarray(v, dtype=float).reshape(3) for v in joint_limits)
    arm = PlanarArm(lower=lower, upper=upper)  # validates the limits
    Q = np.random.default_rng(seed).uniform(arm.lower, arm.upper, (n, 3))
    return Q, np.asarray(arm.hand(Q))


def evenly_spaced(indices, k: int) -> np.ndarray:
    """At most ``k`` of ``indices``, evenly spaced from the first to the last."""
    indices = np.asarray(indices)
    return indices[np.linspace(0, len(indices) - 1, min(k, len(indices))).astype(int)]


N_SECTORS = 6  # object-angle sectors of 30° over the 180° object region
NEAR = 0.05  # a pool posture reaches the object when ‖hand − o‖ < NEAR


def sector_samples(
    objects: np.ndarray, per_sector: int, n_sectors: int = N_SECTORS, angle_range: tuple = (0.0, np.pi)
) -> Iterator[tuple[int, np.ndarray]]:
    """``(k, idx)`` for every non-empty object-angle sector k of ``objects`` (sectors of the object
    region's ``angle_range``, radians): at most ``per_sector`` of its sample indices, evenly spaced
    (the samples the per-sector probes evaluate)."""
    sector = object_sectors(objects, n_sectors, *angle_range)
    for k in range(n_sectors):
        members = np.flatnonzero(sector == k)
        if len(members):
            yield k, evenly_spaced(members, per_sector)

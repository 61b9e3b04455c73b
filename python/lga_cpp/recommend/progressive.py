"""Blocks of a time-ordered click log for the progressive protocol (docs/design/recommender.md §4)."""

from __future__ import annotations

import numpy as np


def time_blocks(timestamps, seconds: float) -> list[tuple[int, int]]:
    """(start, end) row ranges of consecutive blocks of `seconds` each, counted from the first
    timestamp (non-decreasing timestamps); empty blocks are left out."""
    ts = np.asarray(timestamps, dtype=np.int64)
    if not (np.isfinite(seconds) and seconds > 0):
        raise ValueError(f"seconds must be a number > 0, got {seconds!r}")
    if ts.size == 0:
        return []
    if np.any(np.diff(ts) < 0):
        raise ValueError("timestamps must be non-decreasing (a time-ordered log)")
    k = np.floor((ts - ts[0]) / float(seconds)).astype(np.int64)  # block of each event
    starts = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
    ends = np.r_[starts[1:], ts.size]
    return [(int(a), int(b)) for a, b in zip(starts, ends)]

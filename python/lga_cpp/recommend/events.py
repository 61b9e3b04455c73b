"""What the fit and the evaluation read of a click log: its events batch by batch.

Two kinds of event source have the same interface (``len``, ``n_features``, ``n_articles``,
``article_names``, ``batches(size)``, ``summary()``):

- a :class:`~lga_cpp.recommend.log.ClickLog` in memory (``batches()`` yields the whole log as one
  batch, ``batches(size)`` slices of it);
- a :class:`~lga_cpp.recommend.stream.LogPart` of R6B files, read again on every pass, one reader
  batch at a time, so that the events are never all held at once.

:class:`LogSummary` is what one pass over the events gives without a model: the counts of the data
description, the per-article shows and clicks of the popularity policy, the first and last visit at
which each context column is active, whether the contexts are binary and time-ordered. It is
accumulated batch by batch (:meth:`LogSummary.add`), so both sources share it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class LogSummary:
    """Counts of a stretch of events, accumulated batch by batch (``add``)."""

    n_features: int
    n_events: int = 0
    n_clicks: int = 0
    n_active_entries: int = 0  # Σ_t |ψc(t)|
    n_anonymous: int = 0  # visits whose only active feature is one (the constant)
    pool_entries: int = 0  # Σ_t |A(t)|
    t_min: int | None = None
    t_max: int | None = None
    time_ordered: bool = True  # timestamps non-decreasing in file order
    binary: bool = True  # every stored context entry is 1
    shows: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # per article
    article_clicks: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    column_counts: np.ndarray | None = None  # visits at which each context column is non-zero
    column_first: np.ndarray | None = None  # first visit (index in the source) with the column active, −1: never

    def __post_init__(self) -> None:
        p = int(self.n_features)
        if self.column_counts is None:
            self.column_counts = np.zeros(p, np.int64)
            self.column_first = np.full(p, -1, np.int64)

    def add(self, batch, contexts: bool = True) -> LogSummary:
        """Add the visits of `batch` (a ClickLog), which follow those already added; without
        `contexts` only the counts of events, clicks and per-article shows and clicks (what the
        popularity policy needs) are added."""
        n = len(batch)
        if n == 0:
            return self
        offset = self.n_events
        self.n_events += n
        self.n_clicks += int(batch.clicks.sum())
        m = max(int(batch.n_articles), self.shows.shape[0])
        self.shows = _grown(self.shows, m) + np.bincount(batch.displayed, minlength=m)
        clicked = batch.displayed[batch.clicks > 0]
        self.article_clicks = _grown(self.article_clicks, m) + np.bincount(clicked, minlength=m)
        if not contexts:
            return self
        X = batch.contexts
        nnz = np.diff(X.indptr)
        self.n_active_entries += int(nnz.sum())
        self.n_anonymous += int(np.count_nonzero(nnz == 1))
        self.pool_entries += int(batch.pool_indptr[-1] - batch.pool_indptr[0])
        ts = batch.timestamps
        if self.t_max is not None and ts[0] < self.t_max or np.any(np.diff(ts) < 0):
            self.time_ordered = False
        lo, hi = int(ts.min()), int(ts.max())
        self.t_min = lo if self.t_min is None else min(self.t_min, lo)
        self.t_max = hi if self.t_max is None else max(self.t_max, hi)
        self.binary = self.binary and bool(np.all(X.data == 1.0))
        nonzero = X.indices
        stored = X.data != 0
        if not stored.all():  # explicit zeros are not activity
            nonzero = nonzero[stored]
        self.column_counts += np.bincount(nonzero, minlength=self.n_features)
        # the first visit of each column not seen before, over growing stretches of rows: after the
        # first rows almost no column is new, so almost no entry reaches the sort
        unseen = self.column_first < 0
        lo, step = 0, 4096
        while lo < n and unseen.any():
            hi = min(n, lo + step)
            a, z = int(X.indptr[lo]), int(X.indptr[hi])
            pos = a + np.flatnonzero(unseen[X.indices[a:z]] & stored[a:z])
            if pos.size:
                cols, first = np.unique(X.indices[pos], return_index=True)
                self.column_first[cols] = offset + np.searchsorted(X.indptr, pos[first], side="right") - 1
                unseen[cols] = False
            lo, step = hi, 2 * step
        return self

    def cover_articles(self, n_articles: int) -> LogSummary:
        """Extend the per-article counts to `n_articles` (articles of the vocabulary never displayed
        in the events added count 0)."""
        self.shows = _grown(self.shows, int(n_articles))
        self.article_clicks = _grown(self.article_clicks, int(n_articles))
        return self

    def active_columns(self, constant_feature: int = 0) -> np.ndarray:
        """Sorted context columns non-zero at some visit, with the constant feature
        (:func:`lga_cpp.recommend.methods.active_columns` of the whole stretch)."""
        nz = self.column_counts > 0
        nz[constant_feature] = True
        return np.flatnonzero(nz)

    def data_statistics(self) -> dict:
        """The data description of ``results.json``."""
        n = self.n_events
        seen = self.shows > 0
        ctr = self.article_clicks[seen] / self.shows[seen]
        return {
            "n_events": n,
            "n_articles": int(self.shows.shape[0]),
            "n_clicks": int(self.n_clicks),
            "ctr": self.n_clicks / n if n else float("nan"),
            "features_seen": int(np.count_nonzero(self.column_counts)),
            "mean_active_features": self.n_active_entries / n if n else float("nan"),
            "anonymous_fraction": self.n_anonymous / n if n else float("nan"),
            "mean_pool_size": self.pool_entries / n if n else float("nan"),
            "article_ctr_min": float(ctr.min()) if ctr.size else None,
            "article_ctr_max": float(ctr.max()) if ctr.size else None,
            "time_span_s": int(self.t_max - self.t_min) if n else 0,
        }


def _grown(a: np.ndarray, m: int) -> np.ndarray:
    if a.shape[0] >= m:
        return a
    out = np.zeros(m, a.dtype)
    out[: a.shape[0]] = a
    return out


def summarize(source, size: int | None = None, contexts: bool = True) -> LogSummary:
    """The :class:`LogSummary` of every event of `source`, one pass (`contexts`: as in
    :meth:`LogSummary.add`)."""
    s = LogSummary(int(source.n_features))
    for b in source.batches(size):
        s.add(b, contexts)
    return s.cover_articles(source.n_articles)

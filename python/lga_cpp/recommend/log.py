"""An in-memory click log of the news experiment (paper Sec. IV) as flat arrays.

Visit t: timestamp, context ψc(t) (row t of a binary CSR matrix, column k-1 = R6B feature id k,
column 0 = the constant feature 1), displayed article a_t, click r_t ∈ {0, 1}, pool A(t) (row t
of a CSR matrix of article indices). Article indices are shared by every part of one log (the
reader's vocabulary), so a model fitted on one part scores the other.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp


def _article_indices(a, n_articles: int, name: str) -> np.ndarray:
    """`a` as contiguous int32 article indices, checked against [0, n_articles) before narrowing."""
    if n_articles < 1:
        raise ValueError(f"n_articles must be >= 1, got {n_articles}")
    arr = np.asarray(a)
    if arr.size and arr.dtype.kind not in "iu":
        raise ValueError(f"{name} must be integer article indices, got dtype {arr.dtype}")
    if arr.size and (arr.min() < 0 or arr.max() >= n_articles):
        raise ValueError(f"{name} must hold article indices in [0, {n_articles})")
    return np.ascontiguousarray(arr, dtype=np.int32)


@dataclass
class ClickLog:
    timestamps: np.ndarray  # (N,) int64, unix seconds
    displayed: np.ndarray  # (N,) int64 article index a_t
    clicks: np.ndarray  # (N,) float64 r_t ∈ {0, 1}
    contexts: sp.csr_matrix  # (N, p') binary ψc
    pool_indptr: np.ndarray  # (N+1,) int64
    pool_indices: np.ndarray  # int32 article indices (≈ 27 per visit: the largest part of a log)
    n_articles: int
    article_names: list = field(default_factory=list)

    def __post_init__(self) -> None:
        self.timestamps = np.ascontiguousarray(self.timestamps, dtype=np.int64)
        self.displayed = np.ascontiguousarray(self.displayed, dtype=np.int64)
        self.clicks = np.ascontiguousarray(self.clicks, dtype=np.float64)
        self.pool_indptr = np.ascontiguousarray(self.pool_indptr, dtype=np.int64)
        self.pool_indices = _article_indices(self.pool_indices, self.n_articles, "pool_indices")
        self.contexts = sp.csr_matrix(self.contexts)
        n = self.timestamps.shape[0]
        for name in ("displayed", "clicks"):
            if getattr(self, name).shape != (n,):
                raise ValueError(
                    f"{name} must have length len(timestamps) = {n}, got shape {getattr(self, name).shape}"
                )
        if self.contexts.shape[0] != n:
            raise ValueError(f"contexts must have {n} rows (one per visit), got {self.contexts.shape[0]}")
        if self.pool_indptr.shape != (n + 1,):
            raise ValueError(f"pool_indptr must have length N+1 = {n + 1}, got {self.pool_indptr.shape[0]}")
        if n and (self.pool_indptr[0] != 0 or self.pool_indptr[-1] != self.pool_indices.shape[0]):
            raise ValueError("pool_indptr must start at 0 and end at len(pool_indices)")
        sizes = np.diff(self.pool_indptr)
        if np.any(sizes <= 0):
            t = int(np.flatnonzero(sizes <= 0)[0])
            raise ValueError(f"pools must not be empty: the pool of visit {t} has {int(sizes[t])} articles")
        if not np.all((self.clicks == 0) | (self.clicks == 1)):
            raise ValueError("clicks must be 0 or 1")
        if self.displayed.size and (self.displayed.min() < 0 or self.displayed.max() >= self.n_articles):
            raise ValueError(f"displayed must hold article indices in [0, {self.n_articles})")

    def __len__(self) -> int:
        return int(self.timestamps.shape[0])

    @property
    def pool_sizes(self) -> np.ndarray:
        """|A(t)| per visit."""
        return np.diff(self.pool_indptr)

    @property
    def n_features(self) -> int:
        return int(self.contexts.shape[1])

    def subset(self, rows: np.ndarray) -> ClickLog:
        """The visits `rows` (indices, in the given order) as a new log with the same vocabulary."""
        rows = np.asarray(rows, dtype=np.int64)
        sizes = self.pool_sizes[rows]
        indptr = np.zeros(rows.shape[0] + 1, dtype=np.int64)
        np.cumsum(sizes, out=indptr[1:])
        starts = self.pool_indptr[rows]
        take = np.repeat(starts - indptr[:-1], sizes) + np.arange(indptr[-1], dtype=np.int64)
        return ClickLog(
            self.timestamps[rows],
            self.displayed[rows],
            self.clicks[rows],
            self.contexts[rows],
            indptr,
            self.pool_indices[take],
            self.n_articles,
            list(self.article_names),
        )

    def slice(self, start: int, stop: int) -> ClickLog:
        """The consecutive visits [start, stop) as a new log with the same vocabulary, equal to
        ``subset(np.arange(start, stop))`` but sharing the per-event arrays and the pool entries with
        this log (views; the row offsets are rebased copies, and scipy copies the context entries of
        a slice holding less than half of them). The time-ordered splits of the protocols take a full
        day apart without copying its pools (the largest part of a log: |A(t)| ≈ 27 entries per visit)."""
        n = len(self)
        start, stop = int(start), int(stop)
        if not 0 <= start <= stop <= n:
            raise ValueError(f"slice needs 0 <= start <= stop <= {n} (the visits of the log), got [{start}, {stop})")
        ptr = self.pool_indptr
        c = self.contexts
        cb, ce = int(c.indptr[start]), int(c.indptr[stop])
        # indptr in the dtype of indices: scipy would otherwise unify them by copying the indices
        cptr = (c.indptr[start : stop + 1] - cb).astype(c.indices.dtype, copy=False)
        contexts = sp.csr_matrix((c.data[cb:ce], c.indices[cb:ce], cptr), shape=(stop - start, c.shape[1]), copy=False)
        contexts.has_sorted_indices = c.has_sorted_indices
        return ClickLog(
            self.timestamps[start:stop],
            self.displayed[start:stop],
            self.clicks[start:stop],
            contexts,
            ptr[start : stop + 1] - ptr[start],
            self.pool_indices[ptr[start] : ptr[stop]],
            self.n_articles,
            list(self.article_names),
        )

    def batches(self, size: int | None = None) -> Iterator[ClickLog]:
        """The visits as consecutive slices of at most `size` (None: the whole log, one batch), the
        event-source interface that the fit and the evaluation read (:mod:`lga_cpp.recommend.events`)."""
        n = len(self)
        if size is not None and int(size) < 1:
            raise ValueError(f"size must be >= 1, got {size}")
        if size is None or int(size) >= n:
            yield self
            return
        for a in range(0, n, int(size)):
            yield self.slice(a, min(a + int(size), n))

    def pool_mask(self) -> sp.csr_matrix:
        """The pools as a binary N×m CSR matrix (row t = indicator of A(t))."""
        data = np.ones(self.pool_indices.shape[0])
        return sp.csr_matrix((data, self.pool_indices, self.pool_indptr), shape=(len(self), self.n_articles))


def concatenate(logs: Sequence[ClickLog]) -> ClickLog:
    """Concatenate logs that share one article vocabulary (in the given order)."""
    if not logs:
        raise ValueError("logs must not be empty")
    m = max(lg.n_articles for lg in logs)
    names = max((lg.article_names for lg in logs), key=len)
    offsets = np.cumsum([0] + [lg.pool_indices.shape[0] for lg in logs])
    indptr = np.concatenate([[0]] + [lg.pool_indptr[1:] + off for lg, off in zip(logs, offsets[:-1])])
    return ClickLog(
        np.concatenate([lg.timestamps for lg in logs]),
        np.concatenate([lg.displayed for lg in logs]),
        np.concatenate([lg.clicks for lg in logs]),
        sp.vstack([lg.contexts for lg in logs], format="csr"),
        indptr,
        np.concatenate([lg.pool_indices for lg in logs]),
        m,
        list(names),
    )


def log_from_batch(batch, articles=None) -> ClickLog:
    """A ClickLog from an :class:`lga_cpp.R6BBatch` (read_r6b)."""
    names = list(articles if articles is not None else getattr(batch, "articles", []))
    m = int(max(batch.n_articles, len(names)))
    return ClickLog(
        batch.timestamps, batch.displayed, batch.clicks, batch.contexts, batch.pool_indptr, batch.pool_indices, m, names
    )


def read_log(
    paths,
    skip_malformed: bool = False,
    articles=None,
    progress: bool = False,
    batch_size: int | None = None,
    timings: dict | None = None,
) -> ClickLog:
    """Read R6B files into one ClickLog (the C++ reader of :mod:`lga_cpp.recommend.r6b`; a tqdm bar over the
    bytes read with `progress`). The malformed-line count is ``log.n_malformed``.

    batch_size: events per reader batch; None reads everything as one batch (no concatenation
    of batches afterwards: on a full day that was half of the reading time) unless `progress` asks
    for a bar, which then advances every 500,000 events. `timings` (a dict) receives ``parse_s``
    (the C++ reader) and ``assembly_s`` (the ClickLog from its batches)."""
    import time

    from .r6b import R6BBatch, R6BReader, read_batches

    t0 = time.perf_counter()

    if batch_size is None:
        batch_size = 500_000 if progress else 1 << 40
    reader = R6BReader(paths, batch_size=batch_size, skip_malformed=skip_malformed, articles=articles)
    batches = list(read_batches(reader, progress))
    t1 = time.perf_counter()
    batch = R6BBatch.concatenate(batches, reader.n_articles, reader.articles)
    log = log_from_batch(batch, reader.articles)
    log.n_malformed = int(reader.n_malformed)
    log.malformed_lines = reader.malformed_reasons  # (file, line, reason) of the first ones
    if timings is not None:
        timings["parse_s"] = t1 - t0
        timings["assembly_s"] = time.perf_counter() - t1
    return log

"""Reading Yahoo! Webscope R6B click logs ("ydata-fp-td-clicks-v2_0", paper Sec. IV).

One visit per line (fields separated by runs of white space)::

    1317513291 id-560620 0 |user 1 9 11 13 ... |id-552077 |id-555224 ... |id-565822

timestamp t, displayed article a_t, click r_t, ``|user`` and the active feature ids of the context
c_t (id k -> column k-1 of ``n_features = 136`` columns; id 1 is the constant), then the pool A(t).
The parser is C++ (``lga_cpp._core.R6BReader``): plain or gzip files, streamed batch by batch, the
GIL released while parsing. See docs/r6b.md.

Pools are returned as CSR-style arrays ``pool_indptr`` (int64) / ``pool_indices`` (int32, article
indices in file order; the dtypes :class:`~lga_cpp.recommend.log.ClickLog` holds, so it takes them
without a copy): the pool of event t is ``pool_indices[pool_indptr[t]:pool_indptr[t+1]]``
(``batch.pool(t)``); ``batch.pools_matrix()`` builds the N x n_articles indicator CSR matrix.
"""

from __future__ import annotations

import glob as _glob
import numbers
import os
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .. import _core
from ..exceptions import ParseError

__all__ = ["n_features", "R6BBatch", "R6BReader", "read_batches", "read_r6b", "expand_paths", "ParseError"]

#: Number of user feature columns of R6B (ids 1..136 -> columns 0..135; column 0 is the constant).
n_features: int = int(_core.R6B_N_FEATURES)


def expand_paths(paths: str | os.PathLike | Iterable[str | os.PathLike]) -> list[str]:
    """One path, a glob pattern (``*``, ``?``, ``[``; matches sorted by name) or a list of either."""
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out: list[str] = []
    for p in paths:
        p = os.fspath(p)
        if not os.path.exists(p) and any(ch in p for ch in "*?["):
            matches = sorted(_glob.glob(p))
            if not matches:
                raise ValueError(f"paths: the pattern {p!r} matches no file")
            out.extend(matches)
        else:
            out.append(p)
    if not out:
        raise ValueError("paths: no file given")
    return out


@dataclass
class R6BBatch:
    """A stretch of the log as flat arrays (N events).

    timestamps (int64, unix s), displayed (int64 article index a_t), clicks (uint8 r_t),
    contexts (scipy.sparse.csr_matrix N x 136 of float64 ones: c_t), pool_indptr / pool_indices
    (int64, A(t) in file order), line_numbers (int64, 1-based line in its file), file_indices
    (int32 into the reader's ``paths``), n_articles (vocabulary size when the batch was read).
    """

    timestamps: np.ndarray
    displayed: np.ndarray
    clicks: np.ndarray
    contexts: sp.csr_matrix
    pool_indptr: np.ndarray
    pool_indices: np.ndarray
    line_numbers: np.ndarray
    file_indices: np.ndarray
    n_articles: int = 0
    articles: list = field(default_factory=list, repr=False)

    def __len__(self) -> int:
        return int(self.timestamps.shape[0])

    @property
    def n_events(self) -> int:
        return len(self)

    @property
    def pool_sizes(self) -> np.ndarray:
        """|A(t)| per event."""
        return np.diff(self.pool_indptr)

    def pool(self, t: int) -> np.ndarray:
        """Article indices of the pool A(t) of event t (a view)."""
        n = len(self)
        if not -n <= t < n:
            raise IndexError(f"t must be in [{-n}, {n}), got {t}")
        t %= n
        return self.pool_indices[self.pool_indptr[t] : self.pool_indptr[t + 1]]

    def pools_matrix(self, n_articles: int | None = None) -> sp.csr_matrix:
        """N x n_articles CSR indicator of the pools (float64 ones, sorted indices)."""
        n_art = self.n_articles if n_articles is None else int(n_articles)
        m = sp.csr_matrix(
            (np.ones(self.pool_indices.shape[0]), self.pool_indices, self.pool_indptr), shape=(len(self), n_art)
        )
        m.sort_indices()
        return m

    @classmethod
    def _from_core(cls, d: dict, n_articles: int, articles: list) -> R6BBatch:
        n = d["timestamps"].shape[0]
        fi = d["feature_indices"]
        contexts = sp.csr_matrix((np.ones(fi.shape[0]), fi, d["feature_indptr"]), shape=(n, n_features), copy=False)
        contexts.has_sorted_indices = True  # the reader emits columns in increasing order
        return cls(
            d["timestamps"],
            d["displayed"],
            d["clicks"],
            contexts,
            d["pool_indptr"],
            d["pool_indices"],
            d["line_numbers"],
            d["file_indices"],
            n_articles,
            articles,
        )

    @classmethod
    def concatenate(cls, batches: Sequence[R6BBatch], n_articles: int, articles: list) -> R6BBatch:
        if not batches:
            e64, e32 = np.zeros(0, np.int64), np.zeros(0, np.int32)
            return cls(
                e64,
                e64,
                np.zeros(0, np.uint8),
                sp.csr_matrix((0, n_features)),
                np.zeros(1, np.int64),
                e64,
                e64,
                e32,
                n_articles,
                articles,
            )
        if len(batches) == 1:
            b = batches[0]
            b.n_articles, b.articles = n_articles, articles
            return b
        offs = np.cumsum([0] + [b.pool_indices.shape[0] for b in batches])
        pool_indptr = np.concatenate(
            [batches[0].pool_indptr[:1]] + [b.pool_indptr[1:] + np.int64(o) for b, o in zip(batches, offs[:-1])]
        )
        return cls(
            np.concatenate([b.timestamps for b in batches]),
            np.concatenate([b.displayed for b in batches]),
            np.concatenate([b.clicks for b in batches]),
            sp.vstack([b.contexts for b in batches], format="csr"),
            pool_indptr.astype(np.int64, copy=False),
            np.concatenate([b.pool_indices for b in batches]),
            np.concatenate([b.line_numbers for b in batches]),
            np.concatenate([b.file_indices for b in batches]),
            n_articles,
            articles,
        )


def _check_size(value, name: str, minimum: int) -> int:
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    if value >= 2**63:
        raise ValueError(f"{name} must be < 2**63, got {value}")
    return int(value)


class R6BReader:
    """Iterate over an R6B log batch by batch (never the whole file in memory).

    Parameters
    ----------
    paths : a path, a glob pattern, or a list of them; plain or gzip (detected by content).
    batch_size : events per batch.
    skip_malformed : False (default) raises :class:`lga_cpp.ParseError` (with ``.file`` and
        ``.line``) at the first malformed line; True skips such lines, counting them in
        ``n_malformed`` and keeping the first ``max_reported`` in ``malformed_lines``.
    articles : fixed article vocabulary (list of ``"id-NNNNNN"``; index = column) so that shards
        agree; an article outside it is a malformed line unless ``extend_articles=True``.
        None: indices by first appearance.
    buffer_bytes, max_line_bytes : read-buffer size (>= 4096) and the longest line accepted (>= 64);
        a longer line is malformed.

    Attributes: ``articles`` (id strings, index = article index, grows while reading without a
    fixed vocabulary), ``n_articles``, ``n_events``, ``n_lines``, ``n_malformed``,
    ``malformed_lines`` (list of (file, line)), ``malformed_reasons`` (list of (file, line, what)),
    ``paths``.
    """

    def __init__(
        self,
        paths,
        batch_size: int = 100_000,
        skip_malformed: bool = False,
        articles=None,
        *,
        extend_articles: bool = False,
        max_reported: int = 10,
        buffer_bytes: int = 1 << 22,
        max_line_bytes: int = 1 << 20,
    ) -> None:
        # sizes the core takes as 64-bit unsigned: checked here (else a bare pybind11 TypeError)
        batch_size = _check_size(batch_size, "batch_size", 1)
        max_reported = _check_size(max_reported, "max_reported", 0)
        buffer_bytes = _check_size(buffer_bytes, "buffer_bytes", 4096)
        max_line_bytes = _check_size(max_line_bytes, "max_line_bytes", 64)
        self.paths = expand_paths(paths)
        self.batch_size = int(batch_size)
        self.skip_malformed = bool(skip_malformed)
        self._fixed = None if articles is None else [str(a) for a in articles]
        if self._fixed is not None and not self._fixed:
            raise ValueError("articles must name at least one article (a fixed vocabulary), or be None")
        self._core = _core.R6BReader(
            self.paths,
            batch_size=self.batch_size,
            skip_malformed=self.skip_malformed,
            max_reported=int(max_reported),
            articles=self._fixed or [],
            extend_articles=bool(extend_articles),
            buffer_bytes=int(buffer_bytes),
            max_line_bytes=int(max_line_bytes),
        )
        self._articles: list[str] = list(self._fixed or [])

    def __iter__(self) -> Iterator[R6BBatch]:
        return self

    def __next__(self) -> R6BBatch:
        d = self._core.next_batch()
        if d is None:
            raise StopIteration
        return R6BBatch._from_core(d, self.n_articles, self.articles)

    @property
    def articles(self) -> list[str]:
        if len(self._articles) != self._core.n_articles:
            self._articles = self._core.article_names()
        return self._articles

    @property
    def n_articles(self) -> int:
        return int(self._core.n_articles)

    def article_index(self, token: str) -> int:
        """Index of ``"id-NNNNNN"``, or -1 if not (yet) seen."""
        return int(self._core.article_index(token))

    @property
    def n_events(self) -> int:
        return int(self._core.events_read)

    @property
    def n_lines(self) -> int:
        return int(self._core.lines_read)

    @property
    def n_malformed(self) -> int:
        return int(self._core.malformed_count)

    @property
    def malformed_lines(self) -> list[tuple[str, int]]:
        return [(f, int(ln)) for f, ln, _ in self._core.malformed_lines]

    @property
    def malformed_reasons(self) -> list[tuple[str, int, str]]:
        return [(f, int(ln), w) for f, ln, w in self._core.malformed_lines]

    @property
    def bytes_read(self) -> int:
        return int(self._core.bytes_read)

    @property
    def total_bytes(self) -> int:
        return int(self._core.total_bytes)

    def __repr__(self) -> str:
        return (
            f"R6BReader({len(self.paths)} file(s), n_events={self.n_events}, n_articles={self.n_articles}, "
            f"n_malformed={self.n_malformed})"
        )


def read_batches(reader: R6BReader, progress: bool = False) -> Iterator[R6BBatch]:
    """The batches of `reader`, with a tqdm bar over the bytes read when `progress` asks for one."""
    if not progress:
        yield from reader
        return
    from tqdm.auto import tqdm

    with tqdm(total=reader.total_bytes, unit="B", unit_scale=True, desc="reading", leave=False) as bar:
        for b in reader:
            bar.update(reader.bytes_read - bar.n)
            yield b


def read_r6b(
    paths, batch_size: int = 1_000_000, skip_malformed: bool = False, articles=None, **kwargs
) -> tuple[R6BBatch, list[str]]:
    """Read a whole log into one batch; returns ``(batch, articles)``. The reader's malformed-line
    report is attached to the batch as ``batch.reader`` (``n_malformed``, ``malformed_lines``)."""
    reader = R6BReader(paths, batch_size=batch_size, skip_malformed=skip_malformed, articles=articles, **kwargs)
    batches = list(reader)
    out = R6BBatch.concatenate(batches, reader.n_articles, reader.articles)
    out.reader = reader
    return out, reader.articles

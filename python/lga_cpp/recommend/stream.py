"""R6B files read pass by pass: the event source of ``lga recommend --data`` that never holds all
events at once (docs/recommend.md, "Memory: the events are read pass by pass").

:class:`LogStream` reads the files once to learn what the fit needs before it sees a model (the
number of events, the article vocabulary, the :class:`~lga_cpp.recommend.events.LogSummary`), then
serves every later pass with the vocabulary fixed, so that article indices agree between passes.
:meth:`LogStream.part` is a stretch [start, stop) of the events (a protocol's fit or evaluation
part), with the interface of a :class:`~lga_cpp.recommend.log.ClickLog` that the fit and the
evaluation read: ``len``, ``n_features``, ``n_articles``, ``article_names``, ``batches(size)``.
One batch of the reader (``batch_size`` visits, ≈ 0.65 KB each) is held at a time.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from .events import LogSummary
from .log import ClickLog, log_from_batch
from .r6b import R6BReader, expand_paths, read_batches

#: Visits per reader batch of a pass (≈ 160 MB of events for R6B).
BATCH_SIZE = 250_000


class LogStream:
    """The events of R6B files, read again on every pass (plain or gzip; see :class:`R6BReader`).

    Construction reads the files once (``summary``, ``articles``, ``n_malformed``,
    ``malformed_lines``); a later pass that finds a different number of events (the files changed)
    raises ``RuntimeError``."""

    def __init__(self, paths, batch_size: int = BATCH_SIZE, skip_malformed: bool = False, progress: bool = False):
        self.paths = expand_paths(paths)
        if isinstance(batch_size, bool) or not isinstance(batch_size, (int, np.integer)) or batch_size < 1:
            raise ValueError(f"batch_size must be an integer >= 1, got {batch_size!r}")
        self.batch_size = int(batch_size)
        self.skip_malformed = bool(skip_malformed)
        reader = R6BReader(self.paths, batch_size=self.batch_size, skip_malformed=self.skip_malformed)
        summary = None
        for b in read_batches(reader, progress):
            log = log_from_batch(b, reader.articles)
            summary = LogSummary(log.n_features) if summary is None else summary
            summary.add(log)
        if summary is None or summary.n_events == 0:
            raise ValueError(f"no events in {', '.join(self.paths)}")
        self.articles = list(reader.articles)
        self.summary = summary.cover_articles(len(self.articles))
        self.n_malformed = int(reader.n_malformed)
        self.malformed_lines = reader.malformed_reasons

    def __len__(self) -> int:
        return int(self.summary.n_events)

    @property
    def n_features(self) -> int:
        return int(self.summary.n_features)

    @property
    def n_articles(self) -> int:
        return len(self.articles)

    @property
    def article_names(self) -> list[str]:
        return list(self.articles)

    def part(self, start: int, stop: int) -> LogPart:
        """The visits [start, stop) in file order."""
        return LogPart(self, start, stop)

    def batches(self, size: int | None = None) -> Iterator[ClickLog]:
        return self.part(0, len(self)).batches(size)

    def _read(self) -> Iterator[ClickLog]:
        """Every event in file order, one reader batch at a time, in the vocabulary of the first pass."""
        reader = R6BReader(
            self.paths, batch_size=self.batch_size, skip_malformed=self.skip_malformed, articles=self.articles
        )
        seen = 0
        for b in reader:
            seen += len(b)
            yield log_from_batch(b, self.articles)
        if seen != len(self):
            raise RuntimeError(
                f"{', '.join(self.paths)}: a pass read {seen} events, the first one {len(self)} (did the files change?)"
            )


class LogPart:
    """Visits [start, stop) of a :class:`LogStream` (the event-source interface of a ClickLog)."""

    def __init__(self, stream: LogStream, start: int, stop: int):
        start, stop = int(start), int(stop)
        if not 0 <= start <= stop <= len(stream):
            raise ValueError(
                f"a part needs 0 <= start <= stop <= {len(stream)} (the visits of the log), got [{start}, {stop})"
            )
        self.stream, self.start, self.stop = stream, start, stop

    def __len__(self) -> int:
        return self.stop - self.start

    @property
    def n_features(self) -> int:
        return self.stream.n_features

    @property
    def n_articles(self) -> int:
        return self.stream.n_articles

    @property
    def article_names(self) -> list[str]:
        return self.stream.article_names

    @property
    def binary(self) -> bool:
        """Every context entry of the stream is 1 (R6B files: always)."""
        return bool(self.stream.summary.binary)

    def active_columns(self, constant_feature: int = 0) -> np.ndarray | None:
        """The context columns active in this part (with the constant feature), from the stream's
        first active visit per column when the part starts at the stream's first visit (the fit parts
        of both protocols); None otherwise (a pass over the part decides it)."""
        if self.start != 0:
            return None
        inside = (self.stream.summary.column_first >= 0) & (self.stream.summary.column_first < self.stop)
        inside[constant_feature] = True
        return np.flatnonzero(inside)

    def batches(self, size: int | None = None) -> Iterator[ClickLog]:
        """The part's visits, reader batch by reader batch (each cut to the part, then into slices of
        at most `size` visits)."""
        if size is not None and int(size) < 1:
            raise ValueError(f"size must be >= 1, got {size}")
        if self.start == self.stop:
            return
        at = 0
        for b in self.stream._read():
            a, z = at, at + len(b)
            at = z
            if z <= self.start:
                continue
            if a >= self.stop:
                break
            lo, hi = max(self.start, a) - a, min(self.stop, z) - a
            yield from (b if (lo, hi) == (0, len(b)) else b.slice(lo, hi)).batches(size)

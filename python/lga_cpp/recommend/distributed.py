"""Dask scale-out of the regression fits (docs/design/lga_batch.md §4): the sufficient statistics of
shards add up exactly, so workers accumulate the C++ statistics of their shard (a file, or a slice
of an in-memory log), the statistics are merged in a binary tree on the cluster, and the client
solves. Three ways to run:

- ``scheduler="tcp://host:8786"``: connect to a running ``dask scheduler`` (workers started by you);
- ``workers=N``: start a ``LocalCluster`` of N single-threaded worker processes for this run;
- neither: in-process (no Dask at all; the same code path as a single shard).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence

import numpy as np

from . import _regression as reg
from .log import ClickLog
from .methods import accumulated_kinds, active_columns, select_columns, statistics_kinds


@contextlib.contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None) -> Iterator[object]:
    """A dask.distributed Client for `scheduler` (an address) or a LocalCluster of `workers`
    processes, closed on exit; ``None`` when neither is given (run in-process)."""
    if scheduler and workers:
        raise ValueError("give either scheduler (an address) or workers (a LocalCluster size), not both")
    if not scheduler and not workers:
        yield None
        return
    from dask.distributed import Client, LocalCluster

    if scheduler:
        client = Client(scheduler, timeout="30s")
        try:
            yield client
        finally:
            client.close()
        return
    if int(workers) < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    cluster = LocalCluster(
        n_workers=int(workers), threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    )
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def _file_statistics(path: str, kind: str, articles: Sequence[str], batch_size: int, columns=None):
    """Worker task: read one R6B file (fixed article vocabulary) and accumulate its statistics
    (of the context columns `columns` only, if given)."""
    from .r6b import R6BReader

    reader = R6BReader(path, batch_size=batch_size, articles=list(articles))
    total = None
    for b in reader:
        X = b.contexts if columns is None else b.contexts[:, columns].tocsr()
        s = reg.statistics(kind, X, b.displayed, b.clicks, len(articles))
        total = s if total is None else reg.merge(total, s)
    if total is None:
        raise ValueError(f"{path}: no events")
    return total


def _shard_statistics(contexts, displayed, clicks, kind: str, n_articles: int):
    return reg.statistics(kind, contexts, displayed, clicks, n_articles)


def _tree_reduce(client, futures: list[object]):
    """Merge statistics pairwise on the cluster (depth log2 k); returns the merged future."""
    while len(futures) > 1:
        nxt = [client.submit(reg.merge, futures[i], futures[i + 1], pure=False) for i in range(0, len(futures) - 1, 2)]
        if len(futures) % 2:
            nxt.append(futures[-1])
        futures = nxt
    return futures[0]


def statistics_from_files(
    paths: Sequence[str],
    articles: Sequence[str],
    kind: str = "quadratic",
    client=None,
    batch_size: int = 200_000,
    columns=None,
):
    """Statistics of the `kind` regression over R6B files, one task per file on `client` (or
    in-process when client is None), tree-merged. `articles` fixes the vocabulary so that every
    shard uses the same article indices; `columns` (sorted context column indices, e.g. the active
    ones) restricts ψc."""
    paths = [str(p) for p in paths]
    if not paths:
        raise ValueError("paths must name at least one file")
    articles = list(articles)
    if not articles:
        raise ValueError("articles must be the (non-empty) article vocabulary shared by the shards")
    if columns is not None:
        columns = np.asarray(columns, dtype=np.int64)
    if client is None:
        stats = [_file_statistics(p, kind, articles, batch_size, columns) for p in paths]
        total = stats[0]
        for s in stats[1:]:
            total = reg.merge(total, s)
        return total
    futures = [client.submit(_file_statistics, p, kind, articles, batch_size, columns, pure=False) for p in paths]
    return _tree_reduce(client, futures).result()


def statistics_from_log(log: ClickLog, kind: str = "quadratic", n_shards: int = 1, client=None, contexts=None):
    """Statistics of an in-memory log split into `n_shards` consecutive shards (scattered to the
    workers of `client`, or in-process). `contexts` overrides the log's ψc (e.g. PCA-reduced)."""
    n_shards = int(n_shards)
    if n_shards < 1:
        raise ValueError(f"n_shards must be >= 1, got {n_shards}")
    X = log.contexts if contexts is None else contexts
    bounds = np.linspace(0, len(log), n_shards + 1).astype(np.int64)
    ranges = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:]) if b > a]

    def part(a: int, b: int):  # the whole log is not copied; a row slice of a CSR matrix is
        if a == 0 and b == len(log):
            return X, log.displayed, log.clicks
        return X[a:b], log.displayed[a:b], log.clicks[a:b]

    if client is None:  # one shard's contexts at a time
        total = None
        for a, b in ranges:
            s = _shard_statistics(*part(a, b), kind, log.n_articles)
            total = s if total is None else reg.merge(total, s)
        return total
    parts = [part(a, b) for a, b in ranges]
    futures = []
    for c, d, r in parts:
        fut = client.scatter([c, d, r])
        futures.append(client.submit(_shard_statistics, *fut, kind, log.n_articles, pure=False))
    return _tree_reduce(client, futures).result()


def methods_statistics(log: ClickLog, methods, n_shards: int = 1, client=None, constant_feature: int = 0):
    """(columns, statistics) for ``RecommenderMethods(methods=...).fit(log, statistics=statistics,
    active_columns=columns)``: the active context columns of `log` and, on them, the statistics of
    every regression `methods` fit (:func:`~lga_cpp.recommend.methods.statistics_kinds`; those of
    :func:`~lga_cpp.recommend.methods.accumulated_kinds`: the bilinear statistics of binary contexts
    are read off the quadratic ones at the fit), each accumulated in `n_shards` shards (on `client`, or in-process). statistics is None when no method
    needs any."""
    cols = active_columns(log.contexts, constant_feature)
    kinds = statistics_kinds(methods)
    if not kinds:
        return cols, None
    X = select_columns(log.contexts, cols)
    X.sort_indices()  # in place: the accumulation would otherwise copy X to sort it, once per kind
    return cols, {
        kind: statistics_from_log(log, kind, n_shards, client, contexts=X) for kind in accumulated_kinds(kinds, X)
    }


def split_r6b_file(path: str, n_shards: int, out_dir: str) -> list[str]:
    """Split an R6B text file into `n_shards` consecutive files of (almost) equal line counts in
    `out_dir` (a sharded dataset like the 15 daily files). Returns their paths."""
    import os

    from .r6b import expand_paths

    (path,) = expand_paths(path)
    n_shards = int(n_shards)
    if n_shards < 1:
        raise ValueError(f"n_shards must be >= 1, got {n_shards}")
    import gzip

    with open(path, "rb") as f:
        magic = f.read(2)
    opener = gzip.open if magic == b"\x1f\x8b" else open
    with opener(path, "rt") as f:
        lines = f.readlines()
    bounds = np.linspace(0, len(lines), n_shards + 1).astype(np.int64)
    os.makedirs(out_dir, exist_ok=True)
    out = []
    base = os.path.basename(path).replace(".gz", "")
    for k, (a, b) in enumerate(zip(bounds[:-1], bounds[1:])):
        p = os.path.join(out_dir, f"{base}.shard{k:03d}")
        with open(p, "w") as f:
            f.writelines(lines[a:b])
        out.append(p)
    return out

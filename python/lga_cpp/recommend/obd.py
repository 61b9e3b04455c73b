"""The Open Bandit Dataset (OBD, ZOZOTOWN fashion e-commerce; docs/design/recommender.md §7) read into a
:class:`~lga_cpp.recommend.log.ClickLog`.

OBD's ``{behavior_policy}/{campaign}/{campaign}.csv`` (e.g. ``random/all/all.csv``) has the header

    ,timestamp,item_id,position,click,propensity_score,user_feature_0,...,user_feature_3,
    user-item_affinity_0,...,user-item_affinity_{K-1}

(the first, unnamed column is the row index) and one row per (impression, position): the item shown
there and whether it was clicked. Beside it ``item_context.csv`` (``,item_id,item_feature_0..3``) lists
the K items. The "random" campaign draws the item uniformly, which is the uniform logging the replay
nCTR needs (docs/design/recommender.md §4).

The click log: one event per row; the article is ``item_id`` (named ``item-<id>``), the click is
``click``, the pool is every item (K, from ``item_context.csv`` when it is there, else the affinity
columns). The binary context ψc is, in this column order:
  * column 0, the constant feature;
  * one column per distinct value of each of the four hashed user features (one-hot; the values
    sorted per feature, so a file always gives the same columns);
  * ``position="feature"`` (default): one column per position 1, 2, 3 (one-hot);
    ``position=1|2|3``: only the rows of that position are read, no position columns;
  * ``affinity="binarise"`` (default): one column per item, 1 where the user–item affinity is > 0;
    ``affinity="none"``: left out.
Timestamps (``2019-11-24 00:00:00.007365+00:00``) become unix seconds. A malformed row raises
:class:`lga_cpp.ParseError` with the file and its line number (``skip_malformed``: skip and count it).
"""

from __future__ import annotations

import csv
import gzip
import io
import os
from datetime import datetime

import numpy as np
import scipy.sparse as sp

from ..exceptions import ParseError
from .log import ClickLog

__all__ = ["OBD_COLUMNS", "is_obd_file", "read_obd"]

OBD_COLUMNS = ("", "timestamp", "item_id", "position", "click", "propensity_score")
_USER = tuple(f"user_feature_{k}" for k in range(4))
_AFFINITY = "user-item_affinity_"
AFFINITY_MODES = ("binarise", "none")


def _open(path: str):
    if path.endswith(".gz"):
        return io.TextIOWrapper(gzip.open(path, "rb"), encoding="utf-8", newline="")
    return open(path, encoding="utf-8", newline="")


def is_obd_file(path) -> bool:
    """True if the first line of `path` is an OBD header (``,timestamp,item_id,position,click,...``)."""
    try:
        with _open(os.fspath(path)) as f:
            head = f.readline()
    except (OSError, UnicodeDecodeError, EOFError):
        return False
    return tuple(next(csv.reader([head]), [])[: len(OBD_COLUMNS)]) == OBD_COLUMNS


def _n_items_from_context(path: str) -> int | None:
    """K from the ``item_context.csv`` next to `path` (None if there is none)."""
    ctx = os.path.join(os.path.dirname(os.path.abspath(path)), "item_context.csv")
    if not os.path.exists(ctx):
        return None
    with open(ctx, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    if not rows or len(rows[0]) < 2 or rows[0][1] != "item_id":
        raise ParseError(f"{ctx}:1: item_context.csv must have the header ',item_id,item_feature_0,...'", ctx, 1)
    ids = []
    for k, row in enumerate(rows[1:], start=2):
        try:
            ids.append(int(row[1]))
        except (IndexError, ValueError):
            raise ParseError(f"{ctx}:{k}: item_id must be an integer, got {row[1:2]}", ctx, k) from None
    if sorted(ids) != list(range(len(ids))):
        raise ParseError(f"{ctx}: item_id must be 0..K-1, each once", ctx, 0)
    return len(ids)


def _timestamp(text: str) -> int:
    return int(datetime.fromisoformat(text.strip()).timestamp())


def read_obd(
    paths, affinity: str = "binarise", position="feature", skip_malformed: bool = False, n_items: int | None = None
) -> ClickLog:
    """Read OBD CSV files (plain or .gz, one layout) into one ClickLog (see the module doc).

    n_items: K (default: from ``item_context.csv`` beside the first file, else the affinity columns).
    The malformed-row count is ``log.n_malformed``."""
    paths = [os.fspath(p) for p in ([paths] if isinstance(paths, (str, os.PathLike)) else paths)]
    if not paths:
        raise ValueError("paths must name at least one OBD CSV file")
    if affinity not in AFFINITY_MODES:
        raise ValueError(f"affinity must be one of {AFFINITY_MODES}, got {affinity!r}")
    if position != "feature" and position not in (1, 2, 3):
        raise ValueError(f"position must be 'feature' or 1, 2, 3, got {position!r}")
    ts, item, pos, click, users, aff_rows, aff_cols = [], [], [], [], [], [], []
    header_affinity = None
    n_malformed = 0
    for path in paths:
        if not os.path.exists(path):
            raise FileNotFoundError(f"paths: no such OBD file {path!r}")
        with _open(path) as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None or tuple(header[: len(OBD_COLUMNS)]) != OBD_COLUMNS:
                raise ParseError(
                    f"{path}:1: not an OBD header (expected ',timestamp,item_id,position,click,propensity_score,"
                    f"user_feature_0..3,user-item_affinity_0..), got {','.join((header or [])[:6])!r}",
                    path,
                    1,
                )
            if tuple(header[6:10]) != _USER:
                raise ParseError(f"{path}:1: columns 7-10 must be {','.join(_USER)}, got {header[6:10]}", path, 1)
            aff = header[10:]
            if any(c != f"{_AFFINITY}{k}" for k, c in enumerate(aff)):
                raise ParseError(f"{path}:1: columns 11.. must be {_AFFINITY}0, {_AFFINITY}1, ...", path, 1)
            if header_affinity is None:
                header_affinity = len(aff)
            elif header_affinity != len(aff):
                raise ParseError(
                    f"{path}:1: {len(aff)} affinity columns, the first file has {header_affinity}", path, 1
                )
            width = len(header)
            for line, row in enumerate(reader, start=2):
                try:
                    if len(row) != width:
                        raise ValueError(f"{len(row)} fields, the header has {width}")
                    t = _timestamp(row[1])
                    a, p, c = int(row[2]), int(row[3]), int(row[4])
                    if a < 0:
                        raise ValueError(f"item_id must be >= 0, got {a}")
                    if p not in (1, 2, 3):
                        raise ValueError(f"position must be 1, 2 or 3, got {p}")
                    if c not in (0, 1):
                        raise ValueError(f"click must be 0 or 1, got {c}")
                    u = tuple(row[6:10])
                    if any(not v for v in u):
                        raise ValueError("a user feature is empty")
                    hot = [k for k, v in enumerate(row[10:]) if float(v) > 0] if affinity == "binarise" else []
                except ValueError as e:
                    if skip_malformed:
                        n_malformed += 1
                        continue
                    raise ParseError(f"{path}:{line}: {e}", path, line) from None
                if position != "feature" and p != position:
                    continue
                k = len(ts)
                ts.append(t)
                item.append(a)
                pos.append(p)
                click.append(c)
                users.append(u)
                aff_rows.extend([k] * len(hot))
                aff_cols.extend(hot)
    K = n_items or _n_items_from_context(paths[0]) or header_affinity or 0
    if item and max(item) >= K:
        raise ValueError(f"item_id {max(item)} is outside the {K} items (item_context.csv / the affinity columns)")
    if K < 1:
        raise ValueError("no items: give n_items, an item_context.csv or affinity columns")
    n = len(ts)
    # the context columns: constant, one-hot user features, positions, binarised affinities
    blocks = [sp.csr_matrix(np.ones((n, 1)))]
    names = ["constant"]
    for k in range(4):
        values = sorted({u[k] for u in users})
        index = {v: j for j, v in enumerate(values)}
        codes = np.array([index[u[k]] for u in users], dtype=np.int64)
        blocks.append(sp.csr_matrix((np.ones(n), (np.arange(n), codes)), shape=(n, len(values))))
        names += [f"user_feature_{k}={v}" for v in values]
    if position == "feature":
        blocks.append(sp.csr_matrix((np.ones(n), (np.arange(n), np.asarray(pos) - 1)), shape=(n, 3)))
        names += [f"position={p}" for p in (1, 2, 3)]
    if affinity == "binarise":
        width = header_affinity or 0
        blocks.append(sp.csr_matrix((np.ones(len(aff_rows)), (aff_rows, aff_cols)), shape=(n, width)))
        names += [f"affinity_{j}>0" for j in range(width)]
    X = sp.hstack(blocks, format="csr")
    X.sort_indices()
    order = np.argsort(np.asarray(ts, dtype=np.int64), kind="stable")  # time-ordered, as R6B
    log = ClickLog(
        np.asarray(ts, dtype=np.int64),
        np.asarray(item, dtype=np.int64),
        np.asarray(click, dtype=np.float64),
        X,
        np.arange(0, n * K + 1, K, dtype=np.int64),
        np.tile(np.arange(K, dtype=np.int64), n),
        K,
        [f"item-{j}" for j in range(K)],
    )
    if not np.all(order == np.arange(n)):
        log = log.subset(order)
    log.n_malformed = n_malformed
    log.feature_names = names
    return log

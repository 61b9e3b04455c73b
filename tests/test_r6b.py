"""The R6B reader seen from Python: round trip against the simulator, plain == gzip, tokenisation,
every malformed-line kind, skip mode, truncated gzip, fixed vocabulary, and a property-based fuzz."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lga_cpp
from lga_cpp import ParseError, R6BReader, n_features, read_r6b
from lga_cpp.recommend.simulator import generate_events, simulate_r6b

GOOD = (
    "1317513291 id-560620 0 |user 1 9 11 13 |id-552077 |id-560620 |id-555224\n"
    "1317513292  id-552077\t1 |user  1\t\t136 |id-552077   |id-560620\r\n"
)


def write(tmp_path, name, text, gz=False):
    p = tmp_path / name
    if gz:
        with gzip.open(p, "wt") as f:
            f.write(text)
    else:
        p.write_text(text)
    return str(p)


@pytest.fixture(scope="module")
def sim(tmp_path_factory):
    d = tmp_path_factory.mktemp("sim")
    plain, gz = str(d / "day.txt"), str(d / "day.txt.gz")
    truth = simulate_r6b(plain, n_events=30_000, seed=7)
    with open(plain, "rb") as f, gzip.open(gz, "wb", compresslevel=1) as g:
        g.write(f.read())
    return truth, plain, gz


def test_round_trip_equals_simulator_arrays(sim):
    truth, plain, _ = sim
    batch, articles = read_r6b(plain, articles=truth.articles)
    assert articles == truth.articles
    ev = list(generate_events(truth, 30_000))

    def cat(k):
        return np.concatenate([e[k] for e in ev])

    np.testing.assert_array_equal(batch.timestamps, cat("timestamps"))
    np.testing.assert_array_equal(batch.displayed, cat("displayed"))
    np.testing.assert_array_equal(batch.clicks, cat("clicks"))
    X = sp.vstack(
        [
            sp.csr_matrix(
                (np.ones(e["feature_indices"].size), e["feature_indices"], e["feature_indptr"]),
                shape=(e["timestamps"].size, n_features),
            )
            for e in ev
        ],
        format="csr",
    )
    assert batch.contexts.shape == (30_000, n_features) and batch.contexts.dtype == np.float64
    np.testing.assert_array_equal(batch.contexts.indptr, X.indptr)
    np.testing.assert_array_equal(batch.contexts.indices, X.indices)
    sizes = np.concatenate([np.diff(e["pool_indptr"]) for e in ev])
    np.testing.assert_array_equal(batch.pool_sizes, sizes)
    np.testing.assert_array_equal(batch.pool_indices, cat("pool_indices"))
    np.testing.assert_array_equal(batch.line_numbers, np.arange(1, 30_001))


def test_first_appearance_mapping_and_names(sim):
    truth, plain, _ = sim
    batch, articles = read_r6b(plain)
    assert sorted(articles) == sorted(truth.articles)
    # the same events, whatever the numbering
    names = np.array(articles)[batch.displayed]
    ref, _ = read_r6b(plain, articles=truth.articles)
    np.testing.assert_array_equal(names, np.array(truth.articles)[ref.displayed])
    first = np.array(articles)[batch.displayed[0]]
    assert articles[0] == first  # the first line's displayed article gets index 0


def test_plain_equals_gzip_and_batches_concatenate(sim):
    _, plain, gz = sim
    a, arts_a = read_r6b(plain)
    b, arts_b = read_r6b(gz)
    assert arts_a == arts_b
    for f in ("timestamps", "displayed", "clicks", "pool_indptr", "pool_indices", "line_numbers"):
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
    assert (a.contexts != b.contexts).nnz == 0
    r = R6BReader(gz, batch_size=4_321)
    parts = list(r)
    assert [len(p) for p in parts[:-1]] == [4_321] * (len(parts) - 1)
    assert r.n_events == 30_000 and r.n_malformed == 0
    np.testing.assert_array_equal(np.concatenate([p.timestamps for p in parts]), a.timestamps)
    t = 12_345
    k, off = divmod(t, 4_321)
    np.testing.assert_array_equal(parts[k].pool(off), a.pool(t))
    np.testing.assert_array_equal(a.pools_matrix()[t].indices, np.sort(a.pool(t)))


def test_tokenises_runs_of_white_space(tmp_path):
    batch, articles = read_r6b(write(tmp_path, "ws.txt", GOOD))
    assert articles == ["id-560620", "id-552077", "id-555224"]
    np.testing.assert_array_equal(batch.timestamps, [1317513291, 1317513292])
    np.testing.assert_array_equal(batch.displayed, [0, 1])
    np.testing.assert_array_equal(batch.clicks, [0, 1])
    np.testing.assert_array_equal(batch.contexts.toarray().nonzero()[1], [0, 8, 10, 12, 0, 135])
    np.testing.assert_array_equal(batch.pool(1), [1, 0])


def test_list_and_glob_of_files(tmp_path):
    a = write(tmp_path, "d1.txt", GOOD)
    write(tmp_path, "d2.txt.gz", GOOD, gz=True)
    batch, _ = read_r6b(str(tmp_path / "d*.txt*"))
    assert len(batch) == 4
    np.testing.assert_array_equal(batch.file_indices, [0, 0, 1, 1])
    np.testing.assert_array_equal(batch.line_numbers, [1, 2, 1, 2])
    assert len(read_r6b([a, a])[0]) == 4
    with pytest.raises(ValueError, match="matches no file"):
        R6BReader(str(tmp_path / "nothing*.gz"))
    with pytest.raises(ValueError, match="no such file"):
        R6BReader(str(tmp_path / "missing.txt"))
    with pytest.raises(ValueError, match="batch_size must be >= 1, got 0"):
        R6BReader(a, batch_size=0)


MALFORMED = [
    ("", "empty line"),
    ("1317513291 id-1 0", "wrong field count"),
    ("1317513291 id-1 0 |user 1 2", "no pool"),
    ("13175x3291 id-1 0 |user 1 |id-1", "timestamp '13175x3291'"),
    ("1317513291 id-x 0 |user 1 |id-1", "displayed article 'id-x'"),
    ("1317513291 id-1 2 |user 1 |id-1", "click '2' is not 0 or 1"),
    ("1317513291 id-1 0 |usr 1 |id-1", "expected '|user'"),
    ("1317513291 id-1 0 |user 1 a |id-1", "feature id 'a' is not an integer"),
    ("1317513291 id-1 0 |user 1 137 |id-1", r"feature id 137 outside 1\.\.136"),
    ("1317513291 id-1 0 |user 1 |id-1 |xyz", "unknown token '|xyz'"),
    ("1317513291 id-1 0 |user 1 |id-2", "displayed article id-1 is not in its pool"),
]


@pytest.mark.parametrize("line,what", MALFORMED)
def test_each_malformed_kind_raises_with_file_and_line(tmp_path, line, what):
    p = write(tmp_path, "bad.txt", "1 id-1 0 |user 1 |id-1\n" * 2 + line + "\n")
    with pytest.raises(ParseError, match=what) as exc:
        read_r6b(p)
    assert exc.value.file == p and exc.value.line == 3
    assert isinstance(exc.value, ValueError) and str(exc.value).startswith(f"{p}:3:")


def test_skip_mode_counts_and_reports_first_lines(tmp_path):
    lines = []
    for i in range(1, 61):
        lines.append(f"{i} id-1 {'x' if i % 4 == 0 else 0} |user 1 |id-1")
    p = write(tmp_path, "skip.txt", "\n".join(lines) + "\n")
    batch, _ = read_r6b(p, skip_malformed=True, batch_size=7)
    r = batch.reader
    assert r.n_malformed == 15 and len(batch) == 45
    assert r.malformed_lines == [(p, 4 * k) for k in range(1, 11)]
    assert all("click 'x'" in w for _, _, w in r.malformed_reasons)
    assert not np.any(batch.line_numbers % 4 == 0)


def test_truncated_gzip_raises(tmp_path, sim):
    _, _, gz = sim
    with open(gz, "rb") as f:
        data = f.read()
    cut = tmp_path / "cut.gz"
    cut.write_bytes(data[: len(data) // 3])
    with pytest.raises(ParseError, match="truncated gzip") as exc:
        read_r6b(str(cut))
    assert exc.value.file == str(cut) and exc.value.line > 1
    batch, _ = read_r6b(str(cut), skip_malformed=True)
    assert batch.reader.n_malformed == 1 and 0 < len(batch) < 30_000


def test_fixed_vocabulary(tmp_path):
    p = write(tmp_path, "v.txt", GOOD)
    batch, arts = read_r6b(p, articles=["id-555224", "id-552077", "id-560620"])
    assert arts == ["id-555224", "id-552077", "id-560620"]
    np.testing.assert_array_equal(batch.displayed, [2, 1])
    assert batch.pools_matrix().shape == (2, 3)
    with pytest.raises(ParseError, match="id-555224 is not in the fixed vocabulary"):
        read_r6b(p, articles=["id-552077", "id-560620"])
    _, arts = read_r6b(p, articles=["id-552077", "id-560620"], extend_articles=True)
    assert arts == ["id-552077", "id-560620", "id-555224"]
    with pytest.raises(ValueError, match=r"articles\[1\] must be an article id"):
        R6BReader(p, articles=["id-1", "x"])


def test_exports():
    assert lga_cpp.n_features == 136
    for name in ("R6BReader", "read_r6b", "R6BBatch", "n_features", "simulate_r6b", "SimulatorTruth"):
        assert name in lga_cpp.__all__


VALID = "1317513291 id-560620 0 |user 1 9 11 13 |id-552077 |id-560620 |id-555224\n"


def _read_bytes(tmp_path, data: bytes, name: str, **kw):
    p = tmp_path / name
    p.write_bytes(data)
    try:
        batch, _ = read_r6b(str(p), batch_size=3, **kw)
    except ParseError as e:
        assert e.file == str(p) and e.line >= 1
        return None
    return batch


@settings(max_examples=100, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.binary(max_size=600))
def test_fuzz_random_bytes_only_parse_error(tmp_path, data):
    _read_bytes(tmp_path, data, "f.bin", buffer_bytes=4096, max_line_bytes=64)
    _read_bytes(tmp_path, b"\x1f\x8b" + data, "f.gz", buffer_bytes=4096)  # looks like gzip


@settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    st.lists(st.tuples(st.integers(0, len(VALID) - 1), st.sampled_from(list(b" \t|-019xid\n\r\x00"))), max_size=6),
    st.booleans(),
)
def test_fuzz_mutated_lines_only_parse_error(tmp_path, edits, as_gzip):
    b = bytearray(VALID.encode() * 3)
    for pos, ch in edits:
        b[pos] = ch
    data = gzip.compress(bytes(b)) if as_gzip else bytes(b)
    # tiny buffers: refills, lines across buffer ends and over-long lines on short inputs
    batch = _read_bytes(
        tmp_path,
        data,
        "m.gz" if as_gzip else "m.txt",
        buffer_bytes=4096,
        max_line_bytes=120,
        skip_malformed=bool(edits) and edits[0][0] % 2 == 0,
    )
    if batch is not None:  # nothing dropped silently
        assert len(batch) + batch.reader.n_malformed == batch.reader.n_lines
    if batch is not None:  # whatever parsed is consistent
        assert batch.contexts.shape[1] == 136
        for t in range(len(batch)):
            assert batch.displayed[t] in batch.pool(t)


def test_batches_are_views_of_the_cpp_arrays(tmp_path):
    from lga_cpp import _core
    from lga_cpp.recommend.r6b import R6BBatch as B

    r = _core.R6BReader([write(tmp_path, "v.txt", GOOD)])
    d = r.next_batch()
    b = B._from_core(d, r.n_articles, r.article_names())
    assert np.shares_memory(b.contexts.indices, d["feature_indices"])
    assert np.shares_memory(b.contexts.indptr, d["feature_indptr"])
    assert b.pool_indices is d["pool_indices"] and b.contexts.has_canonical_format
    assert r.next_batch() is None
    with pytest.raises(IndexError, match="t must be in"):
        b.pool(5)


def test_the_log_holds_the_readers_pools_without_copies(tmp_path):
    from lga_cpp import _core
    from lga_cpp.recommend.log import log_from_batch
    from lga_cpp.recommend.r6b import R6BBatch as B

    r = _core.R6BReader([write(tmp_path, "v.txt", GOOD)])
    d = r.next_batch()
    for name, dtype in (("displayed", np.int64), ("pool_indptr", np.int64), ("pool_indices", np.int32)):
        assert d[name].dtype == dtype, name
    b = B._from_core(d, r.n_articles, r.article_names())
    log = log_from_batch(b, r.article_names())
    for name in ("displayed", "pool_indptr", "pool_indices", "timestamps"):
        assert getattr(log, name) is getattr(b, name), name  # the dtypes ClickLog holds: no copy
    # every array owns its own C++ vector (one capsule each): dropping one frees it whatever the others do
    owners = [d[k].base for k in d]
    assert all(o is not None for o in owners) and len({id(o) for o in owners}) == len(d)

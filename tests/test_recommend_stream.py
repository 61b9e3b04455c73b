"""A streamed log (R6B files read pass by pass, one batch at a time) gives the fit and the evaluation
of the same log held in memory."""

from __future__ import annotations

import numpy as np
import pytest

from lga_cpp import simulate_r6b
from lga_cpp.experiments.recommend import RecommendConfig, run_recommend
from lga_cpp.recommend import RecommenderMethods, random_policy, split_log
from lga_cpp.recommend.evaluation import log_nctr_many
from lga_cpp.recommend.events import LogSummary, summarize
from lga_cpp.recommend.log import read_log
from lga_cpp.recommend.methods import active_columns
from lga_cpp.recommend.stream import LogStream

BATCH = 700  # a few batches, the held-out boundary inside one


@pytest.fixture(scope="module")
def day(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("stream") / "day.txt")
    simulate_r6b(path, 5000, seed=11)
    return path


def test_the_passes_of_a_part_give_exactly_its_events(day):
    log, stream = read_log(day), LogStream(day, batch_size=BATCH)
    assert len(stream) == len(log) and stream.article_names == log.article_names
    for start, stop in ((0, len(log)), (0, 3333), (3333, len(log)), (699, 701), (1400, 1400)):
        got = list(stream.part(start, stop).batches(300))
        assert all(0 < len(b) <= 300 for b in got)
        want = log.slice(start, stop)
        ts = np.concatenate([b.timestamps for b in got]) if got else np.zeros(0, np.int64)
        np.testing.assert_array_equal(ts, want.timestamps)
        pools = np.concatenate([b.pool_indices for b in got]) if got else np.zeros(0, np.int32)
        np.testing.assert_array_equal(pools, want.pool_indices)
        if got:
            X = np.vstack([b.contexts.toarray() for b in got])
            np.testing.assert_array_equal(X, want.contexts.toarray())


def test_the_summary_of_batches_equals_that_of_the_whole_log(day):
    log, stream = read_log(day), LogStream(day, batch_size=BATCH)
    s, whole = stream.summary, summarize(log)
    assert s.data_statistics() == whole.data_statistics()
    np.testing.assert_array_equal(s.shows, np.bincount(log.displayed, minlength=log.n_articles))
    np.testing.assert_array_equal(s.active_columns(0), active_columns(log.contexts, 0))
    dense = log.contexts.toarray() != 0
    first = np.where(dense.any(axis=0), dense.argmax(axis=0), -1)  # the first visit with each column active
    np.testing.assert_array_equal(s.column_first, first)
    for stop in (1, 900, 3333):  # the fit parts of the protocols start at the first visit
        np.testing.assert_array_equal(
            stream.part(0, stop).active_columns(0), active_columns(log.slice(0, stop).contexts, 0)
        )
    assert stream.part(10, 20).active_columns(0) is None  # not decided by the first visits: a pass decides it
    assert s.time_ordered and s.binary


def test_a_streamed_fit_equals_the_in_memory_fit(day):
    log, stream = read_log(day), LogStream(day, batch_size=BATCH)
    exact = dict(n_components=4, solvers=("exact",), gauges=("ranking",))
    # the paper's gradient descent: the PCA methods accumulate its statistics per n in the same pass
    paper = dict(n_components=2, methods=("pca-qr", "pca-blr"), solvers=("paper",))
    for kw in (exact, paper):
        fit_mem, fit_str = split_log(log, "held-out")[0], split_log(stream, "held-out")[0]
        a, b = RecommenderMethods(**kw).fit(fit_mem), RecommenderMethods(**kw).fit(fit_str)
        assert sorted(a.policies_) == sorted(b.policies_)
        np.testing.assert_array_equal(a.popularity_.bias_, b.popularity_.bias_)
        for key, pa in a.policies_.items():
            pb = b.policies_[key]
            if key[0] in ("lga", "lga-no-cost", "blr-svd"):  # statistics of binary contexts: exact counts
                np.testing.assert_array_equal(pa.W_, pb.W_, err_msg=str(key))
                np.testing.assert_array_equal(pa.bias_, pb.bias_, err_msg=str(key))
            else:  # the principal coordinates are summed per batch
                np.testing.assert_allclose(pa.W_, pb.W_, rtol=1e-7, atol=1e-9, err_msg=str(key))
                np.testing.assert_allclose(pa.bias_, pb.bias_, rtol=1e-7, atol=1e-9, err_msg=str(key))
        got = log_nctr_many(list(b.policies_.values()), split_log(stream, "held-out")[1])
        want = log_nctr_many(list(a.policies_.values()), split_log(log, "held-out")[1])
        for r, w in zip(got, want):
            assert r.matched_clicks == w.matched_clicks
            assert r.nctr == pytest.approx(w.nctr, rel=1e-12)


def test_random_draws_batch_by_batch_as_over_the_whole_log(day):
    log = read_log(day)
    rng = np.random.default_rng(4)
    parts = [random_policy(b, rng=rng) for b in log.batches(333)]
    np.testing.assert_array_equal(np.concatenate(parts), random_policy(log, seed=4))


def test_run_recommend_streamed_equals_in_memory(tmp_path, day):
    runs = {}
    for in_memory in (False, True):
        config = RecommendConfig(
            data=[day], components=3, out=str(tmp_path / str(in_memory)), quiet=True, plot=False,
            in_memory=in_memory, batch_size=BATCH,
        )  # fmt: skip
        runs[in_memory] = run_recommend(config)
    streamed, held = runs[False], runs[True]
    assert streamed.data["events_held"] == "one batch at a time" and held.data["events_held"] == "all"
    same = {k: v for k, v in streamed.data.items() if k not in ("events_held", "read_s")}
    assert same == {k: held.data[k] for k in same}
    assert [r["nctr"] for r in streamed.rows] == pytest.approx([r["nctr"] for r in held.rows], rel=1e-12)
    for protocol, refs in held.references.items():
        for name, ref in refs.items():
            got = streamed.references[protocol][name]
            assert (got is None) == (ref is None)
            if ref is not None:
                assert got["nctr"] == pytest.approx(ref["nctr"], rel=1e-12)


def test_a_log_out_of_time_order_is_held_in_memory_for_the_held_out_split(tmp_path, day):
    with open(day) as f:
        lines = f.read().splitlines(keepends=True)
    path = tmp_path / "shuffled.txt"
    path.write_text("".join(lines[2500:] + lines[:2500]))
    stream = LogStream(str(path), batch_size=BATCH)
    assert not stream.summary.time_ordered
    with pytest.raises(ValueError, match="time order"):
        split_log(stream, "held-out")
    config = RecommendConfig(
        data=[str(path)], components=2, methods=("lga",), out=str(tmp_path / "o"), quiet=True, plot=False
    )
    assert run_recommend(config).data["events_held"] == "all"


def test_stream_errors_name_what_is_wrong(tmp_path, day):
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    with pytest.raises(ValueError, match="no events in .*empty.txt"):
        LogStream(str(empty))
    for bad in (0, -3, 2.5, True):
        with pytest.raises(ValueError, match="batch_size"):
            LogStream(day, batch_size=bad)
    copy = tmp_path / "copy.txt"
    with open(day) as f:
        text = f.read()
    copy.write_text(text)
    stream = LogStream(str(copy), batch_size=BATCH)
    with pytest.raises(ValueError, match=r"0 <= start <= stop <= 5000"):
        stream.part(10, 5001)
    with open(copy, "a") as f:  # the file grows between passes
        f.write(text.splitlines(keepends=True)[0])
    with pytest.raises(RuntimeError, match="a pass read 5001 events, the first one 5000"):
        list(stream.batches())
    with pytest.raises(ValueError, match="batch_size must be >= 1"):
        run_recommend(RecommendConfig(data=[day], batch_size=0, out=str(tmp_path / "o"), quiet=True))


def test_summary_add_sees_explicit_zeros_as_inactive():
    import scipy.sparse as sp

    from lga_cpp.recommend import ClickLog

    X = sp.csr_matrix((np.array([1.0, 0.0, 1.0, 1.0]), np.array([0, 2, 0, 1]), np.array([0, 2, 4])), shape=(2, 3))
    log = ClickLog(
        np.array([5, 6]), np.array([0, 1]), np.array([1.0, 0.0]), X, np.array([0, 2, 4]), np.array([0, 1, 1, 0]), 2
    )
    s = LogSummary(3).add(log)
    np.testing.assert_array_equal(s.column_counts, [2, 1, 0])
    np.testing.assert_array_equal(s.column_first, [0, 1, -1])
    assert not s.binary and s.n_anonymous == 0 and s.n_clicks == 1  # stored entries per visit: 2
    np.testing.assert_array_equal(s.shows, [1, 1])
    np.testing.assert_array_equal(s.article_clicks, [1, 0])
    counts = LogSummary(3).add(log, contexts=False)  # what the popularity policy needs, no more
    assert counts.n_events == 2 and counts.n_clicks == 1 and not counts.column_counts.any()
    np.testing.assert_array_equal(counts.shows, s.shows)


def test_statistics_accumulated_batch_by_batch_are_those_of_one_accumulate(day):
    from lga_cpp.recommend import _regression as reg
    from lga_cpp.recommend.methods import select_columns

    log = read_log(day)
    cols = active_columns(log.contexts, 0)
    whole = reg.statistics("quadratic", select_columns(log.contexts, cols), log.displayed, log.clicks, log.n_articles)
    for size in (BATCH, 1999):
        st = reg.new_statistics("quadratic", cols.shape[0], log.n_articles)
        for b in log.batches(size):
            reg.accumulate(st, select_columns(b.contexts, cols), b.displayed, b.clicks)
        assert st.n_events == whole.n_events
        for name in ("gram", "moment", "context_sum", "context_gram"):
            np.testing.assert_array_equal(getattr(st, name), getattr(whole, name), err_msg=name)
        assert st.to_bytes() == whole.to_bytes()

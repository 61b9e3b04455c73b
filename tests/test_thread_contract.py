"""One caller at a time: the stateful C++ objects used from several Python threads at once either run
the calls one after the other or refuse the second concurrent caller with a RuntimeError naming the
call -- never a crash and never a lost update (lga/exclusive_use.hpp)."""

from __future__ import annotations

import copy
import threading

import numpy as np
import pytest

import lga_cpp
from lga_cpp import _core
from lga_cpp.recommend.simulator import simulate_r6b

BUSY = "in use by another thread"


def _run_threads(n, target):
    """Start n threads at once on target(i); returns the per-thread outcome ('ok' or the exception)."""
    barrier = threading.Barrier(n)
    out = [None] * n

    def body(i):
        barrier.wait()
        try:
            target(i)
            out[i] = "ok"
        except Exception as e:
            out[i] = e

    ts = [threading.Thread(target=body, args=(i,)) for i in range(n)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for o in out:
        assert o == "ok" or (isinstance(o, RuntimeError) and BUSY in str(o)), repr(o)
    return out


@pytest.fixture(scope="module")
def r6b_file(tmp_path_factory):
    p = str(tmp_path_factory.mktemp("r6b") / "day.txt")
    simulate_r6b(p, n_events=40_000, seed=3)
    return p


def test_reader_shared_by_two_threads(r6b_file):
    for _ in range(3):
        r = _core.R6BReader([r6b_file], batch_size=500)
        got = [[], []]

        def work(i, r=r, got=got):
            while True:
                try:
                    d = r.next_batch()
                except RuntimeError as e:
                    assert "R6BReader.next_batch" in str(e) and BUSY in str(e)
                    continue  # the other thread is inside: try again
                if d is None:
                    return
                got[i].append(d["line_numbers"].copy())

        _run_threads(2, work)
        lines = np.sort(np.concatenate(got[0] + got[1]))
        np.testing.assert_array_equal(lines, np.arange(1, 40_001))  # every event once
        assert r.events_read == 40_000 and r.lines_read == 40_000


def test_experiment_run_epoch_from_two_threads():
    p = lga_cpp.ReachingParams()
    p.epoch_samples, p.replay_size, p.replay_passes = 300, 600, 1
    e = lga_cpp.ReachingExperiment(p, seed=1)
    out = _run_threads(2, lambda i: e.run_epoch())
    n_ok = sum(o == "ok" for o in out)
    assert n_ok >= 1 and e.epochs == n_ok and e.samples == 300 * n_ok
    # the state is what the same number of epochs gives in one thread
    ref = lga_cpp.ReachingExperiment(p, seed=1)
    for _ in range(n_ok):
        ref.run_epoch()
    assert e == ref


def test_experiment_refuses_reads_during_run_epoch():
    p = lga_cpp.ReachingParams()
    p.epoch_samples, p.replay_size, p.replay_passes = 3000, 3000, 2
    e = lga_cpp.ReachingExperiment(p, seed=2)
    started = threading.Event()
    errors = []

    def reader():
        started.wait()
        while t.is_alive():
            try:
                e.save()
                e.goal(np.zeros(4 + p.noise_dims))
            except RuntimeError as err:
                errors.append(str(err))

    t = threading.Thread(target=lambda: (started.set(), e.run_epoch()))
    rt = threading.Thread(target=reader)
    rt.start()
    t.start()
    t.join()
    rt.join()
    assert all(BUSY in m and m.startswith("ReachingExperiment.") for m in errors)
    assert e.epochs == 1


def test_reward_statistics_no_lost_updates():
    rng = np.random.default_rng(0)
    X = (rng.random((40_000, 20)) < 0.3).astype(float)
    A = rng.integers(0, 6, 40_000)
    R = rng.random(40_000)
    for _ in range(3):
        s = _core.RewardStatistics("quadratic", 20, 6)
        out = _run_threads(4, lambda i, s=s: s.accumulate(X, A, R, n_threads=1))
        n_ok = sum(o == "ok" for o in out)
        ref = _core.RewardStatistics("quadratic", 20, 6)
        for _ in range(n_ok):
            ref.accumulate(X, A, R, n_threads=1)
        assert n_ok >= 1 and s.n_events == 40_000 * n_ok
        np.testing.assert_array_equal(s.gram, ref.gram)
        np.testing.assert_array_equal(s.moment, ref.moment)


def test_online_lga_batched_updates_are_not_lost():
    rng = np.random.default_rng(1)
    C = rng.normal(size=(3000, 6))
    A = rng.normal(size=(3000, 3))
    R = rng.normal(size=3000)
    m = lga_cpp.OnlineLGA(seed=4)
    ref = copy.deepcopy(m)
    out = _run_threads(3, lambda i: m.update_many(C, A, R))
    n_ok = sum(o == "ok" for o in out)
    for _ in range(n_ok):
        ref.update_many(C, A, R)
    assert n_ok >= 1 and m.n_updates == 3000 * n_ok and m == ref


def test_goal_babbling_replay_is_not_lost():
    rng = np.random.default_rng(2)
    n = 2000
    x, xp, g, gp = (rng.uniform(-0.5, 0.5, (n, 2)) for _ in range(4))
    a, ap = (rng.uniform(-1, 1, (n, 3)) for _ in range(2))
    gb = lga_cpp.GoalBabbling(seed=5)
    ref = copy.deepcopy(gb)
    out = _run_threads(2, lambda i: gb.replay(x, xp, g, gp, a, ap, passes=1, seed=0))
    n_ok = sum(o == "ok" for o in out)
    for _ in range(n_ok):
        ref.replay(x, xp, g, gp, a, ap, passes=1, seed=0)
    assert n_ok >= 1 and gb == ref

"""Dask scale-out: shard statistics merged on a cluster equal the single-process statistics."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from lga_cpp import read_r6b, simulate_r6b
from lga_cpp.recommend import _regression as reg
from lga_cpp.recommend.distributed import dask_client, split_r6b_file, statistics_from_files, statistics_from_log
from lga_cpp.recommend.log import read_log

COLUMNS = np.arange(12)  # the constant and 11 features: small statistics, same code path


@pytest.fixture(scope="module")
def shards(tmp_path_factory):
    d = tmp_path_factory.mktemp("r6b")
    path = str(d / "day.txt")
    simulate_r6b(path, 4000, seed=3)
    _, articles = read_r6b(path)
    return path, split_r6b_file(path, 4, str(d / "shards")), articles


def _single(path, articles, kind):
    log = read_log(path, articles=articles)
    return reg.statistics(kind, log.contexts[:, COLUMNS].tocsr(), log.displayed, log.clicks, len(articles))


def _assert_equal_stats(a, b):
    assert a.n_events == b.n_events
    np.testing.assert_allclose(np.asarray(a.gram), np.asarray(b.gram), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(np.asarray(a.moment), np.asarray(b.moment), rtol=1e-12, atol=1e-9)
    assert a.sum_squared_rewards == pytest.approx(b.sum_squared_rewards, rel=1e-12)


def test_split_keeps_every_line(shards):
    path, files, _ = shards

    def count(f):
        with open(f) as fh:
            return sum(1 for _ in fh)

    assert sum(count(f) for f in files) == count(path) == 4000
    assert len(files) == 4


def test_four_shards_on_a_local_cluster_equal_one_process(shards):
    path, files, articles = shards
    single = _single(path, articles, "quadratic")
    with dask_client(workers=2) as client:
        dist = statistics_from_files(files, articles, "quadratic", client=client, columns=COLUMNS)
        log = read_log(path, articles=articles)
        mem = statistics_from_log(log, "bilinear", n_shards=4, client=client, contexts=log.contexts[:, COLUMNS].tocsr())
    _assert_equal_stats(dist, single)
    _assert_equal_stats(mem, _single(path, articles, "bilinear"))
    K1 = np.asarray(reg.fit_quadratic(single, gauge="ranking").K_)
    K2 = np.asarray(reg.fit_quadratic(dist, gauge="ranking").K_)
    np.testing.assert_allclose(K2, K1, atol=1e-9 * np.abs(K1).max())


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def dask_processes(request, tmp_path):
    """A real `dask scheduler` and one `dask worker` on loopback (subprocesses, killed afterwards)."""
    port = _free_port()
    env = dict(os.environ)
    pkg = os.path.dirname(os.path.dirname(os.path.abspath(__import__("lga_cpp").__file__)))
    env["PYTHONPATH"] = pkg + os.pathsep + env.get("PYTHONPATH", "")
    addr = f"tcp://127.0.0.1:{port}"
    procs = []

    def stop():
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()

    request.addfinalizer(stop)
    exe = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs.append(
        subprocess.Popen(
            exe + ["--host", "127.0.0.1", "--port", str(port), "--dashboard-address", ":0"],
            env=env,
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    )
    procs.append(
        subprocess.Popen(
            [
                sys.executable,
                "-m",
                "distributed.cli.dask_worker",
                addr,
                "--nthreads",
                "1",
                "--nworkers",
                "1",
                "--host",
                "127.0.0.1",
                "--dashboard-address",
                ":0",
                "--local-directory",
                str(tmp_path),
            ],
            env=env,
            cwd=tmp_path,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    )
    return addr


def test_fit_through_a_real_scheduler_and_worker(shards, dask_processes):
    path, files, articles = shards
    deadline = time.time() + 60
    while True:  # the scheduler may take a moment to listen
        try:
            with dask_client(scheduler=dask_processes) as client:
                client.wait_for_workers(1, timeout=60)
                assert len(client.scheduler_info()["workers"]) == 1
                dist = statistics_from_files(files, articles, "bilinear", client=client, columns=COLUMNS)
            break
        except OSError:
            if time.time() > deadline:
                raise
            time.sleep(0.5)
    single = _single(path, articles, "bilinear")
    _assert_equal_stats(dist, single)
    B1 = np.asarray(reg.fit_bilinear(single).B_)
    B2 = np.asarray(reg.fit_bilinear(dist).B_)
    np.testing.assert_allclose(B2, B1, atol=1e-9 * np.abs(B1).max())


def test_client_arguments_are_checked():
    with pytest.raises(ValueError, match="not both"), dask_client(scheduler="tcp://127.0.0.1:1", workers=2):
        pass
    with pytest.raises(ValueError, match="n_shards must be >= 1"):
        statistics_from_log(None, n_shards=0)

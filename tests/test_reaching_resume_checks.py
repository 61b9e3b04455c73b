"""Resuming a reaching trial: a rejected checkpoint is said (and which one is used), a checkpoint whose
state does not match its metadata or the configuration is an error, and worker processes die with
their parent (kill -9) without writing another checkpoint."""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import lga_cpp
from lga_cpp.experiments.reaching import run_reaching, run_trial
from lga_cpp.reaching.checkpoint import latest_checkpoint, list_checkpoints, save_rotating
from lga_cpp.reaching.config import ReachingConfig, make_params

CFG = ReachingConfig(samples=3 * 250, trials=1, epoch_samples=250, replay_size=500, replay_passes=1)
PYTHON_DIR = str(Path(lga_cpp.__file__).resolve().parents[1])


@pytest.fixture
def ckdir(tmp_path):
    d = tmp_path / "ck"
    short = dataclasses.replace(CFG, samples=2 * 250)
    run_trial(short, 5, str(d), checkpoint_every=1)
    assert [p.name for p in list_checkpoints(d)] == ["ckpt-00000002.lgack", "ckpt-00000001.lgack"]
    return d


def test_rejected_checkpoint_is_said_and_the_used_one_named(ckdir, capsys):
    newest = list_checkpoints(ckdir)[0]
    newest.write_bytes(newest.read_bytes()[:-50])
    got = run_trial(CFG, 5, str(ckdir), checkpoint_every=1, resume=True)
    err = capsys.readouterr().err.splitlines()
    assert any(line.startswith("lga reach: warning: rejected checkpoint") and "ckpt-00000002" in line for line in err)
    assert any("resuming from" in line and "ckpt-00000001" in line and "(epoch 1)" in line for line in err)
    assert got["timings"]["resumed_from_epoch"] == 1
    assert got["epochs"] == run_trial(CFG, 5)["epochs"]


def test_every_checkpoint_torn_is_an_error_not_a_restart(ckdir, capsys):
    for p in list_checkpoints(ckdir):
        p.write_bytes(p.read_bytes()[:-10])
    with pytest.raises(ValueError, match="no valid checkpoint .* nothing to resume from"):
        run_trial(CFG, 5, str(ckdir), checkpoint_every=1, resume=True)
    assert capsys.readouterr().err.count("warning: rejected checkpoint") == 2


def test_fewer_epoch_records_than_the_state_is_an_error(ckdir):
    ck, _ = latest_checkpoint(ckdir)
    for p in list_checkpoints(ckdir):
        p.unlink()
    meta = dict(ck.meta, epochs=ck.meta["epochs"][:1])  # a valid checksum, one record missing
    save_rotating(ckdir, ck.epoch, meta, ck.state)
    with pytest.raises(ValueError, match="inconsistent: epoch 2, 1 epoch records"):
        run_trial(CFG, 5, str(ckdir), checkpoint_every=1, resume=True)


def test_state_parameters_must_equal_the_configuration(ckdir):
    ck, _ = latest_checkpoint(ckdir)
    other = make_params(dataclasses.replace(CFG, epoch_samples=125))
    exp = lga_cpp.ReachingExperiment(other, 5)
    for _ in range(4):
        exp.run_epoch()
    for p in list_checkpoints(ckdir):
        p.unlink()
    save_rotating(ckdir, ck.epoch, ck.meta, exp.save())  # the meta of one run, the state of another
    with pytest.raises(ValueError, match="its state has epoch_samples = 125 but the configuration has 250"):
        run_trial(CFG, 5, str(ckdir), checkpoint_every=1, resume=True)


def test_resume_without_checkpoints_is_an_error(tmp_path):
    with pytest.raises(ValueError, match="nothing to resume"):
        run_reaching(CFG, 5, out=tmp_path, checkpoint_every=1, resume=True)
    with pytest.raises(ValueError, match="resume needs"):
        run_reaching(CFG, 5, out=tmp_path, resume=True)


def _children(pid: int) -> list[int]:
    out = []
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(d))
    return out


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def test_workers_die_with_the_parent(tmp_path):
    out = tmp_path / "run"
    env = dict(os.environ, PYTHONPATH=PYTHON_DIR + os.pathsep + os.environ.get("PYTHONPATH", ""))
    argv = [sys.executable, "-m", "lga_cpp", "reach", "--trials", "2", "--workers", "2", "--samples", "200000"]
    argv += ["--out", str(out), "--quiet", "--no-figures", "--checkpoint-every", "1"]
    argv += ["--set", "epoch_samples=250", "--set", "replay_size=500", "--set", "replay_passes=1"]
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 120
        ck = [out / "checkpoints" / f"seed-{s}" for s in (0, 1)]
        while time.time() < deadline and not all(list_checkpoints(d) for d in ck) and proc.poll() is None:
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read().decode()
        workers = _children(proc.pid)
        assert len(workers) >= 2
        os.kill(proc.pid, signal.SIGKILL)
        killed = time.time()
    finally:
        proc.wait(timeout=60)
        proc.stderr.close()
    while time.time() < killed + 20 and any(_alive(w) for w in workers):
        time.sleep(0.05)
    assert not any(_alive(w) for w in workers), "a worker outlived its parent"
    written = {p: p.stat().st_mtime for d in ck for p in list_checkpoints(d)}
    time.sleep(1.0)
    assert {p: p.stat().st_mtime for d in ck for p in list_checkpoints(d)} == written
    assert all(t <= killed + 0.5 for t in written.values())  # none written after the kill

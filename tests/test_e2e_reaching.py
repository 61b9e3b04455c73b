"""`lga reach` end to end: results.json and figures; SIGKILL mid-run + --resume gives the results
of an uninterrupted run; a torn newest checkpoint falls back to the previous one."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import lga_cpp
from lga_cpp.cli import main
from lga_cpp.experiments.reaching import run_reaching
from lga_cpp.reaching.checkpoint import list_checkpoints
from lga_cpp.reaching.config import ReachingConfig
from lga_cpp.reaching.metrics import EPOCH_KEYS

# The directory holding the lga_cpp this test imported (the installed package in CI, python/ in a
# development build), so that the child process runs the same code.
PYTHON_DIR = str(Path(lga_cpp.__file__).resolve().parents[1])
TINY = ["--set", "epoch_samples=250", "--set", "replay_size=1000", "--set", "replay_passes=2"]


def _cli(args, **kw):
    env = dict(os.environ)
    env["PYTHONPATH"] = PYTHON_DIR + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.Popen(
        [sys.executable, "-m", "lga_cpp", "reach", *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, **kw
    )


def test_cli_writes_results_and_figures(tmp_path):
    out = tmp_path / "run"
    rc = main(["reach", "--trials", "2", "--samples", "1500", "--seed", "5", "--out", str(out), "--quiet", *TINY])
    assert rc == 0
    data = json.loads((out / "results.json").read_text())
    assert data["config"]["samples"] == 1500 and data["config"]["epoch_samples"] == 250
    assert [t["seed"] for t in data["trials"]] == [5, 6]
    for t in data["trials"]:
        assert [e["epoch"] for e in t["epochs"]] == [1, 2, 3, 4, 5, 6]
        for e in t["epochs"]:
            assert tuple(e) == EPOCH_KEYS
            assert 0.0 <= e["hand_contact"] <= 1.0 and e["self_nrmse"] >= 0.0
            assert set(e["models"]) == {"h", "f", "ec", "ea", "g"}
    assert "versions" in data and "wall_s" in data["timings"] and len(data["summary"]) == 2
    for name in ("fig5_curves.png", "fig5_arm_early.png", "fig5_arm_middle.png", "fig5_arm_late.png"):
        b = (out / name).read_bytes()
        assert b[:8] == b"\x89PNG\r\n\x1a\n" and len(b) > 5000, name
    assert (out / "fig5_reaching.gif").read_bytes()[:6] == b"GIF89a"


def test_cli_rejects_bad_arguments(tmp_path, capsys, monkeypatch):
    # Bad input: one line "lga reach: error: ..." naming the argument, exit status 2, no traceback.
    monkeypatch.delenv("LGA_TRACEBACK", raising=False)
    assert main(["reach", "--samples", "0", "--out", str(tmp_path), "--quiet"]) == 2
    assert "lga reach: error: samples must be a positive integer, got 0" in capsys.readouterr().err
    assert main(["reach", "--set", "bogus=1", "--out", str(tmp_path), "--quiet"]) == 2
    assert "lga reach: error: --set: unknown parameter 'bogus'" in capsys.readouterr().err
    assert main(["reach", "--set", "gb_replay_passes=-1", "--out", str(tmp_path), "--quiet"]) == 2
    assert "gb_replay_passes must be >= 0, got -1" in capsys.readouterr().err
    # LGA_TRACEBACK=1 gives the exception itself (for debugging).
    monkeypatch.setenv("LGA_TRACEBACK", "1")
    with pytest.raises(ValueError, match="samples must be a positive"):
        main(["reach", "--samples", "0", "--out", str(tmp_path), "--quiet"])


def test_sigkill_and_resume_is_identical_to_uninterrupted(tmp_path):
    samples, every = 24 * 250, 2
    args = [
        "--trials",
        "1",
        "--samples",
        str(samples),
        "--seed",
        "11",
        "--quiet",
        "--no-figures",
        "--checkpoint-every",
        str(every),
        *TINY,
    ]
    out = tmp_path / "killed"
    proc = _cli([*args, "--out", str(out)])
    ckdir = out / "checkpoints" / "seed-11"
    deadline = time.time() + 120
    try:
        while time.time() < deadline and len(list_checkpoints(ckdir)) < 2 and proc.poll() is None:
            time.sleep(0.02)
        assert proc.poll() is None, "the run finished before it could be killed: " + proc.stderr.read().decode()
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=60)
        proc.stdout.close()
        proc.stderr.close()
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "results.json").exists()
    cks = list_checkpoints(ckdir)
    assert len(cks) == 2
    killed_at = int(cks[0].name[5:13])
    assert 0 < killed_at < samples // 250
    # Tear the newest checkpoint: resume must fall back to the previous one.
    data = cks[0].read_bytes()
    cks[0].write_bytes(data[: len(data) - 100])

    resumed = _cli([*args, "--out", str(out), "--resume"])
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err.decode()
    got = json.loads((out / "results.json").read_text())
    assert got["trials"][0]["timings"]["resumed_from_epoch"] == killed_at - every
    assert len(got["trials"][0]["timings"]["rejected_checkpoints"]) == 1

    cfg = ReachingConfig(samples=samples, trials=1, epoch_samples=250, replay_size=1000, replay_passes=2)
    ref = run_reaching(cfg, seed=11).to_dict()
    ref = json.loads(json.dumps(ref))  # the same JSON round trip as the file
    assert got["trials"][0]["epochs"] == ref["trials"][0]["epochs"]
    assert got["trials"][0]["snapshots"] == ref["trials"][0]["snapshots"]

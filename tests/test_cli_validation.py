"""Bad arguments are refused before the first sample or event: one line ``lga COMMAND: error: ...``
and exit status 2, never a traceback, never silence."""

from __future__ import annotations

import gzip
import json

import pytest

from lga_cpp import LatentGoalAnalysis, R6BReader
from lga_cpp.cli import main
from lga_cpp.recommend.simulator import simulate_r6b

TINY = ["--set", "epoch_samples=250", "--set", "replay_size=500", "--set", "replay_passes=1"]


@pytest.fixture(autouse=True)
def _no_traceback_env(monkeypatch):
    monkeypatch.delenv("LGA_TRACEBACK", raising=False)


def _error(capsys, argv, *needles):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f"lga {argv[0]}: error: "), err[0]
    for n in needles:
        assert n in err[0], (n, err[0])
    return err[0]


@pytest.mark.parametrize(
    "extra, needles",
    [
        (["--seed", "-1"], ["--seed must be in 0..18446744073709551615", "got -1"]),
        (["--seed", str(2**64)], ["--seed must be in 0..", f"got {2**64}"]),
        (["--seed", str(2**64 - 1)], ["with 2 trials"]),  # seed + 1 overflows
        (["--set", "trials=0"], ["trials must be a positive integer, got 0"]),
        (["--set", "replay_size=1e12"], ["replay_size = 1000000000000 would need a replay buffer of", "GiB"]),
        (["--set", "replay_size=1e30"], ["--set replay_size:", "out of range"]),
        (["--set", "replay_size=abc"], ["--set replay_size: expected an integer, got 'abc'"]),
        (["--workers", "0"], ["--workers must be >= 1, got 0"]),
        (["--checkpoint-every", "-1"], ["--checkpoint-every must be >= 0, got -1"]),
        (["--resume"], ["--resume needs --checkpoint-every"]),
    ],
)
def test_reach_rejects(tmp_path, capsys, extra, needles):
    _error(capsys, ["reach", "--out", str(tmp_path / "o"), "--quiet", *extra], *needles)


def test_reach_set_samples_and_trials_are_fields_like_any_other(tmp_path, capsys):
    out = tmp_path / "run"
    argv = ["reach", "--out", str(out), "--quiet", "--no-figures", *TINY, "--set", "samples=500", "--set", "trials=1"]
    assert main(argv) == 0
    cfg = json.loads((out / "results.json").read_text())["config"]
    assert cfg["samples"] == 500 and cfg["trials"] == 1


def test_reach_output_directory_is_checked_first(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    _error(capsys, ["reach", "--out", str(f), "--quiet"], "--out:", "is not a directory")
    _error(capsys, ["reach", "--out", "/proc/lga-no-such/dir", "--quiet"], "--out: cannot create the directory")


def test_reach_resume_with_nothing_to_resume(tmp_path, capsys):
    for d in (tmp_path / "missing", tmp_path / "empty"):
        if d.name == "empty":
            d.mkdir()
        _error(
            capsys, ["reach", "--out", str(d), "--quiet", "--resume", "--checkpoint-every", "1"], "nothing to resume"
        )


def test_simulate_r6b_output_file_is_checked(tmp_path, capsys):
    _error(capsys, ["simulate-r6b", "--events", "10", "--out", "/proc/lga-no-such/s.gz"], "does not exist")
    _error(capsys, ["simulate-r6b", "--events", "10", "--out", str(tmp_path)], "is a directory")
    _error(capsys, ["simulate-r6b", "--events", "10", "--seed", "-3", "--out", str(tmp_path / "a.gz")], "--seed")
    _error(capsys, ["simulate-r6b", "--events", "0", "--out", str(tmp_path / "a.gz")], "--events must be >= 1")
    assert not (tmp_path / "a.gz").exists()


@pytest.mark.parametrize(
    "extra, needles",
    [
        (["--seed", str(2**64)], ["seed must be in 0..", f"got {2**64}"]),
        (["--workers", "0"], ["workers must be >= 1, got 0"]),
        (["--shards", "0"], ["shards must be >= 1, got 0"]),
        (["--data", "/proc/sys/vm/drop_caches"], ["data: cannot read", "Permission denied"]),
        (["--data", "/proc"], ["data: '/proc' is not a regular file"]),
        (["--data", "/no/such/file.gz"], ["no such file"]),
    ],
)
def test_recommend_rejects(tmp_path, capsys, extra, needles):
    _error(capsys, ["recommend", "--out", str(tmp_path / "o"), "--quiet", *extra], *needles)


def test_recommend_skip_malformed_says_which_lines(tmp_path, capsys):
    p = tmp_path / "day.txt.gz"
    simulate_r6b(str(tmp_path / "day.txt"), n_events=2000, seed=2)
    lines = (tmp_path / "day.txt").read_text().splitlines(keepends=True)
    lines[4] = "garbage\n"
    lines[1500] = lines[1500].replace("|user", "|usr", 1)
    with gzip.open(p, "wt") as f:
        f.writelines(lines)
    out = tmp_path / "o"
    argv = ["recommend", "--data", str(p), "--skip-malformed", "--out", str(out), "--quiet", "--no-plot"]
    argv += ["--components", "1", "--protocol", "in-sample", "--methods", "lga", "--gauge", "ranking"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "lga recommend: warning: skipped 2 malformed line(s)" in err
    assert f"{p}:5:" in err and f"{p}:1501:" in err
    data = json.loads((out / "results.json").read_text())["data"]
    assert data["n_malformed"] == 2 and [m[1] for m in data["malformed_lines"]] == [5, 1501]


def test_library_arguments_are_value_errors(tmp_path):
    p = tmp_path / "x.txt"
    p.write_text("1 id-1 0 |user 1 |id-1\n")
    with pytest.raises(ValueError, match="max_reported must be >= 0, got -1"):
        R6BReader(str(p), max_reported=-1)
    with pytest.raises(ValueError, match=r"batch_size must be < 2\*\*63"):
        R6BReader(str(p), batch_size=2**70)
    with pytest.raises(ValueError, match="articles must name at least one article"):
        R6BReader(str(p), articles=[])
    import numpy as np

    K = np.eye(4)
    with pytest.raises(ValueError, match=r"random_state must be an integer in 0..2\*\*64-1"):
        LatentGoalAnalysis(random_state=2**64).fit(K, 2)

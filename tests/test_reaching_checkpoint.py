"""Crash-safe checkpoints: atomic write, checksum, fallback to the previous file, rotation."""

from __future__ import annotations

import pytest

from lga_cpp.reaching.checkpoint import (
    CheckpointError,
    latest_checkpoint,
    list_checkpoints,
    read_checkpoint,
    save_rotating,
    write_checkpoint,
)


def test_round_trip(tmp_path):
    p = write_checkpoint(tmp_path / "ckpt-00000001.lgack", {"epoch": 1, "metrics": [1.5]}, b"\x00state\xff")
    ck = read_checkpoint(p)
    assert ck.meta == {"epoch": 1, "metrics": [1.5]} and ck.state == b"\x00state\xff" and ck.epoch == 1
    assert not list(tmp_path.glob("*.tmp"))  # no temp file left behind


def test_rotation_keeps_last_two(tmp_path):
    for e in (2, 4, 6, 8):
        save_rotating(tmp_path, e, {"x": e}, bytes([e]) * 100)
    assert [p.name for p in list_checkpoints(tmp_path)] == ["ckpt-00000008.lgack", "ckpt-00000006.lgack"]
    ck, rejected = latest_checkpoint(tmp_path)
    assert ck.epoch == 8 and ck.meta["x"] == 8 and rejected == []


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty"])
def test_torn_checkpoint_falls_back_to_previous(tmp_path, damage):
    save_rotating(tmp_path, 1, {"x": 1}, b"a" * 1000)
    newest = save_rotating(tmp_path, 2, {"x": 2}, b"b" * 1000)
    data = newest.read_bytes()
    if damage == "truncate":
        newest.write_bytes(data[: len(data) // 2])
    elif damage == "flip":
        newest.write_bytes(data[:-10] + bytes([data[-10] ^ 1]) + data[-9:])
    else:
        newest.write_bytes(b"")
    with pytest.raises(CheckpointError, match="ckpt-00000002"):
        read_checkpoint(newest)
    ck, rejected = latest_checkpoint(tmp_path)
    assert ck.epoch == 1 and ck.state == b"a" * 1000
    assert len(rejected) == 1


def test_no_checkpoint(tmp_path):
    assert latest_checkpoint(tmp_path / "missing") == (None, [])
    with pytest.raises(ValueError, match="keep"):
        save_rotating(tmp_path, 1, {}, b"", keep=0)

"""Crash-safe checkpoints of a reaching trial.

A checkpoint file is

    b"LGACKPT1" | uint64 payload length | SHA-256 of the payload (32 bytes) | payload
    payload = uint64 length of meta | meta (UTF-8 JSON: epoch, metrics so far, ...) | state bytes

It is written atomically: to a temporary file in the same directory, flushed and fsync'ed, then
renamed over its final name (``os.replace``) and the directory fsync'ed. A file whose length or
checksum does not match (a torn write, a truncated copy, bit rot) is rejected on load and the
previous checkpoint is used instead; the last ``keep`` (default 2) checkpoints are kept.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import struct
import tempfile
from dataclasses import dataclass
from pathlib import Path

__all__ = [
    "CheckpointError",
    "Checkpoint",
    "write_checkpoint",
    "read_checkpoint",
    "list_checkpoints",
    "latest_checkpoint",
    "save_rotating",
]

MAGIC = b"LGACKPT1"
_HEADER = struct.Struct("<8sQ32s")
_NAME = re.compile(r"^ckpt-(\d{8})\.lgack$")


class CheckpointError(ValueError):
    """A checkpoint file is torn, truncated or not a checkpoint."""


@dataclass
class Checkpoint:
    path: Path
    meta: dict
    state: bytes

    @property
    def epoch(self) -> int:
        return int(self.meta["epoch"])


def _fsync_dir(directory: Path) -> None:
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_checkpoint(path: str | os.PathLike, meta: dict, state: bytes) -> Path:
    """Write one checkpoint atomically (temp file in the same directory, fsync, rename)."""
    path = Path(path)
    meta_b = json.dumps(meta, sort_keys=True, allow_nan=True).encode("utf-8")
    payload = struct.pack("<Q", len(meta_b)) + meta_b + bytes(state)
    header = _HEADER.pack(MAGIC, len(payload), hashlib.sha256(payload).digest())
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(header)
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(path.parent)
    return path


def read_checkpoint(path: str | os.PathLike) -> Checkpoint:
    """Read and verify one checkpoint; raises CheckpointError naming the file when it is torn."""
    path = Path(path)
    data = path.read_bytes()
    if len(data) < _HEADER.size:
        raise CheckpointError(f"{path}: truncated checkpoint ({len(data)} bytes, header needs {_HEADER.size})")
    magic, length, digest = _HEADER.unpack_from(data)
    if magic != MAGIC:
        raise CheckpointError(f"{path}: not a checkpoint (magic {magic!r})")
    payload = data[_HEADER.size :]
    if len(payload) != length:
        raise CheckpointError(f"{path}: torn checkpoint (payload {len(payload)} bytes, header says {length})")
    if hashlib.sha256(payload).digest() != digest:
        raise CheckpointError(f"{path}: checksum mismatch (corrupt checkpoint)")
    (meta_len,) = struct.unpack_from("<Q", payload)
    if 8 + meta_len > len(payload):
        raise CheckpointError(f"{path}: metadata length {meta_len} exceeds the payload")
    meta = json.loads(payload[8 : 8 + meta_len].decode("utf-8"))
    return Checkpoint(path=path, meta=meta, state=payload[8 + meta_len :])


def list_checkpoints(directory: str | os.PathLike) -> list[Path]:
    """Checkpoint files of a directory, newest (highest epoch) first."""
    directory = Path(directory)
    if not directory.is_dir():
        return []
    found = []
    for p in directory.iterdir():
        m = _NAME.match(p.name)
        if m:
            found.append((int(m.group(1)), p))
    return [p for _, p in sorted(found, reverse=True)]


def latest_checkpoint(directory: str | os.PathLike) -> tuple[Checkpoint | None, list[str]]:
    """The newest valid checkpoint of ``directory`` (or None) and the reasons the newer ones were
    rejected (torn files are skipped: the previous checkpoint is used)."""
    rejected: list[str] = []
    for p in list_checkpoints(directory):
        try:
            return read_checkpoint(p), rejected
        except (CheckpointError, OSError, ValueError) as exc:  # json errors are ValueErrors
            rejected.append(str(exc))
    return None, rejected


def save_rotating(directory: str | os.PathLike, epoch: int, meta: dict, state: bytes, keep: int = 2) -> Path:
    """Write ``ckpt-<epoch>.lgack`` atomically, then delete all but the newest ``keep`` files."""
    if keep < 1:
        raise ValueError(f"keep must be >= 1, got {keep}")
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    path = write_checkpoint(directory / f"ckpt-{int(epoch):08d}.lgack", dict(meta, epoch=int(epoch)), state)
    for old in list_checkpoints(directory)[keep:]:
        with contextlib.suppress(OSError):
            old.unlink()
    return path

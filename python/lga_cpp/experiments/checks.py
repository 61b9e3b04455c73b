"""Checks the drivers run on their arguments before the first sample or event: seeds, counts, input
files and output locations. Each raises ValueError naming the argument (``lga`` turns it into one
line ``lga COMMAND: error: ...`` and exit status 2)."""

from __future__ import annotations

import numbers
import os
import tempfile
from collections.abc import Iterable

UINT64_MAX = 2**64 - 1

__all__ = ["check_count", "check_input_files", "check_output_dir", "check_output_file", "check_seed"]


def check_seed(seed, name: str = "seed", n_derived: int = 1) -> int:
    """An integer seed with seed .. seed + n_derived - 1 all in 0..2**64-1 (the engines' seed range)."""
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool):
        raise ValueError(f"{name} must be an integer, got {seed!r}")
    seed = int(seed)
    last = seed + max(int(n_derived), 1) - 1
    if seed < 0 or last > UINT64_MAX:
        extra = f" (with {n_derived} trials, seed + {n_derived - 1} too)" if n_derived > 1 else ""
        raise ValueError(f"{name} must be in 0..{UINT64_MAX}{extra}, got {seed}")
    return seed


def check_count(value, name: str, minimum: int = 1, allow_none: bool = False):
    """An integer >= minimum (or None when allowed)."""
    if value is None and allow_none:
        return None
    if not isinstance(value, numbers.Integral) or isinstance(value, bool):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _probe_directory(directory: str, name: str, what: str) -> None:
    """Create a temporary file in directory (and remove it): the only test that also holds for root
    and for file systems that refuse writes whatever the mode bits say."""
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as e:
        raise ValueError(f"{name}: cannot write {what} in {directory!r}: {e.strerror}") from None


def check_output_dir(path, name: str = "--out") -> str:
    """A directory that exists or can be created, and in which files can be written (it is created)."""
    path = os.fspath(path)
    if os.path.exists(path) and not os.path.isdir(path):
        raise ValueError(f"{name}: {path!r} exists and is not a directory")
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        raise ValueError(f"{name}: cannot create the directory {path!r}: {e.strerror}") from None
    _probe_directory(path, name, "files")
    return path


def check_output_file(path, name: str = "--out") -> str:
    """A file path that is not a directory, in an existing directory where it can be written."""
    path = os.fspath(path)
    if path.endswith(os.sep) or os.path.isdir(path):
        raise ValueError(f"{name}: {path!r} is a directory; give a file name")
    parent = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(parent):
        raise ValueError(f"{name}: cannot write {path!r}: the directory {parent!r} does not exist")
    if os.path.exists(path):
        try:
            with open(path, "ab"):
                pass
        except OSError as e:
            raise ValueError(f"{name}: cannot write {path!r}: {e.strerror}") from None
    else:
        _probe_directory(parent, name, f"{os.path.basename(path)!r}")
    return path


def check_input_files(paths: Iterable, name: str = "--data") -> list[str]:
    """Every path is a regular file that can be opened for reading."""
    out = []
    for p in paths:
        p = os.fspath(p)
        if not os.path.exists(p):
            raise ValueError(f"{name}: no such file {p!r}")
        if not os.path.isfile(p):
            raise ValueError(f"{name}: {p!r} is not a regular file")
        try:
            with open(p, "rb"):
                pass
        except OSError as e:
            raise ValueError(f"{name}: cannot read {p!r}: {e.strerror}") from None
        out.append(p)
    return out

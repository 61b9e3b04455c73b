"""atheris fuzz target for the R6B reader: any input bytes (as plain text, and behind a gzip magic /
inside a real gzip stream) must either parse or raise lga_cpp.ParseError -- never crash, hang or
raise anything else.

    PYTHONPATH=python python3 bench/fuzz_r6b.py -max_total_time=180 [-dict=...] [corpus_dir]

Prints the number of inputs tried at the end (also in libFuzzer's own stats lines).
"""

from __future__ import annotations

import atexit
import gzip
import os
import sys
import tempfile

import atheris
import numpy  # noqa: F401  (imported first: not instrumented)
import scipy.sparse  # noqa: F401

with atheris.instrument_imports(include=["lga_cpp"]):
    from lga_cpp import ParseError, _core

_DIR = tempfile.mkdtemp(prefix="fuzz_r6b_", dir="/dev/shm" if os.path.isdir("/dev/shm") else None)
_PATH = os.path.join(_DIR, "input")
_count = [0]
SEED = b"1317513291 id-560620 0 |user 1 9 11 13 |id-552077 |id-560620 |id-555224\n"


def _check(data: bytes) -> None:
    with open(_PATH, "wb") as f:
        f.write(data)
    r = _core.R6BReader([_PATH], batch_size=4, max_reported=3)  # the C++ reader without scipy
    try:
        while (d := r.next_batch()) is not None:
            n = d["timestamps"].shape[0]
            assert d["pool_indptr"].shape == (n + 1,) and d["feature_indptr"].shape == (n + 1,)
            if d["feature_indices"].size:
                assert 0 <= d["feature_indices"].min() and d["feature_indices"].max() < 136
            if d["pool_indices"].size:
                assert 0 <= d["pool_indices"].min() and d["pool_indices"].max() < r.n_articles
    except ParseError as e:
        assert e.file == _PATH and e.line >= 1, (e.file, e.line)


def test_one_input(data: bytes) -> None:
    _count[0] += 1
    fdp = atheris.FuzzedDataProvider(data)
    mode = fdp.ConsumeIntInRange(0, 3)
    body = fdp.ConsumeBytes(fdp.remaining_bytes())
    if mode == 0:
        _check(body)
    elif mode == 1:
        _check(SEED + body)                              # a valid line, then junk
    elif mode == 2:
        _check(gzip.compress(SEED + body, mtime=0))      # valid gzip around junk text
    else:
        z = gzip.compress(SEED * 3, mtime=0)
        _check(z[: len(z) * (len(body) % 7 + 1) // 8] + body)  # truncated / corrupt gzip


def _report() -> None:
    print(f"fuzz_r6b: {_count[0]} inputs tried", file=sys.stderr)


if __name__ == "__main__":
    atexit.register(_report)
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()

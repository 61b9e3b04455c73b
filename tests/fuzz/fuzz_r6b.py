"""atheris fuzz target for the R6B reader: any input bytes (as plain text, and behind a gzip magic /
inside a real gzip stream) must either parse or raise lga_cpp.ParseError -- never crash, hang or
raise anything else -- and in skip mode every line is counted once (events + malformed == lines).

    PYTHONPATH=python python3 tests/fuzz/fuzz_r6b.py -max_total_time=180 [-dict=...] [corpus_dir]

libFuzzer prints the number of inputs tried ("Done N runs in T second(s)"). The C++ core is not
coverage-instrumented, so pass a seed corpus of real lines (a few simulated lines per file) to
get longer, format-like inputs; -len_control=0 -max_len=4096 lets them grow at once.
"""

from __future__ import annotations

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
SEED = b"1317513291 id-560620 0 |user 1 9 11 13 |id-552077 |id-560620 |id-555224\n"
# several valid lines (shared and changing pools, anonymous and logged-in users) to mutate
VALID = (
    SEED + SEED + b"1317513292  id-552077\t1 |user 1 136 14 13 |id-552077 |id-560620 |id-555224\r\n"
    b"1317513293 id-555224 0 |user 1 |id-552077 |id-555224 |id-560999\n"
    b"1317513294 id-560999 1 |user 1 2 3 4 5 6 7 8 9 10 |id-560999\n"
)


def _check(data: bytes, skip: bool) -> None:
    with open(_PATH, "wb") as f:
        f.write(data)
    # the C++ reader without scipy; tiny buffers so that refills, over-long lines and lines across
    # buffer boundaries are exercised by short inputs
    r = _core.R6BReader(
        [_PATH], batch_size=4, skip_malformed=skip, max_reported=3, buffer_bytes=4096, max_line_bytes=96
    )
    events = 0
    try:
        while (d := r.next_batch()) is not None:
            n = d["timestamps"].shape[0]
            events += n
            assert d["pool_indptr"].shape == (n + 1,) and d["feature_indptr"].shape == (n + 1,)
            if d["feature_indices"].size:
                assert d["feature_indices"].min() >= 0 and d["feature_indices"].max() < 136
            if d["pool_indices"].size:
                assert d["pool_indices"].min() >= 0 and d["pool_indices"].max() < r.n_articles
    except ParseError as e:
        assert e.file == _PATH and e.line >= 1, (e.file, e.line)
        return
    # every line is an event or a counted malformed line, once
    assert events == r.events_read and events + r.malformed_count == r.lines_read, (
        events,
        r.malformed_count,
        r.lines_read,
    )


def test_one_input(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    mode = fdp.ConsumeIntInRange(0, 5)
    skip = fdp.ConsumeBool()
    body = fdp.ConsumeBytes(fdp.remaining_bytes())
    if mode == 0:
        _check(body, skip)
    elif mode == 1:
        _check(SEED + body, skip)  # a valid line, then junk
    elif mode == 2:
        _check(gzip.compress(SEED + body, mtime=0), skip)  # valid gzip around junk text
    elif mode == 3:
        z = gzip.compress(SEED * 3, mtime=0)
        _check(z[: len(z) * (len(body) % 7 + 1) // 8] + body, skip)  # truncated / corrupt gzip
    else:
        # structured: a few byte edits (position, byte) of valid lines; mode 5 also gzips them
        text = bytearray(VALID * (1 + len(body) % 4))
        for i in range(0, len(body) - 2, 3):
            pos = (body[i] << 8 | body[i + 1]) % len(text)
            text[pos] = body[i + 2]
        data = bytes(text)
        _check(gzip.compress(data, mtime=0) if mode == 5 else data, skip)


if __name__ == "__main__":
    atheris.Setup(sys.argv, test_one_input)
    atheris.Fuzz()

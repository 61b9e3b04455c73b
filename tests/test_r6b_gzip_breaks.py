"""The R6B reader on damaged gzip files: every intact line before the break is kept, the break is
reported at one line whatever the buffer sizes, and skip mode's counts add up
(n_events + n_malformed == n_lines), also under fuzzing."""

from __future__ import annotations

import base64
import gzip
import struct
import zlib

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lga_cpp import ParseError, read_r6b

N_LINES = 30_000
BUFFERS = (4096, 65_536, 1 << 22)


def _lines(n: int, long_last: int = 0) -> bytes:
    rows = [
        f"{1317513291 + i} id-{552077 + i % 3} {i % 2} |user 1 {2 + i % 50} |id-552077 |id-552078 |id-552079\n"
        for i in range(n)
    ]
    if long_last:
        rows.append(f"{1317513291 + n} id-552077 0 |user 1 " + "7 " * long_last + "|id-552077\n")
    return "".join(rows).encode()


def _read(path, buffer_bytes, **kw):
    batch, _ = read_r6b(str(path), skip_malformed=True, batch_size=7_001, buffer_bytes=buffer_bytes, **kw)
    r = batch.reader
    assert len(batch) + r.n_malformed == r.n_lines  # nothing dropped, nothing counted twice
    return batch, r


@pytest.fixture(scope="module")
def text():
    return _lines(N_LINES)


def test_bad_crc_trailer_keeps_every_line(tmp_path, text):
    data = bytearray(gzip.compress(text, compresslevel=1, mtime=0))
    data[-8] ^= 0xFF  # CRC32 of the trailer
    p = tmp_path / "crc.gz"
    p.write_bytes(bytes(data))
    for buf in BUFFERS:
        batch, r = _read(p, buf)
        assert len(batch) == N_LINES and r.n_malformed == 1
        assert r.malformed_lines == [(str(p), N_LINES + 1)]
        assert "incorrect data check" in r.malformed_reasons[0][2]
    with pytest.raises(ParseError, match="incorrect data check") as exc:
        read_r6b(str(p))
    assert exc.value.line == N_LINES + 1


def test_bad_length_trailer_keeps_every_line(tmp_path, text):
    z = gzip.compress(text, compresslevel=1, mtime=0)
    p = tmp_path / "isize.gz"
    p.write_bytes(z[:-4] + struct.pack("<I", (len(text) + 1) & 0xFFFFFFFF))
    for buf in BUFFERS:
        batch, r = _read(p, buf)
        assert len(batch) == N_LINES and r.malformed_lines == [(str(p), N_LINES + 1)]


def test_damaged_second_member_keeps_the_first(tmp_path, text):
    first = text[: len(text) // 2]
    first = first[: first.rindex(b"\n") + 1]
    n_first = first.count(b"\n")
    second = bytearray(gzip.compress(text[len(first) :], compresslevel=1, mtime=0))
    second[len(second) // 2 : len(second) // 2 + 64] = bytes(64)  # zeroed deflate data mid-member
    p = tmp_path / "members.gz"
    p.write_bytes(gzip.compress(first, mtime=0) + bytes(second))
    seen = set()
    for buf in BUFFERS:
        batch, r = _read(p, buf, max_reported=10**6)
        assert r.n_malformed >= 1 and len(batch) >= n_first
        assert list(batch.line_numbers[:n_first]) == list(range(1, n_first + 1))
        assert "corrupt gzip stream" in r.malformed_reasons[-1][2]
        seen.add((len(batch), r.n_lines, tuple(r.malformed_lines)))
    assert len(seen) == 1  # the same events and the same break line for every buffer size
    (_, n_lines, malformed) = seen.pop()
    assert malformed[-1][1] == n_lines > n_first  # the break is the last line


def test_truncated_member_break_line_is_independent_of_buffers(tmp_path, text):
    z = gzip.compress(text, compresslevel=1, mtime=0)
    p = tmp_path / "cut.gz"
    p.write_bytes(z[: len(z) * 2 // 3])
    results = {(len(b), tuple(r.malformed_lines)) for b, r in (_read(p, buf) for buf in BUFFERS)}
    assert len(results) == 1
    n, ((_, line),) = results.pop()
    assert line == n + 1  # the line the stream broke in, right after the last event


def test_truncated_over_long_last_line_counts_once(tmp_path):
    text = _lines(20, long_last=400)
    z = gzip.compress(text, mtime=0)
    p = tmp_path / "long.gz"
    p.write_bytes(z[:-12])  # the trailer and the end of the long line are gone
    for buf in BUFFERS:
        batch, r = _read(p, buf, max_line_bytes=200)
        assert len(batch) == 20 and r.n_malformed == 1 and r.n_lines == 21
        assert r.malformed_lines == [(str(p), 21)]
        assert "longer than 200 bytes" in r.malformed_reasons[0][2]


FUZZ_TEXT = _lines(40, long_last=60)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    cut=st.integers(0, 2_000),
    flips=st.lists(st.tuples(st.integers(0, 2_000), st.integers(1, 255)), max_size=3),
    members=st.booleans(),
)
def test_fuzz_damaged_gzip_counts_add_up(tmp_path, cut, flips, members):
    z = bytearray(gzip.compress(FUZZ_TEXT, mtime=0))
    if members:
        z = bytearray(gzip.compress(FUZZ_TEXT[:1000], mtime=0)) + z
    for pos, x in flips:
        z[pos % len(z)] ^= x
    data = bytes(z[: len(z) - cut % len(z)])
    p = tmp_path / "fuzz.gz"
    p.write_bytes(data)
    seen = set()
    for buf in (4096, 1 << 16):
        try:
            batch, r = _read(p, buf, max_line_bytes=120)
        except ParseError as e:  # only a fixed vocabulary or options could raise in skip mode
            pytest.fail(f"skip mode raised {e}")
        seen.add((len(batch), r.n_lines, tuple(r.malformed_lines)))
    assert len(seen) == 1, seen


def test_zlib_agrees_on_the_intact_prefix(tmp_path, text):
    # the events kept from a truncated member are exactly the complete lines zlib can inflate
    z = gzip.compress(text, compresslevel=1, mtime=0)
    part = z[: len(z) // 2]
    d = zlib.decompressobj(16 + zlib.MAX_WBITS)
    prefix = d.decompress(part)
    p = tmp_path / "half.gz"
    p.write_bytes(part)
    batch, r = _read(p, 4096)
    assert len(batch) == prefix.count(b"\n") and r.n_malformed == 1


def test_truncated_member_read_in_small_pieces_loses_nothing(tmp_path):
    # inflate can hold decoded text that did not fit into a small read: it is drained at the end of
    # the input, so a small buffer (4096 bytes) gives what a large one gives
    text = _lines(120)
    p = tmp_path / "cut.gz"
    for cut in range(40, 400, 7):
        z = gzip.compress(text[:300], mtime=0) + gzip.compress(text, mtime=0)
        p.write_bytes(z[: len(z) - cut])
        got = {(len(b), r.n_lines, tuple(r.malformed_lines)) for b, r in (_read(p, buf) for buf in (4096, 1 << 16))}
        assert len(got) == 1, (cut, got)


# A fuzz input (a gzip member, then a damaged one cut short) on which a 4096-byte buffer once lost the
# last lines that inflate still held when the input ended.
FUZZ_FOUND = base64.b64decode(
    "H4sIAAAAAAACA62OOw6AMAxDZ5C4gy+AVCf9KPeBgRXE1sMjVGgREwPKEtnOi6lMgSpGLNMYoovi4JD3bV5BGEhQkU8ziEup"
    "rCVX1CDie94cAWq2YwVRI+i/oIbGUlT10ekNKP7FMrN271FFtCrp53l8PgAmxXtDTgEAAB+LCAAAAAAAAgPt0jsKQjEQheFa"
    "wT2cDQiZyYvsRwtbxe4uwGWLRhMRC4tb/qQJM5OT8BGLVrNFb6bTYZ9LKB4UtFwvx7NMTWayqOXRzB5q7ds+16vZPW3tnePS"
    "mN3YCLJYZOmfqN3MihrVjzd9B/T+K6u1Ns8njaLmU+rK69fNaKKJJppoormy5g1N/iaaaKKJJppoook="
)


def test_fuzz_found_input_is_read_alike_with_any_buffer(tmp_path):
    p = tmp_path / "found.gz"
    p.write_bytes(FUZZ_FOUND)
    got = {
        (len(b), r.n_lines, tuple(r.malformed_lines)) for b, r in (_read(p, buf, max_line_bytes=96) for buf in BUFFERS)
    }
    assert len(got) == 1, got

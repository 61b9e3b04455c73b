"""Every from_bytes on damaged buffers (flipped, cut, spliced bytes): a ValueError naming the blob or an
object, never a crash or another exception; declared sizes are checked against the buffer before
anything of that size is allocated; the statistics' size cap is stated in memory."""

from __future__ import annotations

import contextlib
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lga_cpp
from lga_cpp import GoalBabbling, LocalLinearMap, OnlineLGA, ReachingExperiment, ReachingParams, RewardStatistics


def _blobs() -> dict:
    rng = np.random.default_rng(0)
    s = RewardStatistics("quadratic", 4, 3)
    s.accumulate((rng.random((50, 4)) < 0.5).astype(float), rng.integers(0, 3, 50), rng.random(50))
    m = LocalLinearMap(2, 1, 0.3, seed=1)
    for _ in range(20):
        m.train(rng.random(2), rng.random(1), 0.1)
    o = OnlineLGA(seed=2)
    o.update_many(rng.normal(size=(30, 6)), rng.normal(size=(30, 3)), rng.normal(size=30))
    p = ReachingParams()
    p.epoch_samples, p.replay_size, p.replay_passes = 40, 60, 1
    e = ReachingExperiment(p, 3)
    e.run_epoch()
    return {
        RewardStatistics: s.to_bytes(),
        LocalLinearMap: m.to_bytes(),
        OnlineLGA: o.to_bytes(),
        GoalBabbling: GoalBabbling(seed=4).to_bytes(),
        ReachingExperiment: e.save(),
    }


BLOBS = _blobs()
CLASSES = list(BLOBS)


def _try(cls, data: bytes) -> None:
    with contextlib.suppress(ValueError):  # std::invalid_argument naming what was read
        cls.from_bytes(data)


@settings(max_examples=300, deadline=None)
@given(
    k=st.integers(0, len(CLASSES) - 1),
    edits=st.lists(st.tuples(st.integers(0, 1 << 20), st.integers(0, 255)), max_size=4),
    cut=st.integers(0, 1 << 20),
    splice=st.binary(max_size=16),
)
def test_fuzz_every_from_bytes(k, edits, cut, splice):
    cls = CLASSES[k]
    b = bytearray(BLOBS[cls])
    for pos, x in edits:
        b[pos % len(b)] = x
    at = cut % (len(b) + 1)
    _try(cls, bytes(b))
    _try(cls, bytes(b[:at]))
    _try(cls, bytes(b[:at]) + splice + bytes(b[at:]))


def test_intact_blobs_round_trip():
    for cls, blob in BLOBS.items():
        got = cls.from_bytes(blob)
        assert (got.save() if cls is ReachingExperiment else got.to_bytes()) == blob


def _stats_header(p: int, m: int) -> bytes:
    # magic, version 1, design 0 (quadratic), p', m', one-hot, N = 0, then a few bytes
    return b"LGARSTAT" + struct.pack("<IIqqIq", 1, 0, p, m, 1, 0) + bytes(1200)


def test_declared_sizes_are_checked_before_allocation():
    with pytest.raises(ValueError, match=r"buffer truncated or corrupt: \d+ bytes, but p' = 136, m' = 49 declare"):
        RewardStatistics.from_bytes(_stats_header(136, 49))
    # the same in a fresh process: the peak memory stays far below the 2 GB such a G would take
    code = (
        "import resource, struct, lga_cpp\n"
        f"b = {_stats_header(136, 49)!r}\n"
        "before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
        "try:\n    lga_cpp.RewardStatistics.from_bytes(b)\nexcept ValueError:\n    pass\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before)\n"
    )
    env_path = str(Path(lga_cpp.__file__).resolve().parents[1])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env={"PYTHONPATH": env_path})
    assert out.returncode == 0, out.stderr
    assert int(out.stdout.split()[-1]) < 50_000  # KiB of peak growth (a G of this size: 2,000,000)


def test_online_lga_dimensions_are_checked_before_the_maps_are_built():
    blob = bytearray(BLOBS[OnlineLGA])
    at = blob.index(b"OnlineLGA") + len("OnlineLGA") + 4 + 8  # tag, version, context_dim -> action_dim
    blob[at : at + 8] = struct.pack("<q", 936_302_870_531)  # a flipped byte of a real fuzz input
    with pytest.raises(ValueError, match=r"OnlineLGA.from_bytes: .*implausible dimensions \(6, 936302870531, 2\)"):
        OnlineLGA.from_bytes(bytes(blob))


def test_matrix_shapes_whose_product_overflows_are_refused():
    # four zero bytes spliced into a GoalBabbling state (a hypothesis find): a matrix shape whose
    # rows x columns wraps around 64 bits passed the length check and raised std::bad_alloc
    blob = BLOBS[GoalBabbling]
    with pytest.raises(ValueError, match="GoalBabbling.from_bytes: corrupt or truncated state"):
        GoalBabbling.from_bytes(blob[:33] + bytes(4) + blob[33:])


def test_parameter_cap_is_stated_in_memory():
    with pytest.raises(ValueError, match=r"38001 parameters: its Gram matrix G \(q x q\) would take 10.8 GiB"):
        RewardStatistics("quadratic", 1, 19000)
    with pytest.raises(ValueError, match="more than the 4 GiB allowed"):
        RewardStatistics("bilinear", 136, 200)

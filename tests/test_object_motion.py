"""lga_cpp.ObjectMotion: continuous object path in the upper half-annulus."""

from __future__ import annotations

import math

import numpy as np
import pytest

import lga_cpp


def test_path_stays_in_annulus_and_is_continuous():
    m = lga_cpp.ObjectMotion(seed=3)
    P = m.path(5000)
    r = np.linalg.norm(P, axis=1)
    assert r.min() >= 0.4 - 1e-9 and r.max() <= 0.9 + 1e-9
    assert P[:, 1].min() >= -1e-9
    steps = np.linalg.norm(np.diff(P, axis=0), axis=1)
    assert steps.max() <= 0.02 + 1e-12
    assert np.median(steps) == pytest.approx(0.02, abs=1e-12)
    assert m.steps == 5000


def test_deterministic_and_save_load():
    a, b = lga_cpp.ObjectMotion(seed=9), lga_cpp.ObjectMotion(seed=9)
    np.testing.assert_array_equal(a.path(300), b.path(300))
    state = a.save()
    c = lga_cpp.ObjectMotion(seed=1)
    c.load(state)
    assert c == a
    np.testing.assert_array_equal(a.path(100), c.path(100))
    with pytest.raises(ValueError, match="ObjectMotion"):
        c.load(state[:-3])


def test_angle_range_parameter():
    m = lga_cpp.ObjectMotion(angle_min=0.0, angle_max=math.pi / 2, seed=4)
    P = m.path(3000)
    assert P.min() >= -1e-9  # first quadrant only


@pytest.mark.parametrize(
    "kwargs,match",
    [
        ({"r_min": -0.1}, "r_min"),
        ({"r_max": 0.2}, "r_max"),
        ({"speed": 0.0}, "speed"),
        ({"angle_max": 0.0}, "angle_max"),
    ],
)
def test_bad_parameters_raise(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lga_cpp.ObjectMotion(**kwargs)


def _end_share(path, lo=-math.pi / 2, hi=math.pi / 2):
    from lga_cpp.reaching.metrics import object_sectors

    s = object_sectors(path, 6, lo, hi)
    return float(np.mean((s == 0) | (s == 5)))


def test_angle_exponent_puts_more_samples_at_the_ends_of_the_turned_region():
    lo, hi = -math.pi / 2, math.pi / 2
    uniform = lga_cpp.ObjectMotion(angle_min=lo, angle_max=hi, seed=2)
    ends = lga_cpp.ObjectMotion(angle_min=lo, angle_max=hi, seed=2, angle_exponent=0.5)
    assert ends.angle_exponent == 0.5 and uniform.angle_exponent == 1.0
    P, Q = uniform.path(50_000), ends.path(50_000)
    for path in (P, Q):
        r = np.linalg.norm(path, axis=1)
        assert r.min() >= 0.4 - 1e-9 and r.max() <= 0.9 + 1e-9 and path[:, 0].min() >= -1e-9
    assert _end_share(Q) > 1.3 * _end_share(P), (_end_share(P), _end_share(Q))


def test_angle_exponent_is_part_of_the_state():
    a = lga_cpp.ObjectMotion(seed=5, angle_exponent=0.6)
    a.path(100)
    b = lga_cpp.ObjectMotion(seed=5, angle_exponent=0.6)
    b.load(a.save())
    assert a == b and a != lga_cpp.ObjectMotion(seed=5)
    np.testing.assert_array_equal(a.path(50), b.path(50))
    with pytest.raises(ValueError, match="different parameters"):
        lga_cpp.ObjectMotion(seed=5).load(a.save())
    with pytest.raises(ValueError, match="angle_exponent"):
        lga_cpp.ObjectMotion(angle_exponent=0.0)

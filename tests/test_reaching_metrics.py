"""Evaluation metrics of the reaching experiment (docs/design/reaching.md §7)."""

from __future__ import annotations

import numpy as np
import pytest

from lga_cpp.reaching.metrics import epoch_metrics, linear_fit_nrmse, pc1_nrmse


def test_perfect_linear_encoding_has_zero_nrmse(rng):
    x = rng.normal(size=(500, 2))
    R = np.array([[0.3, -0.4], [0.4, 0.3]])  # rotation + scale 0.5
    internal = x @ R.T + np.array([1.0, -2.0])
    assert linear_fit_nrmse(internal, x) == pytest.approx(0.0, abs=1e-10)


def test_noise_has_nrmse_near_one(rng):
    x = rng.normal(size=(5000, 2))
    internal = rng.normal(size=(5000, 2))
    assert linear_fit_nrmse(internal, x) == pytest.approx(1.0, abs=0.02)
    assert linear_fit_nrmse(internal, x) <= 1.0  # least squares never beats... the mean (with bias)


def test_known_value_partial_encoding(rng):
    # y = u + noise with Var(u) = 1, Var(noise) = s^2: the best fit leaves the noise, NRMSE = s/sqrt(1+s^2).
    n, s = 200_000, 0.5
    u = rng.normal(size=n)
    y = u + s * rng.normal(size=n)
    assert linear_fit_nrmse(u, y) == pytest.approx(s / np.sqrt(1 + s * s), rel=0.01)


def test_pc1_picks_the_high_variance_axis(rng):
    n = 2000
    top_down = rng.normal(size=n)
    other = rng.normal(size=n)
    # internal: first axis (high variance) encodes y, second (low variance) encodes the other coordinate
    internal = np.column_stack([3.0 * top_down, 0.5 * other])
    # (the sample PC1 tilts slightly by the sample correlation of the axes: ~1e-3)
    assert pc1_nrmse(internal, top_down) == pytest.approx(0.0, abs=0.01)
    assert pc1_nrmse(internal[:, :1] @ np.array([[0.6, 0.8]]), top_down) == pytest.approx(0.0, abs=1e-9)
    internal_swapped = np.column_stack([3.0 * other, 0.5 * top_down])
    assert pc1_nrmse(internal_swapped, top_down) == pytest.approx(1.0, abs=0.05)
    # A constant internal representation encodes nothing.
    assert pc1_nrmse(np.ones((n, 2)), top_down) == pytest.approx(1.0)


def test_epoch_metrics_record(rng):
    n = 100
    hand = rng.normal(size=(n, 2))
    obj = rng.normal(size=(n, 2))
    rec = {
        "hand": hand,
        "object": obj,
        "outcome": 2 * hand,
        "goal": rng.normal(size=(n, 2)),
        "hand_contact": np.arange(n) < 25,
        "arm_contact": np.arange(n) < 60,
        "reward": np.full(n, 0.7),
        "models": {"h": 1, "f": 5},
    }
    m = epoch_metrics(3, 3000, rec)
    assert m["epoch"] == 3 and m["samples"] == 3000
    assert m["self_nrmse"] == pytest.approx(0.0, abs=1e-10)
    assert m["goal_nrmse"] > 0.8
    assert m["hand_contact"] == pytest.approx(0.25) and m["arm_contact"] == pytest.approx(0.6)
    assert m["mean_reward"] == pytest.approx(0.7)
    assert m["models"] == {"h": 1, "f": 5}


def test_bad_inputs_raise():
    with pytest.raises(ValueError, match="same number of rows"):
        linear_fit_nrmse(np.zeros((5, 2)), np.zeros((4, 2)))
    with pytest.raises(ValueError, match="non-finite"):
        linear_fit_nrmse(np.full((5, 2), np.nan), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="at least 2 samples"):
        linear_fit_nrmse(np.zeros((1, 2)), np.zeros((1, 2)))
    assert np.isnan(linear_fit_nrmse(np.random.default_rng(0).normal(size=(5, 2)), np.ones((5, 2))))


def test_contact_by_sector_known_values():
    from lga_cpp.reaching.metrics import contact_by_sector

    # Two objects at 10 deg (one contact), one at 100 deg (contact), one at 170 deg (none).
    deg = np.radians([10.0, 10.0, 100.0, 170.0])
    o = 0.6 * np.c_[np.cos(deg), np.sin(deg)]
    hit = np.array([True, False, True, False])
    ih = o + np.array([[0.1, 0.0], [0.3, 0.0], [0.0, 0.0], [0.0, 0.2]])
    rows = contact_by_sector(o, hit, ih, n_sectors=3)
    assert [r["n"] for r in rows] == [2, 1, 1]
    assert [r["from_deg"] for r in rows] == [0.0, 60.0, 120.0]
    assert rows[0]["hand_contact"] == 0.5 and rows[1]["hand_contact"] == 1.0 and rows[2]["hand_contact"] == 0.0
    assert np.isclose(rows[0]["hand_error"], 0.2) and np.isclose(rows[2]["hand_error"], 0.2)
    empty = contact_by_sector(o, hit, n_sectors=6)[2]  # 60-90 deg: no object
    assert empty["n"] == 0 and np.isnan(empty["hand_contact"]) and "hand_error" not in empty
    with pytest.raises(ValueError, match="hand_contact has 3 entries"):
        contact_by_sector(o, hit[:3])
    with pytest.raises(ValueError, match="n_sectors"):
        contact_by_sector(o, hit, n_sectors=0)
    with pytest.raises(ValueError, match="inverse_hand must have the shape"):
        contact_by_sector(o, hit, ih[:2])


def test_linear_fit_residuals_agree_with_the_nrmse(rng):
    from lga_cpp.reaching.metrics import linear_fit_residuals

    x = rng.normal(size=(400, 2))
    y = x @ np.array([[0.4, -1.0], [2.0, 0.3]]) + 0.7
    assert np.max(linear_fit_residuals(x, y)) < 1e-12  # an exact affine encoding
    noisy = y + 0.3 * rng.normal(size=y.shape)
    r = linear_fit_residuals(x, noisy)
    var = np.mean(np.sum((noisy - noisy.mean(0)) ** 2, axis=1))
    assert r.shape == (400,)
    assert np.isclose(np.sqrt(np.mean(r**2) / var), linear_fit_nrmse(x, noisy), rtol=1e-12)


def test_sectors_of_the_turned_region_and_their_minimum():
    from lga_cpp.reaching.metrics import N_SECTORS, object_sectors

    # Turned region -90° ... 90°: -80° is sector 0, -10° sector 2, 10° sector 3, 89° sector 5.
    deg = np.radians([-80.0, -80.0, -10.0, 10.0, 89.0, 89.0, 89.0, 89.0])
    o = 0.6 * np.c_[np.cos(deg), np.sin(deg)]
    assert object_sectors(o, N_SECTORS, -np.pi / 2, np.pi / 2).tolist() == [0, 0, 2, 3, 5, 5, 5, 5]
    # The default range is the upper half-annulus: -80° lies outside and maps to the nearest end.
    assert object_sectors(o[2:4], N_SECTORS).tolist() == [5, 0]
    hit = np.array([1, 0, 1, 1, 1, 1, 1, 0], dtype=bool)
    rec = {
        "hand": o,
        "object": o,
        "outcome": o,
        "goal": o,
        "hand_contact": hit,
        "arm_contact": hit,
        "reward": np.ones(len(o)),
        "action": np.array([[0.0, 0.1, 0.2]] * 6 + [[0.0, 1.5, 0.2], [-np.pi, 0.0, 0.0]]),
        "models": {},
    }
    m = epoch_metrics(1, 8, rec, angle_range=(-np.pi / 2, np.pi / 2), limits=([-np.pi, -1.5, -1.5], [np.pi, 1.5, 1.5]))
    assert m["sector_samples"] == [2, 0, 1, 1, 0, 4] and m["sector_hand_contacts"] == [1, 0, 1, 1, 0, 3]
    assert m["hand_contact"] == pytest.approx(6 / 8) and m["hand_contact_sector_min"] == pytest.approx(0.5)
    assert m["clipped_share"] == pytest.approx(2 / 8)
    assert np.isnan(epoch_metrics(1, 8, rec)["clipped_share"])  # no limits given
    with pytest.raises(ValueError, match="angle_min < angle_max"):
        object_sectors(o, 6, 1.0, 1.0)
    with pytest.raises(ValueError, match="lower and upper must have 3 entries"):
        epoch_metrics(1, 8, rec, limits=([0.0], [1.0]))


def test_goal_nrmse_parts_separate_a_curved_map_from_the_previous_hand(rng):
    from lga_cpp.reaching.metrics import goal_nrmse_parts

    o = rng.uniform(-1, 1, (4000, 2))
    rest = rng.uniform(-1, 1, (4000, 4))  # (x_{t−1}; ε)
    # A curved but faithful goal map: x̂* = D(o) with D cubic and invertible.
    curved = np.c_[o[:, 0] + 0.3 * o[:, 1] ** 2, o[:, 1] + 0.2 * o[:, 0] ** 3]
    p = goal_nrmse_parts(curved, o, rest)
    assert (
        p["linear"] > 0.05 and p["cubic"] < 0.5 * p["linear"] and p["with_rest"] == pytest.approx(p["linear"], abs=0.01)
    )
    # A linear map that mixes in the previous hand position: only the fit with it is exact.
    mixed = o @ np.array([[1.0, 0.2], [-0.3, 0.8]]) + 0.4 * rest[:, :2]
    p = goal_nrmse_parts(mixed, o, rest)
    assert p["linear"] > 0.1 and p["with_rest"] < 1e-10 and p["cubic_with_rest"] < 1e-10
    assert p["linear"] == linear_fit_nrmse(mixed, o)
    with pytest.raises(ValueError, match="same number of rows"):
        goal_nrmse_parts(mixed, o, rest[:10])

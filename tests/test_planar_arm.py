"""PlanarArm: kinematics against hand-computed postures, clipping, contacts, batching, errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lga_cpp import PlanarArm
from lga_cpp.reaching.perception import HAND_RADIUS, OBJECT_RADIUS, SEGMENT_MARGIN

PI = np.pi


def test_hand_of_known_postures():
    arm = PlanarArm()
    np.testing.assert_allclose(arm.hand(np.zeros(3)), [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(arm.hand([PI / 2, 0, 0]), [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(arm.hand([0, PI / 2, -PI / 2]), [2 / 3, 1 / 3], atol=1e-12)
    np.testing.assert_allclose(arm.hand([PI, 0, 0]), [-1.0, 0.0], atol=1e-12)


def test_joints_and_batched_hand(rng):
    arm = PlanarArm()
    Q = rng.uniform(arm.lower, arm.upper, size=(50, 3))
    J = arm.joints(Q)
    assert J.shape == (50, 4, 2)
    np.testing.assert_allclose(J[:, 0], 0.0)
    np.testing.assert_allclose(np.linalg.norm(np.diff(J, axis=1), axis=2), 1 / 3, atol=1e-12)
    np.testing.assert_allclose(J[:, 3], arm.hand(Q), atol=1e-15)
    # Against a NumPy forward kinematics.
    th = np.cumsum(Q, axis=1)
    ref = np.stack([np.cos(th).sum(1), np.sin(th).sum(1)], axis=1) / 3
    np.testing.assert_allclose(arm.hand(Q), ref, atol=1e-12)
    assert arm.joints(Q[0]).shape == (4, 2)


def test_jacobian_finite_differences(rng):
    arm = PlanarArm(lengths=[0.5, 0.3, 0.2])
    q = rng.uniform(arm.lower, arm.upper)
    h = 1e-6
    fd = np.stack([(arm.hand(q + h * e) - arm.hand(q - h * e)) / (2 * h) for e in np.eye(3)], axis=1)
    np.testing.assert_allclose(arm.jacobian(q), fd, atol=1e-8)


def test_clip_and_limits():
    arm = PlanarArm()
    np.testing.assert_array_equal(arm.clip([4.0, -2.0, 0.3]), [PI, -PI / 2, 0.3])
    np.testing.assert_array_equal(
        arm.clip([[4.0, -2.0, 0.3], [0.1, 0.2, 2.0]]), [[PI, -PI / 2, 0.3], [0.1, 0.2, PI / 2]]
    )
    assert not arm.within_limits([4.0, 0, 0])
    assert arm.within_limits([0.1, 0.2, 0.3])
    np.testing.assert_array_equal(arm.within_limits([[4.0, 0, 0], [0, 0, 0]]), [False, True])
    np.testing.assert_allclose(arm.lower, [-PI, -PI / 2, -PI / 2])
    np.testing.assert_allclose(arm.upper, [PI, PI / 2, PI / 2])


def test_sample_postures_seeded_and_within_limits():
    arm = PlanarArm()
    a = arm.sample_postures(1000, seed=4)
    np.testing.assert_array_equal(a, arm.sample_postures(1000, seed=4))
    assert not np.array_equal(a, arm.sample_postures(1000, seed=5))
    assert arm.within_limits(a).all()


def test_contacts_hand_made():
    arm = PlanarArm()
    q = np.zeros(3)  # hand at (1, 0)
    reach = OBJECT_RADIUS + HAND_RADIUS
    assert OBJECT_RADIUS == 0.1 and pytest.approx(2.5 / 24) == HAND_RADIUS and pytest.approx(1 / 48) == SEGMENT_MARGIN
    assert arm.hand_contact(q, [1 + reach - 1e-9, 0])
    assert not arm.hand_contact(q, [1 + reach + 1e-9, 0])
    # Beside the middle segment: arm contact only.
    m = OBJECT_RADIUS + SEGMENT_MARGIN
    assert arm.arm_contact(q, [0.5, m - 1e-9]) and not arm.hand_contact(q, [0.5, m - 1e-9])
    assert not arm.arm_contact(q, [0.5, m + 1e-9])
    assert arm.arm_contact(q, [0.5, 0.2], margin=0.11)
    # Batched over postures and objects with broadcasting.
    Q = np.array([[0, 0, 0], [PI, 0, 0]], dtype=float)
    np.testing.assert_array_equal(arm.hand_contact(Q, [1.0, 0.0]), [True, False])
    np.testing.assert_array_equal(arm.hand_contact(q, [[1.0, 0.0], [-1.0, 0.0]]), [True, False])
    np.testing.assert_allclose(
        arm.segment_distances(q, [0.5, 0.2]), [np.hypot(0.5 - 1 / 3, 0.2), 0.2, np.hypot(1 / 6, 0.2)]
    )


def test_bad_parameters_raise():
    with pytest.raises(ValueError, match=r"lengths\[0\] must be finite and > 0, got 0"):
        PlanarArm(lengths=0.0)
    with pytest.raises(ValueError, match=r"lengths\[1\]"):
        PlanarArm(lengths=[0.3, -1.0, 0.3])
    with pytest.raises(ValueError, match="lengths must be a number or 3 numbers"):
        PlanarArm(lengths=[0.3, 0.3])
    with pytest.raises(ValueError, match="lower < upper"):
        PlanarArm(lower=[0, 0, 0], upper=[0, 1, 1])
    arm = PlanarArm()
    with pytest.raises(ValueError, match=r"q must have shape \(3,\) or \(N, 3\)"):
        arm.hand([0.0, 0.0])
    with pytest.raises(ValueError, match="q contains a non-finite value"):
        arm.hand([0.0, np.nan, 0.0])
    with pytest.raises(ValueError, match="object_radius must be finite and >= 0"):
        arm.hand_contact(np.zeros(3), [0.0, 0.0], object_radius=-1.0)
    with pytest.raises(ValueError, match="same number of rows"):
        arm.hand_contact(np.zeros((3, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="n must be >= 0"):
        arm.sample_postures(-1, seed=0)


def test_pickle_round_trip():
    arm = PlanarArm(lengths=[0.5, 0.3, 0.2])
    back = pickle.loads(pickle.dumps(arm))
    np.testing.assert_array_equal(back.lengths, arm.lengths)
    np.testing.assert_array_equal(back.hand([0.1, 0.2, 0.3]), arm.hand([0.1, 0.2, 0.3]))
    assert "PlanarArm(lengths=(0.5" in repr(arm)

"""SceneRenderer: pixel mapping, hand disk, additive layers, absent/outside objects, errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lga_cpp import PlanarArm, SceneRenderer

PI = np.pi


def test_pixel_mapping():
    ren = SceneRenderer()
    np.testing.assert_array_equal(ren.to_pixel([0.0, 0.0]), [24, 24])
    np.testing.assert_array_equal(ren.to_pixel([0.5, -0.25]), [36, 30])  # col = 24 + 24x, row = 24 − 24y


def test_hand_disk_and_additive_overlap():
    ren = SceneRenderer()
    q = np.array([0.0, PI / 2, -PI / 2])  # hand (2/3, 1/3) -> (col 40, row 16)
    img = ren.render(q)
    assert img.dtype == np.float32 and img.shape == (48, 48)
    assert img[16, 40] == pytest.approx(0.5)
    assert img.max() == pytest.approx(0.5)
    assert img[16, 45] == 0.0 and img[11, 40] == 0.0
    assert not ren.object_layer.any()
    img = ren.render(q, PlanarArm().hand(q))
    assert img.max() == pytest.approx(1.5)
    assert img[16, 40] == pytest.approx(1.5)
    np.testing.assert_array_equal(img, ren.arm_layer + ren.object_layer)
    assert ren.object_layer.max() == pytest.approx(1.0)
    # Object disk centred where it is mapped (intensity centroid, sub-pixel).
    ren.render([PI, 0, 0], [0.3, 0.2])
    B = ren.object_layer
    rows, cols = np.indices(B.shape)
    c = np.array([(B * cols).sum(), (B * rows).sum()]) / B.sum()
    np.testing.assert_allclose(c, ren.to_pixel([0.3, 0.2]), atol=0.1)


def test_object_absent_or_outside_is_safe():
    ren = SceneRenderer()
    a = ren.render([0.2, 0.3, 0.4], None)
    b = ren.render([0.2, 0.3, 0.4], [1e9, -1e9])
    np.testing.assert_array_equal(a, b)
    far = SceneRenderer(PlanarArm(lengths=1e6))
    img = far.render([0.3, 0.1, -0.2], [5.0, 5.0])
    assert np.isfinite(img).all() and img.max() <= 0.5 + 1e-6


def test_parameters_and_errors():
    ren = SceneRenderer(size=64, pixels_per_unit=32, hand_radius_px=3, arm_intensity=0.25)
    assert ren.render(np.zeros(3)).shape == (64, 64)
    assert ren.render(np.zeros(3)).max() == pytest.approx(0.25)
    with pytest.raises(ValueError, match="size must be a positive even number"):
        SceneRenderer(size=47)
    with pytest.raises(ValueError, match="pixels_per_unit must be finite and > 0, got -1"):
        SceneRenderer(pixels_per_unit=-1)
    with pytest.raises(ValueError, match="object_radius_px"):
        SceneRenderer(object_radius_px=np.nan)
    with pytest.raises(ValueError, match=r"q must have 3 entries"):
        SceneRenderer().render([0.0, 0.0])
    with pytest.raises(ValueError, match="o contains a non-finite value"):
        SceneRenderer().render(np.zeros(3), [np.inf, 0.0])
    with pytest.raises(ValueError, match="o must have 2 entries"):
        SceneRenderer().render(np.zeros(3), [0.0, 0.0, 0.0])


def test_hand_intensity_of_its_own():
    # By default the hand disk follows the segments' intensity; given, it scales the disk alone.
    q = np.array([0.0, np.pi / 2, -np.pi / 2])  # hand at pixel (40, 16), segments far from it
    assert SceneRenderer(arm_intensity=0.25).hand_intensity == 0.25
    bright = SceneRenderer(hand_intensity=1.0)
    assert bright.hand_intensity == 1.0 and bright.arm_intensity == 0.5
    img, ref = bright.render(q), SceneRenderer().render(q)
    assert img[16, 40] == pytest.approx(1.0) and ref[16, 40] == pytest.approx(0.5)
    no_hand = SceneRenderer(hand_radius_px=0).render(q)
    far = no_hand > 0  # the segments' pixels outside the disk keep 0.5 of coverage
    far &= SceneRenderer(arm_intensity=0.0, hand_intensity=1.0).render(q) == 0
    assert far.sum() > 10
    np.testing.assert_array_equal(img[far], ref[far])
    again = pickle.loads(pickle.dumps(bright))
    assert again.hand_intensity == 1.0
    np.testing.assert_array_equal(again.render(q), img)
    # a pickle of 7 fields predates hand_intensity: the hand at the arm's intensity
    state = bright.__getstate__()
    assert len(state) == 8
    old = SceneRenderer.__new__(SceneRenderer)
    old.__setstate__(state[:5] + (0.3,) + state[6:7])
    assert old.hand_intensity == 0.3 and old.arm_intensity == 0.3
    with pytest.raises(ValueError, match="hand_intensity must be finite and >= 0, got -1"):
        SceneRenderer(hand_intensity=-1)

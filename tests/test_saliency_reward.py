"""SaliencyReward: the acceptance tests (docs/design/reaching.md §3), agreement with the
same pipeline in opencv-python, degenerate scenes, bad inputs."""

from __future__ import annotations

import threading

import cv2  # opencv-python-headless (the peers extra): the agreement peer
import numpy as np
import pytest

from lga_cpp import REACHING_REWARD_NORMALISER, PlanarArm, SaliencyReward, SceneRenderer, sample_objects
from lga_cpp.reaching.perception import SALIENCY_NORMALISER


def cv2_reward(img: np.ndarray, C: float = SALIENCY_NORMALISER) -> tuple[float, np.ndarray]:
    """The renderer and saliency pipeline written directly in opencv-python."""
    L = [img.astype(np.float32)]
    for _ in range(4):
        L.append(cv2.pyrDown(L[-1]))
    U = []
    for k, lev in enumerate(L):
        u = lev
        for _ in range(k):
            u = cv2.pyrUp(u)
        U.append(u)
    S = sum(np.abs(U[i] - U[j]) for i in range(5) for j in range(i + 1, 5))
    Sm = cv2.GaussianBlur(S, (0, 0), 10, borderType=cv2.BORDER_CONSTANT)
    return float(Sm.max()) / C, Sm


def test_agrees_with_opencv_python(rng):
    s = SaliencyReward()
    arm = PlanarArm()
    for o in sample_objects(20, rng):
        q = rng.uniform(arm.lower, arm.upper)
        r = s.reward(q, o)
        m = s.maps()
        ref, Sm = cv2_reward(m["image"])
        assert r == pytest.approx(ref, abs=2e-6)
        np.testing.assert_allclose(m["smoothed"], Sm, atol=1e-6)
        assert m["reward"] == r and m["max_saliency"] == pytest.approx(r * s.normaliser)
        col, row = m["argmax"]
        assert m["smoothed"][row, col] == m["smoothed"].max()
        assert [lv.shape for lv in m["levels"]] == [(48, 48), (24, 24), (12, 12), (6, 6), (3, 3)]
        assert all(u.shape == (48, 48) for u in m["upsampled"])


# The scenes of the acceptance tests: (object angle range, distal joint limit, hand intensity, C).
# The upper half-annulus with ±π/2 is the paper-era scene; the turned region −90°…90° is that of
# `lga reach` (docs/design/reaching.md §1), with ±π/2 and with ±3π/4, and with the hand disk at the
# segments' intensity 0.5 or at 1.0 with its own normaliser (§2, §3).
SCENES = {
    "upper, ±π/2": ((0.0, np.pi), np.pi / 2, 0.5, SALIENCY_NORMALISER),
    "turned, ±π/2": ((-np.pi / 2, np.pi / 2), np.pi / 2, 0.5, SALIENCY_NORMALISER),
    "turned, ±3π/4": ((-np.pi / 2, np.pi / 2), 3 * np.pi / 4, 0.5, SALIENCY_NORMALISER),
    "turned, ±3π/4, bright hand": ((-np.pi / 2, np.pi / 2), 3 * np.pi / 4, 1.0, REACHING_REWARD_NORMALISER),
}


@pytest.mark.parametrize("scene", list(SCENES))
def test_acceptance_best_posture_has_the_hand_in_the_object(scene):
    """Spec: for 50 random objects the best of 5000 random postures has ‖hand − o‖ <= 0.1 for >= 48;
    median reward hand contact > elbow/wrist-only contact > no contact; rewards in [0, 1.1]."""
    (lo, hi), limit, hand_intensity, C = SCENES[scene]
    rng = np.random.default_rng(2026)
    arm = PlanarArm(lower=[-np.pi, -limit, -limit], upper=[np.pi, limit, limit])
    s = SaliencyReward(SceneRenderer(arm, hand_intensity=hand_intensity), normaliser=C)
    objs = sample_objects(50, rng, angle_min=lo, angle_max=hi)
    inside = 0
    hand, armonly, none_ = [], [], []
    for o in objs:
        Q = rng.uniform(arm.lower, arm.upper, size=(5000, 3))
        r = s.rewards(Q, o, n_threads=2)
        assert r.min() >= 0.0 and r.max() <= 1.1
        best = Q[np.argmax(r)]
        inside += np.linalg.norm(arm.hand(best) - o) <= 0.1
        hc = arm.hand_contact(Q, o)
        ac = arm.arm_contact(Q, o)
        hand.append(r[hc])
        armonly.append(r[ac & ~hc])
        none_.append(r[~ac])
    assert inside >= 48, inside
    mh, ma, mn = (float(np.median(np.concatenate(v))) for v in (hand, armonly, none_))
    assert mh > ma > mn, (mh, ma, mn)
    assert 0.85 < mh < 1.0  # C puts hand-contact rewards just below 1


@pytest.mark.parametrize("hand_intensity", [0.5, 1.0])
@pytest.mark.parametrize("o", [[0.3, 0.6], [0.6, -0.3]])  # in the upper and in the turned region
def test_reward_decreases_with_hand_object_distance(rng, o, hand_intensity):
    from scipy.stats import spearmanr

    arm = PlanarArm()
    s = SaliencyReward(SceneRenderer(arm, hand_intensity=hand_intensity))
    o = np.array(o)
    Q = rng.uniform(arm.lower, arm.upper, size=(3000, 3))
    r = s.rewards(Q, o)
    d = np.linalg.norm(arm.hand(Q) - o, axis=1)
    # A brighter hand is salient on its own as well, more so away from the image border, so the
    # ordering by distance is a little weaker (measured: -0.89 here, median -0.944 over 50 objects)
    assert spearmanr(r, d)[0] < (-0.9 if hand_intensity == 0.5 else -0.85)


def test_batched_rewards_match_single_and_broadcast(rng):
    arm = PlanarArm()
    s = SaliencyReward()
    Q = rng.uniform(arm.lower, arm.upper, size=(40, 3))
    O = sample_objects(40, rng)
    r = s.rewards(Q, O)
    np.testing.assert_array_equal(r, [s.reward(q, o) for q, o in zip(Q, O)])
    np.testing.assert_array_equal(s.rewards(Q, O[0]), s.rewards(Q, O[:1]))
    np.testing.assert_array_equal(s.rewards(Q, O[0]), [s.reward(q, O[0]) for q in Q])
    Qb = np.tile(Q, (10, 1))  # 400 rows over 3 threads
    np.testing.assert_array_equal(s.rewards(Qb, O[0], n_threads=3), np.tile(s.rewards(Q, O[0]), 10))
    with pytest.raises(ValueError, match="n_threads must be >= 1, got 0"):
        s.rewards(Q, O, n_threads=0)
    # Threads share one SaliencyReward safely (each batched call works on its own buffers).
    out = [None] * 4

    def work(i):
        out[i] = s.rewards(Q, O)

    ts = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    for o in out:
        np.testing.assert_array_equal(o, r)


def test_degenerate_scenes_are_finite():
    s = SaliencyReward()
    assert s.score(np.zeros((48, 48), np.float32)) == 0.0
    assert np.isfinite(s.score(np.ones((48, 48))))  # float64 accepted
    assert np.isfinite(s.reward([0.1, 0.2, 0.3]))  # no object
    assert np.isfinite(s.reward([0.1, 0.2, 0.3], [40.0, -40.0]))  # object outside
    far = SaliencyReward(SceneRenderer(PlanarArm(lengths=1e3)))
    assert np.isfinite(far.reward([0.0, 0.0, 0.0], [5.0, 5.0]))
    # Non-contiguous input is accepted (copied).
    big = np.zeros((48, 96), np.float32)
    big[20:25, 40:45] = 1.0
    assert s.score(big[:, ::2]) == pytest.approx(s.score(np.ascontiguousarray(big[:, ::2])))


def test_mirrored_border_moves_saliency_to_the_edge():
    img = SceneRenderer().render([0.0, 0.0, 0.0], [0.95, 0.0])  # hand and object at the right edge
    zero = SaliencyReward().score(img)
    mirrored = SaliencyReward(constant_border=False).score(img)
    assert mirrored > 1.3 * zero


def test_bad_inputs_raise():
    s = SaliencyReward()
    with pytest.raises(ValueError, match="image must be 48x48, got 47x48"):
        s.score(np.zeros((47, 48), np.float32))
    with pytest.raises(ValueError, match="image must be float32 or float64, got dtype uint8"):
        s.score(np.zeros((48, 48), np.uint8))
    with pytest.raises(ValueError, match="image must be a 2-D array"):
        s.score(np.zeros((48, 48, 3), np.float32))
    bad = np.zeros((48, 48), np.float32)
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        s.score(bad)
    with pytest.raises(ValueError, match="Q must have 3 columns"):
        s.rewards(np.zeros((5, 2)), np.zeros(2))
    with pytest.raises(ValueError, match="O must have 1 row or as many rows as Q"):
        s.rewards(np.zeros((5, 3)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="Q contains a non-finite value"):
        s.rewards(np.full((2, 3), np.nan), np.zeros(2))
    with pytest.raises(ValueError, match="sigma must be finite and > 0, got 0"):
        SaliencyReward(sigma=0.0)
    with pytest.raises(ValueError, match="normaliser must be finite and > 0"):
        SaliencyReward(normaliser=0.0)
    with pytest.raises(ValueError, match=r"divisible by 2\^\(levels - 1\)"):
        SaliencyReward(levels=6)
    with pytest.raises(ValueError, match="n must be >= 0, got -1"):
        sample_objects(-1, np.random.default_rng(0))


def test_pickle_round_trip():
    import pickle

    s = SaliencyReward(SceneRenderer(PlanarArm(lengths=[0.4, 0.3, 0.3]), hand_radius_px=3.0), sigma=8.0, normaliser=0.5)
    back = pickle.loads(pickle.dumps(s))
    assert back.sigma == 8.0 and back.normaliser == 0.5 and back.renderer.hand_radius_px == 3.0
    np.testing.assert_array_equal(back.renderer.arm.lengths, [0.4, 0.3, 0.3])
    assert back.reward([0.1, 0.2, 0.3], [0.4, 0.4]) == s.reward([0.1, 0.2, 0.3], [0.4, 0.4])
    assert "SaliencyReward(levels=5" in repr(s)

"""lga_cpp.GoalBabbling: weights on hand-made cases, the noise process, action = clip(g + E),
the training step, pickling, errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lga_cpp import GoalBabbling

Z2, Z3 = np.zeros(2), np.zeros(3)
LIMITS = dict(lower=[-np.pi, -np.pi / 2, -np.pi / 2], upper=[np.pi, np.pi / 2, np.pi / 2])


def test_weights_hand_made_cases():
    da = np.array([0.3, 0.4, 0.0])  # |da| = 0.5
    assert GoalBabbling.weights([0.1, 0], Z2, [0.3, 0], Z2, da, Z3) == pytest.approx((1.0, 0.2))
    assert GoalBabbling.weights([-0.1, 0], Z2, [0.3, 0], Z2, da, Z3) == pytest.approx((0.0, 0.2))
    assert GoalBabbling.weights([0, 0.1], Z2, [0.3, 0], Z2, da, Z3) == pytest.approx((0.5, 0.2))
    assert GoalBabbling.weights(Z2, Z2, [0.3, 0], Z2, da, Z3) == (0.5, 0.0)  # zero movement
    assert GoalBabbling.weights([0.1, 0], Z2, Z2, Z2, da, Z3) == pytest.approx((0.5, 0.2))
    assert GoalBabbling.weights([0.1, 0], Z2, [0.3, 0], Z2, Z3, Z3)[1] == 0.0  # |da| = 0


def test_train_clips_efficiency_and_moves_g_toward_a():
    gb = GoalBabbling()
    home = gb.home
    np.testing.assert_allclose(home, [0, np.pi / 4, np.pi / 4])
    a = home + [0.1, 0, 0]
    x = np.array([0.2, 0.0])
    assert gb.train(x, Z2, [1.0, 0], Z2, a, home) == 1.0  # w_eff = 0.2/0.1 -> clipped to 1
    assert gb.n_clipped == 1 and gb.last_w_eff == 1.0 and gb.n_models == 1
    np.testing.assert_allclose(gb.inverse(x), home + gb.eta * (a - home), atol=1e-15)


def test_action_is_clipped_inverse_plus_noise():
    gb = GoalBabbling(sigma=1.0, seed=3, **LIMITS)
    lo, hi = np.array(LIMITS["lower"]), np.array(LIMITS["upper"])
    hits = 0
    for t in range(100):
        goal = np.array([np.cos(t), np.sin(t)])
        raw = gb.inverse(goal) + gb.noise(goal)
        np.testing.assert_allclose(gb.noise(goal), gb.noise_matrix @ goal + gb.noise_offset, atol=1e-15)
        a = gb.action(goal)
        np.testing.assert_allclose(a, np.clip(raw, lo, hi), atol=1e-15)
        hits += not np.array_equal(raw, a)
    assert hits > 5


def test_noise_variance_stays_sigma_squared():
    sigma = 0.15
    samples = []
    for seed in range(200):
        gb = GoalBabbling(seed=seed)
        for _ in range(300):
            gb.advance_noise()
        samples += [gb.noise_matrix.ravel(), gb.noise_offset]
    v = np.concatenate(samples)
    assert v.size == 1800
    assert np.mean(v**2) / sigma**2 == pytest.approx(1.0, abs=0.12)


def test_goal_babbling_loop_pickles_and_continues_identically(rng):
    gb = GoalBabbling(seed=7, **LIMITS)

    def run(g, steps, t0, state):
        ws = []
        for t in range(t0, t0 + steps):
            goal = 0.3 * np.array([np.cos(0.05 * t), np.sin(0.05 * t)])
            a = g.action(goal)
            x = np.array([0.3 * a[0] + 0.1 * a[1], 0.2 * a[2] - 0.1 * a[1]])
            ws.append(g.train(x, state["x"], goal, state["g"], a, state["a"]))
            state.update(x=x, g=goal, a=a)
        return ws

    s = dict(x=Z2, g=Z2, a=gb.home)
    run(gb, 200, 0, s)
    c = pickle.loads(pickle.dumps(gb))
    assert c == gb
    s2 = dict(s)
    assert run(gb, 200, 200, s) == run(c, 200, 200, s2)
    assert gb.to_bytes() == c.to_bytes()
    assert gb.n_models > 3


def test_paper_radius_available():
    assert GoalBabbling.PAPER_RADIUS == 0.15 and GoalBabbling.DEFAULT_RADIUS == 0.06
    assert GoalBabbling(radius=GoalBabbling.PAPER_RADIUS).radius == 0.15


def test_bad_parameters_and_inputs_raise():
    with pytest.raises(ValueError, match="radius must be a positive finite number, got 0"):
        GoalBabbling(radius=0)
    with pytest.raises(ValueError, match="home must have length action_dim = 3, got 2"):
        GoalBabbling(home=[0.0, 0.0])
    with pytest.raises(ValueError, match="home must lie within"):
        GoalBabbling(lower=[1, 1, 1], upper=[2, 2, 2])
    with pytest.raises(ValueError, match="home_probability must be in"):
        GoalBabbling(home_probability=2)
    gb = GoalBabbling()
    with pytest.raises(ValueError, match="goal must have length 2, got 3"):
        gb.action(np.zeros(3))
    with pytest.raises(ValueError, match="a must have length 3, got 2"):
        gb.train(Z2, Z2, Z2, Z2, Z2, Z3)
    with pytest.raises(ValueError, match="goal contains a non-finite value"):
        gb.inverse(np.array([np.nan, 0.0]))


def test_replay_is_seeded_consolidation_of_train_steps():
    # Two stored pairs (one per row, with its predecessor), one pass: g equals one of the two
    # orders of train() on the rows; the counters stay; seeded; errors name the argument.
    X = np.array([[0.10, 0.00], [0.02, 0.05]])
    Xp = np.array([[0.05, 0.00], [0.00, 0.00]])
    G = np.array([[0.30, 0.01], [0.00, 0.20]])
    A = np.array([[0.3, 0.9, 0.7], [-0.2, 0.8, 0.9]])
    Ap = np.tile([0.0, 0.785, 0.785], (2, 1))
    base = GoalBabbling(seed=3, **LIMITS)
    outcomes = []
    for order in ([0, 1], [1, 0]):
        g = pickle.loads(pickle.dumps(base))
        w = [g.train(X[i], Xp[i], G[i], Z2, A[i], Ap[i]) for i in order]
        outcomes.append((g, np.mean(w)))
    assert outcomes[0][0].model != outcomes[1][0].model
    g = pickle.loads(pickle.dumps(base))
    w = g.replay(X, Xp, G, np.zeros_like(G), A, Ap, passes=1, seed=5)
    assert sum(w == ow and g.model == o.model for o, ow in outcomes) == 1
    assert g.n_trained == 0 and g.n_clipped == 0
    h = pickle.loads(pickle.dumps(base))
    h.replay(X, Xp, G, np.zeros_like(G), A, Ap, passes=1, seed=5)
    assert h == g and h.model == g.model
    assert base.replay(X[:0], Xp[:0], G[:0], G[:0], A[:0], Ap[:0]) == 0.0
    with pytest.raises(ValueError, match="a_prev must be 2 x 3"):
        base.replay(X, Xp, G, G, A, Ap[:1])
    with pytest.raises(ValueError, match="passes must be >= 0, got -2"):
        base.replay(X, Xp, G, G, A, Ap, passes=-2)
    with pytest.raises(ValueError, match="goal"):
        base.replay(X, Xp, np.full_like(G, np.nan), G, A, Ap)

"""lga_cpp.OnlineLGA: the reward model identity, the update as a gradient step (eps = 0), batching,
pickling / bit-identical continuation, and errors."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from lga_cpp import LocalLinearMap, OnlineLGA

SMALL = dict(context_dim=3, action_dim=2, radius_h=0.8, radius_f=0.5, radius_ec=0.6, radius_ea=0.6, init_sd=0.3)


def toy_samples(rng, n):
    C = rng.uniform(-1, 1, (n, 3))
    A = rng.uniform(-1, 1, (n, 2))
    r = -((C[:, :2] - A) ** 2).sum(axis=1)
    return C, A, r


def test_predict_is_latent_distance_plus_efforts(rng):
    m = OnlineLGA(**SMALL, seed=1)
    m.update_many(*toy_samples(rng, 300))
    C, A, _ = toy_samples(rng, 10)
    expect = [
        -np.sum((m.goal(c) - m.outcome(a)) ** 2) + m.effort_context(c) + m.effort_action(a) + m.bias
        for c, a in zip(C, A)
    ]
    np.testing.assert_allclose(m.predict(C, A), expect, atol=1e-12)
    np.testing.assert_allclose(m.goals(C), [m.goal(c) for c in C], atol=0)
    np.testing.assert_allclose(m.outcomes(A), [m.outcome(a) for a in A], atol=0)


def test_update_steps_k_by_gradient_and_f_by_the_spec_rule(rng):
    """eps = 0: dk = eta_c e (= -eta_c d(e^2/2)/dk) and d theta_f = eta_d e (x^* - x^)^T df^/dtheta_f.
    (The full finite-difference check over every parameter of all four maps is the gtest
    OnlineLGA.UpdateWithZeroEpsilonIsAGradientStepOnHalfSquaredError.)"""
    m = OnlineLGA(**SMALL, epsilon=0.0, seed=2)
    C, A, r = toy_samples(rng, 300)
    m.update_many(C, A, r)
    c, a, rr = C[5], A[7], 0.3
    e = rr - m.predict(c, a)
    # k: dL/dk = -e
    k0 = m.bias
    err = m.update(c, a, rr)
    assert err == pytest.approx(e, abs=1e-14)
    assert m.bias - k0 == pytest.approx(m.params["eta_c"] * e, rel=1e-12)
    # f^: the change of x^ = f^(a) equals -eta_d/2 * (dy/dtheta)(dy/dtheta)^T grad_x L, grad_x L = 2 e (x^*-x^)
    m2 = OnlineLGA(**SMALL, epsilon=0.0, seed=2)
    m2.update_many(C, A, r)
    f = m2.f
    xs, xh = m2.goal(c), m2.outcome(a)
    g = f.parameter_gradient(a, e * (xs - xh))  # (x^* - x^)^T df/dtheta times e
    m2.update(c, a, rr)
    np.testing.assert_allclose(m2.f.parameters() - f.parameters(), m2.params["eta_d"] * g, atol=1e-14)


def test_learns_a_toy_distance_reward(rng):
    m = OnlineLGA(**SMALL, epsilon=0.0, eta_d=0.05, eta_c=0.02, seed=3)
    C, A, r = toy_samples(rng, 20000)
    e = m.update_many(C, A, r)
    assert np.mean(e[-1000:] ** 2) < 0.1 * np.mean(e[:1000] ** 2)
    assert m.n_updates == 20000
    counts = m.model_counts
    assert set(counts) == {"h", "f", "ec", "ea"} and all(v > 0 for v in counts.values())
    assert isinstance(m.h, LocalLinearMap) and m.h.n_models == counts["h"]


def test_partial_fit_returns_self_and_equals_update_many(rng):
    C, A, r = toy_samples(rng, 200)
    a, b = OnlineLGA(**SMALL, seed=4), OnlineLGA(**SMALL, seed=4)
    assert a.partial_fit(C, A, r) is a
    b.update_many(C, A, r)
    assert a == b


def test_replay_is_seeded_consolidation_of_plain_updates(rng):
    C, A, r = toy_samples(rng, 300)
    base = OnlineLGA(**SMALL, seed=4)
    base.update_many(C, A, r)
    # One pass over two rows is one of the two orders of plain updates, bit for bit, and returns
    # the mean e^2 of those updates.
    outcomes = []
    for order in ([0, 1], [1, 0]):
        m = pickle.loads(pickle.dumps(base))
        e = [m.update(C[i], A[i], r[i]) for i in order]
        outcomes.append((m, np.mean(np.square(e))))
    m = pickle.loads(pickle.dumps(base))
    mse = m.replay(C[:2], A[:2], r[:2], passes=1, seed=3)
    match = [mse == o_mse and m == o for o, o_mse in outcomes]
    assert sum(match) == 1
    # Seeded and deterministic; another seed gives other orders.
    a, b, c = (pickle.loads(pickle.dumps(base)) for _ in range(3))
    assert a.replay(C, A, r, passes=3, seed=7) == b.replay(C, A, r, passes=3, seed=7) and a == b
    c.replay(C, A, r, passes=3, seed=8)
    assert c != a
    assert base.replay(C[:0], A[:0], r[:0]) == 0.0
    with pytest.raises(ValueError, match="passes must be >= 0, got -1"):
        base.replay(C, A, r, passes=-1)
    with pytest.raises(ValueError, match="A must have action_dim = 2 columns, got 3"):
        base.replay(C, C, r)
    with pytest.raises(ValueError, match="r must be finite|non-finite|finite"):
        base.replay(C, A, np.full(len(r), np.nan))


def test_pickle_continues_bit_identically(rng):
    m = OnlineLGA(seed=5)  # the reaching experiment's defaults
    C, A = rng.normal(0, 0.5, (500, 6)), rng.normal(0, 0.8, (500, 3))
    m.update_many(C, A, rng.uniform(size=500))
    c = pickle.loads(pickle.dumps(m))
    assert c == m
    C2, A2, R2 = rng.normal(0, 0.5, (300, 6)), rng.normal(0, 0.8, (300, 3)), rng.uniform(size=300)
    np.testing.assert_array_equal(m.update_many(C2, A2, R2), c.update_many(C2, A2, R2))
    assert m.to_bytes() == c.to_bytes()


def test_defaults_are_the_papers():
    p = OnlineLGA().params
    assert (p["radius_h"], p["radius_f"], p["radius_ec"], p["radius_ea"]) == (2.0, 0.25, 0.5, 0.5)
    assert (p["eta_d"], p["eta_c"], p["epsilon"]) == (0.015, 0.005, 0.05)
    assert (p["context_dim"], p["action_dim"], p["latent_dim"]) == (6, 3, 2)


def test_bad_parameters_and_inputs_raise():
    with pytest.raises(ValueError, match="radius_f must be a positive finite number, got -1"):
        OnlineLGA(radius_f=-1)
    with pytest.raises(ValueError, match="latent_dim must be >= 1, got 0"):
        OnlineLGA(latent_dim=0)
    with pytest.raises(ValueError, match="epsilon must be finite and >= 0"):
        OnlineLGA(epsilon=np.inf)
    m = OnlineLGA()
    with pytest.raises(ValueError, match="context c must have length context_dim = 6, got 5"):
        m.update(np.zeros(5), np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="C, A, R must have the same number of rows"):
        m.update_many(np.zeros((3, 6)), np.zeros((2, 3)), np.zeros(3))
    with pytest.raises(ValueError, match="r must be finite"):
        m.update(np.zeros(6), np.zeros(3), np.nan)
    with pytest.raises(ValueError, match="A must have action_dim = 3 columns, got 2"):
        m.outcomes(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="truncated"):
        OnlineLGA.from_bytes(m.to_bytes()[:40])


def test_concurrent_threads_on_one_object_do_not_corrupt_it(rng):
    """Batched calls release the GIL on a private copy: another thread using the same object
    meanwhile sees a consistent state, and the result equals the sequential run."""
    import threading

    C, A, r = toy_samples(rng, 4000)
    m = OnlineLGA(**SMALL, seed=6)
    ref = OnlineLGA(**SMALL, seed=6)
    ref.update_many(C, A, r)
    seen = []

    def reader():
        for _ in range(20):
            seen.append(m.goals(C[:300]).shape)
            m.predict(C[0], A[0])

    t = threading.Thread(target=reader)
    t.start()
    m.update_many(C, A, r)
    t.join()
    assert seen == [(300, 2)] * 20
    assert m == ref

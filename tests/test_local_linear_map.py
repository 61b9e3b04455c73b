"""lga_cpp.LocalLinearMap through the Python boundary: formula, derivatives, insertion, search
modes, pickling, and errors that name the argument."""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from lga_cpp import LocalLinearMap


def random_map(rng, din=3, dout=2, r=0.5, n=50, width=1.0, cutoff=3.0):
    m = LocalLinearMap(din, dout, r, cutoff=cutoff)
    for _ in range(n):
        m.add_model(rng.uniform(-width, width, din), rng.normal(size=dout), rng.normal(size=(dout, din)))
    return m


def reference(m, x):
    z = -((m.centres - x) ** 2).sum(axis=1) / m.radius**2
    phi = np.exp(z - z.max())
    phi /= phi.sum()
    local = m.offsets + np.einsum("kij,kj->ki", m.matrices, x - m.centres)
    return phi @ local


def test_output_is_the_softmax_weighted_local_models(rng):
    m = random_map(rng, cutoff=1e3)
    for x in rng.normal(size=(10, 3)):
        np.testing.assert_allclose(m.predict(x), reference(m, x), atol=1e-12)
    X = rng.normal(size=(6, 3))
    np.testing.assert_allclose(m.predict(X), np.array([m.predict(x) for x in X]), atol=0)
    assert m.predict(X).shape == (6, 2)


def test_jacobian_matches_finite_differences(rng):
    m = random_map(rng)
    x = m.centres[4] + 0.05 * rng.normal(size=3)
    J = m.jacobian(x)
    h = 1e-6
    fd = np.column_stack([(m.predict(x + h * e) - m.predict(x - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(J, fd, atol=1e-6)


def test_insertion_keeps_value_and_slope(rng):
    m = random_map(rng, r=0.3, n=10, cutoff=1e3)
    x = np.array([0.9, -0.9, 0.9])
    assert m.nearest_distance(x) > m.radius
    y0, J0 = m.predict(x), m.jacobian(x)
    assert m.ensure_model(x)
    assert m.n_models == 11 and len(m) == 11
    np.testing.assert_allclose(m.predict(x), y0, atol=1e-12)
    np.testing.assert_allclose(m.jacobian(x), J0, atol=1e-10)
    assert not m.ensure_model(x)


def test_update_is_eta_times_parameter_gradient(rng):
    m = random_map(rng)
    x = m.centres[0] + 0.01
    u = rng.normal(size=2)
    theta = m.parameters()
    g = m.parameter_gradient(x, u)
    # d(u.y)/dtheta by finite differences (y is linear in theta)
    for p in rng.choice(theta.size, 20, replace=False):
        tp = theta.copy()
        tp[p] += 1e-4
        m.set_parameters(tp)
        fp = u @ m.predict(x)
        m.set_parameters(theta)
        assert (fp - u @ m.predict(x)) / 1e-4 == pytest.approx(g[p], abs=1e-8)
    m.update(x, u, 0.2)
    np.testing.assert_allclose(m.parameters(), theta + 0.2 * g, atol=1e-14)


@pytest.mark.parametrize("mode", ["auto", "occupied_cells", "neighbour_cells"])
def test_search_modes_equal_brute_force(rng, mode):
    m = random_map(rng, din=6, r=0.5, n=800, width=1.5)
    X = np.vstack([m.centres[:20] + 0.1 * rng.normal(size=(20, 6)), rng.normal(size=(20, 6))])
    m.neighbour_search = "brute"
    yb = m.predict(X)
    nb = [m.neighbours(x) for x in X]
    m.neighbour_search = mode
    assert m.neighbour_search == mode
    np.testing.assert_allclose(m.predict(X), yb, atol=1e-12)
    assert [m.neighbours(x) for x in X] == nb


def test_far_from_every_centre_is_finite(rng):
    m = random_map(rng, r=0.05)
    x = np.array([1e5, -1e5, 3e4])
    assert np.isfinite(m.predict(x)).all()
    w = m.weights(x)
    assert w.sum() == pytest.approx(1.0) and (w >= 0).all()


def test_empty_map_is_init_value_then_random_first_model():
    m = LocalLinearMap(2, 3, 0.1, init_value=[1.0, 2.0, 3.0], init_sd=0.01, seed=4)
    np.testing.assert_array_equal(m.predict(np.zeros(2)), [1, 2, 3])
    m.ensure_model(np.zeros(2))
    assert 0 < np.abs(m.offsets[0] - [1, 2, 3]).max() < 0.1
    assert 0 < np.abs(m.matrices[0]).max() < 0.1


def test_pickle_and_copy_continue_identically(rng):
    m = LocalLinearMap(3, 2, 0.3, init_sd=0.01, seed=1)
    for _ in range(200):
        m.update(rng.normal(size=3), rng.normal(size=2), 0.1)
    clones = [pickle.loads(pickle.dumps(m)), copy.deepcopy(m), LocalLinearMap.from_bytes(m.to_bytes())]
    X, U = rng.normal(size=(100, 3)), rng.normal(size=(100, 2))
    for x, u in zip(X, U):
        for c in [m, *clones]:
            c.update(x, u, 0.1)
    assert all(c == m for c in clones)
    assert all(c.to_bytes() == m.to_bytes() for c in clones)


def test_bad_parameters_and_inputs_raise():
    with pytest.raises(ValueError, match="radius must be a positive finite number, got 0"):
        LocalLinearMap(2, 1, 0.0)
    with pytest.raises(ValueError, match="input_dim must be >= 1, got 0"):
        LocalLinearMap(0, 1, 1.0)
    with pytest.raises(ValueError, match="cutoff must be"):
        LocalLinearMap(2, 1, 1.0, cutoff=0.5)
    m = LocalLinearMap(2, 1, 0.5)
    with pytest.raises(ValueError, match="x must have length input_dim = 2, got 3"):
        m.predict(np.zeros(3))
    with pytest.raises(ValueError, match="X must have input_dim = 2 columns, got 3"):
        m.predict(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="x must be a 1-D array"):
        m.update(np.zeros((1, 2)), np.zeros(1), 0.1)
    with pytest.raises(ValueError, match="x contains a non-finite value"):
        m.update(np.array([0.0, np.nan]), np.zeros(1), 0.1)
    with pytest.raises(ValueError, match="neighbour_search must be"):
        m.neighbour_search = "kd-tree"
    with pytest.raises(IndexError):
        _ = LocalLinearMap(2, 1, 0.5).centres[0]
    with pytest.raises(ValueError, match="truncated"):
        LocalLinearMap.from_bytes(m.to_bytes()[:-5])

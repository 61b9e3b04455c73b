"""Inputs of the recommender functions that used to be coerced silently: float indices, a W_ of the
wrong height, non-integer action counts, non-real rewards -- now ValueErrors naming the argument."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from lga_cpp import BilinearRewardRegressor, model_recommend, model_recommend_many
from lga_cpp.recommend import AffinePolicy


@pytest.fixture
def policy():
    return AffinePolicy(method="x", n=0, W_=np.arange(6.0).reshape(3, 2), bias_=np.zeros(2))


def test_model_recommend_refuses_float_pool_indices(policy):
    c = sp.csr_matrix(np.eye(3)[:1])
    assert model_recommend(policy, [0, 2], [0, 1], contexts=c).tolist() == [1]
    with pytest.raises(ValueError, match="pool_indices must be integer indices, got dtype float64"):
        model_recommend(policy, [0, 2], [0.9, 2.7], contexts=c)
    with pytest.raises(ValueError, match="pool_indptr must be integer indices"):
        model_recommend(np.zeros((1, 2)), np.array([0.0, 2.0]), [0, 1])
    with pytest.raises(ValueError, match="pool_indices must be integer indices"):
        model_recommend_many([policy], [0, 2], [0.5, 1.0], c)


def test_model_recommend_refuses_a_W_of_the_wrong_height(policy):
    c = sp.csr_matrix(np.eye(2)[:1])  # 2 context columns, W_ has 3 rows
    with pytest.raises(ValueError, match=r"W_ must have one row per context column \(2\), got shape \(3, 2\)"):
        model_recommend(policy, [0, 2], [0, 1], contexts=c)
    with pytest.raises(ValueError, match=r"models\[0\].W_ must have one row per context column"):
        model_recommend_many([policy], [0, 2], [0, 1], c)


@pytest.mark.parametrize("n_actions", [5.7, True, "3"])
def test_n_actions_must_be_an_integer(n_actions):
    X = np.ones((4, 2))
    with pytest.raises(ValueError, match="n_actions must be an integer"):
        BilinearRewardRegressor().fit(X, np.array([0, 1, 0, 1]), np.ones(4), n_actions=n_actions)


@pytest.mark.parametrize("rewards", [np.array(["1", "0", "1", "0"]), np.array([1j, 0, 1, 0])])
def test_rewards_must_be_real(rewards):
    with pytest.raises(ValueError, match="rewards must be real numbers"):
        BilinearRewardRegressor().fit(np.ones((4, 2)), np.array([0, 1, 0, 1]), rewards, n_actions=2)

"""LatentGoalAnalysis and the constrained gradient search (docs/design/lga_batch.md §1–3, §5)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
import scipy.sparse as sp
from sklearn.base import clone
from sklearn.exceptions import ConvergenceWarning

from lga_cpp import (
    GoalSpaceProblem,
    LatentGoalAnalysis,
    NotFittedError,
    solve_goal_space_lbfgs,
    solve_goal_space_paper,
)


def random_K(rng, p, m, scale=1.0):
    G = rng.standard_normal((p + m, p + m))
    return scale * (G + G.T) / 2


def random_orthonormal(rng, n):
    q, r = np.linalg.qr(rng.standard_normal((n, n)))
    return q * np.sign(np.diag(r))


def phi_K_phi(K, pc, pa):
    phi = np.hstack([pc, pa])
    return np.einsum("ij,jk,ik->i", phi, K, phi)


def truncated_K(K, p, n):
    U, S, Vt = np.linalg.svd(K[:p, p:])
    Kn = K.copy()
    Kn[:p, p:] = U[:, :n] * S[:n] @ Vt[:n]
    Kn[p:, :p] = Kn[:p, p:].T
    return Kn


# ----------------------------------------------------------------------------- identities
def test_full_rank_reproduces_K_for_random_v_s(rng):
    p, m = 7, 5
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=5).fit(K, p)
    assert lga.rank_ == 5
    pc, pa = rng.standard_normal((30, p)), rng.standard_normal((30, m))
    truth = phi_K_phi(K, pc, pa)
    np.testing.assert_allclose(lga.reward(pc, pa), truth, rtol=0, atol=1e-10 * np.abs(truth).max())
    for _ in range(3):
        lga.set_latent_basis(random_orthonormal(rng, 5), rng.uniform(0.2, 4.0, 5))
        np.testing.assert_allclose(lga.reward(pc, pa), truth, rtol=0, atol=1e-10 * np.abs(truth).max())
        np.testing.assert_allclose(lga.H_.T @ lga.M_, lga.Kca_, atol=1e-12 * np.abs(K).max())
        np.testing.assert_allclose(lga.Rc_, lga.Kcc_ + lga.H_.T @ lga.H_, atol=1e-12)
        np.testing.assert_allclose(lga.Ra_, lga.Kaa_ + lga.M_.T @ lga.M_, atol=1e-12)
        assert lga.self_check_["factorization"] < 1e-12 and lga.self_check_["reward"] < 1e-12


def test_truncation_formula_independent_of_v_s(rng):
    p, m, n = 9, 6, 3
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=n).fit(K, p)
    pc, pa = rng.standard_normal((25, p)), rng.standard_normal((25, m))
    truth = phi_K_phi(truncated_K(K, p, n), pc, pa)
    tol = 1e-10 * np.abs(truth).max()
    np.testing.assert_allclose(lga.reward(pc, pa), truth, rtol=0, atol=tol)
    np.testing.assert_allclose(lga.truncated_reward(pc, pa), truth, rtol=0, atol=tol)
    split0 = lga.cost_split(pc, pa)
    lga.set_latent_basis(random_orthonormal(rng, n), rng.uniform(0.2, 4.0, n))
    np.testing.assert_allclose(lga.reward(pc, pa), truth, rtol=0, atol=tol)
    split1 = lga.cost_split(pc, pa)
    assert split0["reward"] == pytest.approx(split1["reward"], rel=1e-10)
    assert abs(split0["goal"] - split1["goal"]) > 1e-3  # only the split depends on v, s
    for split in (split0, split1):
        assert split["goal"] + split["context_cost"] + split["action_cost"] == pytest.approx(split["reward"])


def test_attributes_shapes_and_gauge(rng):
    p, m, n = 8, 5, 2
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=n).fit(K, p)
    assert lga.H_.shape == (n, p) and lga.M_.shape == (n, m)
    assert lga.Rc_.shape == (p, p) and lga.Ra_.shape == (m, m)
    assert lga.singular_values_.shape == (5,)
    np.testing.assert_allclose(lga.singular_values_, np.linalg.svd(K[:p, p:], compute_uv=False), rtol=1e-12)
    np.testing.assert_allclose(lga.X_, lga.v_ @ np.diag(lga.s_**2) @ lga.v_.T, atol=1e-12)
    idx = np.argmax(np.abs(lga.U_), axis=0)
    assert np.all(lga.U_[idx, np.arange(n)] > 0)  # sign gauge
    np.testing.assert_array_equal(LatentGoalAnalysis(n_components=n).fit(K, p).H_, lga.H_)  # reproducible
    assert lga.goals(rng.standard_normal((4, p))).shape == (4, n)
    assert lga.n_iter_ >= 1 and np.isfinite(lga.objective_)
    assert set(lga.self_check_) == {"factorization", "reward", "stationarity"}


# ----------------------------------------------------------------------------- gradients
@pytest.mark.parametrize("norm", ["squared-frobenius", "frobenius"])
@pytest.mark.parametrize("offset", [0.0, 3.0])
def test_gradients_against_finite_differences(rng, norm, offset):
    n, h = 4, 1e-6
    A = random_K(rng, 2, 2)
    B = random_K(rng, 2, 2)
    P = GoalSpaceProblem(A, B, rng.uniform(0.5, 2.0, n), norm=norm, offset_c=offset, offset_a=offset / 2)
    v = random_orthonormal(rng, n)
    s = rng.uniform(0.5, 2.0, n)
    X = v @ np.diag(s**2) @ v.T
    assert P.objective_vs(v, s) == pytest.approx(P.objective(X), rel=1e-12)
    G = P.gradient(X)
    for _ in range(3):
        E = random_K(rng, 2, 2)
        fd = (P.objective(X + h * E) - P.objective(X - h * E)) / (2 * h)
        assert fd == pytest.approx(np.sum(G * E), abs=1e-6 * max(1, np.linalg.norm(G)))
    L = np.linalg.cholesky(X)
    GL = P.gradient_L(L)
    assert np.allclose(np.triu(GL, 1), 0)
    for _ in range(3):
        E = np.tril(rng.standard_normal((n, n)))
        fd = (P.objective_L(L + h * E) - P.objective_L(L - h * E)) / (2 * h)
        assert fd == pytest.approx(np.sum(GL * E), abs=1e-6 * max(1, np.linalg.norm(GL)))
    gv, gs = P.gradient_vs(v, s)
    E = rng.standard_normal((n, n))
    fd = (P.objective_vs(v + h * E, s) - P.objective_vs(v - h * E, s)) / (2 * h)
    assert fd == pytest.approx(np.sum(gv * E), abs=1e-6 * max(1, np.linalg.norm(gv)))
    for k in range(n):
        e = np.zeros(n)
        e[k] = h
        fd = (P.objective_vs(v, s + e) - P.objective_vs(v, s - e)) / (2 * h)
        assert fd == pytest.approx(gs[k], abs=1e-6 * max(1, np.linalg.norm(gs)))


# ----------------------------------------------------------------------------- closed forms
def test_zero_costs_give_X_equal_S():
    # A = B = 0 (Kcc = Kaa = 0) → X* = S'
    rng = np.random.default_rng(3)
    p, m = 6, 4
    K = np.zeros((p + m, p + m))
    K[:p, p:] = rng.standard_normal((p, m))
    K[p:, :p] = K[:p, p:].T
    lga = LatentGoalAnalysis(n_components=3).fit(K, p)
    np.testing.assert_allclose(lga.X_, np.diag(lga.singular_values_[:3]), atol=1e-8 * lga.singular_values_[0])


@pytest.mark.parametrize("a,b,delta", [(0.7, 1.3, 2.0), (0.0, 3.0, 0.5), (15.0, 0.2, 40.0)])
def test_one_component_quartic_root(a, b, delta):
    # n = 1, squared Frobenius: t = s² is the positive root of t⁴ + b t³ − a δ² t − δ⁴ = 0
    roots = np.roots([1.0, b, 0.0, -a * delta**2, -(delta**4)])
    t = max(r.real for r in roots if abs(r.imag) < 1e-9 and r.real > 0)
    P = GoalSpaceProblem(np.array([[a]]), np.array([[b]]), np.array([delta]))
    sol = solve_goal_space_lbfgs(P)
    assert sol["converged"], sol["message"]
    assert sol["X"][0, 0] == pytest.approx(t, rel=1e-9)
    # the same through the estimator: K with Kcc = a, Kaa = b, Kca = δ on a 1+1 problem
    K = np.array([[a, delta], [delta, b]])
    lga = LatentGoalAnalysis(n_components=1).fit(K, 1)
    assert lga.s_[0] ** 2 == pytest.approx(t, rel=1e-9)


@pytest.mark.parametrize("norm", ["squared-frobenius", "frobenius"])
def test_lbfgs_agrees_with_paper_solver_and_is_stationary(rng, norm):
    p, m, n = 6, 5, 3
    Gc, Ga = rng.standard_normal((p, p)), rng.standard_normal((m, m))
    K = np.zeros((p + m, p + m))
    K[:p, :p] = 0.05 * Gc @ Gc.T  # click-sized, PSD cost blocks: the paper's step converges
    K[p:, p:] = 0.05 * Ga @ Ga.T
    K[:p, p:] = 0.3 * rng.standard_normal((p, m))
    K[p:, :p] = K[:p, p:].T
    a = LatentGoalAnalysis(n_components=n, norm=norm).fit(K, p)
    b = LatentGoalAnalysis(n_components=n, norm=norm, solver="paper", tol=1e-15).fit(K, p)
    assert a.objective_ <= b.objective_ * (1 + 1e-9)
    np.testing.assert_allclose(a.X_, b.X_, atol=1e-4 * np.linalg.norm(a.X_))
    assert b.n_iter_ > 10 * a.n_iter_  # the fixed step needs far more iterations
    P = GoalSpaceProblem(a._core.problem_A, a._core.problem_B, a.singular_values_[:n], norm=norm)
    lhs, rhs = P.stationarity(a.X_)  # X Ga X = D Gc D
    np.testing.assert_allclose(lhs, rhs, atol=1e-8 * np.linalg.norm(rhs))
    assert a.self_check_["stationarity"] < 1e-8


def test_full_and_projected_scope(rng):
    p, m, n = 7, 5, 2
    K = random_K(rng, p, m)
    sq_p = LatentGoalAnalysis(n_components=n, scope="projected").fit(K, p)
    sq_f = LatentGoalAnalysis(n_components=n, scope="full").fit(K, p)
    # squared Frobenius: the same minimiser, objectives differ by ‖Kcc‖² − ‖A‖² + ‖Kaa‖² − ‖B‖²
    np.testing.assert_allclose(sq_p.X_, sq_f.X_, atol=1e-7 * np.linalg.norm(sq_p.X_))
    full = np.linalg.norm(sq_f.Rc_) ** 2 + np.linalg.norm(sq_f.Ra_) ** 2
    assert sq_f.objective_ == pytest.approx(full, rel=1e-10)
    fr_f = LatentGoalAnalysis(n_components=n, norm="frobenius", scope="full").fit(K, p)
    assert fr_f.objective_ == pytest.approx(np.linalg.norm(fr_f.Rc_) + np.linalg.norm(fr_f.Ra_), rel=1e-10)
    fr_p = LatentGoalAnalysis(n_components=n, norm="frobenius", scope="projected").fit(K, p)
    assert fr_f.objective_ <= np.linalg.norm(fr_p.Rc_) + np.linalg.norm(fr_p.Ra_) + 1e-9
    assert np.linalg.norm(fr_f.X_ - fr_p.X_) > 1e-6  # the two readings differ under the plain norm


def test_paper_solver_divergence_is_reported_without_nans(rng):
    p, m, n = 5, 4, 2
    K = np.zeros((p + m, p + m))
    G = rng.standard_normal((p, p))
    K[:p, :p] = 30 * G @ G.T
    K[p:, p:] = 30 * np.eye(m)
    K[:p, p:] = 30 * rng.standard_normal((p, m))
    K[p:, :p] = K[:p, p:].T
    with pytest.warns(ConvergenceWarning, match="diverged at iteration"):
        lga = LatentGoalAnalysis(n_components=n, solver="paper").fit(K, p)
    assert lga.solution_["diverged"]
    for attr in ("X_", "H_", "M_", "Rc_", "Ra_"):
        assert np.all(np.isfinite(getattr(lga, attr)))
    pc, pa = rng.standard_normal((5, p)), rng.standard_normal((5, m))
    np.testing.assert_allclose(lga.reward(pc, pa), phi_K_phi(truncated_K(K, p, n), pc, pa), rtol=1e-10, atol=1e-8)
    # the default solver handles the same K
    ok = LatentGoalAnalysis(n_components=n).fit(K, p)
    assert ok.solution_["converged"] and ok.objective_ < lga.objective_


def test_multistart_on_indefinite_case_keeps_best(rng):
    p, m, n = 8, 7, 4
    K = random_K(rng, p, m, scale=2.0)
    lga = LatentGoalAnalysis(n_components=n, n_restarts=4, random_state=5).fit(K, p)
    A, B = lga._core.problem_A, lga._core.problem_B
    assert np.linalg.eigvalsh(A).min() < 0 < np.linalg.eigvalsh(A).max()
    assert np.linalg.eigvalsh(B).min() < 0 < np.linalg.eigvalsh(B).max()
    sol = lga.solution_
    assert sol["n_starts"] == 5 and len(sol["start_objectives"]) == 5
    assert lga.objective_ == pytest.approx(min(sol["start_objectives"]), rel=1e-9)
    assert sol["start_objectives"][lga.best_start_] == pytest.approx(min(sol["start_objectives"]), rel=1e-9)
    single = LatentGoalAnalysis(n_components=n, n_restarts=0).fit(K, p)
    assert single.solution_["n_starts"] == 1
    assert lga.objective_ <= single.objective_ * (1 + 1e-12)


# ----------------------------------------------------------------------------- policy
def test_policy_with_action_cost_independent_of_v_s_without_dependent(rng):
    p, m, n = 10, 6, 2
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=n).fit(K, p)
    pc = rng.standard_normal((50, p))
    with0 = lga.policy_scores(pc)
    without0 = lga.policy_scores(pc, with_action_cost=False)
    assert with0.shape == (50, m)
    for a in range(m):
        pa = np.tile(np.eye(m)[a], (50, 1))
        np.testing.assert_allclose(with0[:, a], lga.reward(pc, pa), atol=1e-10 * np.abs(with0).max())
        np.testing.assert_allclose(without0[:, a], lga.reward(pc, pa) - lga.action_cost(pa), atol=1e-9)
    # the one-hot quadratic score of docs/design/lga_batch.md §5: 2ψ_cᵀKca e_a + Kaa[a, a] (+ a constant per context)
    Kn = truncated_K(K, p, n)
    ref = 2 * pc @ Kn[:p, p:] + np.diag(K[p:, p:])
    np.testing.assert_allclose(with0 - with0[:, :1], ref - ref[:, :1], atol=1e-9)
    lga.set_latent_basis(random_orthonormal(rng, n), rng.uniform(0.2, 5.0, n))
    np.testing.assert_allclose(lga.policy_scores(pc), with0, atol=1e-10 * np.abs(with0).max())
    np.testing.assert_array_equal(lga.predict(pc), np.argmax(with0, axis=1))
    assert np.abs(lga.policy_scores(pc, with_action_cost=False) - without0).max() > 1e-3


def test_sparse_contexts_match_dense(rng):
    p, m = 12, 5
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=2).fit(K, p)
    pc = (rng.random((20, p)) < 0.3).astype(float)
    pa = np.eye(m)[rng.integers(0, m, 20)]
    csr = sp.csr_matrix(pc)
    np.testing.assert_allclose(lga.goals(csr), lga.goals(pc), atol=1e-12)
    np.testing.assert_allclose(lga.context_cost(csr), lga.context_cost(pc), atol=1e-12)
    np.testing.assert_allclose(lga.reward(csr, pa), lga.reward(pc, pa), atol=1e-12)
    np.testing.assert_allclose(lga.policy_scores(csr), lga.policy_scores(pc), atol=1e-11)
    assert lga.cost_split(csr, pa) == pytest.approx(lga.cost_split(pc, pa))


def test_zero_components(rng):
    p, m = 6, 4
    K = random_K(rng, p, m)
    lga = LatentGoalAnalysis(n_components=0).fit(K, p)
    assert lga.H_.shape == (0, p) and lga.M_.shape == (0, m) and lga.X_.shape == (0, 0)
    pc, pa = rng.standard_normal((8, p)), rng.standard_normal((8, m))
    np.testing.assert_allclose(lga.reward(pc, pa), phi_K_phi(truncated_K(K, p, 0), pc, pa), atol=1e-12)
    split = lga.cost_split(pc, pa)
    assert split["goal"] == 0.0
    scores = lga.policy_scores(pc)
    np.testing.assert_allclose(scores - scores[:, :1], np.tile(np.diag(K[p:, p:]) - K[p, p], (8, 1)), atol=1e-12)


def test_sklearn_contract_and_pickle(rng):
    p, m = 6, 4
    K = random_K(rng, p, m)
    est = LatentGoalAnalysis(n_components=2, norm="frobenius", random_state=3)
    assert est.get_params()["norm"] == "frobenius"
    assert not hasattr(est, "H_")
    c = clone(est).set_params(n_components=1)
    assert c.n_components == 1 and est.n_components == 2
    assert est.fit(K, p) is est
    est2 = pickle.loads(pickle.dumps(est))
    pc, pa = rng.standard_normal((5, p)), rng.standard_normal((5, m))
    np.testing.assert_allclose(est2.reward(pc, pa), est.reward(pc, pa), rtol=1e-12)
    np.testing.assert_allclose(est2.H_, est.H_, rtol=1e-12)


def test_n_features_in_is_the_number_of_context_features(rng):
    p, m = 6, 4
    est = LatentGoalAnalysis(n_components=2)
    assert not hasattr(est, "n_features_in_")
    est.fit(random_K(rng, p, m), p)
    assert est.n_features_in_ == est.n_context_features_ == p
    assert est.goals(sp.csr_matrix(rng.standard_normal((3, p)))).shape == (3, 2)
    assert pickle.loads(pickle.dumps(est)).n_features_in_ == p


# ----------------------------------------------------------------------------- errors
def test_bad_inputs_raise_named_errors(rng):
    p, m = 5, 4
    K = random_K(rng, p, m)
    with pytest.raises(ValueError, match="K must be a square"):
        LatentGoalAnalysis().fit(K[:, :-1], p)
    bad = K.copy()
    bad[0, 1] += 1.0
    with pytest.raises(ValueError, match="K must be symmetric"):
        LatentGoalAnalysis().fit(bad, p)
    bad = K.copy()
    bad[2, 2] = np.nan
    with pytest.raises(ValueError, match="K contains a non-finite value"):
        LatentGoalAnalysis().fit(bad, p)
    with pytest.raises(ValueError, match=r"n_context_features must be in \[1, 8\] \(K has 9 rows.*got 10"):
        LatentGoalAnalysis().fit(K, 10)
    for bad_p in (-1, 0, 9):  # no context or no action feature: Kca would be empty
        with pytest.raises(ValueError, match=rf"n_context_features must be in \[1, 8\].*got {bad_p}$"):
            LatentGoalAnalysis().fit(K, bad_p)
    with pytest.raises(ValueError, match="n_components must be >= 0, got -1"):
        LatentGoalAnalysis(n_components=-1).fit(K, p)
    with pytest.raises(ValueError, match=r"n_components = 5 exceeds the numerical rank of Kca \(4"):
        LatentGoalAnalysis(n_components=5).fit(K, p)
    low = K.copy()
    low[:p, p:] = np.outer(rng.standard_normal(p), rng.standard_normal(m))
    low[p:, :p] = low[:p, p:].T
    with pytest.raises(ValueError, match=r"n_components = 2 exceeds the numerical rank of Kca \(1"):
        LatentGoalAnalysis(n_components=2).fit(low, p)
    with pytest.raises(ValueError, match="norm must be one of"):
        LatentGoalAnalysis(norm="spectral").fit(K, p)
    with pytest.raises(ValueError, match="solver must be one of"):
        LatentGoalAnalysis(solver="adam").fit(K, p)
    with pytest.raises(ValueError, match="scope must be one of"):
        LatentGoalAnalysis(scope="half").fit(K, p)
    with pytest.raises(ValueError, match="n_restarts"):
        LatentGoalAnalysis(n_restarts=-2).fit(K, p)
    with pytest.raises(ValueError, match="norm '2' is not supported"):
        GoalSpaceProblem(np.eye(1), np.eye(1), np.ones(1), norm="2")
    with pytest.raises(NotFittedError, match="not fitted"):
        LatentGoalAnalysis().goals(np.zeros((1, p)))
    lga = LatentGoalAnalysis(n_components=2).fit(K, p)
    with pytest.raises(ValueError, match="psi_c must have 5 columns"):
        lga.goals(np.zeros((3, 4)))
    with pytest.raises(ValueError, match="psi_a must have 4 columns"):
        lga.policy_scores(np.zeros((3, p)), np.eye(3))
    with pytest.raises(ValueError, match="same number of rows"):
        lga.reward(np.zeros((3, p)), np.zeros((2, m)))
    with pytest.raises(ValueError, match="psi_c contains a non-finite value"):
        lga.context_cost(np.full((1, p), np.inf))
    with pytest.raises(ValueError, match="v must be orthonormal"):
        lga.set_latent_basis(np.ones((2, 2)), np.ones(2))
    with pytest.raises(ValueError, match="s must be positive"):
        lga.set_latent_basis(np.eye(2), np.array([1.0, -1.0]))
    with pytest.raises(ValueError, match="X must be finite, symmetric positive definite"):
        GoalSpaceProblem(np.eye(2), np.eye(2), np.ones(2)).gradient(-np.eye(2))
    with pytest.raises(ValueError, match="A must be 2x2"):
        GoalSpaceProblem(np.eye(3), np.eye(2), np.ones(2))
    with pytest.raises(ValueError, match="must be positive"):
        GoalSpaceProblem(np.eye(2), np.eye(2), np.array([1.0, 0.0]))
    with pytest.raises(ValueError, match="step must be positive"):
        solve_goal_space_paper(GoalSpaceProblem(np.eye(1), np.eye(1), np.ones(1)), step=-1.0)


def test_multistart_escapes_a_spurious_stationary_point_of_the_default_start():
    # A known indefinite instance: from X₀ = D̂ L-BFGS converges to a stationary point that is not the
    # best; a seeded random start finds a lower E (docs/design/lga_batch.md §3: "add 3–5 seeded random SPD starts").
    rng = np.random.default_rng(4)
    n = 3
    G = rng.standard_normal((n, n))
    A = 3 * (G + G.T) / 2
    G = rng.standard_normal((n, n))
    B = 3 * (G + G.T) / 2
    d = np.sort(rng.uniform(0.2, 2, n))[::-1]
    P = GoalSpaceProblem(A, B, d)
    single = solve_goal_space_lbfgs(P, n_starts=1)
    multi = solve_goal_space_lbfgs(P, n_starts=5, seed=1)
    assert single["converged"] and single["relative_gradient"] <= 1e-10  # a genuine stationary point
    assert multi["best_start"] != 0
    assert multi["objective"] < single["objective"] * (1 - 1e-3)
    assert multi["start_objectives"][0] == pytest.approx(single["objective"], rel=1e-10)
    lhs, rhs = P.stationarity(multi["X"])
    np.testing.assert_allclose(lhs, rhs, atol=1e-8 * np.linalg.norm(rhs))


# ----------------------------------------------------------------------------- CSR index checks
def _bad_csr(indices, indptr=(0, 1), shape=(1, 3)):
    # scipy's constructor does not check the index values (only check_format(full_check=True) would)
    return sp.csr_matrix((np.ones(len(indices)), np.array(indices), np.array(indptr)), shape=shape)


@pytest.mark.parametrize("col", [10**6, 3, -5, -1])
def test_sparse_methods_reject_out_of_range_columns(rng, col):
    p, m = 3, 2
    lga = LatentGoalAnalysis(n_components=1).fit(random_K(rng, p, m), p)
    c = _bad_csr([col])
    calls = [
        lambda: lga.goals(c),
        lambda: lga.context_cost(c),
        lambda: lga.reward(c, np.eye(m)[:1]),
        lambda: lga.policy_scores(c),
        lambda: lga.predict(c),
    ]
    for call in calls:
        with pytest.raises(IndexError, match=rf"psi_c has a column index {col} outside 0..2"):
            call()
    core = lga._core  # the C++ core checks too (for callers that bypass the Python layer)
    with pytest.raises(IndexError, match=rf"psi_c has a column index {col} outside 0..2"):
        core.goals_sparse(c)
    with pytest.raises(IndexError, match="psi_c has a column index"):
        core.policy_scores_sparse(c, np.eye(m), True)


def test_sparse_methods_reject_bad_row_pointers(rng):
    p, m = 3, 2
    lga = LatentGoalAnalysis(n_components=1).fit(random_K(rng, p, m), p)
    c = _bad_csr([0, 1, 2], indptr=(0, 3, 1), shape=(2, 3))  # decreasing indptr
    with pytest.raises(ValueError, match="psi_c has decreasing row pointers"):
        lga.goals(c)
    good = sp.csr_matrix(np.array([[1.0, 0, 2], [0, 3, 0]]))
    np.testing.assert_allclose(lga.goals(good), lga.goals(good.toarray()))

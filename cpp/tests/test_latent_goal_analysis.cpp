// Tests of LatentGoalAnalysis and the constrained gradient search (docs/design/lga_batch.md §1–3, §5).
#include <gtest/gtest.h>

#include <cstdio>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <random>

#include "lga/batch/goal_space_search.hpp"
#include "lga/batch/latent_goal_analysis.hpp"
#include "lga/errors.hpp"
#include "test_helpers.hpp"

using lga::Index;
using lga::Matrix;
using lga::RowMatrix;
using lga::Vector;
using lga_test::randn_matrix;
using lga_test::random_orthonormal;
using lga_test::random_positive;
using lga_test::random_symmetric;

namespace {

Vector phi_K_phi(const Matrix& K, const RowMatrix& pc, const RowMatrix& pa) {
  Vector out(pc.rows());
  for (Index i = 0; i < pc.rows(); ++i) {
    Vector phi(K.rows());
    phi << pc.row(i).transpose(), pa.row(i).transpose();
    out(i) = phi.dot(K * phi);
  }
  return out;
}

lga::LatentGoalAnalysisOptions opts(Index n, lga::CostNorm norm = lga::CostNorm::SquaredFrobenius) {
  lga::LatentGoalAnalysisOptions o;
  o.n_components = n;
  o.norm = norm;
  return o;
}

// Symmetric finite-difference directional derivative of f at X along E.
template <class F>
double fd(F f, const Matrix& X, const Matrix& E, double h = 1e-6) {
  return (f(X + h * E) - f(X - h * E)) / (2 * h);
}

}  // namespace

TEST(LatentGoalAnalysis, FullRankReproducesKForAnyVS) {
  std::mt19937_64 rng(1);
  const Index p = 6, m = 4;
  const Matrix K = random_symmetric(p + m, rng);
  lga::LatentGoalAnalysis lga(opts(4));
  lga.fit(K, p);
  EXPECT_EQ(lga.rank(), 4);
  const RowMatrix pc = randn_matrix(20, p, rng), pa = randn_matrix(20, m, rng);
  const Vector truth = phi_K_phi(K, pc, pa);
  EXPECT_LT((lga.reward(pc, pa) - truth).cwiseAbs().maxCoeff(), 1e-10 * truth.cwiseAbs().maxCoeff());
  for (int trial = 0; trial < 3; ++trial) {
    lga.set_latent_basis(random_orthonormal(4, rng), random_positive(4, rng));
    EXPECT_LT((lga.reward(pc, pa) - truth).cwiseAbs().maxCoeff(), 1e-10 * truth.cwiseAbs().maxCoeff());
    EXPECT_LT(lga.self_check().factorization, 1e-12);
    EXPECT_LT(lga.self_check().reward, 1e-12);
  }
  // The blocks: Rc = Kcc + HᵀH, Ra = Kaa + MᵀM, HᵀM = Kca.
  EXPECT_LT((lga.H().transpose() * lga.M() - lga.Kca()).norm(), 1e-12 * K.norm());
  EXPECT_LT((lga.Rc() - lga.Kcc() - lga.H().transpose() * lga.H()).norm(), 1e-12 * K.norm());
  EXPECT_LT((lga.Ra() - lga.Kaa() - lga.M().transpose() * lga.M()).norm(), 1e-12 * K.norm());
}

TEST(LatentGoalAnalysis, TruncationFormulaIndependentOfVS) {
  std::mt19937_64 rng(2);
  const Index p = 7, m = 5, n = 2;
  const Matrix K = random_symmetric(p + m, rng);
  lga::LatentGoalAnalysis lga(opts(n));
  lga.fit(K, p);
  const RowMatrix pc = randn_matrix(15, p, rng), pa = randn_matrix(15, m, rng);
  // φᵀK_nφ built independently from a fresh SVD.
  Eigen::JacobiSVD<Matrix> svd(K.topRightCorner(p, m), Eigen::ComputeThinU | Eigen::ComputeThinV);
  Matrix Kn = K;
  const Matrix Kca_n =
      svd.matrixU().leftCols(n) * svd.singularValues().head(n).asDiagonal() * svd.matrixV().leftCols(n).transpose();
  Kn.topRightCorner(p, m) = Kca_n;
  Kn.bottomLeftCorner(m, p) = Kca_n.transpose();
  const Vector truth = phi_K_phi(Kn, pc, pa);
  const double tol = 1e-10 * truth.cwiseAbs().maxCoeff();
  EXPECT_LT((lga.reward(pc, pa) - truth).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((lga.truncated_reward(pc, pa) - truth).cwiseAbs().maxCoeff(), tol);
  const Vector goal_term0 = -(lga.goals(pc) - lga.outcomes(pa)).rowwise().squaredNorm();
  lga.set_latent_basis(random_orthonormal(n, rng), random_positive(n, rng));
  EXPECT_LT((lga.reward(pc, pa) - truth).cwiseAbs().maxCoeff(), tol);
  const Vector goal_term1 = -(lga.goals(pc) - lga.outcomes(pa)).rowwise().squaredNorm();
  EXPECT_GT((goal_term0 - goal_term1).cwiseAbs().maxCoeff(), 1e-3);  // the split does depend on v, s
}

TEST(LatentGoalAnalysis, SignGaugeIsReproducible) {
  std::mt19937_64 rng(3);
  const Matrix K = random_symmetric(9, rng);
  lga::LatentGoalAnalysis a(opts(3)), b(opts(3));
  a.fit(K, 5);
  b.fit(-(-K), 5);
  for (Index j = 0; j < 3; ++j) {
    Index imax;
    a.U().col(j).cwiseAbs().maxCoeff(&imax);
    EXPECT_GT(a.U()(imax, j), 0.0);
  }
  EXPECT_EQ((a.H() - b.H()).norm(), 0.0);
}

TEST(GoalSpaceSearch, GradientsMatchFiniteDifferencesBothNorms) {
  std::mt19937_64 rng(4);
  const Index n = 4;
  for (lga::CostNorm norm : {lga::CostNorm::SquaredFrobenius, lga::CostNorm::Frobenius}) {
    for (double off : {0.0, 2.5}) {
      const lga::GoalSpaceProblem P(random_symmetric(n, rng), random_symmetric(n, rng), random_positive(n, rng), norm,
                                    off, 0.5 * off);
      const Matrix v = random_orthonormal(n, rng);
      const Vector s = random_positive(n, rng);
      const Matrix X = v * s.array().square().matrix().asDiagonal() * v.transpose();
      const Matrix G = P.gradient(X);
      auto fX = [&](const Matrix& Y) { return P.objective(Y); };
      for (int k = 0; k < 3; ++k) {
        const Matrix E = random_symmetric(n, rng);
        EXPECT_NEAR(fd(fX, X, E), (G.cwiseProduct(E)).sum(), 1e-6 * std::max(1.0, G.norm()));
      }
      // ∇_L with X = LLᵀ
      const Matrix L = Eigen::LLT<Matrix>(X).matrixL();
      const Matrix GL = P.gradient_L(L);
      auto fL = [&](const Matrix& Y) { return P.objective_L(Y); };
      for (int k = 0; k < 3; ++k) {
        const Matrix E = Matrix(randn_matrix(n, n, rng).triangularView<Eigen::Lower>());
        EXPECT_NEAR(fd(fL, L, E), (GL.cwiseProduct(E)).sum(), 1e-6 * std::max(1.0, GL.norm()));
      }
      // ∂E/∂v (v free), ∂E/∂s
      auto [gv, gs] = P.gradient_vs(v, s);
      EXPECT_NEAR(P.objective_vs(v, s), P.objective(X), 1e-10 * std::abs(P.objective(X)));
      auto fv = [&](const Matrix& w) { return P.objective_vs(w, s); };
      const Matrix Ev = randn_matrix(n, n, rng);
      EXPECT_NEAR(fd(fv, v, Ev), gv.cwiseProduct(Ev).sum(), 1e-6 * std::max(1.0, gv.norm()));
      for (Index k = 0; k < n; ++k) {
        Vector sp = s, sm = s;
        sp(k) += 1e-6, sm(k) -= 1e-6;
        EXPECT_NEAR((P.objective_vs(v, sp) - P.objective_vs(v, sm)) / 2e-6, gs(k), 1e-6 * std::max(1.0, gs.norm()));
      }
    }
  }
}

TEST(GoalSpaceSearch, ClosedFormZeroCostsGivesXEqualsS) {
  const Vector d = (Vector(3) << 5.0, 2.0, 0.5).finished();
  const lga::GoalSpaceProblem P(Matrix::Zero(3, 3), Matrix::Zero(3, 3), d, lga::CostNorm::SquaredFrobenius);
  const auto sol = lga::solve_lbfgs(P);
  EXPECT_TRUE(sol.converged) << sol.message;
  EXPECT_LT((sol.X - Matrix(d.asDiagonal())).norm(), 1e-8 * d.norm());
}

TEST(GoalSpaceSearch, ClosedFormOneComponentQuarticRoot) {
  for (auto [a, b, delta] : {std::tuple{0.7, 1.3, 2.0}, std::tuple{0.0, 3.0, 0.5}, std::tuple{12.0, 0.1, 30.0}}) {
    // positive root of t⁴ + b t³ − a δ² t − δ⁴ = 0 (unique for a, b ≥ 0) by bisection
    auto q = [&](double t) { return t * t * t * t + b * t * t * t - a * delta * delta * t - std::pow(delta, 4); };
    double lo = 0, hi = 1;
    while (q(hi) < 0) hi *= 2;
    for (int i = 0; i < 200; ++i) (q(0.5 * (lo + hi)) < 0 ? lo : hi) = 0.5 * (lo + hi);
    const double t = 0.5 * (lo + hi);
    const lga::GoalSpaceProblem P(Matrix::Constant(1, 1, a), Matrix::Constant(1, 1, b), Vector::Constant(1, delta),
                                  lga::CostNorm::SquaredFrobenius);
    const auto sol = lga::solve_lbfgs(P);
    EXPECT_NEAR(sol.X(0, 0), t, 1e-9 * t);
    EXPECT_NEAR(sol.s(0), std::sqrt(t), 1e-9 * std::sqrt(t));
  }
}

TEST(GoalSpaceSearch, LbfgsAgreesWithPaperSolverAndIsStationary) {
  std::mt19937_64 rng(5);
  const Index n = 3;
  for (lga::CostNorm norm : {lga::CostNorm::SquaredFrobenius, lga::CostNorm::Frobenius}) {
    const Matrix Ga = randn_matrix(n, n, rng), Gb = randn_matrix(n, n, rng);
    // Convex, click-sized case (A, B PSD, d ~ 1), where the paper's fixed step converges.
    const lga::GoalSpaceProblem P(0.3 * Ga * Ga.transpose(), 0.3 * Gb * Gb.transpose(),
                                  (Vector(n) << 1.0, 0.6, 0.3).finished(), norm);
    const auto a = lga::solve_lbfgs(P);
    lga::PaperSolverOptions po;
    po.tol = 1e-15;
    const auto b = lga::solve_paper(P, po);
    ASSERT_FALSE(b.diverged) << b.message;
    EXPECT_TRUE(a.converged) << a.message;
    EXPECT_LT(a.iterations, 200);
    EXPECT_LE(a.objective, b.objective * (1 + 1e-9));
    EXPECT_LT((a.X - b.X).norm(), 1e-4 * a.X.norm());
    auto [lhs, rhs] = P.stationarity(a.X);  // X Ga X = D Gc D
    EXPECT_LT((lhs - rhs).norm(), 1e-8 * rhs.norm());
  }
}

// Singular values spread over 3.5 decades (σ₈/σ₁ = 6e-4, as in the demo's K): the diagonally
// preconditioned L-BFGS still converges to the gradient tolerance well inside max_iter, and the
// result is stationary. (Unpreconditioned, the demo's n = 8 stopped at max_iter = 1000 with a
// stationarity residual 3.9e-6.)
TEST(GoalSpaceSearch, LbfgsConvergesOnIllConditionedSingularValues) {
  std::mt19937_64 rng(17);
  const Index n = 8;
  const Vector d = (Vector(n) << 2.974, 1.918, 1.107, 0.6404, 0.08984, 0.00575, 0.003784, 0.001854).finished();
  for (lga::CostNorm norm : {lga::CostNorm::SquaredFrobenius, lga::CostNorm::Frobenius}) {
    const Matrix Ga = randn_matrix(n, n, rng), Gb = randn_matrix(n, n, rng);
    const lga::GoalSpaceProblem P(0.5 * Ga * Ga.transpose(), 0.1 * Gb * Gb.transpose(), d, norm);
    const auto a = lga::solve_lbfgs(P);
    std::printf("%s: %lld iterations, relative gradient %.3g (%s)\n", lga::cost_norm_name(norm).c_str(), a.iterations,
                a.relative_gradient, a.message.c_str());
    EXPECT_LT(a.iterations, 300) << a.message;
    // Converged to gradient_tol = 1e-10, or (Frobenius: E = sqrt(...) is flatter) stopped where E
    // is flat to machine precision just above it.
    EXPECT_LE(a.relative_gradient, 3e-10) << a.message;
    auto [lhs, rhs] = P.stationarity(a.X);  // X Ga X = D Gc D
    EXPECT_LT((lhs - rhs).norm(), 1e-7 * rhs.norm());
  }
}

TEST(GoalSpaceSearch, PaperSolverDivergenceIsReportedWithoutNaNs) {
  std::mt19937_64 rng(6);
  const Index n = 3;
  const Matrix Ga = randn_matrix(n, n, rng);
  // K ×10 under the squared norm: the fixed step 0.001 overshoots.
  const lga::GoalSpaceProblem P(300.0 * Ga * Ga.transpose(), 300.0 * Matrix::Identity(n, n),
                                (Vector(n) << 300.0, 100.0, 30.0).finished(), lga::CostNorm::SquaredFrobenius);
  const auto sol = lga::solve_paper(P);
  EXPECT_TRUE(sol.diverged);
  EXPECT_NE(sol.message.find("iteration"), std::string::npos) << sol.message;
  EXPECT_TRUE(sol.X.allFinite());
  EXPECT_TRUE(std::isfinite(sol.objective));
}

TEST(GoalSpaceSearch, MultiStartKeepsTheBestStart) {
  std::mt19937_64 rng(7);
  const Index n = 4;
  // Both A and B indefinite.
  const Matrix A = random_symmetric(n, rng, 3.0), B = random_symmetric(n, rng, 3.0);
  ASSERT_FALSE(lga::is_positive_semidefinite(A, 1.0));
  ASSERT_FALSE(lga::is_positive_semidefinite(B, 1.0));
  const lga::GoalSpaceProblem P(A, B, (Vector(n) << 2.0, 1.0, 0.5, 0.2).finished(), lga::CostNorm::SquaredFrobenius);
  lga::LbfgsOptions o;
  o.n_starts = 5;
  o.seed = 11;
  const auto sol = lga::solve_lbfgs(P, o);
  ASSERT_EQ(sol.start_objectives.size(), 5u);
  const double best = *std::min_element(sol.start_objectives.begin(), sol.start_objectives.end());
  EXPECT_NEAR(sol.objective, best, 1e-9 * std::abs(best));
  EXPECT_NEAR(sol.start_objectives[sol.best_start], best, 1e-9 * std::abs(best));
  // Each single start alone is no better than the multi-start result.
  lga::LbfgsOptions one;
  const auto single = lga::solve_lbfgs(P, one);
  EXPECT_LE(sol.objective, single.objective * (1 + 1e-12));
}

TEST(LatentGoalAnalysis, PolicyWithActionCostIndependentOfVSWithoutItDependent) {
  std::mt19937_64 rng(8);
  const Index p = 8, m = 6, n = 2;
  const Matrix K = random_symmetric(p + m, rng);
  lga::LatentGoalAnalysis lga(opts(n));
  lga.fit(K, p);
  const RowMatrix pc = randn_matrix(40, p, rng);
  const RowMatrix I = RowMatrix::Identity(m, m);
  const RowMatrix with0 = lga.policy_scores(pc, I, true), without0 = lga.policy_scores(pc, I, false);
  // Scores agree with reward() on the pairs.
  for (Index a = 0; a < m; ++a) {
    const RowMatrix pa = I.row(a).replicate(pc.rows(), 1);
    EXPECT_LT((with0.col(a) - lga.reward(pc, pa)).cwiseAbs().maxCoeff(), 1e-10 * with0.cwiseAbs().maxCoeff());
    EXPECT_LT((without0.col(a) - lga.reward(pc, pa) + lga.action_cost(pa)).cwiseAbs().maxCoeff(),
              1e-10 * with0.cwiseAbs().maxCoeff());
  }
  lga.set_latent_basis(random_orthonormal(n, rng), 3.0 * random_positive(n, rng));
  const RowMatrix with1 = lga.policy_scores(pc, I, true), without1 = lga.policy_scores(pc, I, false);
  EXPECT_LT((with0 - with1).cwiseAbs().maxCoeff(), 1e-10 * with0.cwiseAbs().maxCoeff());
  EXPECT_GT((without0 - without1).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(LatentGoalAnalysis, ZeroComponentsKeepsOnlyCosts) {
  std::mt19937_64 rng(9);
  const Index p = 5, m = 3;
  const Matrix K = random_symmetric(p + m, rng);
  lga::LatentGoalAnalysis lga(opts(0));
  lga.fit(K, p);
  EXPECT_EQ(lga.H().rows(), 0);
  EXPECT_EQ(lga.M().cols(), m);
  const RowMatrix pc = randn_matrix(10, p, rng), pa = randn_matrix(10, m, rng);
  Matrix K0 = K;
  K0.topRightCorner(p, m).setZero();
  K0.bottomLeftCorner(m, p).setZero();
  EXPECT_LT((lga.reward(pc, pa) - phi_K_phi(K0, pc, pa)).cwiseAbs().maxCoeff(), 1e-12 * K.norm() * 100);
  EXPECT_EQ(lga.goals(pc).cols(), 0);
}

TEST(LatentGoalAnalysis, SparseAndDenseContextsAgree) {
  std::mt19937_64 rng(10);
  const Index p = 6, m = 4;
  const Matrix K = random_symmetric(p + m, rng);
  lga::LatentGoalAnalysis lga(opts(2));
  lga.fit(K, p);
  RowMatrix pc = randn_matrix(12, p, rng);
  pc = (pc.array() > 0.5).cast<double>().matrix();
  const lga::SparseRowMatrix sp = pc.sparseView();
  const RowMatrix pa = randn_matrix(12, m, rng);
  EXPECT_LT((lga.goals(pc) - lga.goals(sp)).norm(), 1e-12);
  EXPECT_LT((lga.context_cost(pc) - lga.context_cost(sp)).norm(), 1e-12);
  EXPECT_LT((lga.reward(pc, pa) - lga.reward(sp, pa)).norm(), 1e-12);
  EXPECT_LT((lga.policy_scores(pc, pa) - lga.policy_scores(sp, pa)).norm(), 1e-11);
}

TEST(LatentGoalAnalysis, BadInputsRaiseNamedErrors) {
  std::mt19937_64 rng(11);
  const Matrix K = random_symmetric(8, rng);
  auto expect_msg = [](auto f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "no exception, expected one mentioning " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_msg([&] { lga::LatentGoalAnalysis(opts(1)).fit(Matrix::Zero(3, 4), 2); }, "square");
  Matrix A = K;
  A(0, 1) += 1.0;
  expect_msg([&] { lga::LatentGoalAnalysis(opts(1)).fit(A, 4); }, "symmetric");
  Matrix N = K;
  N(2, 2) = std::nan("");
  expect_msg([&] { lga::LatentGoalAnalysis(opts(1)).fit(N, 4); }, "non-finite");
  expect_msg([&] { lga::LatentGoalAnalysis(opts(1)).fit(K, 9); }, "n_context_features");
  expect_msg([&] { lga::LatentGoalAnalysis(opts(1)).fit(K, -1); }, "n_context_features");
  expect_msg([&] { lga::LatentGoalAnalysis(opts(-1)).fit(K, 4); }, "n_components");
  expect_msg([&] { lga::LatentGoalAnalysis(opts(5)).fit(K, 4); }, "rank");
  // Rank-deficient Kca: rank 1.
  Matrix R = K;
  const Vector u = randn_matrix(4, 1, rng), w = randn_matrix(4, 1, rng);
  R.topRightCorner(4, 4) = u * w.transpose();
  R.bottomLeftCorner(4, 4) = w * u.transpose();
  expect_msg([&] { lga::LatentGoalAnalysis(opts(2)).fit(R, 4); },
             "n_components = 2 exceeds the numerical rank of Kca (1");
  expect_msg([] { lga::parse_cost_norm("spectral"); }, "norm");
  expect_msg([] { lga::parse_goal_solver("adam"); }, "solver");
  lga::LatentGoalAnalysis unfitted(opts(1));
  EXPECT_THROW(unfitted.H(), lga::NotFittedError);
  EXPECT_THROW(unfitted.goals(RowMatrix::Zero(1, 4)), lga::NotFittedError);
  lga::LatentGoalAnalysis fitted(opts(1));
  fitted.fit(K, 4);
  expect_msg([&] { fitted.goals(RowMatrix::Zero(2, 3)); }, "psi_c");
  expect_msg([&] { fitted.reward(RowMatrix::Zero(2, 4), RowMatrix::Zero(3, 4)); }, "same number of rows");
}

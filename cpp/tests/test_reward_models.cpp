// QuadraticRewardModel / BilinearRewardModel: identities, min-norm = long-run gradient descent, gauges.
#include <gtest/gtest.h>

#include <random>

#include "lga/batch/bilinear_reward_model.hpp"
#include "lga/batch/quadratic_reward_model.hpp"
#include "lga/batch/reward_solver.hpp"
#include "lga/errors.hpp"

namespace {

using lga::Index;

struct Problem {
  lga::RowMatrix X;
  std::vector<std::int64_t> a;
  std::vector<double> r;
  Index N, p, m;
  lga::ContextBatch contexts() const { return lga::ContextBatch::dense(X.data(), N, p); }
  lga::ActionBatch actions() const { return lga::ActionBatch::one_hot(a.data(), N, m); }
  lga::RewardStatistics stats(lga::RewardDesign d) const {
    lga::RewardStatistics s(d, p, m, true);
    s.accumulate(contexts(), actions(), r.data(), N);
    return s;
  }
};

Problem make(Index N, Index p, Index m, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Problem P{lga::RowMatrix::Zero(N, p), {}, {}, N, p, m};
  for (Index e = 0; e < N; ++e) {
    P.X(e, 0) = 1.0;
    for (Index i = 1; i < p; ++i) P.X(e, i) = u(gen) < 0.5 ? 1.0 : 0.0;
    P.a.push_back(static_cast<std::int64_t>(gen() % m));
    P.r.push_back(P.X(e, 1) * (P.a.back() == 0 ? 1.0 : -0.5) + 0.2 * u(gen));
  }
  return P;
}

}  // namespace

TEST(QuadraticRewardModel, PredictionIsTheQuadraticFormAndZTheta) {
  Problem P = make(200, 4, 3, 1);
  auto s = P.stats(lga::RewardDesign::Quadratic);
  lga::QuadraticRewardModel mdl;
  mdl.fit(s);
  const lga::Vector pred = mdl.predict(P.contexts(), P.actions());
  const lga::Vector th = mdl.theta(s);
  for (Index e = 0; e < P.N; ++e) {
    lga::Vector phi = lga::Vector::Zero(P.p + P.m);
    phi.head(P.p) = P.X.row(e).transpose();
    phi[P.p + P.a[e]] = 1.0;
    EXPECT_NEAR(pred[e], phi.dot(mdl.K() * phi), 1e-10);
  }
  // training RMSE from the statistics equals the RMSE of the predictions
  double se = 0.0;
  for (Index e = 0; e < P.N; ++e) se += (pred[e] - P.r[e]) * (pred[e] - P.r[e]);
  EXPECT_NEAR(mdl.train_rmse(), std::sqrt(se / P.N), 1e-9);
  EXPECT_EQ(th.size(), s.n_parameters());
}

TEST(QuadraticRewardModel, ExactSolveEqualsLongRunGradientDescentFromZero) {
  Problem P = make(300, 3, 2, 2);
  auto s = P.stats(lga::RewardDesign::Quadratic);
  auto exact = lga::solve_min_norm(s, 0.0);
  const double lmax = lga::estimate_lambda_max(s.gram(), 200) / static_cast<double>(P.N);
  lga::Vector gd =
      lga::gradient_descent(s, lga::Vector::Zero(s.n_parameters()), 1.0 / lmax, 200000, 0.0, {}, nullptr, "test");
  EXPECT_LE((gd - exact.theta).cwiseAbs().maxCoeff(), 1e-8 * exact.theta.cwiseAbs().maxCoeff());
  EXPECT_LT(exact.n_active, s.n_parameters() + 1);
}

TEST(QuadraticRewardModel, PerBlockNullSpaceGivesTheSameMinimumNormSolution) {
  // binary contexts with a duplicate column (3 = 1) and an exclusive pair (4 = 1 − 2): null directions
  // inside the article blocks (Kaa[a,a] = Kca[0,a], Kca[3,a] = Kca[1,a], ...) and in the Kcc block
  Problem P = make(400, 5, 4, 7);
  for (Index e = 0; e < P.N; ++e) {
    P.X(e, 3) = P.X(e, 1);
    P.X(e, 4) = 1.0 - P.X(e, 2);
  }
  for (auto design : {lga::RewardDesign::Quadratic, lga::RewardDesign::Bilinear})
    for (double ridge : {0.0, 0.01}) {
      auto s = P.stats(design);
      const auto whole = lga::solve_min_norm(s, ridge, 0, lga::kRankRtol, lga::NullSpaceBasis::Whole);
      const auto block = lga::solve_min_norm(s, ridge, 0, lga::kRankRtol, lga::NullSpaceBasis::PerBlock);
      if (ridge == 0.0) EXPECT_GT(block.n_null_in_blocks, 0);  // (a ridge leaves the bilinear blocks regular)
      EXPECT_EQ(block.n_null_in_blocks, whole.n_null_in_blocks);
      EXPECT_EQ(block.n_null_in_rest, whole.n_null_in_rest);
      EXPECT_EQ(block.rank, whole.rank);
      EXPECT_LE((block.theta - whole.theta).cwiseAbs().maxCoeff(), 1e-10 * whole.theta.cwiseAbs().maxCoeff());
    }
}

TEST(QuadraticRewardModel, RankingGaugeKeepsEveryPrediction) {
  Problem P = make(250, 5, 4, 3);
  auto s = P.stats(lga::RewardDesign::Quadratic);
  lga::QuadraticRewardModel mn, rk;
  mn.fit(s);
  lga::RewardFitOptions o;
  o.gauge = "ranking";
  rk.fit(s, o);
  EXPECT_LE((mn.predict(P.contexts(), P.actions()) - rk.predict(P.contexts(), P.actions())).cwiseAbs().maxCoeff(),
            1e-9);
  EXPECT_GT((mn.Kca() - rk.Kca()).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(rk.Kca().row(0).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LE(rk.Kca().rowwise().sum().cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_EQ(rk.gauge(), "ranking");
}

TEST(QuadraticRewardModel, PaperSolverReportsDivergence) {
  Problem P = make(100, 4, 3, 4);
  auto s = P.stats(lga::RewardDesign::Quadratic);
  lga::RewardFitOptions o;
  o.solver = "paper";
  o.step = 2.0;
  o.epochs = 100;
  lga::QuadraticRewardModel mdl;
  try {
    mdl.fit(s, o);
    FAIL() << "no divergence reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("exceeds the stability bound 2/λmax"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(mdl.fitted());
  EXPECT_THROW(mdl.K(), lga::NotFittedError);
  o.solver = "newton";
  EXPECT_THROW(mdl.fit(s, o), std::invalid_argument);
}

TEST(BilinearRewardModel, MinNormScoresAndPredictions) {
  Problem P = make(200, 4, 3, 5);
  auto s = P.stats(lga::RewardDesign::Bilinear);
  lga::BilinearRewardModel mdl;
  mdl.fit(s);
  const lga::RowMatrix S = mdl.scores(P.contexts());
  const lga::Vector pred = mdl.predict(P.contexts(), P.actions());
  for (Index e = 0; e < P.N; ++e) EXPECT_NEAR(S(e, P.a[e]), pred[e], 1e-12);
  // normal equations hold on the statistics: G θ = b
  const lga::Vector th = mdl.theta();
  EXPECT_LE((s.gram() * th - s.moment()).cwiseAbs().maxCoeff(), 1e-7 * s.moment().cwiseAbs().maxCoeff());
  lga::RewardFitOptions o;
  o.gauge = "ranking";
  EXPECT_THROW(mdl.fit(s, o), std::invalid_argument);
  auto q = P.stats(lga::RewardDesign::Quadratic);
  EXPECT_THROW(mdl.fit(q), std::invalid_argument);
}

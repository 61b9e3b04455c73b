// GoalBabbling: the weights on hand-made cases, the exploratory noise process (variance stays
// sigma^2), action = clip(g + E), the training step, home returns, save/load, bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "lga/byte_stream.hpp"
#include "lga/online/goal_babbling.hpp"

using lga::GoalBabbling;
using lga::GoalBabblingParams;
using lga::Index;
using lga::RowMatrix;
using lga::Vector;

namespace {
Vector v2(double a, double b) { return (Vector(2) << a, b).finished(); }
Vector v3(double a, double b, double c) { return (Vector(3) << a, b, c).finished(); }
}  // namespace

TEST(GoalBabbling, WeightsOnHandMadeCases) {
  const Vector z = v2(0, 0), a0 = v3(0, 0, 0);
  // Same direction, |dx^| = 0.1, |da| = 0.5: w_dir = 1, w_eff = 0.2.
  auto [wd, we] = GoalBabbling::weights(v2(0.1, 0), z, v2(0.3, 0), z, v3(0.3, 0.4, 0), a0);
  EXPECT_DOUBLE_EQ(wd, 1.0);
  EXPECT_DOUBLE_EQ(we, 0.2);
  // Opposite direction: w_dir = 0.
  std::tie(wd, we) = GoalBabbling::weights(v2(-0.1, 0), z, v2(0.3, 0), z, v3(0.3, 0.4, 0), a0);
  EXPECT_NEAR(wd, 0.0, 1e-15);
  // Orthogonal: w_dir = 1/2.
  std::tie(wd, we) = GoalBabbling::weights(v2(0, 0.1), z, v2(0.3, 0), z, v3(0.3, 0.4, 0), a0);
  EXPECT_NEAR(wd, 0.5, 1e-15);
  // 60 degrees: 1/2 (1 + 1/2) = 0.75.
  std::tie(wd, we) = GoalBabbling::weights(v2(0.5, std::sqrt(3.0) / 2), z, v2(1, 0), z, v3(0.3, 0.4, 0), a0);
  EXPECT_NEAR(wd, 0.75, 1e-15);
  // Zero movement of the outcome or of the goal: w_dir = 1/2 (and w_eff = 0 if dx^ = 0).
  std::tie(wd, we) = GoalBabbling::weights(z, z, v2(0.3, 0), z, v3(0.3, 0.4, 0), a0);
  EXPECT_DOUBLE_EQ(wd, 0.5);
  EXPECT_DOUBLE_EQ(we, 0.0);
  std::tie(wd, we) = GoalBabbling::weights(v2(0.1, 0), z, z, z, v3(0.3, 0.4, 0), a0);
  EXPECT_DOUBLE_EQ(wd, 0.5);
  EXPECT_DOUBLE_EQ(we, 0.2);
  // ||da|| = 0: w_eff = 0.
  std::tie(wd, we) = GoalBabbling::weights(v2(0.1, 0), z, v2(0.3, 0), z, a0, a0);
  EXPECT_DOUBLE_EQ(we, 0.0);
}

TEST(GoalBabbling, TrainClipsEfficiencyAndStepsTowardTheAction) {
  GoalBabbling gb;
  const Vector home = gb.home();
  EXPECT_NEAR(home[1], M_PI / 4, 1e-15);
  const Vector z = v2(0, 0), x = v2(0.2, 0);
  // |dx^| = 0.2 > |da| = 0.1: w_eff clipped to 1, counted.
  const Vector a = home + v3(0.1, 0, 0);
  const double w = gb.train(x, z, v2(1, 0), z, a, home);
  EXPECT_DOUBLE_EQ(w, 1.0);
  EXPECT_EQ(gb.n_clipped(), 1);
  EXPECT_DOUBLE_EQ(gb.last_w_eff(), 1.0);
  // One model at x^ (g started as the constant home): g(x^) = home + eta w (a - home).
  ASSERT_EQ(gb.model().size(), 1);
  EXPECT_LT((gb.inverse(x) - (home + gb.params().eta * 1.0 * (a - home))).norm(), 1e-15);
  // Zero weight (opposite direction): no change, no insertion.
  const Vector before = gb.inverse(v2(5, 5));
  EXPECT_DOUBLE_EQ(gb.train(v2(5, 5), v2(5.1, 5), v2(0.3, 0), z, a, home), 0.0);
  EXPECT_EQ(gb.model().size(), 1);
  EXPECT_EQ(gb.inverse(v2(5, 5)), before);
  EXPECT_EQ(gb.n_clipped(), 1);
}

TEST(GoalBabbling, StartsAtHomeAndActionIsClippedInversePlusNoise) {
  GoalBabblingParams p;
  p.lower = v3(-M_PI, -M_PI / 2, -M_PI / 2);
  p.upper = v3(M_PI, M_PI / 2, M_PI / 2);
  p.sigma = 1.0;  // large, so that clipping fires
  p.seed = 4;
  GoalBabbling gb(p);
  EXPECT_EQ(gb.inverse(v2(0.3, -0.2)), gb.home());
  int clipped = 0;
  for (int t = 0; t < 200; ++t) {
    const Vector goal = v2(std::cos(0.1 * t), std::sin(0.1 * t));
    Vector expect = gb.inverse(goal) + gb.noise(goal);
    const Vector raw = expect;
    expect = expect.cwiseMax(p.lower).cwiseMin(p.upper);
    clipped += (raw != expect);
    const RowMatrix A0 = gb.noise_matrix();
    const Vector a = gb.action(goal);
    EXPECT_LT((a - expect).norm(), 1e-15);
    EXPECT_NE(gb.noise_matrix(), A0);  // the noise advanced
  }
  EXPECT_GT(clipped, 10);
  EXPECT_EQ(gb.n_actions(), 200);
}

namespace {
// Over 400 independent streams (seeds 0..399) of GoalBabbling(p), every entry of A_t and b_t at
// t = t_end: the mean of the squares and the mean (3600 samples; the standard error of the
// variance estimate is about 2.4%).
std::pair<double, double> noise_moments(GoalBabblingParams p, int t_end) {
  double s2 = 0, s1 = 0;
  int n = 0;
  for (int seed = 0; seed < 400; ++seed) {
    p.seed = seed;
    GoalBabbling gb(p);
    for (int t = 0; t < t_end; ++t) gb.advance_noise();
    for (Index i = 0; i < 3; ++i) {
      for (Index j = 0; j < 2; ++j, ++n) {
        s2 += gb.noise_matrix()(i, j) * gb.noise_matrix()(i, j);
        s1 += gb.noise_matrix()(i, j);
      }
      s2 += gb.noise_offset()[i] * gb.noise_offset()[i];
      s1 += gb.noise_offset()[i];
      ++n;
    }
  }
  return {s2 / n, s1 / n};
}

// The lag-1 correlation of one entry of the noise (entry(gb) reads it) over 20000 steps of one stream.
template <class Entry>
double noise_lag1(const GoalBabblingParams& p, Entry entry) {
  GoalBabbling gb(p);
  double num = 0, den = 0;
  for (int t = 0; t < 20000; ++t) {
    const double before = entry(gb);
    gb.advance_noise();
    num += before * entry(gb);
    den += before * before;
  }
  return num / den;
}
}  // namespace

TEST(GoalBabbling, NoiseProcessKeepsVarianceSigmaSquared) {
  // Entries of A_t, b_t at t = 0 and t = 400 over 400 independent streams: variance sigma^2
  // (tolerance 10%).
  const double sigma = 0.15;
  for (int t_end : {0, 400}) {
    const auto [sq, mean] = noise_moments(GoalBabblingParams{}, t_end);
    EXPECT_NEAR(sq / (sigma * sigma), 1.0, 0.1) << "t = " << t_end;
    EXPECT_NEAR(mean, 0.0, 0.02);
  }
  // Slowly varying: lag-1 correlation nu = sqrt(1 / 1.01).
  EXPECT_NEAR(noise_lag1(GoalBabblingParams{}, [](const GoalBabbling& g) { return g.noise_offset()[0]; }),
              std::sqrt(1 / 1.01), 0.01);
}

TEST(GoalBabbling, FastNoiseKeepsItsVarianceAndDecorrelatesAtNu) {
  // The reaching experiment's σ_Δ/σ = 10 (and the earlier 3): each step keeps ν = 1/sqrt(1 + ratio²)
  // of every entry (lag-1 standard error ≈ 0.007), and the variance stays σ² at t = 400.
  const double sigma = 0.15;
  for (double ratio : {3.0, 10.0}) {
    GoalBabblingParams p;
    p.sigma_delta_ratio = ratio;
    const double nu = 1.0 / std::sqrt(1.0 + ratio * ratio);
    EXPECT_NEAR(noise_lag1(p, [](const GoalBabbling& g) { return g.noise_matrix()(1, 0); }), nu, 0.03)
        << "ratio " << ratio;
    EXPECT_NEAR(noise_moments(p, 400).first / (sigma * sigma), 1.0, 0.1) << "ratio " << ratio;
  }
}

TEST(GoalBabbling, HomeReturnIsAStraightNoiseFreePath) {
  GoalBabblingParams p;
  p.home_probability = 1.0;
  p.home_interval = 3;
  p.home_steps = 4;
  GoalBabbling gb(p);
  const Vector goal = v2(0.1, 0.2);
  Vector a;
  for (int t = 0; t < 3; ++t) a = gb.action(goal);
  EXPECT_TRUE(gb.returning_home());
  const Vector from = a;
  for (int s = 1; s <= 4; ++s) {
    a = gb.action(goal);
    EXPECT_LT((a - (from + (s / 4.0) * (gb.home() - from))).norm(), 1e-14);
  }
  EXPECT_LT((a - gb.home()).norm(), 1e-14);
  // During the return train() uses w = w_eff.
  const double w = gb.train(v2(0.1, 0), v2(0, 0), v2(-1, 0), v2(0, 0), v3(0.5, 0, 0), v3(0, 0, 0));
  EXPECT_DOUBLE_EQ(w, 0.2);
  // Off by default.
  GoalBabbling off;
  for (int t = 0; t < 200; ++t) {
    off.action(goal);
    EXPECT_FALSE(off.returning_home());
  }
}

TEST(GoalBabbling, SaveLoadContinuesBitIdentically) {
  GoalBabblingParams p;
  p.seed = 9;
  p.home_probability = 0.3;
  p.home_interval = 5;
  GoalBabbling gb(p);
  Vector gp = v2(0, 0), xp = v2(0, 0), ap = gb.home();
  auto step = [](GoalBabbling& g, int t, Vector& gp, Vector& xp, Vector& ap) {
    const Vector goal = v2(0.3 * std::cos(0.05 * t), 0.3 * std::sin(0.05 * t));
    const Vector a = g.action(goal);
    const Vector x = v2(0.3 * a[0] + 0.1 * a[1], 0.2 * a[2] - 0.1 * a[1]);
    const double w = g.train(x, xp, goal, gp, a, ap);
    gp = goal;
    xp = x;
    ap = a;
    return w;
  };
  for (int t = 0; t < 300; ++t) step(gb, t, gp, xp, ap);
  GoalBabbling c = GoalBabbling::from_bytes(gb.to_bytes());
  EXPECT_TRUE(c == gb);
  Vector gp2 = gp, xp2 = xp, ap2 = ap;
  for (int t = 300; t < 600; ++t) ASSERT_EQ(step(gb, t, gp, xp, ap), step(c, t, gp2, xp2, ap2));
  EXPECT_EQ(gb.to_bytes(), c.to_bytes());
  EXPECT_GT(gb.model().size(), 3);
  const std::string blob = gb.to_bytes();
  EXPECT_THROW(GoalBabbling::from_bytes(blob.substr(0, 100)), std::invalid_argument);
}

TEST(GoalBabbling, BadParametersRaise) {
  GoalBabblingParams p;
  p.radius = 0;
  EXPECT_THROW(GoalBabbling{p}, std::invalid_argument);
  p = GoalBabblingParams{};
  p.sigma = -0.1;
  EXPECT_THROW(GoalBabbling{p}, std::invalid_argument);
  p = GoalBabblingParams{};
  p.home = v2(0, 0);
  EXPECT_THROW(GoalBabbling{p}, std::invalid_argument);
  p = GoalBabblingParams{};
  p.lower = v3(1, 1, 1);
  p.upper = v3(0, 0, 0);
  EXPECT_THROW(GoalBabbling{p}, std::invalid_argument);
  p = GoalBabblingParams{};
  p.lower = v3(1, 1, 1);  // home outside the limits
  EXPECT_THROW(GoalBabbling{p}, std::invalid_argument);
  GoalBabbling gb;
  try {
    gb.action(v3(0, 0, 0));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("goal must have length 2, got 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gb.train(v2(0, 0), v2(0, 0), v2(0, 0), v2(0, 0), v2(0, 0), v3(0, 0, 0)), std::invalid_argument);
}

TEST(GoalBabbling, ReplayIsTheShuffledLoopOfTrainSteps) {
  // Two stored pairs (rows), one pass: g equals one of the two orders of train() on the rows; the
  // counters, last weights and the noise process are left alone; the result is seeded.
  GoalBabblingParams p;
  p.seed = 3;
  const GoalBabbling start(p);
  RowMatrix X(2, 2), Xp(2, 2), G(2, 2), Gp(2, 2), A(2, 3), Ap(2, 3);
  X << 0.10, 0.00, 0.02, 0.05;
  Xp << 0.05, 0.00, 0.00, 0.00;
  G << 0.30, 0.01, 0.00, 0.20;
  Gp << 0.00, 0.00, 0.00, 0.00;
  A << 0.3, 0.9, 0.7, -0.2, 0.8, 0.9;
  Ap << 0.0, 0.785, 0.785, 0.0, 0.785, 0.785;
  auto by_train = [&](std::initializer_list<Index> rows) {
    GoalBabbling g = start;
    double wsum = 0;
    for (Index i : rows)
      wsum += g.train(X.row(i).transpose(), Xp.row(i).transpose(), G.row(i).transpose(), Gp.row(i).transpose(),
                      A.row(i).transpose(), Ap.row(i).transpose());
    return std::make_pair(g, wsum / 2);
  };
  const auto [g01, w01] = by_train({0, 1});
  const auto [g10, w10] = by_train({1, 0});
  ASSERT_FALSE(g01.model() == g10.model());  // the order matters, so the test can tell them apart
  GoalBabbling g = start;
  lga::RandomStream rng(7);
  std::vector<Index> order;
  const double w = g.replay(X, Xp, G, Gp, A, Ap, 1, rng, order);
  EXPECT_TRUE(g.model() == g01.model() || g.model() == g10.model());
  EXPECT_DOUBLE_EQ(w, g.model() == g01.model() ? w01 : w10);
  EXPECT_GT(w, 0.0);
  EXPECT_EQ(g.n_trained(), 0);
  EXPECT_EQ(g.n_clipped(), 0);
  EXPECT_EQ(g.noise_matrix(), start.noise_matrix());
  // Seeded: the same seed gives the same g; several passes move g further toward the actions.
  GoalBabbling h = start;
  lga::RandomStream rng2(7);
  h.replay(X, Xp, G, Gp, A, Ap, 1, rng2, order);
  EXPECT_TRUE(h.model() == g.model());
  GoalBabbling many = start;
  many.replay(X, Xp, G, Gp, A, Ap, 50, rng2, order);
  const Vector x0 = X.row(0).transpose(), a0 = A.row(0).transpose();
  EXPECT_LT((many.inverse(x0) - a0).norm(), (g.inverse(x0) - a0).norm());
  // Zero passes or rows: nothing changes.
  GoalBabbling same = start;
  EXPECT_EQ(same.replay(X, Xp, G, Gp, A, Ap, 0, rng2, order), 0.0);
  EXPECT_EQ(same.model().size(), 0);
}

TEST(GoalBabbling, ReplayRejectsBadShapesNamingTheArgument) {
  GoalBabbling g;
  lga::RandomStream rng(1);
  std::vector<Index> order;
  RowMatrix X = RowMatrix::Zero(3, 2), A = RowMatrix::Zero(3, 3);
  auto expect_bad = [&](auto call, const char* name) {
    try {
      call();
      ADD_FAILURE() << "no exception for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  RowMatrix short_goal = RowMatrix::Zero(2, 2), wide_a = RowMatrix::Zero(3, 4), nan_x = X;
  nan_x(1, 1) = NAN;
  expect_bad([&] { g.replay(X, X, short_goal, X, A, A, 1, rng, order); }, "goal");
  expect_bad([&] { g.replay(X, X, X, X, wide_a, A, 1, rng, order); }, "a must be");
  expect_bad([&] { g.replay(X, nan_x, X, X, A, A, 1, rng, order); }, "x_hat_prev");
  expect_bad([&] { g.replay(X, X, X, X, A, A, -1, rng, order); }, "passes");
  EXPECT_EQ(g.model().size(), 0);
}

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "lga/recommend/greedy_policy.hpp"
#include "lga/recommend/low_rank_policy.hpp"
#include "test_helpers.hpp"

using lga_test::index_vector;

namespace {

// A nested family on random visits: contexts with many repeats (a third "anonymous": the constant
// feature only), pools of 1..8 articles (also lengths that are not a multiple of the vector width),
// the same pool set in two orders. dyadic = true: U, V, biases and context values are small multiples
// of powers of two, so every score of both paths is exact and ties are frequent.
struct FamilyCase {
  lga::IndexVector ci, cj, pi, pj, ranks;
  lga::Vector cd;
  lga::RowMatrix U, V, B;  // U: p × R, V: R × m, biases: J × m
  lga::Index n, p, m, R, J;
};

FamilyCase make_family_case(std::uint32_t seed, bool valued, bool dyadic, lga::Index n = 3000) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  FamilyCase c;
  c.n = n, c.p = 9, c.m = 11, c.R = 5;
  std::vector<std::int64_t> ind, ptr{0}, pind, pptr{0};
  std::vector<double> val;
  std::vector<std::vector<std::int64_t>> pools;
  for (int len : {1, 3, 4, 5, 7, 8}) {
    std::vector<std::int64_t> all(c.m);
    for (lga::Index a = 0; a < c.m; ++a) all[a] = a;
    std::shuffle(all.begin(), all.end(), rng);
    pools.emplace_back(all.begin(), all.begin() + len);
  }
  for (lga::Index t = 0; t < c.n; ++t) {
    if (rng() % 3 == 0) {
      ind.push_back(0);
      val.push_back(1.0);
    } else {
      for (lga::Index j = 0; j < c.p; ++j)
        if (j == 0 || rng() % 2 == 0) {
          ind.push_back(j);
          val.push_back(valued ? static_cast<double>(1 + rng() % 3) * 0.5 : 1.0);
        }
    }
    ptr.push_back(static_cast<std::int64_t>(ind.size()));
    auto pool = pools[rng() % pools.size()];
    if (rng() % 2) std::reverse(pool.begin(), pool.end());
    pind.insert(pind.end(), pool.begin(), pool.end());
    pptr.push_back(static_cast<std::int64_t>(pind.size()));
  }
  c.ci = index_vector(ptr), c.cj = index_vector(ind), c.pi = index_vector(pptr), c.pj = index_vector(pind);
  c.cd = valued ? Eigen::Map<lga::Vector>(val.data(), static_cast<lga::Index>(val.size())) : lga::Vector(0);
  auto draw = [&](double step, int half) {
    return dyadic ? static_cast<double>(static_cast<int>(rng() % (2 * half + 1)) - half) * step : nd(rng);
  };
  c.U.resize(c.p, c.R);
  c.V.resize(c.R, c.m);
  for (lga::Index j = 0; j < c.p; ++j)
    for (lga::Index k = 0; k < c.R; ++k) c.U(j, k) = draw(0.25, 2);
  for (lga::Index k = 0; k < c.R; ++k)
    for (lga::Index a = 0; a < c.m; ++a) c.V(k, a) = draw(0.5, 1);
  // two identical articles (equal V columns): equal scores in both paths, the lower index wins
  c.V.col(7) = c.V.col(2);
  // the truncations 0..R (twice: with and without an action cost), one out of order
  const std::vector<std::int64_t> r = {0, 1, 2, 3, 4, 5, 3, 0, 5, 1};
  c.J = static_cast<lga::Index>(r.size());
  c.ranks = index_vector(r);
  c.B.resize(c.J, c.m);
  for (lga::Index j = 0; j < c.J; ++j)
    for (lga::Index a = 0; a < c.m; ++a) c.B(j, a) = j % 2 ? draw(0.125, 2) : 0.0;
  for (lga::Index j = 0; j < c.J; ++j) c.B(j, 7) = c.B(j, 2);
  return c;
}

// W_j = U[:, :r_j] V[:r_j, :], stacked for recommend_linear_many.
lga::RowMatrix stacked_weights(const FamilyCase& c) {
  lga::RowMatrix W = lga::RowMatrix::Zero(c.J * c.p, c.m);
  for (lga::Index j = 0; j < c.J; ++j)
    if (c.ranks(j) > 0) W.middleRows(j * c.p, c.p) = c.U.leftCols(c.ranks(j)) * c.V.topRows(c.ranks(j));
  return W;
}

lga::ChoiceMatrix low_rank(const FamilyCase& c, int threads = 0, bool dedup = true) {
  return lga::recommend_low_rank_many(c.ci, c.cj, c.cd, c.U, c.V, c.B, c.ranks, c.pi, c.pj, threads, dedup);
}

// The message of the std::exception of type E that f throws ("" if none).
template <class E>
std::string thrown(const std::function<void()>& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(RecommendLowRankMany, EqualsTheAffinePathExactlyOnDyadicCasesWithTies) {
  for (bool valued : {false, true}) {
    const FamilyCase c = make_family_case(valued ? 5 : 4, valued, true);
    const lga::ChoiceMatrix ref = lga::recommend_linear_many(c.ci, c.cj, c.cd, stacked_weights(c), c.B, c.pi, c.pj);
    const lga::ChoiceMatrix got = low_rank(c);
    ASSERT_EQ(got.rows(), c.n);
    ASSERT_EQ(got.cols(), c.J);
    lga::Index ties = 0;  // visits where some policy's maximum is shared by two articles of the pool
    const lga::RowMatrix W = stacked_weights(c);
    for (lga::Index t = 0; t < c.n; ++t)
      for (lga::Index j = 0; j < c.J; ++j) {
        ASSERT_EQ(got(t, j), ref(t, j)) << "visit " << t << " policy " << j << " valued " << valued;
        double best = -std::numeric_limits<double>::infinity();
        int count = 0;
        for (lga::Index k = c.pi(t); k < c.pi(t + 1); ++k) {
          double s = c.B(j, c.pj(k));
          for (lga::Index e = c.ci(t); e < c.ci(t + 1); ++e)
            s += (valued ? c.cd(e) : 1.0) * W(j * c.p + c.cj(e), c.pj(k));
          count = s > best ? 1 : count + (s == best);
          best = std::max(best, s);
        }
        ties += count > 1;
      }
    EXPECT_GT(ties, c.n / 10) << "the case must exercise the tie rule";
  }
}

TEST(RecommendLowRankMany, IndependentOfThreadsAndDeduplication) {
  for (bool valued : {false, true}) {
    const FamilyCase c = make_family_case(9, valued, false, 6000);
    const lga::ChoiceMatrix ref = low_rank(c, 1, false);
    for (int threads : {1, 2, 3})
      for (bool dedup : {true, false})
        EXPECT_TRUE((low_rank(c, threads, dedup).array() == ref.array()).all())
            << "threads " << threads << " dedup " << dedup << " valued " << valued;
  }
}

TEST(RecommendLowRankMany, GaussianCasesAgreeWithTheScoresToRounding) {
  // Real-valued factors: a choice is an article whose score (in long double, from W_j) is the pool's
  // maximum to within 1e-12 relative; the equal columns 2 and 7 always go to 2.
  const FamilyCase c = make_family_case(21, true, false);
  const lga::ChoiceMatrix got = low_rank(c);
  const lga::ChoiceMatrix exact = lga::recommend_linear_many(c.ci, c.cj, c.cd, stacked_weights(c), c.B, c.pi, c.pj);
  lga::Index agree = 0;
  for (lga::Index t = 0; t < c.n; ++t)
    for (lga::Index j = 0; j < c.J; ++j) {
      long double best = -std::numeric_limits<long double>::infinity(), chosen = 0, scale = 0;
      bool has_2 = false;
      for (lga::Index k = c.pi(t); k < c.pi(t + 1); ++k) {
        const lga::Index a = c.pj(k);
        has_2 = has_2 || a == 2;
        long double s = c.B(j, a);
        for (lga::Index e = c.ci(t); e < c.ci(t + 1); ++e)
          for (lga::Index q = 0; q < c.ranks(j); ++q)
            s += static_cast<long double>(c.cd(e)) * c.U(c.cj(e), q) * c.V(q, a);
        best = std::max(best, s);
        scale = std::max(scale, std::fabs(s));
        if (a == got(t, j)) chosen = s;
      }
      ASSERT_LE(best - chosen, 1e-12L * std::max(scale, 1.0L)) << "visit " << t << " policy " << j;
      if (has_2) EXPECT_NE(got(t, j), 7) << "article 7 equals article 2 (in the pool): the lower index wins";
      agree += got(t, j) == exact(t, j);
    }
  EXPECT_GE(agree, c.n * c.J * 999 / 1000);
}

TEST(RecommendLowRankMany, TiesToLowestIndexAndBadInputsNameTheArgument) {
  // one visit, pool {4, 1, 3}; rank 0 with equal biases: article 1; rank 1 prefers article 4
  lga::RowMatrix U(2, 1), V = lga::RowMatrix::Zero(1, 5), B = lga::RowMatrix::Zero(2, 5);
  U << 1.0, 0.0;
  V(0, 4) = 0.5;
  const lga::IndexVector ci = index_vector({0, 1}), cj = index_vector({0}), pi = index_vector({0, 3}),
                         pj = index_vector({4, 1, 3}), r = index_vector({0, 1});
  const lga::Vector none(0);
  const auto out = lga::recommend_low_rank_many(ci, cj, none, U, V, B, r, pi, pj);
  EXPECT_EQ(out(0, 0), 1);
  EXPECT_EQ(out(0, 1), 4);
  using IA = std::invalid_argument;
  using OR = std::out_of_range;
  auto call = [&](const lga::RowMatrix& u, const lga::RowMatrix& v, const lga::RowMatrix& b, const lga::IndexVector& rk,
                  const lga::IndexVector& cjj, const lga::IndexVector& pjj, const lga::IndexVector& pii) {
    return [=]() { lga::recommend_low_rank_many(ci, cjj, none, u, v, b, rk, pii, pjj); };
  };
  EXPECT_NE(thrown<IA>(call(U, lga::RowMatrix::Zero(2, 5), B, r, cj, pj, pi)).find("V must have U.shape[1]"),
            std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, lga::RowMatrix::Zero(1, 4), B, r, cj, pj, pi)).find("V must have biases.shape[1]"),
            std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, V, B, index_vector({0}), cj, pj, pi)).find("ranks must have"), std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, V, B, index_vector({0, 2}), cj, pj, pi)).find("ranks[1] = 2"), std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, V, B, index_vector({-1, 0}), cj, pj, pi)).find("ranks[0] = -1"), std::string::npos);
  lga::RowMatrix Vn = V;
  Vn(0, 1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(thrown<IA>(call(U, Vn, B, r, cj, pj, pi)).find("V"), std::string::npos);
  lga::RowMatrix Un = U;
  Un(1, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(thrown<IA>(call(Un, V, B, r, cj, pj, pi)).find("U"), std::string::npos);
  EXPECT_NE(thrown<OR>(call(U, V, B, r, index_vector({2}), pj, pi)).find("context_indices[0] = 2"), std::string::npos);
  EXPECT_NE(thrown<OR>(call(U, V, B, r, cj, index_vector({4, 1, 5}), pi)).find("pool_indices[2] = 5"),
            std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, V, B, r, cj, lga::IndexVector(0), index_vector({0, 0}))).find("empty"),
            std::string::npos);
  EXPECT_NE(thrown<IA>(call(U, V, lga::RowMatrix::Zero(0, 5), lga::IndexVector(0), cj, pj, pi)).find("biases"),
            std::string::npos);
  // no visits: an empty result
  EXPECT_EQ(lga::recommend_low_rank_many(index_vector({0}), lga::IndexVector(0), none, U, V, B, r, index_vector({0}),
                                         lga::IndexVector(0))
                .rows(),
            0);
}

TEST(VisitPlan, SharedByBothScorersEqualsTheirOwnPasses) {
  const FamilyCase c = make_family_case(31, true, false);
  const lga::RowMatrix W = stacked_weights(c);
  for (bool dedup : {true, false}) {
    const lga::VisitPlan plan(c.ci, c.cj, c.cd, c.pi, c.pj, c.p, c.m, 2, dedup);
    EXPECT_EQ(plan.n_visits(), c.n);
    EXPECT_TRUE(
        (lga::recommend_low_rank_many(plan, c.U, c.V, c.B, c.ranks).array() == low_rank(c, 1, true).array()).all());
    EXPECT_TRUE((lga::recommend_linear_many(plan, W, c.B).array() ==
                 lga::recommend_linear_many(c.ci, c.cj, c.cd, W, c.B, c.pi, c.pj, 1, true).array())
                    .all());
  }
  const lga::VisitPlan plan(c.ci, c.cj, c.cd, c.pi, c.pj, c.p, c.m);
  using IA = std::invalid_argument;
  EXPECT_NE(thrown<IA>([&] {
              lga::recommend_low_rank_many(plan, c.U.topRows(c.p - 1), c.V, c.B, c.ranks);
            }).find("U must have n_features = 9 rows"),
            std::string::npos);
  EXPECT_NE(thrown<IA>([&] {
              lga::recommend_linear_many(plan, W.topRows(W.rows() - 1), c.B);
            }).find("W_stacked must have P·p = 90 rows"),
            std::string::npos);
  EXPECT_NE(thrown<IA>([&] {
              lga::recommend_linear_many(plan, W.leftCols(c.m - 1), c.B.leftCols(c.m - 1));
            }).find("biases must have n_articles = 11 columns"),
            std::string::npos);
  // both passes into the columns of one shared matrix; a column outside it or repeated is an error
  lga::ChoiceMatrix shared = lga::ChoiceMatrix::Constant(c.n, 2 * c.J + 1, -7);
  lga::IndexVector even(c.J), odd(c.J);
  for (lga::Index j = 0; j < c.J; ++j) even(j) = 2 * j, odd(j) = 2 * j + 1;
  lga::recommend_low_rank_many_into(plan, c.U, c.V, c.B, c.ranks, shared, odd);
  lga::recommend_linear_many_into(plan, W, c.B, shared, even);
  const lga::ChoiceMatrix lr = lga::recommend_low_rank_many(plan, c.U, c.V, c.B, c.ranks);
  const lga::ChoiceMatrix li = lga::recommend_linear_many(plan, W, c.B);
  for (lga::Index j = 0; j < c.J; ++j) {
    EXPECT_TRUE((shared.col(2 * j + 1).array() == lr.col(j).array()).all()) << "low-rank policy " << j;
    EXPECT_TRUE((shared.col(2 * j).array() == li.col(j).array()).all()) << "affine policy " << j;
  }
  EXPECT_TRUE((shared.col(2 * c.J).array() == -7).all()) << "a column no pass owns is not touched";
  lga::IndexVector bad = odd;
  bad(3) = 2 * c.J + 1;
  EXPECT_NE(thrown<std::out_of_range>([&] {
              lga::recommend_low_rank_many_into(plan, c.U, c.V, c.B, c.ranks, shared, bad);
            }).find("columns[3] = 21"),
            std::string::npos);
  bad(3) = odd(2);
  EXPECT_NE(thrown<IA>([&] { lga::recommend_linear_many_into(plan, W, c.B, shared, bad); }).find("distinct"),
            std::string::npos);
  lga::ChoiceMatrix short_out(c.n - 1, c.J);
  EXPECT_NE(thrown<IA>([&] {
              lga::recommend_linear_many_into(plan, W, c.B, short_out, even.array() / 2);
            }).find("out must have one row per visit"),
            std::string::npos);
  // the plan validates its visits for its feature and article counts
  EXPECT_THROW(lga::VisitPlan(c.ci, c.cj, c.cd, c.pi, c.pj, c.p - 1, c.m), std::out_of_range);
  EXPECT_THROW(lga::VisitPlan(c.ci, c.cj, c.cd, c.pi, c.pj, c.p, c.m - 1), std::out_of_range);
  EXPECT_THROW(lga::VisitPlan(c.ci, c.cj, c.cd, c.pi, c.pj, c.p, 0), std::invalid_argument);
}

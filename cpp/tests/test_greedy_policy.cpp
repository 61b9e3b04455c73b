#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "lga/recommend/greedy_policy.hpp"
#include "test_helpers.hpp"

using lga_test::index_vector;

TEST(Recommend, ArgmaxOverPoolOnly) {
  lga::RowMatrix s(2, 4);
  s << 0.1, 0.9, 0.5, 0.2,  //
      5.0, 1.0, 2.0, 3.0;
  // Visit 0 may pick {0, 2, 3} (not the global argmax 1); visit 1 may pick {1, 3}.
  auto out = lga::recommend(s, index_vector({0, 3, 5}), index_vector({3, 0, 2, 1, 3}));
  ASSERT_EQ(out.size(), 2);
  EXPECT_EQ(out(0), 2);
  EXPECT_EQ(out(1), 3);
}

TEST(Recommend, TiesGoToLowestIndexWhateverThePoolOrder) {
  lga::RowMatrix s = lga::RowMatrix::Constant(1, 5, 1.0);
  EXPECT_EQ(lga::recommend(s, index_vector({0, 3}), index_vector({4, 2, 3}))(0), 2);
  s(0, 4) = 2.0;
  EXPECT_EQ(lga::recommend(s, index_vector({0, 3}), index_vector({4, 2, 3}))(0), 4);
}

TEST(Recommend, AgreesWithBruteForceOnRandomPools) {
  std::mt19937_64 gen(7);
  std::uniform_int_distribution<int> coarse(0, 3);  // coarse scores produce many ties
  const int n = 200, m = 12;
  lga::RowMatrix s(n, m);
  for (int t = 0; t < n; ++t)
    for (int a = 0; a < m; ++a) s(t, a) = coarse(gen);
  std::vector<std::int64_t> ptr{0}, idx;
  std::bernoulli_distribution keep(0.5);
  for (int t = 0; t < n; ++t) {
    for (int a = m - 1; a >= 0; --a)
      if (keep(gen) || (a == 0 && ptr.back() == static_cast<std::int64_t>(idx.size()))) idx.push_back(a);
    ptr.push_back(static_cast<std::int64_t>(idx.size()));
  }
  auto out = lga::recommend(s, Eigen::Map<lga::IndexVector>(ptr.data(), ptr.size()),
                            Eigen::Map<lga::IndexVector>(idx.data(), idx.size()));
  for (int t = 0; t < n; ++t) {
    std::int64_t best = -1;
    for (auto k = ptr[t]; k < ptr[t + 1]; ++k) {
      auto a = idx[k];
      if (best < 0 || s(t, a) > s(t, best) || (s(t, a) == s(t, best) && a < best)) best = a;
    }
    EXPECT_EQ(out(t), best) << "visit " << t;
  }
}

TEST(Recommend, EmptyPoolIsAClearError) {
  lga::RowMatrix s = lga::RowMatrix::Zero(2, 3);
  try {
    lga::recommend(s, index_vector({0, 1, 1}), index_vector({0}));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pool of visit 1 is empty"), std::string::npos) << e.what();
  }
}

TEST(Recommend, BadIndicesAndShapes) {
  lga::RowMatrix s = lga::RowMatrix::Zero(1, 3);
  EXPECT_THROW(lga::recommend(s, index_vector({0, 1}), index_vector({3})), std::out_of_range);
  EXPECT_THROW(lga::recommend(s, index_vector({0, 1}), index_vector({-1})), std::out_of_range);
  EXPECT_THROW(lga::recommend(s, index_vector({0, 1, 1}), index_vector({0})),
               std::invalid_argument);                                                              // indptr too long
  EXPECT_THROW(lga::recommend(s, index_vector({1, 1}), index_vector({0})), std::invalid_argument);  // indptr[0] != 0
  EXPECT_THROW(lga::recommend(s, index_vector({0, 2}), index_vector({0})),
               std::invalid_argument);  // indptr[-1] mismatch
  s(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lga::recommend(s, index_vector({0, 2}), index_vector({0, 1})), std::invalid_argument);
  EXPECT_EQ(lga::recommend(s, index_vector({0, 1}), index_vector({0}))(0),
            0);  // a NaN outside the pool does not matter
}

TEST(RecommendMatches, MatchesAndDisplayedNotInPool) {
  lga::RowMatrix s(2, 3);
  s << 1, 2, 3,  //
      3, 2, 1;
  auto m = lga::recommend_matches(s, index_vector({0, 2, 4}), index_vector({0, 1, 0, 2}), index_vector({1, 2}));
  EXPECT_TRUE(m(0));
  EXPECT_FALSE(m(1));
  try {
    lga::recommend_matches(s, index_vector({0, 2, 4}), index_vector({0, 1, 0, 2}), index_vector({2, 2}));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("displayed[0] = 2 is not in the pool of visit 0"), std::string::npos);
  }
  EXPECT_THROW(lga::recommend_matches(s, index_vector({0, 2, 4}), index_vector({0, 1, 0, 2}), index_vector({1})),
               std::invalid_argument);
}

TEST(RecommendLinear, AgreesWithDenseScoresAndRecommend) {
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const lga::Index n = 60, p = 7, m = 9;
  lga::RowMatrix W(p, m);
  lga::Vector bias(m);
  for (lga::Index i = 0; i < p; ++i)
    for (lga::Index a = 0; a < m; ++a) W(i, a) = u(gen);
  for (lga::Index a = 0; a < m; ++a) bias(a) = u(gen);
  std::vector<std::int64_t> ci{0}, cj, pi{0}, pj;
  std::vector<double> cd;
  lga::RowMatrix X = lga::RowMatrix::Zero(n, p);
  for (lga::Index t = 0; t < n; ++t) {
    for (lga::Index j = 0; j < p; ++j)
      if (u(gen) > 0.2) {
        cj.push_back(j);
        cd.push_back(u(gen));
        X(t, j) = cd.back();
      }
    ci.push_back(static_cast<std::int64_t>(cj.size()));
    for (lga::Index a = 0; a < m; ++a)
      if (u(gen) > 0.0 || a == t % m) pj.push_back(a);
    pi.push_back(static_cast<std::int64_t>(pj.size()));
  }
  auto vec = [](const std::vector<std::int64_t>& v) {
    return lga::IndexVector(Eigen::Map<const lga::IndexVector>(v.data(), static_cast<lga::Index>(v.size())));
  };
  lga::Vector data = Eigen::Map<const lga::Vector>(cd.data(), static_cast<lga::Index>(cd.size()));
  lga::RowMatrix S = X * W;
  S.rowwise() += bias.transpose();
  auto expected = lga::recommend(S, vec(pi), vec(pj));
  auto got = lga::recommend_linear(vec(ci), vec(cj), data, W, bias, vec(pi), vec(pj));
  ASSERT_EQ(got.size(), n);
  for (lga::Index t = 0; t < n; ++t) EXPECT_EQ(got(t), expected(t)) << "visit " << t;
  // Binary contexts (empty data) = all stored values 1.
  lga::RowMatrix Xb = (X.array() != 0.0).cast<double>().matrix();
  lga::RowMatrix Sb = Xb * W;
  Sb.rowwise() += bias.transpose();
  auto eb = lga::recommend(Sb, vec(pi), vec(pj));
  auto gb = lga::recommend_linear(vec(ci), vec(cj), lga::Vector(), W, bias, vec(pi), vec(pj));
  for (lga::Index t = 0; t < n; ++t) EXPECT_EQ(gb(t), eb(t)) << "visit " << t;
}

TEST(RecommendLinear, TiesToLowestIndexAndBadInputs) {
  lga::RowMatrix W = lga::RowMatrix::Zero(2, 4);
  lga::Vector bias = lga::Vector::Zero(4);
  // Two visits, contexts {0} and {1}; all scores tie -> lowest index of the pool.
  auto got = lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector(), W, bias,
                                   index_vector({0, 2, 5}), index_vector({3, 1, 2, 0, 3}));
  EXPECT_EQ(got(0), 1);
  EXPECT_EQ(got(1), 0);
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 2}), lga::Vector(), W, bias,
                                     index_vector({0, 2, 5}), index_vector({3, 1, 2, 0, 3})),
               std::out_of_range);  // feature 2 outside [0, 2)
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector(), W, bias,
                                     index_vector({0, 2, 2}), index_vector({3, 1})),
               std::invalid_argument);  // empty pool
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector(), W, bias,
                                     index_vector({0, 1, 2}), index_vector({3, 4})),
               std::out_of_range);  // article 4 outside [0, 4)
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector::Ones(3), W, bias,
                                     index_vector({0, 1, 2}), index_vector({3, 1})),
               std::invalid_argument);  // data length
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector(), W,
                                     lga::Vector::Zero(3), index_vector({0, 1, 2}), index_vector({3, 1})),
               std::invalid_argument);  // bias length
  lga::RowMatrix Wn = W;
  Wn(1, 2) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 2}), index_vector({0, 1}), lga::Vector(), Wn, bias,
                                     index_vector({0, 1, 2}), index_vector({3, 1})),
               std::invalid_argument);
  EXPECT_THROW(lga::recommend_linear(index_vector({0, 1, 3}), index_vector({0, 1}), lga::Vector(), W, bias,
                                     index_vector({0, 1, 2}), index_vector({3, 1})),
               std::invalid_argument);  // indptr[-1] != nnz
}

namespace {

// A random CSR of binary (or valued) contexts with many exact duplicates and shared prefixes, small
// integer weights (so that ties are frequent), pools drawn from a few distinct ones in random order.
// `features` columns are used, column j at j·stride of p = features·stride: a large stride makes the
// plan's sort keys hold fewer features than many rows have.
struct ManyCase {
  lga::IndexVector ci, cj, pi, pj;
  lga::Vector cd;
  lga::RowMatrix W, B;  // W stacked (P·p × m), biases (P × m)
  lga::Index n, p, m, P;
};

ManyCase make_many_case(std::uint32_t seed, bool valued, lga::Index P, lga::Index features = 9, lga::Index stride = 1) {
  std::mt19937 rng(seed);
  ManyCase c;
  c.n = 3000, c.p = features * stride, c.m = 11, c.P = P;
  std::vector<std::int64_t> ind, ptr{0}, pind, pptr{0};
  std::vector<double> val;
  std::vector<std::vector<std::int64_t>> pools;
  for (int k = 0; k < 5; ++k) {
    std::vector<std::int64_t> all(c.m);
    for (lga::Index a = 0; a < c.m; ++a) all[a] = a;
    std::shuffle(all.begin(), all.end(), rng);
    pools.emplace_back(all.begin(), all.begin() + 3 + k);
  }
  for (lga::Index t = 0; t < c.n; ++t) {
    if (rng() % 3 == 0) {  // an "anonymous" visit: the constant feature only
      ind.push_back(0);
      val.push_back(1.0);
    } else {
      for (lga::Index j = 0; j < features; ++j)
        if (j == 0 || rng() % 2 == 0) {
          ind.push_back(j * stride);
          val.push_back(valued ? static_cast<double>(rng() % 3) * 0.5 : 1.0);
        }
    }
    ptr.push_back(static_cast<std::int64_t>(ind.size()));
    auto pool = pools[rng() % pools.size()];
    if (rng() % 2) std::reverse(pool.begin(), pool.end());  // the same set in another order
    pind.insert(pind.end(), pool.begin(), pool.end());
    pptr.push_back(static_cast<std::int64_t>(pind.size()));
  }
  c.ci = index_vector(ptr), c.cj = index_vector(ind), c.pi = index_vector(pptr), c.pj = index_vector(pind);
  c.cd = valued ? Eigen::Map<lga::Vector>(val.data(), static_cast<lga::Index>(val.size())) : lga::Vector(0);
  c.W.resize(P * c.p, c.m);
  c.B.resize(P, c.m);
  for (lga::Index r = 0; r < c.W.rows(); ++r)
    for (lga::Index a = 0; a < c.m; ++a) c.W(r, a) = static_cast<double>(static_cast<int>(rng() % 5) - 2) * 0.25;
  for (lga::Index k = 0; k < P; ++k)
    for (lga::Index a = 0; a < c.m; ++a) c.B(k, a) = static_cast<double>(rng() % 3) * 0.125;
  return c;
}

}  // namespace

TEST(RecommendLinearMany, EqualsRecommendLinearPerPolicyExactly) {
  for (bool valued : {false, true})
    for (lga::Index P : {1, 8, 13}) {
      const ManyCase c = make_many_case(11 + static_cast<std::uint32_t>(P), valued, P);
      const lga::ChoiceMatrix ref_dedup = lga::recommend_linear_many(c.ci, c.cj, c.cd, c.W, c.B, c.pi, c.pj, 1, true);
      for (int threads : {1, 2, 3})
        for (bool dedup : {true, false}) {
          const lga::ChoiceMatrix got =
              lga::recommend_linear_many(c.ci, c.cj, c.cd, c.W, c.B, c.pi, c.pj, threads, dedup);
          ASSERT_EQ(got.rows(), c.n);
          ASSERT_EQ(got.cols(), P);
          EXPECT_TRUE((got.array() == ref_dedup.array()).all()) << "threads " << threads << " dedup " << dedup;
        }
      for (lga::Index k = 0; k < P; ++k) {
        const lga::IndexVector one =
            lga::recommend_linear(c.ci, c.cj, c.cd, c.W.middleRows(k * c.p, c.p), c.B.row(k).transpose(), c.pi, c.pj);
        for (lga::Index t = 0; t < c.n; ++t)
          ASSERT_EQ(ref_dedup(t, k), one(t)) << "policy " << k << " visit " << t << " valued " << valued;
      }
    }
}

TEST(RecommendLinearMany, RowsLongerThanTheSortKeysAreOrderedAndReusedAlike) {
  // p = 6,400 columns: 13 bits per feature, 4 features per key word, so rows of more than 8 features
  // (about a third of these) are ordered beyond the keys; the choices must not depend on it
  for (lga::Index P : {1, 9}) {
    const ManyCase c = make_many_case(101 + static_cast<std::uint32_t>(P), false, P, 16, 400);
    lga::Index long_rows = 0;
    for (lga::Index t = 0; t < c.n; ++t) long_rows += (c.ci(t + 1) - c.ci(t)) > 8;
    ASSERT_GT(long_rows, c.n / 4);
    const lga::ChoiceMatrix ref = lga::recommend_linear_many(c.ci, c.cj, c.cd, c.W, c.B, c.pi, c.pj, 1, false);
    for (int threads : {1, 2, 3}) {
      const lga::ChoiceMatrix got = lga::recommend_linear_many(c.ci, c.cj, c.cd, c.W, c.B, c.pi, c.pj, threads, true);
      EXPECT_TRUE((got.array() == ref.array()).all()) << "P " << P << " threads " << threads;
    }
    for (lga::Index k = 0; k < P; ++k) {
      const lga::IndexVector one =
          lga::recommend_linear(c.ci, c.cj, c.cd, c.W.middleRows(k * c.p, c.p), c.B.row(k).transpose(), c.pi, c.pj);
      for (lga::Index t = 0; t < c.n; ++t) ASSERT_EQ(ref(t, k), one(t)) << "policy " << k << " visit " << t;
    }
  }
}

TEST(RecommendLinearMany, TiesToLowestIndexAndBadInputs) {
  // One visit, pool {4, 1, 3} in that order, all scores equal: article 1.
  lga::RowMatrix W = lga::RowMatrix::Zero(2 * 2, 5), B = lga::RowMatrix::Zero(2, 5);
  B(1, 4) = 1.0;  // policy 1 prefers article 4
  const auto out = lga::recommend_linear_many(index_vector({0, 1}), index_vector({0}), lga::Vector(0), W, B,
                                              index_vector({0, 3}), index_vector({4, 1, 3}));
  EXPECT_EQ(out(0, 0), 1);
  EXPECT_EQ(out(0, 1), 4);
  EXPECT_THROW(lga::recommend_linear_many(index_vector({0, 1}), index_vector({0}), lga::Vector(0),
                                          lga::RowMatrix::Zero(3, 5), B, index_vector({0, 3}), index_vector({4, 1, 3})),
               std::invalid_argument);  // 3 rows are not P·p for P = 2
  EXPECT_THROW(lga::recommend_linear_many(index_vector({0, 1}), index_vector({2}), lga::Vector(0), W, B,
                                          index_vector({0, 3}), index_vector({4, 1, 3})),
               std::out_of_range);  // feature 2 with p = 2
  EXPECT_THROW(lga::recommend_linear_many(index_vector({0, 1}), index_vector({0}), lga::Vector(0), W, B,
                                          index_vector({0, 3}), index_vector({4, 1, 5})),
               std::out_of_range);  // article 5 with m = 5
  lga::RowMatrix Bn = B;
  Bn(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lga::recommend_linear_many(index_vector({0, 1}), index_vector({0}), lga::Vector(0), W, Bn,
                                          index_vector({0, 3}), index_vector({4, 1, 3})),
               std::invalid_argument);
  EXPECT_THROW(lga::recommend_linear_many(index_vector({0, 1}), index_vector({0}), lga::Vector(0), W, B,
                                          index_vector({0, 0}), lga::IndexVector(0)),
               std::invalid_argument);  // empty pool
}

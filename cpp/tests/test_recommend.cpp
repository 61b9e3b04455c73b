#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "lga/recommend.hpp"

namespace {

lga::IndexVector iv(std::initializer_list<std::int64_t> v) {
  lga::IndexVector out(static_cast<lga::Index>(v.size()));
  lga::Index i = 0;
  for (auto x : v) out(i++) = x;
  return out;
}

}  // namespace

TEST(Recommend, ArgmaxOverPoolOnly) {
  lga::RowMatrix s(2, 4);
  s << 0.1, 0.9, 0.5, 0.2,  //
      5.0, 1.0, 2.0, 3.0;
  // Visit 0 may pick {0, 2, 3} (not the global argmax 1); visit 1 may pick {1, 3}.
  auto out = lga::recommend(s, iv({0, 3, 5}), iv({3, 0, 2, 1, 3}));
  ASSERT_EQ(out.size(), 2);
  EXPECT_EQ(out(0), 2);
  EXPECT_EQ(out(1), 3);
}

TEST(Recommend, TiesGoToLowestIndexWhateverThePoolOrder) {
  lga::RowMatrix s = lga::RowMatrix::Constant(1, 5, 1.0);
  EXPECT_EQ(lga::recommend(s, iv({0, 3}), iv({4, 2, 3}))(0), 2);
  s(0, 4) = 2.0;
  EXPECT_EQ(lga::recommend(s, iv({0, 3}), iv({4, 2, 3}))(0), 4);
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
    lga::recommend(s, iv({0, 1, 1}), iv({0}));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pool of visit 1 is empty"), std::string::npos) << e.what();
  }
}

TEST(Recommend, BadIndicesAndShapes) {
  lga::RowMatrix s = lga::RowMatrix::Zero(1, 3);
  EXPECT_THROW(lga::recommend(s, iv({0, 1}), iv({3})), std::out_of_range);
  EXPECT_THROW(lga::recommend(s, iv({0, 1}), iv({-1})), std::out_of_range);
  EXPECT_THROW(lga::recommend(s, iv({0, 1, 1}), iv({0})), std::invalid_argument);  // indptr too long
  EXPECT_THROW(lga::recommend(s, iv({1, 1}), iv({0})), std::invalid_argument);     // indptr[0] != 0
  EXPECT_THROW(lga::recommend(s, iv({0, 2}), iv({0})), std::invalid_argument);     // indptr[-1] mismatch
  s(0, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(lga::recommend(s, iv({0, 2}), iv({0, 1})), std::invalid_argument);
  EXPECT_EQ(lga::recommend(s, iv({0, 1}), iv({0}))(0), 0);  // a NaN outside the pool does not matter
}

TEST(RecommendMatches, MatchesAndDisplayedNotInPool) {
  lga::RowMatrix s(2, 3);
  s << 1, 2, 3,  //
      3, 2, 1;
  auto m = lga::recommend_matches(s, iv({0, 2, 4}), iv({0, 1, 0, 2}), iv({1, 2}));
  EXPECT_TRUE(m(0));
  EXPECT_FALSE(m(1));
  try {
    lga::recommend_matches(s, iv({0, 2, 4}), iv({0, 1, 0, 2}), iv({2, 2}));
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("displayed[0] = 2 is not in the pool of visit 0"), std::string::npos);
  }
  EXPECT_THROW(lga::recommend_matches(s, iv({0, 2, 4}), iv({0, 1, 0, 2}), iv({1})), std::invalid_argument);
}

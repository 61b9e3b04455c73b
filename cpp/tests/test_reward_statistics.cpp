// RewardStatistics: fast subset-count path and generic path against an explicit z, merge, bytes, errors.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "lga/batch/reward_features.hpp"
#include "lga/batch/reward_statistics.hpp"
#include "lga/byte_stream.hpp"

namespace {

using lga::Index;

struct Log {
  lga::RowMatrix X;
  std::vector<std::int64_t> a;
  std::vector<double> r;
};

Log make_log(Index N, Index p, Index m, bool binary, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Log L;
  L.X = lga::RowMatrix::Zero(N, p);
  for (Index e = 0; e < N; ++e) {
    L.X(e, 0) = 1.0;
    for (Index i = 1; i < p; ++i)
      if (u(gen) < 0.45) L.X(e, i) = binary ? 1.0 : 0.5 + u(gen);
    L.a.push_back(static_cast<std::int64_t>(gen() % m));
    L.r.push_back(u(gen) - 0.3);
  }
  return L;
}

// z of one event in the layout of s (one-hot actions), written out from the definitions.
lga::Vector explicit_z(const lga::RewardStatistics& s, const lga::Vector& x, Index a) {
  const Index p = s.n_context_features(), m = s.n_action_features();
  lga::Vector z = lga::Vector::Zero(s.n_parameters());
  if (s.design() == lga::RewardDesign::Bilinear) {
    for (Index i = 0; i < p; ++i) z[s.ca_index(i, a)] = x[i];
    return z;
  }
  for (Index i = 0; i < p; ++i)
    for (Index j = i; j < p; ++j) z[s.cc_index(i, j)] = (i == j ? 1.0 : 2.0) * x[i] * x[j];
  for (Index i = 0; i < p; ++i) z[s.ca_index(i, a)] = 2.0 * x[i];
  for (Index k = 0; k < m; ++k) z[s.aa_index(k, k)] = k == a ? 1.0 : 0.0;
  return z;
}

void expect_matches_explicit(lga::RewardDesign d, bool binary) {
  const Index N = 150, p = 5, m = 3;
  Log L = make_log(N, p, m, binary, 7);
  lga::RewardStatistics s(d, p, m, true);
  s.accumulate(lga::ContextBatch::dense(L.X.data(), N, p), lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(), N);
  lga::Matrix G = lga::Matrix::Zero(s.n_parameters(), s.n_parameters());
  lga::Vector b = lga::Vector::Zero(s.n_parameters());
  for (Index e = 0; e < N; ++e) {
    lga::Vector z = explicit_z(s, L.X.row(e).transpose(), L.a[e]);
    G += z * z.transpose();
    b += L.r[e] * z;
  }
  EXPECT_LE((s.gram() - G).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_LE((s.moment() - b).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_EQ(s.n_events(), N);
  EXPECT_EQ(s.constant_feature(), 0);
}

}  // namespace

TEST(RewardStatistics, QuadraticBinaryFastPathMatchesExplicitDesign) {
  expect_matches_explicit(lga::RewardDesign::Quadratic, true);
}
TEST(RewardStatistics, QuadraticGenericPathMatchesExplicitDesign) {
  expect_matches_explicit(lga::RewardDesign::Quadratic, false);
}
TEST(RewardStatistics, BilinearBinaryFastPathMatchesExplicitDesign) {
  expect_matches_explicit(lga::RewardDesign::Bilinear, true);
}
TEST(RewardStatistics, BilinearGenericPathMatchesExplicitDesign) {
  expect_matches_explicit(lga::RewardDesign::Bilinear, false);
}

TEST(RewardStatistics, SparseEqualsDenseAndShardsMergeToTheWhole) {
  const Index N = 300, p = 6, m = 4;
  Log L = make_log(N, p, m, true, 11);
  std::vector<std::int64_t> indptr{0}, indices;
  for (Index e = 0; e < N; ++e) {
    for (Index i = 0; i < p; ++i)
      if (L.X(e, i) != 0.0) indices.push_back(i);
    indptr.push_back(static_cast<std::int64_t>(indices.size()));
  }
  lga::RewardStatistics whole(lga::RewardDesign::Quadratic, p, m, true), sparse = whole, a = whole, b = whole;
  whole.accumulate(lga::ContextBatch::dense(L.X.data(), N, p), lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(),
                   N);
  sparse.accumulate(lga::ContextBatch::csr(indptr.data(), N, indices.data(), nullptr, indices.size(), p),
                    lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(), N);
  EXPECT_EQ((sparse.gram() - whole.gram()).cwiseAbs().maxCoeff(), 0.0);
  const Index h = 101;
  a.accumulate(lga::ContextBatch::dense(L.X.data(), h, p), lga::ActionBatch::one_hot(L.a.data(), h, m), L.r.data(), h,
               1);
  b.accumulate(lga::ContextBatch::dense(L.X.data() + h * p, N - h, p),
               lga::ActionBatch::one_hot(L.a.data() + h, N - h, m), L.r.data() + h, N - h, 2);
  a.merge(b);
  EXPECT_EQ(a.n_events(), N);
  EXPECT_LE((a.gram() - whole.gram()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LE((a.moment() - whole.moment()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(a.sum_squared_rewards(), whole.sum_squared_rewards(), 1e-12);
  lga::RewardStatistics other(lga::RewardDesign::Quadratic, p, m + 1, true);
  EXPECT_THROW(a.merge(other), std::invalid_argument);
}

TEST(RewardStatistics, BytesRoundTripAndCorruptBuffers) {
  const Index N = 80, p = 4, m = 3;
  Log L = make_log(N, p, m, false, 3);
  lga::RewardStatistics s(lga::RewardDesign::Quadratic, p, m, true);
  s.accumulate(lga::ContextBatch::dense(L.X.data(), N, p), lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(), N);
  const std::string buf = s.to_bytes();
  lga::RewardStatistics t = lga::RewardStatistics::from_bytes(buf);
  EXPECT_EQ((t.gram() - s.gram()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((t.context_gram() - s.context_gram()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(t.n_events(), s.n_events());
  EXPECT_THROW(lga::RewardStatistics::from_bytes(buf.substr(0, buf.size() - 1)), std::invalid_argument);
  EXPECT_THROW(lga::RewardStatistics::from_bytes(buf.substr(0, 12)), std::invalid_argument);
  std::string bad = buf;
  bad[bad.size() / 2] ^= 0x10;
  EXPECT_THROW(lga::RewardStatistics::from_bytes(bad), std::invalid_argument);
  EXPECT_THROW(lga::RewardStatistics::from_bytes("garbage"), std::invalid_argument);
}

TEST(RewardStatistics, BadInputsThrowTheNamedException) {
  lga::RowMatrix X = lga::RowMatrix::Ones(2, 3);
  std::vector<std::int64_t> a{0, 5};
  std::vector<double> r{1.0, 0.0};
  EXPECT_THROW(lga::ActionBatch::one_hot(a.data(), 2, 3), std::out_of_range);
  X(1, 2) = std::nan("");
  EXPECT_THROW(lga::ContextBatch::dense(X.data(), 2, 3), std::invalid_argument);
  EXPECT_THROW(lga::ContextBatch::dense(X.data(), 0, 3), std::invalid_argument);
  std::vector<std::int64_t> indptr{0, 2, 3}, unsorted{2, 1, 0}, outside{0, 1, 3};
  EXPECT_THROW(lga::ContextBatch::csr(indptr.data(), 2, unsorted.data(), nullptr, 3, 3), std::invalid_argument);
  EXPECT_THROW(lga::ContextBatch::csr(indptr.data(), 2, outside.data(), nullptr, 3, 3), std::invalid_argument);
  r[1] = INFINITY;
  EXPECT_THROW(lga::validate_rewards(r.data(), 2, 2), std::invalid_argument);
  EXPECT_THROW(lga::validate_rewards(r.data(), 1, 2), std::invalid_argument);
  EXPECT_THROW(lga::RewardStatistics(lga::RewardDesign::Quadratic, 0, 3, true), std::invalid_argument);
  EXPECT_THROW(lga::parse_reward_design("cubic"), std::invalid_argument);
}

TEST(RewardStatistics, BytesOfFixedStatisticsAreUnchanged) {
  // Exact dyadic values (every sum exact, whatever the build): to_bytes of version 1 is fixed, so that
  // statistics pickled before load the same. FNV-1a (lga::fnv1a64) and size of the whole buffer.
  const double X[] = {1, 0.5, 0, 1, 0.25, 2, 1, 0, 1, 1, 1.5, 0.5, 1, 0, 0};
  const std::int64_t a[] = {0, 1, 1, 0, 1};
  const double r[] = {0.5, -1.0, 0.25, 2.0, 0.0};
  lga::RewardStatistics s(lga::RewardDesign::Quadratic, 3, 2, true);
  s.accumulate(lga::ContextBatch::dense(X, 5, 3), lga::ActionBatch::one_hot(a, 5, 2), r, 5, 1);
  const std::string b = s.to_bytes();
  EXPECT_EQ(b.size(), 1092u);
  EXPECT_EQ(lga::fnv1a64(b.data(), b.size()), 0x17d11a7586e99a83ULL);
  const double A[] = {1, 0.5, 0, 1, 2, 1, 0.5, 0.5, 1, 0};
  lga::RewardStatistics t(lga::RewardDesign::Bilinear, 3, 2, false);
  t.accumulate(lga::ContextBatch::dense(X, 5, 3), lga::ActionBatch::dense(A, 5, 2), r, 5, 1);
  const std::string c = t.to_bytes();
  EXPECT_EQ(c.size(), 356u);
  EXPECT_EQ(lga::fnv1a64(c.data(), c.size()), 0xc525d793a096d225ULL);
  EXPECT_EQ(lga::RewardStatistics::from_bytes(c).to_bytes(), c);
  // The checksum is the last 8 bytes: FNV-1a of everything before.
  std::uint64_t stored;
  std::memcpy(&stored, b.data() + b.size() - 8, 8);
  EXPECT_EQ(stored, lga::fnv1a64(b.data(), b.size() - 8));
}

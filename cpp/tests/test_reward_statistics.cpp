// RewardStatistics: fast subset-count path (bit for bit, every thread count) and generic path against an
// explicit z, merge, bytes, errors.
#include <gtest/gtest.h>

#include <algorithm>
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

// A binary log as CSR rows drawn from `n_contexts` distinct contexts (repeated contexts), with the
// features in `always` active in every row unless `empty_rows` (then every 7th row has no feature at all),
// the last feature never active, actions in [0, m − 1) (action m − 1 unused), rewards 0 for half the
// events and otherwise integers or, when !integer_rewards, non-integers.
struct CsrLog {
  std::vector<std::int64_t> indptr{0}, indices, a;
  std::vector<double> r;
};

CsrLog make_repeated_log(Index N, Index p, Index m, const std::vector<Index>& always, bool empty_rows,
                         bool integer_rewards, Index n_contexts, unsigned seed) {
  std::mt19937_64 gen(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<std::int64_t>> pool(n_contexts);
  for (auto& c : pool)
    for (Index i = 0; i < p - 1; ++i)
      if (std::find(always.begin(), always.end(), i) != always.end() || u(gen) < 0.5) c.push_back(i);
  CsrLog L;
  for (Index e = 0; e < N; ++e) {
    if (!(empty_rows && e % 7 == 3)) {
      const auto& c = pool[gen() % n_contexts];
      L.indices.insert(L.indices.end(), c.begin(), c.end());
    }
    L.indptr.push_back(static_cast<std::int64_t>(L.indices.size()));
    L.a.push_back(static_cast<std::int64_t>(gen() % (m - 1)));
    const double v = u(gen) < 0.5 ? 0.0 : integer_rewards ? static_cast<double>(gen() % 5) : u(gen) - 0.3;
    L.r.push_back(v);
  }
  return L;
}

// The statistics of L written out from the definitions: G = Σ z zᵀ (integer sums, exact in any order),
// b = w · Σ_a (Σ r over the events of a with the set active, in event order) as the fast path documents
// its sums, Σr², Σr in event order, and the context moments.
struct Expected {
  lga::Matrix G, cg;
  lga::Vector b, cs;
  double r2 = 0.0, r1 = 0.0;
};

Expected explicit_statistics(lga::RewardDesign d, const CsrLog& L, Index p, Index m) {
  const Index N = static_cast<Index>(L.a.size());
  lga::RewardStatistics s(d, p, m, true);
  const Index q = s.n_parameters();
  Expected x0;
  lga::Matrix& G = x0.G;
  G = lga::Matrix::Zero(q, q);
  lga::Matrix per_action = lga::Matrix::Zero(q, m);  // Σ r over the events of a with z_u ≠ 0, per a
  lga::Vector& cs = x0.cs;
  lga::Matrix& cg = x0.cg;
  cs = lga::Vector::Zero(p);
  cg = lga::Matrix::Zero(p, p);
  double &r2 = x0.r2, &r1 = x0.r1;
  for (Index e = 0; e < N; ++e) {
    lga::Vector x = lga::Vector::Zero(p);
    for (auto k = L.indptr[e]; k < L.indptr[e + 1]; ++k) x[L.indices[k]] = 1.0;
    const lga::Vector z = explicit_z(s, x, L.a[e]);
    G += z * z.transpose();
    for (Index u = 0; u < q; ++u)
      if (z[u] != 0.0) per_action(u, L.a[e]) += L.r[e];
    cs += x;
    cg += x * x.transpose();
    r2 += L.r[e] * L.r[e];
    r1 += L.r[e];
  }
  lga::Vector& b = x0.b;
  b = lga::Vector::Zero(q);
  lga::Vector w = lga::Vector::Zero(q);  // the weight of z_u: 1 or 2 (quadratic), 1 (bilinear)
  for (Index i = 0; i < p; ++i)
    for (Index a = 0; a < m; ++a) w[s.ca_index(i, a)] = d == lga::RewardDesign::Quadratic ? 2.0 : 1.0;
  if (d == lga::RewardDesign::Quadratic) {
    for (Index i = 0; i < p; ++i)
      for (Index j = i; j < p; ++j) w[s.cc_index(i, j)] = i == j ? 1.0 : 2.0;
    for (Index a = 0; a < m; ++a) w[s.aa_index(a, a)] = 1.0;
  }
  for (Index u = 0; u < q; ++u) {
    double sum = 0.0;
    for (Index a = 0; a < m; ++a) sum += per_action(u, a);
    b[u] = w[u] * sum;
  }
  return x0;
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

// The binary fast path gives exactly the explicit statistics (bit for bit, also for non-integer rewards,
// whose sums the fast path forms per action in event order) on every number of threads: repeated contexts,
// features active in every event (left out of the counted subsets) or none, rows without any feature, a
// feature never active, an action without events, many events without reward.
void expect_exact_on_every_thread_count(lga::RewardDesign d, const CsrLog& L, Index p, Index m) {
  const Index N = static_cast<Index>(L.a.size());
  const Expected x = explicit_statistics(d, L, p, m);
  for (int threads : {1, 2, 3}) {
    SCOPED_TRACE(testing::Message() << "threads = " << threads);
    lga::RewardStatistics s(d, p, m, true);
    s.accumulate(lga::ContextBatch::csr(L.indptr.data(), N, L.indices.data(), nullptr, L.indices.size(), p),
                 lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(), N, threads);
    EXPECT_TRUE((s.gram().array() == x.G.array()).all()) << "max |ΔG| " << (s.gram() - x.G).cwiseAbs().maxCoeff();
    EXPECT_TRUE((s.moment().array() == x.b.array()).all()) << "max |Δb| " << (s.moment() - x.b).cwiseAbs().maxCoeff();
    EXPECT_TRUE((s.context_sum().array() == x.cs.array()).all());
    EXPECT_TRUE((s.context_gram().array() == x.cg.array()).all());
    EXPECT_EQ(s.sum_squared_rewards(), x.r2);
    EXPECT_EQ(s.sum_rewards(), x.r1);
    EXPECT_EQ(s.n_events(), N);
  }
}

TEST(RewardStatistics, BinaryFastPathIsExactOnRepeatedContextsAndEveryThreadCount) {
  const Index p = 9, m = 5;
  for (auto d : {lga::RewardDesign::Quadratic, lga::RewardDesign::Bilinear}) {
    SCOPED_TRACE(lga::to_string(d));
    {
      SCOPED_TRACE("features 0 and 5 in every event, non-integer rewards");
      expect_exact_on_every_thread_count(d, make_repeated_log(2000, p, m, {0, 5}, false, false, 40, 3), p, m);
    }
    {
      SCOPED_TRACE("rows without features, integer rewards");
      expect_exact_on_every_thread_count(d, make_repeated_log(2000, p, m, {0, 5}, true, true, 40, 4), p, m);
    }
    {
      SCOPED_TRACE("every context distinct");
      expect_exact_on_every_thread_count(d, make_repeated_log(1500, p, m, {0}, false, false, 1500, 5), p, m);
    }
  }
  {
    SCOPED_TRACE("no feature counted: every active feature is in every event");
    expect_exact_on_every_thread_count(lga::RewardDesign::Quadratic,
                                       make_repeated_log(900, 3, 2, {0, 1}, false, false, 1, 6), 3, 2);
  }
}

// Events [lo, hi) of a CSR log, with rebased row offsets.
CsrLog slice_log(const CsrLog& L, Index lo, Index hi) {
  CsrLog out;
  const std::int64_t b = L.indptr[lo];
  for (Index e = lo; e < hi; ++e) out.indptr.push_back(L.indptr[e + 1] - b);
  out.indices.assign(L.indices.begin() + b, L.indices.begin() + L.indptr[hi]);
  out.a.assign(L.a.begin() + lo, L.a.begin() + hi);
  out.r.assign(L.r.begin() + lo, L.r.begin() + hi);
  return out;
}

void accumulate_log(lga::RewardStatistics& s, const CsrLog& L, Index p, Index m, int threads = 2) {
  const Index N = static_cast<Index>(L.a.size());
  s.accumulate(lga::ContextBatch::csr(L.indptr.data(), N, L.indices.data(), nullptr, L.indices.size(), p),
               lga::ActionBatch::one_hot(L.a.data(), N, m), L.r.data(), N, threads);
}

void expect_same(const lga::RewardStatistics& s, const Expected& x) {
  EXPECT_TRUE((s.gram().array() == x.G.array()).all()) << "max |ΔG| " << (s.gram() - x.G).cwiseAbs().maxCoeff();
  EXPECT_TRUE((s.moment().array() == x.b.array()).all()) << "max |Δb| " << (s.moment() - x.b).cwiseAbs().maxCoeff();
  EXPECT_TRUE((s.context_sum().array() == x.cs.array()).all());
  EXPECT_TRUE((s.context_gram().array() == x.cg.array()).all());
}

// Binary batches are counted into pending counts that are added into G once, when the statistics are read:
// batch by batch gives the statistics of the whole log bit for bit (the reward sums continue in event
// order), also in a copy taken between batches. A batch counted differently (a one-event batch: all its
// features are in every event of it) has the pending counts added first: G stays exact, b's reward sums
// are then grouped by batch. merge and to_bytes see the pending counts.
TEST(RewardStatistics, BatchByBatchEqualsTheWholeLogBitForBit) {
  const Index p = 9, m = 5;
  for (auto d : {lga::RewardDesign::Quadratic, lga::RewardDesign::Bilinear}) {
    SCOPED_TRACE(lga::to_string(d));
    const CsrLog L = make_repeated_log(2000, p, m, {0, 5}, false, false, 300, 8);
    const Expected whole = explicit_statistics(d, L, p, m);
    const std::vector<Index> cuts{0, 700, 1300, 2000};
    lga::RewardStatistics s(d, p, m, true);
    lga::RewardStatistics first(d, p, m, true);
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      accumulate_log(s, slice_log(L, cuts[k], cuts[k + 1]), p, m, 1 + static_cast<int>(k % 2));
      if (k == 0) first = s;  // shares the pending counts of the first batch
    }
    EXPECT_EQ(s.n_events(), 2000);
    expect_same(s, whole);
    EXPECT_EQ(s.sum_squared_rewards(), whole.r2);
    expect_same(first, explicit_statistics(d, slice_log(L, 0, 700), p, m));

    lga::RewardStatistics cut(d, p, m, true);  // the one-event batch is counted differently
    for (auto [lo, hi] : {std::pair<Index, Index>{0, 700}, {700, 701}, {701, 2000}})
      accumulate_log(cut, slice_log(L, lo, hi), p, m);
    EXPECT_TRUE((cut.gram().array() == whole.G.array()).all());        // integer counts: exact in any grouping
    EXPECT_LE((cut.moment() - whole.b).cwiseAbs().maxCoeff(), 1e-12);  // reward sums grouped by batch

    lga::RewardStatistics a(d, p, m, true), b(d, p, m, true), settled(d, p, m, true), pending(d, p, m, true);
    accumulate_log(a, slice_log(L, 0, 1000), p, m);
    accumulate_log(b, slice_log(L, 1000, 2000), p, m);
    a.merge(b);  // both pending
    EXPECT_LE((a.gram() - whole.G).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LE((a.moment() - whole.b).cwiseAbs().maxCoeff(), 1e-12);
    accumulate_log(settled, L, p, m);
    settled.settle();
    accumulate_log(pending, L, p, m);
    EXPECT_EQ(pending.to_bytes(), settled.to_bytes());
  }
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

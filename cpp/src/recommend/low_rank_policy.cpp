// The truncations of a nested low-rank family scored together: one projection u(t) = Uᵀψc(t) per
// distinct visit, one running sum over the components per pool article, one argmax per truncation.
#include "lga/recommend/low_rank_policy.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "lga/errors.hpp"
#include "visit_program.hpp"

namespace lga {

namespace {

using detail::DistinctPools;
using detail::PrefixProgram;

constexpr Index kLane = 4;  // articles per vector; every pool row is padded to a multiple of it

// Per distinct pool c (articles a_0 < a_1 < … of the pool, padded to L_c = a multiple of kLane):
// V[:, a_i] and bias_j[a_i] gathered contiguously, so that the running sums and the argmax read rows.
// Padding: V = 0 and bias = −∞, never the maximum of a row of finite scores.
struct PoolBlocks {
  std::vector<Index> ptr{0};          // pool c's padded articles: [ptr[c], ptr[c + 1])
  std::vector<std::int32_t> article;  // a_i per padded slot (−1 for padding)
  std::vector<Index> len;             // real articles of pool c
  std::vector<Index> v_off, b_off;    // offsets of pool c's R_used × L_c and J × L_c blocks
  std::vector<double> v, b;
  Index max_width = 0;

  PoolBlocks(const DistinctPools& pools, const std::vector<std::int64_t>& sorted, const Eigen::Ref<const RowMatrix>& V,
             const Eigen::Ref<const RowMatrix>& biases, Index r_used) {
    const Index n_pools = static_cast<Index>(pools.ptr.size()) - 1, J = biases.rows();
    for (Index c = 0; c < n_pools; ++c) {
      const Index lb = pools.ptr[c], le = pools.ptr[c + 1], l = le - lb;
      const Index L = (l + kLane - 1) / kLane * kLane;
      max_width = std::max(max_width, L);
      len.push_back(l);
      v_off.push_back(static_cast<Index>(v.size()));
      b_off.push_back(static_cast<Index>(b.size()));
      for (Index i = 0; i < L; ++i) article.push_back(i < l ? static_cast<std::int32_t>(sorted[lb + i]) : -1);
      ptr.push_back(static_cast<Index>(article.size()));
      for (Index k = 0; k < r_used; ++k)
        for (Index i = 0; i < L; ++i) v.push_back(i < l ? V(k, sorted[lb + i]) : 0.0);
      for (Index j = 0; j < J; ++j)
        for (Index i = 0; i < L; ++i)
          b.push_back(i < l ? biases(j, sorted[lb + i]) : -std::numeric_limits<double>::infinity());
    }
  }
};

// s_{k+1} = s_k + u_k · v_k over L (a multiple of kLane) entries, s_0 = 0: rows 0..r of s (r × L).
inline void running_sums(const double* u, const double* v, Index r, Index L, double* s) {
  std::fill(s, s + L, 0.0);
  for (Index k = 0; k < r; ++k) {
    const double* vk = v + k * L;
    const double* prev = s + k * L;
    double* next = s + (k + 1) * L;
#ifdef __AVX2__
    const __m256d uk = _mm256_set1_pd(u[k]);
    for (Index i = 0; i < L; i += kLane)
      _mm256_storeu_pd(next + i, _mm256_add_pd(_mm256_loadu_pd(prev + i), _mm256_mul_pd(uk, _mm256_loadu_pd(vk + i))));
#else
    const double uk = u[k];
    for (Index i = 0; i < L; ++i) next[i] = prev[i] + uk * vk[i];
#endif
  }
}

// The first position of the maximum of b[i] + s[i] over i < L (L a multiple of kLane, ≥ kLane): the
// lowest article among the maxima, the articles being in increasing order.
inline Index first_argmax(const double* b, const double* s, Index L) {
#ifdef __AVX2__
  // the maximum (two running maxima), then the lowest position equal to it: a bit mask of 64 positions
  // at a time, without a data-dependent branch inside a block of 64 (the pools are short)
  __m256d m0 = _mm256_add_pd(_mm256_loadu_pd(b), _mm256_loadu_pd(s)), m1 = m0;
  Index i = kLane;
  for (; i + kLane < L; i += 2 * kLane) {
    m0 = _mm256_max_pd(m0, _mm256_add_pd(_mm256_loadu_pd(b + i), _mm256_loadu_pd(s + i)));
    m1 = _mm256_max_pd(m1, _mm256_add_pd(_mm256_loadu_pd(b + i + kLane), _mm256_loadu_pd(s + i + kLane)));
  }
  if (i < L) m0 = _mm256_max_pd(m0, _mm256_add_pd(_mm256_loadu_pd(b + i), _mm256_loadu_pd(s + i)));
  const __m256d mx = _mm256_max_pd(m0, m1);
  const __m128d h = _mm_max_pd(_mm256_castpd256_pd128(mx), _mm256_extractf128_pd(mx, 1));
  const __m256d best = _mm256_set1_pd(std::max(_mm_cvtsd_f64(h), _mm_cvtsd_f64(_mm_unpackhi_pd(h, h))));
  for (Index base = 0; base < L; base += 64) {
    std::uint64_t hits = 0;
    const Index end = std::min<Index>(L, base + 64);
    for (Index k = base; k < end; k += kLane) {
      const __m256d v = _mm256_add_pd(_mm256_loadu_pd(b + k), _mm256_loadu_pd(s + k));
      hits |= static_cast<std::uint64_t>(_mm256_movemask_pd(_mm256_cmp_pd(v, best, _CMP_EQ_OQ))) << (k - base);
    }
    if (hits) return base + __builtin_ctzll(hits);
  }
  return 0;  // only for non-finite sums (overflow): no score equals the maximum
#else
  Index best = 0;
  double best_score = b[0] + s[0];
  for (Index i = 1; i < L; ++i) {
    const double v = b[i] + s[i];
    if (v > best_score) best = i, best_score = v;
  }
  return best;
#endif
}

}  // namespace

void recommend_low_rank_many_into(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& U,
                                  const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                  const Eigen::Ref<const IndexVector>& ranks, Eigen::Ref<ChoiceMatrix> out,
                                  const Eigen::Ref<const IndexVector>& columns) {
  const detail::PlanData& D = plan.data();
  const Index n = D.n, p = D.p, m = D.m, R = U.cols(), J = biases.rows();
  require(J >= 1, "biases must have one row per policy (at least one), got shape (", J, ", ", biases.cols(), ")");
  require(biases.cols() == m, "biases must have n_articles = ", m, " columns, got ", biases.cols());
  require(U.rows() == p, "U must have n_features = ", p, " rows (one per context feature), got ", U.rows());
  require(V.rows() == R, "V must have U.shape[1] = ", R, " rows (one per component), got ", V.rows());
  require(V.cols() == m, "V must have n_articles = ", m, " columns (one per article), got ", V.cols());
  require(ranks.size() == J, "ranks must have one entry per row of biases (", J, "), got ", ranks.size());
  Index r_used = 0;
  for (Index j = 0; j < J; ++j) {
    require(ranks(j) >= 0 && ranks(j) <= R, "ranks[", j, "] = ", ranks(j), " is not a number of components in [0, ", R,
            "] (U has ", R, " columns)");
    r_used = std::max<Index>(r_used, ranks(j));
  }
  require_finite(U, "U");
  require_finite(V, "V");
  require_finite(biases, "biases");
  detail::check_choice_columns(n, J, out, columns);
  if (n == 0) return;

  const PrefixProgram& prog = D.prog;
  const std::vector<Index> col(columns.data(), columns.data() + J);
  const Index stride = out.outerStride();
  const PoolBlocks blocks(D.pools, D.pool_sorted, V, biases, r_used);
  const int n_shards = static_cast<int>(prog.shard.size()) - 1;
  // U restricted to the components used, contiguous (one row per feature: the prefix additions)
  const RowMatrix Ur = U.leftCols(r_used);
  const std::vector<Index> rk(ranks.data(), ranks.data() + J);
#pragma omp parallel num_threads(D.T)
  {
    RowMatrix S(prog.max_len + 1, std::max<Index>(r_used, 1));  // S.row(d): u after the first d features
    S.setZero();
    std::vector<double> sums((r_used + 1) * blocks.max_width);
#pragma omp for schedule(dynamic, 1)
    for (int sh = 0; sh < n_shards; ++sh) {
      for (Index i = prog.shard[sh]; i < prog.shard[sh + 1]; ++i) {
        std::int32_t* row = out.data() + static_cast<std::size_t>(D.order[i]) * stride;
        if (prog.repeat[i]) {  // the context and pool of position i − 1 (same shard): its choices
          const std::int32_t* prev = out.data() + static_cast<std::size_t>(D.order[i - 1]) * stride;
          for (Index j = 0; j < J; ++j) row[col[j]] = prev[col[j]];
          continue;
        }
        // u(j1..jd) = u(j1..jd−1) + x_d U[jd, :], in the row's stored order
        Index d = prog.lcp[i];
        if (r_used > 0)
          for (Index k = prog.suf_ptr[i]; k < prog.suf_ptr[i + 1]; ++k, ++d) {
            if (D.binary) {
              S.row(d + 1) = S.row(d) + Ur.row(prog.suf_j[k]);
            } else {
              S.row(d + 1) = S.row(d);
              S.row(d + 1).noalias() += prog.suf_x[k] * Ur.row(prog.suf_j[k]);
            }
          }
        const std::int32_t c = D.pool_at[i];
        const Index L = blocks.ptr[c + 1] - blocks.ptr[c];
        running_sums(S.row(prog.len[i]).data(), blocks.v.data() + blocks.v_off[c], r_used, L, sums.data());
        const std::int32_t* art = blocks.article.data() + blocks.ptr[c];
        const double* b = blocks.b.data() + blocks.b_off[c];
        for (Index j = 0; j < J; ++j) row[col[j]] = art[first_argmax(b + j * L, sums.data() + rk[j] * L, L)];
      }
    }
  }
}

ChoiceMatrix recommend_low_rank_many(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& U,
                                     const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                     const Eigen::Ref<const IndexVector>& ranks) {
  const Index J = std::max<Index>(biases.rows(), 0);
  ChoiceMatrix out(plan.n_visits(), J);
  IndexVector columns(J);
  for (Index j = 0; j < J; ++j) columns(j) = j;
  recommend_low_rank_many_into(plan, U, V, biases, ranks, out, columns);
  return out;
}

ChoiceMatrix recommend_low_rank_many(const Eigen::Ref<const IndexVector>& context_indptr,
                                     const Eigen::Ref<const IndexVector>& context_indices,
                                     const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& U,
                                     const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                     const Eigen::Ref<const IndexVector>& ranks,
                                     const Eigen::Ref<const IndexVector>& pool_indptr,
                                     const Eigen::Ref<const IndexVector>& pool_indices, int n_threads,
                                     bool deduplicate) {
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  const Index J = biases.rows(), m = biases.cols();
  require(J >= 1, "biases must have one row per policy (at least one), got shape (", J, ", ", m, ")");
  require(m >= 1, "biases must have at least one column (article), got shape (", J, ", ", m, ")");
  require(m < (Index{1} << 31), "biases must have fewer than 2^31 columns (articles), got ", m);
  require(V.rows() == U.cols(), "V must have U.shape[1] = ", U.cols(), " rows (one per component), got ", V.rows());
  require(V.cols() == m, "V must have biases.shape[1] = ", m, " columns (one per article), got ", V.cols());
  require(ranks.size() == J, "ranks must have one entry per row of biases (", J, "), got ", ranks.size());
  for (Index j = 0; j < J; ++j)
    require(ranks(j) >= 0 && ranks(j) <= U.cols(), "ranks[", j, "] = ", ranks(j),
            " is not a number of components in [0, ", U.cols(), "] (U has ", U.cols(), " columns)");
  require_finite(U, "U");
  require_finite(V, "V");
  require_finite(biases, "biases");
  const VisitPlan plan(context_indptr, context_indices, context_data, pool_indptr, pool_indices, U.rows(), m, n_threads,
                       deduplicate);
  return recommend_low_rank_many(plan, U, V, biases, ranks);
}

}  // namespace lga

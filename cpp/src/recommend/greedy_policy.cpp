// π(c_t) = argmax over the pool A(t) of the score matrix row t; ties to the lowest article index.
#include "lga/recommend/greedy_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "lga/errors.hpp"
#include "visit_program.hpp"

namespace lga {

using detail::check_linear;
using detail::check_pool_rows;

namespace {

void check_pool(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& indptr,
                const Eigen::Ref<const IndexVector>& indices) {
  check_pool_rows(scores.rows(), scores.cols(), indptr, indices);
}

// argmax of scores(t, ·) over the pool row; ties to the lowest article index.
std::int64_t argmax_row(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& indptr,
                        const Eigen::Ref<const IndexVector>& indices, Index t) {
  std::int64_t best = -1;
  double best_score = 0.0;
  for (Index k = indptr(t); k < indptr(t + 1); ++k) {
    const std::int64_t a = indices(k);
    const double s = scores(t, a);
    if (!std::isfinite(s)) throw std::invalid_argument(msg("scores[", t, ", ", a, "] is not finite (", s, ")"));
    if (best < 0 || s > best_score || (s == best_score && a < best)) {
      best = a;
      best_score = s;
    }
  }
  return best;
}

// argmax over the articles [pb, pe) (increasing) of the kBlock interleaved score vectors at s_row
// (s_row[a·kBlock + kk] = score of policy kk for article a), strict ">" so that the lowest index among
// the maxima wins; writes the first nb choices to ch. Branch-free, side by side over the policies.
constexpr Index kBlock = 8;
inline void block_argmax(const double* s_row, const std::int64_t* pb, const std::int64_t* pe, Index nb,
                         std::int32_t* ch) {
#ifdef __AVX2__
  static_assert(kBlock == 8, "the AVX2 path handles blocks of 8 policies");
  // Two running maxima (articles at even / odd positions of the pool) halve the dependency chain of
  // compare + blend; merged at the end with the tie rule (equal scores: the lower index).
  struct Acc {
    __m256d b0, b1, i0, i1;  // best scores and their indices (as doubles, exact below 2^53)
    void init(const double* v, double a) {
      b0 = _mm256_loadu_pd(v);
      b1 = _mm256_loadu_pd(v + 4);
      i0 = i1 = _mm256_set1_pd(a);
    }
    void step(const double* v, double a) {
      const __m256d v0 = _mm256_loadu_pd(v), v1 = _mm256_loadu_pd(v + 4), ia = _mm256_set1_pd(a);
      const __m256d g0 = _mm256_cmp_pd(v0, b0, _CMP_GT_OQ), g1 = _mm256_cmp_pd(v1, b1, _CMP_GT_OQ);
      b0 = _mm256_blendv_pd(b0, v0, g0);
      b1 = _mm256_blendv_pd(b1, v1, g1);
      i0 = _mm256_blendv_pd(i0, ia, g0);
      i1 = _mm256_blendv_pd(i1, ia, g1);
    }
  };
  Acc x, y;
  x.init(s_row + *pb * kBlock, static_cast<double>(*pb));
  const std::int64_t* ap = pb + 1;
  if (ap == pe) {
    y = x;
  } else {
    y.init(s_row + *ap * kBlock, static_cast<double>(*ap));
    ++ap;
    for (; ap + 1 < pe; ap += 2) {
      x.step(s_row + ap[0] * kBlock, static_cast<double>(ap[0]));
      y.step(s_row + ap[1] * kBlock, static_cast<double>(ap[1]));
    }
    if (ap != pe) x.step(s_row + ap[0] * kBlock, static_cast<double>(ap[0]));
  }
  // y wins a lane where its score is larger, or equal with a lower index
  const __m256d w0 =
      _mm256_or_pd(_mm256_cmp_pd(y.b0, x.b0, _CMP_GT_OQ),
                   _mm256_and_pd(_mm256_cmp_pd(y.b0, x.b0, _CMP_EQ_OQ), _mm256_cmp_pd(y.i0, x.i0, _CMP_LT_OQ)));
  const __m256d w1 =
      _mm256_or_pd(_mm256_cmp_pd(y.b1, x.b1, _CMP_GT_OQ),
                   _mm256_and_pd(_mm256_cmp_pd(y.b1, x.b1, _CMP_EQ_OQ), _mm256_cmp_pd(y.i1, x.i1, _CMP_LT_OQ)));
  alignas(32) double idx[kBlock];
  _mm256_store_pd(idx, _mm256_blendv_pd(x.i0, y.i0, w0));
  _mm256_store_pd(idx + 4, _mm256_blendv_pd(x.i1, y.i1, w1));
  for (Index kk = 0; kk < nb; ++kk) ch[kk] = static_cast<std::int32_t>(idx[kk]);
#else
  double best_score[kBlock];
  std::int64_t best[kBlock];
  for (Index kk = 0; kk < kBlock; ++kk) {
    best_score[kk] = s_row[*pb * kBlock + kk];
    best[kk] = *pb;
  }
  for (const std::int64_t* ap = pb + 1; ap != pe; ++ap) {
    const double* v = s_row + *ap * kBlock;
    for (Index kk = 0; kk < kBlock; ++kk) {
      const bool gt = v[kk] > best_score[kk];
      best_score[kk] = gt ? v[kk] : best_score[kk];
      best[kk] = gt ? *ap : best[kk];
    }
  }
  for (Index kk = 0; kk < nb; ++kk) ch[kk] = static_cast<std::int32_t>(best[kk]);
#endif
}

}  // namespace

IndexVector recommend_linear(const Eigen::Ref<const IndexVector>& context_indptr,
                             const Eigen::Ref<const IndexVector>& context_indices,
                             const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& W,
                             const Eigen::Ref<const Vector>& bias, const Eigen::Ref<const IndexVector>& pool_indptr,
                             const Eigen::Ref<const IndexVector>& pool_indices) {
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  const Index n = context_indptr.size() - 1;
  const bool binary = context_data.size() == 0;
  const Index p = W.rows(), m = W.cols();
  require(m >= 1, "W must have at least one column (article), got shape (", p, ", ", m, ")");
  require(bias.size() == m, "bias must have length W.shape[1] = ", m, ", got ", bias.size());
  require_finite(W, "W");
  require_finite(bias, "bias");
  check_linear(context_indptr, context_indices, context_data, p, m, pool_indptr, pool_indices);

  IndexVector out(n);
  // Scores of all m articles of one visit: bias + Σ_j x_j W[j, :] (a few sparse rows, vectorised);
  // then the argmax over the pool only. Events are independent: parallel over t.
#pragma omp parallel
  {
    Eigen::Matrix<double, 1, Eigen::Dynamic> s(m);
#pragma omp for schedule(static)
    for (Index t = 0; t < n; ++t) {
      s = bias.transpose();
      for (Index k = context_indptr(t); k < context_indptr(t + 1); ++k) {
        const double x = binary ? 1.0 : context_data(k);
        s.noalias() += x * W.row(context_indices(k));
      }
      std::int64_t best = -1;
      double best_score = 0.0;
      for (Index k = pool_indptr(t); k < pool_indptr(t + 1); ++k) {
        const std::int64_t a = pool_indices(k);
        const double v = s(a);
        if (best < 0 || v > best_score || (v == best_score && a < best)) {
          best = a;
          best_score = v;
        }
      }
      out(t) = best;
    }
  }
  return out;
}

// ---- recommend_linear_many: the steps -------------------------------------------------------------------
namespace {

using detail::ContextRows;
using detail::DistinctPools;
using detail::PrefixProgram;

// The policies in blocks of kBlock, interleaved: column a·kBlock + kk of a block's W (p × m·kBlock) is
// W_{k0+kk}[:, a], so one context feature adds one contiguous row for all policies of the block and the
// argmax compares the block's policies side by side (a short block is padded with zero policies, whose
// choices are discarded).
struct InterleavedPolicies {
  using RowVector = Eigen::Matrix<double, 1, Eigen::Dynamic>;
  Index n_blocks, width;
  std::vector<RowMatrix> W;  // per block, p × width
  std::vector<RowVector> bias;

  InterleavedPolicies(const Eigen::Ref<const RowMatrix>& W_stacked, const Eigen::Ref<const RowMatrix>& biases, Index p)
      : n_blocks((biases.rows() + kBlock - 1) / kBlock),
        width(biases.cols() * kBlock),
        W(n_blocks, RowMatrix::Zero(p, width)),
        bias(n_blocks, RowVector::Zero(width)) {
    const Index P = biases.rows(), m = biases.cols();
    for (Index blk = 0; blk < n_blocks; ++blk)
      for (Index kk = 0; kk < kBlock && blk * kBlock + kk < P; ++kk) {
        const Index k = blk * kBlock + kk;
        for (Index j = 0; j < p; ++j)
          for (Index a = 0; a < m; ++a) W[blk](j, a * kBlock + kk) = W_stacked(k * p + j, a);
        for (Index a = 0; a < m; ++a) bias[blk](a * kBlock + kk) = biases(k, a);
      }
  }
};

// The kernel: for every shard and block, the scores along the prefix tree and the argmax over the pool.
// Choices in sorted order, block-major (block, position, policy of the block): written sequentially.
std::vector<std::int32_t> choose_in_sorted_order(const PrefixProgram& prog, const InterleavedPolicies& pol,
                                                 const DistinctPools& pools,
                                                 const std::vector<std::int64_t>& pool_sorted,
                                                 const std::vector<Index>& order, Index P, bool binary, int T) {
  const Index n = static_cast<Index>(order.size());
  const int n_shards = static_cast<int>(prog.shard.size()) - 1;
  std::vector<std::int32_t> chosen(static_cast<std::size_t>(pol.n_blocks) * n * kBlock);
#pragma omp parallel num_threads(T)
  {
    RowMatrix S(prog.max_len + 1, pol.width);  // S.row(d): scores after the first d features of the current row
#pragma omp for schedule(dynamic, 1)
    for (int sh = 0; sh < n_shards; ++sh) {
      for (Index blk = 0; blk < pol.n_blocks; ++blk) {
        const Index k0 = blk * kBlock, nb = std::min(kBlock, P - k0);
        const RowMatrix& Wk = pol.W[blk];
        S.row(0) = pol.bias[blk];
        for (Index i = prog.shard[sh]; i < prog.shard[sh + 1]; ++i) {
          std::int32_t* ch = chosen.data() + (static_cast<std::size_t>(blk) * n + i) * kBlock;
          if (prog.repeat[i]) {
            std::copy(ch - kBlock, ch - kBlock + nb, ch);
            continue;
          }
          // s(j1..jd) = s(j1..jd-1) + x_d W[jd, :] (recommend_linear's additions, in the row's order)
          Index d = prog.lcp[i];
          for (Index k = prog.suf_ptr[i]; k < prog.suf_ptr[i + 1]; ++k, ++d) {
            if (binary) {
              S.row(d + 1) = S.row(d) + Wk.row(prog.suf_j[k]);
            } else {
              S.row(d + 1) = S.row(d);
              S.row(d + 1).noalias() += prog.suf_x[k] * Wk.row(prog.suf_j[k]);
            }
          }
          const double* s_row = S.row(prog.len[i]).data();
          const std::int32_t pid = pools.id[order[i]];
          const std::int64_t *pb = pool_sorted.data() + pools.ptr[pid], *pe = pool_sorted.data() + pools.ptr[pid + 1];
          block_argmax(s_row, pb, pe, nb, ch);
        }
      }
    }
  }
  return chosen;
}

}  // namespace

VisitPlan::VisitPlan(IndexSpan context_indptr, IndexSpan context_indices, const Eigen::Ref<const Vector>& context_data,
                     IndexSpan pool_indptr, IndexSpan pool_indices, Index n_features, Index n_articles, int n_threads,
                     bool deduplicate) {
  require(n_features >= 0, "n_features must be >= 0, got ", n_features);
  require(n_articles >= 1, "n_articles must be >= 1, got ", n_articles);
  require(n_articles < (Index{1} << 31), "n_articles must be below 2^31, got ", n_articles);
  check_linear(context_indptr, context_indices, context_data, n_features, n_articles, pool_indptr, pool_indices);
  const ContextRows X{context_indptr, context_indices, context_data, context_data.size() == 0};
  data_ = std::make_shared<const detail::PlanData>(X, pool_indptr, pool_indices, n_features, n_articles, n_threads,
                                                   deduplicate);
}

Index VisitPlan::n_visits() const { return data_->n; }
Index VisitPlan::n_features() const { return data_->p; }
Index VisitPlan::n_articles() const { return data_->m; }
Index VisitPlan::n_pools() const { return static_cast<Index>(data_->pools.ptr.size()) - 1; }
Index VisitPlan::n_pool_entries() const { return static_cast<Index>(data_->pools.idx.size()); }

void detail::check_choice_columns(Index n, Index P, const Eigen::Ref<ChoiceMatrix>& out,
                                  const Eigen::Ref<const IndexVector>& columns) {
  require(out.rows() == n, "out must have one row per visit (", n, "), got ", out.rows());
  require(columns.size() == P, "columns must have one entry per policy (", P, "), got ", columns.size());
  std::vector<char> used(static_cast<std::size_t>(out.cols()), 0);
  for (Index k = 0; k < P; ++k) {
    if (columns(k) < 0 || columns(k) >= out.cols())
      throw std::out_of_range(
          msg("columns[", k, "] = ", columns(k), " is not a column of out (", out.cols(), " columns)"));
    require(!used[columns(k)], "columns must be distinct, but columns[", k, "] = ", columns(k), " repeats");
    used[columns(k)] = 1;
  }
}

void recommend_linear_many_into(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& W_stacked,
                                const Eigen::Ref<const RowMatrix>& biases, Eigen::Ref<ChoiceMatrix> out,
                                const Eigen::Ref<const IndexVector>& columns) {
  const detail::PlanData& D = plan.data();
  const Index n = D.n, p = D.p, m = D.m, P = biases.rows();
  require(P >= 1, "biases must have one row per policy (at least one), got shape (", P, ", ", biases.cols(), ")");
  require(biases.cols() == m, "biases must have n_articles = ", m, " columns, got ", biases.cols());
  require(W_stacked.cols() == m, "W_stacked must have n_articles = ", m, " columns, got ", W_stacked.cols());
  require(W_stacked.rows() == P * p, "W_stacked must have P·p = ", P * p, " rows for P = biases.shape[0] = ", P,
          " policies of p = ", p, " features, got ", W_stacked.rows());
  require_finite(W_stacked, "W_stacked");
  require_finite(biases, "biases");
  detail::check_choice_columns(n, P, out, columns);
  if (n == 0) return;
  const InterleavedPolicies pol(W_stacked, biases, p);
  const std::vector<std::int32_t> chosen =
      choose_in_sorted_order(D.prog, pol, D.pools, D.pool_sorted, D.order, P, D.binary, D.T);
  // The choices into the rows of out (visit order[i], policy blk·kBlock + kk → column columns[·]).
  const std::vector<Index> col(columns.data(), columns.data() + P);
  const Index stride = out.outerStride();
#pragma omp parallel for schedule(static) num_threads(D.T)
  for (Index i = 0; i < n; ++i) {
    std::int32_t* row = out.data() + static_cast<std::size_t>(D.order[i]) * stride;
    for (Index blk = 0; blk < pol.n_blocks; ++blk) {
      const std::int32_t* ch = chosen.data() + (static_cast<std::size_t>(blk) * n + i) * kBlock;
      for (Index kk = 0; kk < kBlock && blk * kBlock + kk < P; ++kk) row[col[blk * kBlock + kk]] = ch[kk];
    }
  }
}

ChoiceMatrix recommend_linear_many(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& W_stacked,
                                   const Eigen::Ref<const RowMatrix>& biases) {
  const Index P = biases.rows();
  ChoiceMatrix out(plan.n_visits(), std::max<Index>(P, 0));
  IndexVector columns(std::max<Index>(P, 0));
  for (Index k = 0; k < columns.size(); ++k) columns(k) = k;
  recommend_linear_many_into(plan, W_stacked, biases, out, columns);
  return out;
}

ChoiceMatrix recommend_linear_many(const Eigen::Ref<const IndexVector>& context_indptr,
                                   const Eigen::Ref<const IndexVector>& context_indices,
                                   const Eigen::Ref<const Vector>& context_data,
                                   const Eigen::Ref<const RowMatrix>& W_stacked,
                                   const Eigen::Ref<const RowMatrix>& biases,
                                   const Eigen::Ref<const IndexVector>& pool_indptr,
                                   const Eigen::Ref<const IndexVector>& pool_indices, int n_threads, bool deduplicate) {
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  const Index P = biases.rows(), m = biases.cols();
  require(P >= 1, "biases must have one row per policy (at least one), got shape (", P, ", ", m, ")");
  require(m >= 1, "biases must have at least one column (article), got shape (", P, ", ", m, ")");
  require(W_stacked.cols() == m, "W_stacked must have biases.shape[1] = ", m, " columns, got ", W_stacked.cols());
  require(W_stacked.rows() % P == 0 && W_stacked.rows() > 0,
          "W_stacked must have P·p rows for P = biases.shape[0] = ", P, " policies, got ", W_stacked.rows());
  const Index p = W_stacked.rows() / P;
  require(m < (Index{1} << 31), "biases must have fewer than 2^31 columns (articles), got ", m);
  require_finite(W_stacked, "W_stacked");
  require_finite(biases, "biases");
  const VisitPlan plan(context_indptr, context_indices, context_data, pool_indptr, pool_indices, p, m, n_threads,
                       deduplicate);
  return recommend_linear_many(plan, W_stacked, biases);
}

IndexVector recommend(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& pool_indptr,
                      const Eigen::Ref<const IndexVector>& pool_indices) {
  check_pool(scores, pool_indptr, pool_indices);
  IndexVector out(scores.rows());
  for (Index t = 0; t < scores.rows(); ++t) out(t) = argmax_row(scores, pool_indptr, pool_indices, t);
  return out;
}

Eigen::Matrix<bool, Eigen::Dynamic, 1> recommend_matches(const Eigen::Ref<const RowMatrix>& scores,
                                                         const Eigen::Ref<const IndexVector>& pool_indptr,
                                                         const Eigen::Ref<const IndexVector>& pool_indices,
                                                         const Eigen::Ref<const IndexVector>& displayed) {
  require(displayed.size() == scores.rows(), "displayed must have length scores.shape[0] = ", scores.rows(), ", got ",
          displayed.size());
  check_pool(scores, pool_indptr, pool_indices);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> out(scores.rows());
  for (Index t = 0; t < scores.rows(); ++t) {
    bool in_pool = false;
    for (Index k = pool_indptr(t); k < pool_indptr(t + 1) && !in_pool; ++k) in_pool = pool_indices(k) == displayed(t);
    if (!in_pool)
      throw std::invalid_argument(msg("displayed[", t, "] = ", displayed(t), " is not in the pool of visit ", t,
                                      " (the logged article must be one of the pool's articles)"));
    out(t) = argmax_row(scores, pool_indptr, pool_indices, t) == displayed(t);
  }
  return out;
}

}  // namespace lga

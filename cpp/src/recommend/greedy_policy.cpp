// π(c_t) = argmax over the pool A(t) of the score matrix row t; ties to the lowest article index.
#include "lga/recommend/greedy_policy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif
#ifdef __AVX2__
#include <immintrin.h>
#endif

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {

void check_pool_rows(Index n, Index m, const Eigen::Ref<const IndexVector>& indptr,
                     const Eigen::Ref<const IndexVector>& indices) {
  require(indptr.size() == n + 1, "pool_indptr must have length scores.shape[0] + 1 = ", n + 1, ", got ",
          indptr.size());
  require(indptr.size() == 0 || indptr(0) == 0, "pool_indptr[0] must be 0, got ", indptr.size() ? indptr(0) : 0);
  require(indptr.size() == 0 || indptr(n) == indices.size(),
          "pool_indptr[-1] must equal len(pool_indices) = ", indices.size(), ", got ", indptr.size() ? indptr(n) : 0);
  for (Index t = 0; t < n; ++t) {
    require(indptr(t + 1) >= indptr(t), "pool_indptr must be non-decreasing, but pool_indptr[", t + 1,
            "] = ", indptr(t + 1), " < pool_indptr[", t, "] = ", indptr(t));
    require(indptr(t + 1) > indptr(t), "the pool of visit ", t, " is empty: every visit needs at least one article");
  }
  for (Index k = 0; k < indices.size(); ++k)
    if (indices(k) < 0 || indices(k) >= m)
      throw std::out_of_range(msg("pool_indices[", k, "] = ", indices(k), " is not an article index in [0, ", m,
                                  ") (scores has ", m, " columns)"));
}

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

// Validation shared by recommend_linear and recommend_linear_many (W: p×m, one bias of length m).
void check_linear(const Eigen::Ref<const IndexVector>& context_indptr,
                  const Eigen::Ref<const IndexVector>& context_indices, const Eigen::Ref<const Vector>& context_data,
                  Index p, Index m, const Eigen::Ref<const IndexVector>& pool_indptr,
                  const Eigen::Ref<const IndexVector>& pool_indices) {
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  const Index n = context_indptr.size() - 1;
  require(context_indptr(0) == 0, "context_indptr[0] must be 0, got ", context_indptr(0));
  require(context_indptr(n) == context_indices.size(),
          "context_indptr[-1] must equal len(context_indices) = ", context_indices.size(), ", got ", context_indptr(n));
  for (Index t = 0; t < n; ++t)
    require(context_indptr(t + 1) >= context_indptr(t), "context_indptr must be non-decreasing, but context_indptr[",
            t + 1, "] = ", context_indptr(t + 1), " < context_indptr[", t, "] = ", context_indptr(t));
  const bool binary = context_data.size() == 0;
  require(binary || context_data.size() == context_indices.size(),
          "context_data must be empty (binary contexts) or have len(context_indices) = ", context_indices.size(),
          " entries, got ", context_data.size());
  if (!binary) require_finite(context_data, "context_data");
  for (Index k = 0; k < context_indices.size(); ++k)
    if (context_indices(k) < 0 || context_indices(k) >= p)
      throw std::out_of_range(msg("context_indices[", k, "] = ", context_indices(k), " is not a feature index in [0, ",
                                  p, ") (W has ", p, " rows)"));
  check_pool_rows(n, m, pool_indptr, pool_indices);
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

using IndexRef = Eigen::Ref<const IndexVector>;

// The CSR context rows ψc(t) (context_data empty: binary).
struct ContextRows {
  const IndexRef& indptr;
  const IndexRef& indices;
  const Eigen::Ref<const Vector>& data;
  bool binary;
};

// The distinct pools A(t) (exact equality of the pool rows), ids in order of first appearance; the
// distinct pools compacted in ptr/idx (small and cache-resident).
struct DistinctPools {
  std::vector<std::int32_t> id;  // pool id of each visit
  std::vector<Index> ptr{0};
  std::vector<std::int32_t> idx;

  DistinctPools(Index n, const IndexRef& pool_indptr, const IndexRef& pool_indices) : id(n) {
    std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_hash;
    for (Index t = 0; t < n; ++t) {
      const Index b = pool_indptr(t), e = pool_indptr(t + 1);
      const std::uint64_t h = fnv1a64(reinterpret_cast<const char*>(pool_indices.data() + b),
                                      static_cast<std::size_t>(e - b) * sizeof(std::int64_t));
      auto& cands = by_hash[h];
      std::int32_t found = -1;
      for (std::int32_t c : cands) {
        const Index cb = ptr[c], ce = ptr[c + 1];
        if (ce - cb != e - b) continue;
        bool same = true;
        for (Index k = 0; k < e - b && same; ++k) same = idx[cb + k] == pool_indices(b + k);
        if (same) {
          found = c;
          break;
        }
      }
      if (found < 0) {
        found = static_cast<std::int32_t>(ptr.size() - 1);
        for (Index k = b; k < e; ++k) idx.push_back(static_cast<std::int32_t>(pool_indices(k)));
        ptr.push_back(static_cast<Index>(idx.size()));
        cands.push_back(found);
      }
      id[t] = found;
    }
  }
  // The articles of every distinct pool in increasing order: a scan with a strict ">" then keeps the
  // lowest index among the maxima (the tie rule of recommend_linear, whatever the pool's order).
  std::vector<std::int64_t> sorted_articles() const {
    std::vector<std::int64_t> out(idx.begin(), idx.end());
    for (std::size_t c = 0; c + 1 < ptr.size(); ++c) std::sort(out.begin() + ptr[c], out.begin() + ptr[c + 1]);
    return out;
  }
};

// The visit order: sorted by (context row, pool) so that shared prefixes and duplicates are adjacent
// (the identity without deduplication). A total order (ties by visit index): deterministic.
std::vector<Index> visit_order(const ContextRows& X, const std::vector<std::int32_t>& pool_id, Index p,
                               bool deduplicate, int T) {
  const Index n = X.indptr.size() - 1;
  std::vector<Index> order(n);
  if (!deduplicate) {
    for (Index t = 0; t < n; ++t) order[t] = t;
    return order;
  }
  auto row_less = [&](Index a, Index b) {
    const Index ab = X.indptr(a), ae = X.indptr(a + 1), bb = X.indptr(b), be = X.indptr(b + 1);
    const Index la = ae - ab, lb = be - bb, l = std::min(la, lb);
    for (Index k = 0; k < l; ++k) {
      const std::int64_t ia = X.indices(ab + k), ib = X.indices(bb + k);
      if (ia != ib) return ia < ib;
      if (!X.binary) {
        const double xa = X.data(ab + k), xb = X.data(bb + k);
        if (xa != xb) return xa < xb;
      }
    }
    if (la != lb) return la < lb;
    if (pool_id[a] != pool_id[b]) return pool_id[a] < pool_id[b];
    return a < b;
  };
  // Sort keys: the first feature indices (+1; 0 = end of row) packed into 64 bits decide most
  // comparisons without touching the rows (binary contexts; with values every comparison is a full one).
  // Key order agrees with row_less, which breaks the ties: a total order.
  struct Item {
    std::uint64_t key;
    Index row;
  };
  int bits = 1;  // bits per field: feature index + 1 ∈ [1, p], 0 = end of row
  while ((Index{1} << bits) <= p) ++bits;
  const int fields = X.binary ? 64 / bits : 0;
  std::vector<Item> items(n);
#pragma omp parallel for schedule(static) num_threads(T)
  for (Index t = 0; t < n; ++t) {
    std::uint64_t key = 0;
    const Index rb = X.indptr(t), l = X.indptr(t + 1) - rb;
    for (int k = 0; k < fields; ++k)
      key = (key << bits) | (k < l ? static_cast<std::uint64_t>(X.indices(rb + k) + 1) : 0);
    items[t] = Item{key, t};
  }
  auto item_less = [&](const Item& x, const Item& y) {
    return x.key != y.key ? x.key < y.key : row_less(x.row, y.row);
  };
  // T contiguous pieces sorted in parallel, then merged pairwise (the same result as one sort).
  std::vector<Index> cut(T + 1);
  for (int k = 0; k <= T; ++k) cut[k] = n * k / T;
#pragma omp parallel for schedule(static, 1) num_threads(T)
  for (int k = 0; k < T; ++k) std::sort(items.begin() + cut[k], items.begin() + cut[k + 1], item_less);
  for (int w = 1; w < T; w *= 2)
    for (int k = 0; k + w < T; k += 2 * w)
      std::inplace_merge(items.begin() + cut[k], items.begin() + cut[k + w],
                         items.begin() + cut[std::min(T, k + 2 * w)], item_less);
  for (Index i = 0; i < n; ++i) order[i] = items[i].row;
  return order;
}

// The program of the kernel over the sorted order: per position i its shared prefix with the previous
// position (lcp), whether it repeats the previous (context, pool) exactly, and its suffix of (feature j,
// value x) to add; the shards of the parallel schedule.
struct PrefixProgram {
  std::vector<std::int32_t> lcp, len;
  std::vector<char> repeat;
  Index max_len = 0;
  std::vector<Index> shard;  // shard k = positions [shard[k], shard[k + 1])
  std::vector<Index> suf_ptr;
  std::vector<std::int32_t> suf_j;
  std::vector<double> suf_x;  // empty for binary contexts

  PrefixProgram(const ContextRows& X, const std::vector<Index>& order, const std::vector<std::int32_t>& pool_id,
                bool deduplicate, int T) {
    shared_prefixes(X, order, pool_id, deduplicate, T);
    balance_shards(T);
    suffixes(X, order, T);
  }

 private:
  void shared_prefixes(const ContextRows& X, const std::vector<Index>& order, const std::vector<std::int32_t>& pool_id,
                       bool deduplicate, int T) {
    const Index n = static_cast<Index>(order.size());
    lcp.assign(n, 0);
    len.resize(n);
    repeat.assign(n, 0);
    Index longest = 0;
#pragma omp parallel for schedule(static) num_threads(T) reduction(max : longest)
    for (Index i = 0; i < n; ++i) {
      const Index r = order[i];
      const Index rb = X.indptr(r), re = X.indptr(r + 1);
      len[i] = static_cast<std::int32_t>(re - rb);
      longest = std::max<Index>(longest, re - rb);
      if (deduplicate && i > 0) {
        const Index q = order[i - 1], qb = X.indptr(q), qe = X.indptr(q + 1);
        const Index l = std::min(re - rb, qe - qb);
        Index c = 0;
        while (c < l && X.indices(rb + c) == X.indices(qb + c) && (X.binary || X.data(rb + c) == X.data(qb + c))) ++c;
        lcp[i] = static_cast<std::int32_t>(c);
        repeat[i] = c == re - rb && c == qe - qb && pool_id[r] == pool_id[q];
      }
    }
    max_len = longest;
  }

  // Shards of the sorted order with about equal work (the sorted order is uneven: e.g. all anonymous
  // visits, mostly repeats, come first), 4 per thread for a dynamic schedule. Work of a position: its
  // additions plus ~2 for its argmax; repeats ~0. A shard starts from the bias (lcp = 0, no repeat),
  // which does not change any result.
  void balance_shards(int T) {
    const Index n = static_cast<Index>(len.size());
    const int n_shards = static_cast<int>(std::min<Index>(4 * T, n));
    shard.assign(n_shards + 1, n);
    double total = 0.0;
    for (Index i = 0; i < n; ++i) total += repeat[i] ? 0.05 : 2.0 + (len[i] - lcp[i]);
    double acc = 0.0;
    int k = 1;
    shard[0] = 0;
    for (Index i = 0; i < n && k < n_shards; ++i) {
      if (acc >= total * k / n_shards) shard[k++] = i;
      acc += repeat[i] ? 0.05 : 2.0 + (len[i] - lcp[i]);
    }
    for (; k < n_shards; ++k) shard[k] = n;
    for (k = 1; k < n_shards; ++k)
      if (shard[k] < n) lcp[shard[k]] = 0, repeat[shard[k]] = 0;
  }

  void suffixes(const ContextRows& X, const std::vector<Index>& order, int T) {
    const Index n = static_cast<Index>(order.size());
    suf_ptr.assign(n + 1, 0);
    for (Index i = 0; i < n; ++i) suf_ptr[i + 1] = suf_ptr[i] + (repeat[i] ? 0 : len[i] - lcp[i]);
    suf_j.resize(suf_ptr[n]);
    suf_x.resize(X.binary ? 0 : suf_ptr[n]);
#pragma omp parallel for schedule(static) num_threads(T)
    for (Index i = 0; i < n; ++i) {
      if (repeat[i]) continue;
      const Index rb = X.indptr(order[i]);
      for (Index k = lcp[i]; k < len[i]; ++k) {
        suf_j[suf_ptr[i] + k - lcp[i]] = static_cast<std::int32_t>(X.indices(rb + k));
        if (!X.binary) suf_x[suf_ptr[i] + k - lcp[i]] = X.data(rb + k);
      }
    }
  }
};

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
                                                 const DistinctPools& pools, const std::vector<Index>& order, Index P,
                                                 bool binary, int T) {
  const Index n = static_cast<Index>(order.size());
  const int n_shards = static_cast<int>(prog.shard.size()) - 1;
  const std::vector<std::int64_t> pool_sorted = pools.sorted_articles();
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

ChoiceMatrix recommend_linear_many(const Eigen::Ref<const IndexVector>& context_indptr,
                                   const Eigen::Ref<const IndexVector>& context_indices,
                                   const Eigen::Ref<const Vector>& context_data,
                                   const Eigen::Ref<const RowMatrix>& W_stacked,
                                   const Eigen::Ref<const RowMatrix>& biases,
                                   const Eigen::Ref<const IndexVector>& pool_indptr,
                                   const Eigen::Ref<const IndexVector>& pool_indices, int n_threads, bool deduplicate) {
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  const Index n = context_indptr.size() - 1;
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
  check_linear(context_indptr, context_indices, context_data, p, m, pool_indptr, pool_indices);
  const ContextRows X{context_indptr, context_indices, context_data, context_data.size() == 0};
  ChoiceMatrix out(n, P);
  if (n == 0) return out;

  int T = n_threads > 0 ? n_threads : 1;
#ifdef _OPENMP
  if (n_threads <= 0) T = omp_get_max_threads();
#endif
  T = static_cast<int>(std::max<Index>(1, std::min<Index>(T, n / 1024)));
  const DistinctPools pools(n, pool_indptr, pool_indices);
  const std::vector<Index> order = visit_order(X, pools.id, p, deduplicate, T);
  const PrefixProgram prog(X, order, pools.id, deduplicate, T);
  const InterleavedPolicies pol(W_stacked, biases, p);
  const std::vector<std::int32_t> chosen = choose_in_sorted_order(prog, pol, pools, order, P, X.binary, T);
  // The choices into the rows of out (visit order[i], policy blk·kBlock + kk).
#pragma omp parallel for schedule(static) num_threads(T)
  for (Index i = 0; i < n; ++i) {
    std::int32_t* row = out.data() + static_cast<std::size_t>(order[i]) * P;
    for (Index blk = 0; blk < pol.n_blocks; ++blk) {
      const std::int32_t* ch = chosen.data() + (static_cast<std::size_t>(blk) * n + i) * kBlock;
      for (Index kk = 0; kk < kBlock && blk * kBlock + kk < P; ++kk) row[blk * kBlock + kk] = ch[kk];
    }
  }
  return out;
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

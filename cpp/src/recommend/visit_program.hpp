// The shared steps of the batched greedy policies (lga/recommend/greedy_policy.hpp,
// lga/recommend/low_rank_policy.hpp): validation of the CSR contexts and pools, the distinct pools, the
// order of the visits sorted by (context row, pool) and the prefix program over that order (shared
// prefixes, exact repeats, balanced shards). Internal to the core.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "lga/errors.hpp"
#include "lga/recommend/greedy_policy.hpp"
#include "lga/types.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace lga::detail {

// The pools as CSR rows of N visits over m articles: offsets, non-empty rows, indices in [0, m).
inline void check_pool_rows(Index n, Index m, IndexSpan indptr, IndexSpan indices) {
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

// Validation shared by recommend_linear and recommend_linear_many (W: p×m, one bias of length m).
inline void check_linear(IndexSpan context_indptr, IndexSpan context_indices,
                         const Eigen::Ref<const Vector>& context_data, Index p, Index m, IndexSpan pool_indptr,
                         IndexSpan pool_indices) {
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

// The CSR context rows ψc(t) (context_data empty: binary).
struct ContextRows {
  IndexSpan indptr;
  IndexSpan indices;
  const Eigen::Ref<const Vector>& data;
  bool binary;
};

// The distinct pools A(t) (exact equality of the pool rows), ids in order of first appearance; the
// distinct pools compacted in ptr/idx (small and cache-resident).
struct DistinctPools {
  std::vector<std::int32_t> id;  // pool id of each visit
  std::vector<Index> ptr{0};
  std::vector<std::int32_t> idx;

  DistinctPools(Index n, IndexSpan pool_indptr, IndexSpan pool_indices) : id(n) {
    std::unordered_map<std::uint64_t, std::vector<std::int32_t>> by_hash;
    for (Index t = 0; t < n; ++t) {
      const Index b = pool_indptr(t), e = pool_indptr(t + 1);
      std::uint64_t h = 1469598103934665603ULL;  // FNV-1a over the row's entries
      for (Index k = b; k < e; ++k) h = (h ^ static_cast<std::uint64_t>(pool_indices(k))) * 1099511628211ULL;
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
inline std::vector<Index> visit_order(const ContextRows& X, const std::vector<std::int32_t>& pool_id, Index p,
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
  // Sort keys: the first feature indices (+1; 0 = end of row) packed into two 64-bit words decide most
  // comparisons without touching the rows (binary contexts; with values every comparison is a full one).
  // Key order agrees with row_less. A row of at most 2·fields features is the key itself, so two such
  // rows with equal keys are equal and only their pools and visit indices decide, from the item (the
  // anonymous visits, which share one row, are a third of a day); longer rows are broken by row_less.
  // A total order, the one of row_less.
  struct Item {
    std::uint64_t key[2];
    std::int32_t len, pool;
    Index row;
  };
  int bits = 1;  // bits per field: feature index + 1 ∈ [1, p], 0 = end of row
  while ((Index{1} << bits) <= p) ++bits;
  const int fields = X.binary ? 64 / bits : 0;
  std::vector<Item> items(n);
#pragma omp parallel for schedule(static) num_threads(T)
  for (Index t = 0; t < n; ++t) {
    const Index rb = X.indptr(t), l = X.indptr(t + 1) - rb;
    Item it{{0, 0}, static_cast<std::int32_t>(std::min<Index>(l, Index{1} << 30)), pool_id[t], t};
    for (int w = 0; w < 2; ++w)
      for (int k = w * fields; k < (w + 1) * fields; ++k)
        it.key[w] = (it.key[w] << bits) | (k < l ? static_cast<std::uint64_t>(X.indices(rb + k) + 1) : 0);
    items[t] = it;
  }
  const Index whole = 2 * static_cast<Index>(fields);  // rows this long or shorter are their key
  auto item_less = [&](const Item& x, const Item& y) {
    if (x.key[0] != y.key[0]) return x.key[0] < y.key[0];
    if (x.key[1] != y.key[1]) return x.key[1] < y.key[1];
    if (x.len <= whole && y.len <= whole) return x.pool != y.pool ? x.pool < y.pool : x.row < y.row;
    return row_less(x.row, y.row);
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

// The number of threads of a pass over n visits: n_threads (≤ 0: the OpenMP default), at most one
// per 1024 visits and at least one.
inline int pass_threads(int n_threads, Index n) {
  int T = n_threads > 0 ? n_threads : 1;
#ifdef _OPENMP
  if (n_threads <= 0) T = omp_get_max_threads();
#endif
  return static_cast<int>(std::max<Index>(1, std::min<Index>(T, n / 1024)));
}

// Everything a batched policy evaluation needs of its visits, computed once (lga::VisitPlan): the
// distinct pools (and their articles in increasing order), the sorted visit order and its prefix
// program. Owns its data (no reference to the input arrays survives the construction).
struct PlanData {
  Index n, p, m;
  bool binary;
  int T;
  DistinctPools pools;
  std::vector<Index> order;
  PrefixProgram prog;
  std::vector<std::int64_t> pool_sorted;
  std::vector<std::int32_t> pool_at;  // the pool id of sorted position i (pools.id[order[i]], read in order)

  PlanData(const ContextRows& X, IndexSpan pool_indptr, IndexSpan pool_indices, Index p_, Index m_, int n_threads,
           bool deduplicate)
      : n(X.indptr.size() - 1),
        p(p_),
        m(m_),
        binary(X.binary),
        T(pass_threads(n_threads, X.indptr.size() - 1)),
        pools(n, pool_indptr, pool_indices),
        order(visit_order(X, pools.id, p, deduplicate, T)),
        prog(X, order, pools.id, deduplicate, T),
        pool_sorted(pools.sorted_articles()),
        pool_at(n) {
    for (Index i = 0; i < n; ++i) pool_at[i] = pools.id[order[i]];
  }
};

}  // namespace lga::detail

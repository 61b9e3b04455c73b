// Sufficient statistics G = ZᵀZ, b = Zᵀr, Σr², N of the quadratic and bilinear reward designs.
#include "lga/batch/reward_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {

// The q×q Gram matrix G is the statistics' memory: a design whose G would exceed this is refused
// before anything is allocated (4 GiB: q <= 23170, e.g. p' = 136 context features with 100 actions).
constexpr double kMaxGramBytes = 4.0 * (1ull << 30);

// q of a design (docs/design/lga_batch.md §4), in double so that absurd sizes cannot overflow.
double parameter_count(RewardDesign design, double p, double m, bool one_hot) {
  if (design == RewardDesign::Quadratic) return p * (p + 1) / 2 + p * m + (one_hot ? m : m * (m + 1) / 2);
  return p * m;
}

std::string gib(double bytes) { return msg(std::round(bytes / static_cast<double>(1ull << 30) * 10) / 10, " GiB"); }

// Throws std::invalid_argument saying how much memory G of the design would take.
void require_gram_fits(RewardDesign design, double p, double m, bool one_hot) {
  const double q = parameter_count(design, p, m, one_hot), bytes = q * q * sizeof(double);
  require(bytes <= kMaxGramBytes, "the ", to_string(design), " design with n_context_features = ", p, " and ",
          one_hot ? "n_actions" : "n_action_features", " = ", m, " has ", q,
          " parameters: its Gram matrix G (q x q) would take ", gib(bytes), " of memory, more than the ",
          gib(kMaxGramBytes), " allowed; use fewer features or actions");
}

int thread_count(int requested) {
#ifdef _OPENMP
  // More threads than processors only multiplies the per-thread tables.
  return requested > 0 ? std::min(requested, std::max(1, omp_get_num_procs())) : omp_get_max_threads();
#else
  (void)requested;
  return 1;
#endif
}

int this_thread() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

// C(x, k) for x = 0..p (combinatorial number system: the subset {s0 < s1 < ... } of size k has index
// Σ_t C(s_t, t+1)).
struct Binomials {
  std::vector<std::int64_t> c2, c3, c4;
  explicit Binomials(Index p) : c2(p + 1), c3(p + 1), c4(p + 1) {
    for (Index x = 0; x <= p; ++x) {
      c2[x] = x * (x - 1) / 2;
      c3[x] = x * (x - 1) * (x - 2) / 6;
      c4[x] = x * (x - 1) * (x - 2) * (x - 3) / 24;
    }
  }
};

// Sort and deduplicate up to 4 feature indices in place; returns the number of distinct ones.
inline int sort_unique(std::int64_t* s, int n) {
  std::sort(s, s + n);
  return static_cast<int>(std::unique(s, s + n) - s);
}

// The sorted distinct elements of {i, j, k, l} for i ≤ j and k ≤ l (two sorted pairs): the same as
// sort_unique on the four, by a merge (the assembly of the Kcc-Kcc block calls it q²/2 times).
inline int merge_pairs(std::int64_t i, std::int64_t j, std::int64_t k, std::int64_t l, std::int64_t* out) {
  const std::int64_t a[2] = {i, j}, b[2] = {k, l};
  int ia = 0, ib = 0, n = 0;
  while (ia < 2 || ib < 2) {
    const std::int64_t x = (ib == 2 || (ia < 2 && a[ia] <= b[ib])) ? a[ia++] : b[ib++];
    if (n == 0 || out[n - 1] != x) out[n++] = x;
  }
  return n;
}

// G(j, i) = G(i, j) for i > j, j < n_cols: copies the lower part of the first n_cols columns of a
// symmetric matrix to its upper part, in tiles (cache-friendly; writing G(j, i) directly while
// filling column j would stride through memory). Exact copies: the result is the same matrix.
void mirror_lower_columns(Matrix& G, Index n_cols, int n_threads) {
  const Index q = G.rows(), tile = 64, nt = (n_cols + tile - 1) / tile;
#pragma omp parallel for schedule(dynamic) num_threads(n_threads)
  for (Index tj = 0; tj < nt; ++tj) {
    const Index j0 = tj * tile, wj = std::min(tile, n_cols - j0);
    for (Index i0 = j0; i0 < q; i0 += tile) {
      const Index wi = std::min(tile, q - i0);
      if (i0 == j0) {
        for (Index j = j0; j < j0 + wj; ++j)
          for (Index i = j + 1; i < j0 + wi; ++i) G(j, i) = G(i, j);
      } else {
        G.block(j0, i0, wj, wi) = G.block(i0, j0, wi, wj).transpose();
      }
    }
  }
}

}  // namespace

RewardDesign parse_reward_design(const std::string& name) {
  if (name == "quadratic") return RewardDesign::Quadratic;
  if (name == "bilinear") return RewardDesign::Bilinear;
  throw std::invalid_argument(msg("design must be 'quadratic' or 'bilinear', got '", name, "'"));
}

std::string to_string(RewardDesign d) { return d == RewardDesign::Quadratic ? "quadratic" : "bilinear"; }

RewardStatistics::RewardStatistics(RewardDesign design, Index n_context_features, Index n_action_features,
                                   bool one_hot_actions)
    : design_(design), p_(n_context_features), m_(n_action_features), one_hot_(one_hot_actions) {
  require(p_ >= 1, "n_context_features must be >= 1, got ", p_);
  require(m_ >= 1, one_hot_ ? "n_actions" : "n_action_features", " must be >= 1, got ", m_);
  require_gram_fits(design_, static_cast<double>(p_), static_cast<double>(m_), one_hot_);
  q_ = static_cast<Index>(parameter_count(design_, static_cast<double>(p_), static_cast<double>(m_), one_hot_));
  // G (q×q, up to GBs) is zeroed by columns in parallel: the first touch of its pages (page faults
  // and clearing) is spread over the threads.
  G_.resize(q_, q_);
#pragma omp parallel for schedule(static) if (q_ > 2048)
  for (Index j = 0; j < q_; ++j) G_.col(j).setZero();
  b_ = Vector::Zero(q_);
  c_sum_ = Vector::Zero(p_);
  c_gram_ = Matrix::Zero(p_, p_);
}

Index RewardStatistics::cc_index(Index i, Index j) const { return i * p_ - i * (i - 1) / 2 + (j - i); }
Index RewardStatistics::ca_index(Index i, Index k) const { return ca_offset() + i * m_ + k; }
Index RewardStatistics::aa_index(Index k, Index l) const {
  if (one_hot_) return aa_offset() + k;
  return aa_offset() + k * m_ - k * (k - 1) / 2 + (l - k);
}

void RewardStatistics::accumulate(const ContextBatch& contexts, const ActionBatch& actions, const double* rewards,
                                  Index n_rewards, int n_threads) {
  require(contexts.cols() == p_, "contexts must have ", p_, " feature columns (n_context_features), got ",
          contexts.cols());
  require(actions.rows() == contexts.rows(), "actions must have one entry per event (", contexts.rows(), "), got ",
          actions.rows());
  require(actions.is_one_hot() == one_hot_, "actions must be ",
          one_hot_ ? "integer indices (one-hot; these statistics were created for one-hot actions)"
                   : "a 2-D array of action features (these statistics were created for dense actions)");
  require(actions.dim() == m_, one_hot_ ? "n_actions" : "actions", " must be ", m_, one_hot_ ? "" : " feature columns",
          " for these statistics, got ", actions.dim());
  validate_rewards(rewards, n_rewards, contexts.rows());
  if (one_hot_ && contexts.is_binary()) {
    accumulate_binary_one_hot(contexts, actions, rewards, n_threads);
    return;
  }
  settle();  // the other paths add into G directly
  if (one_hot_) {
    // Dense-ish contexts (at least half the entries non-zero on average): grouped matrix products.
    if (2 * contexts.stored_entries() >= contexts.rows() * p_ && p_ <= 256) {
      accumulate_dense_one_hot(contexts, actions, rewards, n_threads);
      return;
    }
  }
  accumulate_generic(contexts, actions, rewards, n_threads);
}

void RewardStatistics::accumulate_generic(const ContextBatch& C, const ActionBatch& A, const double* r, int n_threads) {
  const Index N = C.rows();
  int T = thread_count(n_threads);
  // One private G per thread only while that stays small.
  if (static_cast<double>(q_) * q_ * 8.0 * T > 1.0e9) T = 1;
  T = static_cast<int>(std::min<Index>(T, std::max<Index>(1, N / 64)));
  std::vector<Matrix> Gt(T, Matrix::Zero(q_, q_));
  std::vector<Vector> bt(T, Vector::Zero(q_)), cst(T, Vector::Zero(p_));
  std::vector<Matrix> cgt(T, Matrix::Zero(p_, p_));
  std::vector<double> r2t(T, 0.0), r1t(T, 0.0);
  const bool quad = design_ == RewardDesign::Quadratic;
#pragma omp parallel num_threads(T)
  {
    const int t = this_thread();
    std::vector<std::int64_t> ci(p_), ai(m_), zi(q_);
    std::vector<double> cv(p_), av(m_), zv(q_);
    Matrix& G = Gt[t];
    Vector& b = bt[t];
#pragma omp for schedule(static)
    for (Index e = 0; e < N; ++e) {
      const Index nc = C.nonzeros(e, ci.data(), cv.data());
      const Index na = A.nonzeros(e, ai.data(), av.data());
      Index nz = 0;
      if (quad) {
        for (Index u = 0; u < nc; ++u)  // Kcc: z_ij = w_ij ψc_i ψc_j
          for (Index v = u; v < nc; ++v) {
            zi[nz] = cc_index(ci[u], ci[v]);
            zv[nz++] = (u == v ? 1.0 : 2.0) * cv[u] * cv[v];
          }
        for (Index u = 0; u < nc; ++u)  // Kca: z = 2 ψc_i ψa_k
          for (Index k = 0; k < na; ++k) {
            zi[nz] = ca_index(ci[u], ai[k]);
            zv[nz++] = 2.0 * cv[u] * av[k];
          }
        for (Index k = 0; k < na; ++k)  // Kaa
          for (Index l = k; l < na; ++l) {
            if (one_hot_ && l != k) continue;
            zi[nz] = aa_index(ai[k], ai[l]);
            zv[nz++] = (k == l ? 1.0 : 2.0) * av[k] * av[l];
          }
      } else {
        for (Index u = 0; u < nc; ++u)  // B: z = ψc_i ψa_k
          for (Index k = 0; k < na; ++k) {
            zi[nz] = ca_index(ci[u], ai[k]);
            zv[nz++] = cv[u] * av[k];
          }
      }
      for (Index s = 0; s < nz; ++s) {
        double* col = G.col(zi[s]).data();
        const double vs = zv[s];
        for (Index u = 0; u < nz; ++u) col[zi[u]] += vs * zv[u];
        b[zi[s]] += r[e] * vs;
      }
      for (Index u = 0; u < nc; ++u) {
        cst[t][ci[u]] += cv[u];
        for (Index v = 0; v < nc; ++v) cgt[t](ci[u], ci[v]) += cv[u] * cv[v];
      }
      r2t[t] += r[e] * r[e];
      r1t[t] += r[e];
    }
  }
  for (int t = 0; t < T; ++t) {
    G_ += Gt[t];
    b_ += bt[t];
    c_sum_ += cst[t];
    c_gram_ += cgt[t];
    sum_r2_ += r2t[t];
    sum_r_ += r1t[t];
  }
  n_ += N;
}

void RewardStatistics::accumulate_dense_one_hot(const ContextBatch& C, const ActionBatch& A, const double* r,
                                                int n_threads) {
  const Index N = C.rows(), p = p_, m = m_;
  const bool quad = design_ == RewardDesign::Quadratic;
  const Index ncc = quad ? p * (p + 1) / 2 : 0;
  const Index L = quad ? ncc + p + 1 : p;  // length of the per-action non-zero part w of z
  // Global θ index of each entry of w, for action a: cc entries are shared by all actions.
  auto global_index = [&](Index l, Index a) -> Index {
    if (!quad) return ca_index(l, a);
    if (l < ncc) return l;  // cc_index(i, j) enumerates i ≤ j row-major, as w does
    if (l < ncc + p) return ca_index(l - ncc, a);
    return aa_index(a, a);
  };
  // Group the events by action (counting sort, stable).
  std::vector<Index> start(m + 1, 0), order(N);
  std::vector<std::int64_t> ai(1);
  std::vector<double> av(1);
  std::vector<Index> act(N);
  for (Index e = 0; e < N; ++e) {
    A.nonzeros(e, ai.data(), av.data());
    act[e] = ai[0];
    ++start[ai[0] + 1];
  }
  for (Index a = 0; a < m; ++a) start[a + 1] += start[a];
  {
    std::vector<Index> pos(start.begin(), start.end() - 1);
    for (Index e = 0; e < N; ++e) order[pos[act[e]]++] = e;
  }
  constexpr Index kChunk = 1024;
  int T = thread_count(n_threads);
  T = static_cast<int>(std::min<Index>(T, m));
  std::vector<Matrix> Sa(m);  // per-action L×L sums (cc-cc part excluded when quadratic)
  std::vector<Vector> ba(m);
  // Per action (summed in action order afterwards: deterministic whatever thread took which action).
  std::vector<Vector> cst(m, Vector::Zero(p));
  std::vector<Matrix> cgt(m, Matrix::Zero(p, p));
  std::vector<double> r2t(m, 0.0), r1t(m, 0.0);
#pragma omp parallel num_threads(T)
  {
    Matrix W(L, kChunk);  // columns: w of one event
    Vector rw(kChunk);
    std::vector<std::int64_t> ci(p);
    std::vector<double> cv(p);
    Vector x(p);
#pragma omp for schedule(dynamic)
    for (Index a = 0; a < m; ++a) {
      Matrix S = Matrix::Zero(L, L);
      Vector bv = Vector::Zero(L);
      for (Index c0 = start[a]; c0 < start[a + 1]; c0 += kChunk) {
        const Index nb = std::min<Index>(kChunk, start[a + 1] - c0);
        for (Index k = 0; k < nb; ++k) {
          const Index e = order[c0 + k];
          x.setZero();
          const Index nc = C.nonzeros(e, ci.data(), cv.data());
          for (Index u = 0; u < nc; ++u) x[ci[u]] = cv[u];
          double* w = W.col(k).data();
          if (quad) {
            Index l = 0;
            for (Index i = 0; i < p; ++i)  // z_ij = w_ij ψc_i ψc_j, w_ii = 1, w_ij = 2
              for (Index j = i; j < p; ++j) w[l++] = (i == j ? 1.0 : 2.0) * x[i] * x[j];
            for (Index i = 0; i < p; ++i) w[l++] = 2.0 * x[i];  // Kca: z = 2 ψc_i (ψa = e_a)
            w[l] = 1.0;                                         // Kaa[a,a]
          } else {
            for (Index i = 0; i < p; ++i) w[i] = x[i];  // B: z = ψc_i
          }
          rw[k] = r[e];
          cst[a] += x;
          cgt[a].noalias() += x * x.transpose();
          r2t[a] += r[e] * r[e];
          r1t[a] += r[e];
        }
        auto Wb = W.leftCols(nb);
        S.selfadjointView<Eigen::Lower>().rankUpdate(Wb);  // S += W Wᵀ (lower triangle)
        bv.noalias() += Wb * rw.head(nb);
      }
      S.triangularView<Eigen::StrictlyUpper>() = S.transpose();
      Sa[a] = std::move(S);
      ba[a] = std::move(bv);
    }
  }
  // Scatter into G, b (serial: m small blocks). The cc-cc block, shared by all actions, is summed over
  // the actions in their order (not per thread: the dynamic schedule would make the rounding of the
  // sum depend on which thread took which action).
  if (quad) {
    for (Index a = 0; a < m; ++a)
      if (start[a + 1] > start[a]) {
        G_.topLeftCorner(ncc, ncc) += Sa[a].topLeftCorner(ncc, ncc);
        Sa[a].topLeftCorner(ncc, ncc).setZero();
      }
  }
  for (Index a = 0; a < m; ++a) {
    c_sum_ += cst[a];
    c_gram_ += cgt[a];
    sum_r2_ += r2t[a];
    sum_r_ += r1t[a];
  }
  std::vector<Index> g(L);
  for (Index a = 0; a < m; ++a) {
    if (start[a + 1] == start[a]) continue;
    for (Index l = 0; l < L; ++l) g[l] = global_index(l, a);
    const Matrix& S = Sa[a];
    for (Index j = 0; j < L; ++j) {
      double* col = G_.col(g[j]).data();
      for (Index i = 0; i < L; ++i) col[g[i]] += S(i, j);
      b_[g[j]] += ba[a][j];
    }
  }
  n_ += N;
}

// ---- binary contexts, one-hot actions: G from subset counts ----------------------------------------------
// Binary contexts (x_i ∈ {0,1}, so x_i² = x_i) and one-hot actions: every entry of G is w·w'·(number of
// events, possibly of one action, in which a set of ≤ 4 features is active together), every entry of b
// w·(Σ r over the events of an action with a set of ≤ 2 features active). The steps: FeatureNumbering (the
// features counted) → SubsetCounter (integer counts, per thread) → merge_thread_tables → RewardSums (one
// pass in event order) → SubsetCounts (lookups, action sums) → the blocks of G and b (add_kcc_columns,
// add_context_action_rows, add_action_diagonal) and the context moments. The counts are integers and the
// reward sums run in event order, so the statistics do not depend on the number of threads.
namespace {

// Counts of the events of one batch; a batch of more events takes the generic path.
using Count = std::uint32_t;
constexpr Index kMaxCountedEvents = static_cast<Index>(std::numeric_limits<Count>::max());

// The numbering of the features in the tables. A feature active in every event of the batch (the constant
// feature ψc_0 = 1) is left out: S ∪ {f} is active exactly where S is, so #(S ∪ {f}) = #(S) (this skips a
// quarter of the 4-sets of 16 active features). The others are numbered in reverse, g(f) = n − 1 − (rank of
// f among them): a set whose smallest feature is f then has the largest number g(f), so the sets with
// smallest feature f form one contiguous block of each table. The lower triangle of the Kcc columns
// u = (f, j) (rows v ≥ u) holds only such sets: their assembly reads one block, not the whole table.
struct FeatureNumbering {
  std::vector<std::int64_t> g;  // g[f], −1 for a feature active in every event
  Index n = 0;                  // the features counted

  FeatureNumbering(std::vector<std::int64_t> numbering, Index counted) : g(std::move(numbering)), n(counted) {}
  FeatureNumbering(const ContextBatch& C, int n_threads) : g(C.cols(), -1) {
    const Index N = C.rows(), p = C.cols();
    std::vector<Index> freq(p, 0);
#pragma omp parallel num_threads(n_threads)
    {
      std::vector<Index> f(p, 0);
      std::vector<std::int64_t> idx(p);
      std::vector<double> val(p);
#pragma omp for schedule(static) nowait
      for (Index e = 0; e < N; ++e) {
        const Index s = C.nonzeros(e, idx.data(), val.data());
        for (Index l = 0; l < s; ++l) ++f[idx[l]];
      }
#pragma omp critical
      for (Index i = 0; i < p; ++i) freq[i] += f[i];
    }
    for (Index i = 0; i < p; ++i) n += freq[i] < N;
    for (Index i = 0, r = 0; i < p; ++i)
      if (freq[i] < N) g[i] = n - 1 - r++;
  }
  // The sorted distinct features s[0..k) as the sorted numbers of the counted ones (out, returns their
  // number; g decreases with f, so s is read backwards).
  int reduce(const std::int64_t* s, int k, std::int64_t* out) const {
    int r = 0;
    for (int t = k - 1; t >= 0; --t)
      if (g[s[t]] >= 0) out[r++] = g[s[t]];
    return r;
  }
};

// Layout of the count tables (Count), per action a: c0 | c1 | c2 | c3, then the action-independent c4.
// c_k[a][S] = #_a(S) = the number of events of action a in which every feature of the k-set S is active
// (c0[a] = N_a), c4[S] = #(S) over all events (sets of size 4). The set {s0 < s1 < ...} of counted features
// has the index Σ_t C(s_t, t+1) in its table. The bilinear design needs no c3, c4.
struct SubsetTables {
  std::int64_t n1, n2, n3, n4;  // number of sets of size 1..4
  std::int64_t o_c0, o_c1, o_c2, o_c3, o_c4, total;
  SubsetTables(Index n, Index m, bool quad, const Binomials& bin)
      : n1(n), n2(bin.c2[n]), n3(quad ? bin.c3[n] : 0), n4(quad ? bin.c4[n] : 0) {
    o_c0 = 0, o_c1 = m, o_c2 = o_c1 + m * n1, o_c3 = o_c2 + m * n2, o_c4 = o_c3 + m * n3, total = o_c4 + n4;
  }
};

// The events [lo, hi) of one thread of the team (contiguous, about equal parts).
void thread_range(Index N, int t, Index& lo, Index& hi) {
#ifdef _OPENMP
  const Index team = omp_get_num_threads();  // may be fewer than requested
#else
  const Index team = 1;
#endif
  const Index per = (N + team - 1) / team;
  lo = std::min<Index>(N, per * t);
  hi = std::min<Index>(N, lo + per);
}

// The counted features of event e, sorted (ac, returns their number; idx, val: scratch of size p').
inline Index counted_features(const ContextBatch& C, const FeatureNumbering& F, Index e, std::int64_t* idx, double* val,
                              std::int64_t* ac) {
  const Index s = C.nonzeros(e, idx, val);
  Index n = 0;
  for (Index l = s - 1; l >= 0; --l)
    if (F.g[idx[l]] >= 0) ac[n++] = F.g[idx[l]];
  return n;
}

// Adds chunks of events to one thread's count tables tb. Within a chunk the (event, l) pairs are bucketed
// by the largest feature number il = act[l] of the enumerated subsets, so that all updates of one bucket fall
// into the small table regions that belong to il (cache-resident instead of scattered over the tables). The
// scratch lives as long as the counter: no allocation per event once the first chunk has grown it.
class SubsetCounter {
 public:
  SubsetCounter(const ContextBatch& C, const ActionBatch& A, const FeatureNumbering& F, const SubsetTables& L,
                const Binomials& bin, bool quad, Count* tb)
      : C_(C),
        A_(A),
        F_(F),
        L_(L),
        quad_(quad),
        n_(F.n),
        tb_(tb),
        idx_(C.cols()),
        act_(C.cols()),
        val_(C.cols()),
        b_cnt_(n_ + 1) {
    c2_ = bin.c2.data(), c3_ = bin.c3.data(), c4_ = bin.c4.data();
  }

  // The events [c0, c1): c0 directly, then the subsets.
  void add_chunk(Index c0, Index c1) {
    collect_events(c0, c1);
    bucket_by_feature();
    count_bucketed_subsets();
  }

 private:
  // Counted features of every event of the chunk (ev_act, from ev_off) and its action; the bucket sizes
  // (b_cnt_[i + 1] = number of counted features equal to i).
  void collect_events(Index c0, Index c1) {
    nc_ = c1 - c0;
    ev_off_.assign(nc_ + 1, 0);
    ev_act_.clear();
    ev_a_.resize(nc_);
    std::fill(b_cnt_.begin(), b_cnt_.end(), 0);
    for (Index e = 0; e < nc_; ++e) {
      const Index s = counted_features(C_, F_, c0 + e, idx_.data(), val_.data(), act_.data());
      const std::int64_t a = A_.index(c0 + e);
      ev_a_[e] = a;
      ++tb_[L_.o_c0 + a];
      for (Index l = 0; l < s; ++l) {
        ev_act_.push_back(act_[l]);
        ++b_cnt_[act_[l] + 1];
      }
      ev_off_[e + 1] = static_cast<std::int64_t>(ev_act_.size());
    }
  }

  // Counting sort of the (event e, position l) pairs by the feature ev_act[ev_off[e] + l]: bucket il holds
  // slots [b_cnt_[il], b_cnt_[il + 1]).
  void bucket_by_feature() {
    for (Index i = 0; i < n_; ++i) b_cnt_[i + 1] += b_cnt_[i];
    b_ev_.resize(ev_act_.size());
    b_pos_.resize(ev_act_.size());
    fill_.assign(b_cnt_.begin(), b_cnt_.end() - 1);
    for (Index e = 0; e < nc_; ++e)
      for (std::int64_t k = ev_off_[e]; k < ev_off_[e + 1]; ++k) {
        const std::int64_t slot = fill_[ev_act_[k]]++;
        b_ev_[slot] = e;
        b_pos_[slot] = k - ev_off_[e];
      }
  }

  // For every pair (e, l) of bucket il: the sets with largest element il = ac[l] and the smaller counted
  // features ac[i] < ac[j] < ac[k] of e: #_a{il}, #_a{ac[k], il}, #_a{ac[j], ac[k], il} and
  // #{ac[i], ac[j], ac[k], il}.
  void count_bucketed_subsets() {
    const std::int64_t *c2 = c2_, *c3 = c3_, *c4 = c4_;
    const std::int64_t n1 = L_.n1, n2 = L_.n2, n3 = L_.n3;
    Count* tb = tb_;
    Count* t4 = tb + L_.o_c4;
    for (Index il = 0; il < n_; ++il) {
      const std::int64_t b2 = c2[il], b3il = c3[il], b4il = c4[il];
      for (std::int64_t slot = b_cnt_[il]; slot < b_cnt_[il + 1]; ++slot) {
        const Index e = b_ev_[slot], l = b_pos_[slot];
        const std::int64_t* ac = ev_act_.data() + ev_off_[e];
        const std::int64_t a = ev_a_[e];
        Count* t2 = tb + L_.o_c2 + a * n2 + b2;
        ++tb[L_.o_c1 + a * n1 + il];
        if (!quad_) {
          for (Index k = 0; k < l; ++k) ++t2[ac[k]];
          continue;
        }
        Count* t3 = tb + L_.o_c3 + a * n3 + b3il;
        for (Index k = 0; k < l; ++k) {
          const std::int64_t ak = ac[k];
          ++t2[ak];
          Count* t3k = t3 + c2[ak];
          Count* t4k = t4 + b4il + c3[ak];
          for (Index j = 0; j < k; ++j) {
            ++t3k[ac[j]];
            Count* t4j = t4k + c2[ac[j]];
            for (Index i = 0; i < j; ++i) ++t4j[ac[i]];
          }
        }
      }
    }
  }

  const ContextBatch& C_;
  const ActionBatch& A_;
  const FeatureNumbering& F_;
  const SubsetTables& L_;
  const bool quad_;
  const Index n_;  // features counted
  Count* tb_;
  const std::int64_t *c2_, *c3_, *c4_;
  Index nc_ = 0;  // events in the current chunk
  std::vector<std::int64_t> idx_, act_;
  std::vector<double> val_;
  std::vector<std::int64_t> ev_off_, ev_act_, ev_a_, b_cnt_, b_ev_, b_pos_, fill_;
};

// tab[0] += tab[t] for t ≥ 1, freeing each merged table (integer counts: exact in any order).
void merge_thread_tables(std::vector<std::vector<Count>>& tab, std::int64_t total) {
  const int T = static_cast<int>(tab.size());
  Count* tb = tab[0].data();
  for (int t = 1; t < T; ++t) {
    const Count* src = tab[t].data();
#pragma omp parallel for schedule(static) num_threads(T)
    for (std::int64_t k = 0; k < total; ++k) tb[k] += src[k];
    std::vector<Count>().swap(tab[t]);
  }
}

// The reward sums, per action a: r0[a] = Σ_a r, r1[a][S] and (quadratic) r2[a][S] = Σ r over the events of a
// with the set S of counted features active; and Σr², Σr. One pass in event order (the sums do not depend
// on the number of threads), over the events with r ≠ 0 for the tables (adding +0 changes no sum).
struct RewardSums {
  std::int64_t n1, n2;
  std::vector<double> r0, r1, r2;

  RewardSums(const SubsetTables& L, bool quad, Index m)
      : n1(L.n1), n2(L.n2), r0(m, 0.0), r1(m * L.n1, 0.0), r2(quad ? m * L.n2 : 0, 0.0) {}

  // Continues the sums over the events of a further batch (counted with the same numbering), and Σr², Σr.
  void add(const ContextBatch& C, const ActionBatch& A, const double* r, const FeatureNumbering& F,
           const Binomials& bin, bool quad, double& sum_r2, double& sum_r) {
    const Index N = C.rows(), p = C.cols();
    std::vector<std::int64_t> idx(p), ac(p);
    std::vector<double> val(p);
    for (Index e = 0; e < N; ++e) {
      const double re = r[e];
      sum_r2 += re * re;
      sum_r += re;
      if (re == 0.0) continue;
      const std::int64_t a = A.index(e);
      const Index n = counted_features(C, F, e, idx.data(), val.data(), ac.data());
      r0[a] += re;
      double* q1 = r1.data() + a * n1;
      for (Index l = 0; l < n; ++l) q1[ac[l]] += re;
      if (!quad) continue;
      double* q2 = r2.data() + a * n2;
      for (Index l = 1; l < n; ++l)
        for (Index k = 0; k < l; ++k) q2[bin.c2[ac[l]] + ac[k]] += re;
    }
  }
};

// Lookups in the merged tables by sets of original feature indices (sorted, distinct): #(S) over all events
// (g1, g2, g3 summed over the actions, c4), #_a(S) and Σ_{events of a with S active} r.
struct SubsetCounts {
  const FeatureNumbering& F;
  const SubsetTables& L;
  const Count* tb;
  const RewardSums& R;
  const std::int64_t *c2, *c3, *c4;
  double n_all;
  std::vector<double> g1, g2, g3;  // #(S) for |S| = 1, 2, 3

  SubsetCounts(const FeatureNumbering& numbering, const SubsetTables& layout, const Count* tables,
               const RewardSums& rewards, const Binomials& bin, Index N, Index m)
      : F(numbering),
        L(layout),
        tb(tables),
        R(rewards),
        c2(bin.c2.data()),
        c3(bin.c3.data()),
        c4(bin.c4.data()),
        n_all(static_cast<double>(N)),
        g1(L.n1, 0.0),
        g2(L.n2, 0.0),
        g3(L.n3, 0.0) {
    for (Index a = 0; a < m; ++a) {
      for (std::int64_t k = 0; k < L.n1; ++k) g1[k] += tb[L.o_c1 + a * L.n1 + k];
      for (std::int64_t k = 0; k < L.n2; ++k) g2[k] += tb[L.o_c2 + a * L.n2 + k];
      for (std::int64_t k = 0; k < L.n3; ++k) g3[k] += tb[L.o_c3 + a * L.n3 + k];
    }
  }
  // Index of the set t (sorted counted features, size n = 1..4) in its table.
  std::int64_t index(const std::int64_t* t, int n) const {
    switch (n) {
      case 1:
        return t[0];
      case 2:
        return c2[t[1]] + t[0];
      case 3:
        return c3[t[2]] + c2[t[1]] + t[0];
      default:
        return c4[t[3]] + c3[t[2]] + c2[t[1]] + t[0];
    }
  }
  // #(S) for the set s (size n ≤ 4).
  double all(const std::int64_t* s, int n) const {
    std::int64_t t[4];
    const int k = F.reduce(s, n, t);
    switch (k) {
      case 0:
        return n_all;
      case 1:
        return g1[t[0]];
      case 2:
        return g2[index(t, 2)];
      case 3:
        return g3[index(t, 3)];
      default:
        return tb[L.o_c4 + index(t, 4)];
    }
  }
  // #_a(S) (size n ≤ 3).
  double of_action(Index a, const std::int64_t* s, int n) const {
    std::int64_t t[4];
    const int k = F.reduce(s, n, t);
    switch (k) {
      case 0:
        return tb[L.o_c0 + a];
      case 1:
        return tb[L.o_c1 + a * L.n1 + t[0]];
      case 2:
        return tb[L.o_c2 + a * L.n2 + index(t, 2)];
      default:
        return tb[L.o_c3 + a * L.n3 + index(t, 3)];
    }
  }
  // Σ r over the events of action a with the set s active (size 0, 1 or 2).
  double reward_sum(Index a, const std::int64_t* s, int n) const {
    std::int64_t t[4];
    const int k = F.reduce(s, n, t);
    switch (k) {
      case 0:
        return R.r0[a];
      case 1:
        return R.r1[a * R.n1 + t[0]];
      default:
        return R.r2[a * R.n2 + index(t, 2)];
    }
  }
};

// The per-action counts of the sets of size 0..3 once more with the action innermost, so that the Kcc-Kca
// assembly reads the m counts of one set contiguously (the per-action tables lie n3 apart).
struct ActionInnermostCounts {
  const SubsetCounts& K;
  Index m;
  std::int64_t off1, off2, off3;
  std::vector<Count> tam;

  ActionInnermostCounts(const SubsetCounts& counts, Index actions, int n_threads)
      : K(counts),
        m(actions),
        off1(m),
        off2(off1 + K.L.n1 * m),
        off3(off2 + K.L.n2 * m),
        tam(static_cast<std::size_t>(off3 + K.L.n3 * m)) {
    const SubsetTables& L = K.L;
    const Count* tb = K.tb;
    for (Index a = 0; a < m; ++a) tam[a] = tb[L.o_c0 + a];
#pragma omp parallel for schedule(static) num_threads(n_threads)
    for (std::int64_t k = 0; k < L.n1 + L.n2 + L.n3; ++k) {
      const std::int64_t src = k < L.n1          ? L.o_c1 + k
                               : k < L.n1 + L.n2 ? L.o_c2 + (k - L.n1)
                                                 : L.o_c3 + (k - L.n1 - L.n2);
      const std::int64_t stride = k < L.n1 ? L.n1 : k < L.n1 + L.n2 ? L.n2 : L.n3;
      Count* dst = tam.data() + off1 + k * m;
      for (Index a = 0; a < m; ++a) dst[a] = tb[src + a * stride];
    }
  }
  // #_a(S) for a = 0..m-1 (original features, sorted, distinct, size 1..3).
  const Count* by_action(const std::int64_t* s, int n) const {
    std::int64_t t[4];
    const int k = K.F.reduce(s, n, t);
    const std::int64_t off = k == 0 ? 0 : k == 1 ? off1 : k == 2 ? off2 : off3;
    return tam.data() + off + (k == 0 ? 0 : K.index(t, k) * m);
  }
};

// Quadratic design, the columns u = cc_index(i, j) of Kcc (lower triangle of G only; mirrored afterwards):
// Kcc-Kcc w_ij w_kl #(x_i x_j x_k x_l = 1), Kcc-Kca 2 w_ij #_a(x_i x_j x_k = 1), Kcc-Kaa w_ij #_a(x_i x_j = 1),
// and b_ij = w_ij Σ r x_i x_j (w_ii = 1, w_ij = 2).
void add_kcc_columns(const RewardStatistics& layout, const SubsetCounts& K, Matrix& G, Vector& b, int n_threads) {
  const Index p = layout.n_context_features(), m = layout.n_action_features(), ncc = p * (p + 1) / 2;
  std::vector<std::int64_t> pi(ncc), pj(ncc);
  for (Index i = 0; i < p; ++i)
    for (Index j = i; j < p; ++j) {
      pi[layout.cc_index(i, j)] = i;
      pj[layout.cc_index(i, j)] = j;
    }
  const ActionInnermostCounts tam(K, m, n_threads);
#pragma omp parallel for schedule(dynamic, 16) num_threads(n_threads)
  for (Index u = 0; u < ncc; ++u) {
    const std::int64_t i = pi[u], j = pj[u];
    const double wu = i == j ? 1.0 : 2.0;
    std::int64_t s[4];
    // Kcc-Kcc: w_ij w_kl #(x_i x_j x_k x_l = 1); every set of these rows has the smallest feature i
    for (Index v = u; v < ncc; ++v) {
      const int n = merge_pairs(i, j, pi[v], pj[v], s);
      const double val = wu * (pi[v] == pj[v] ? 1.0 : 2.0) * K.all(s, n);
      G(v, u) += val;  // lower triangle only (column u: contiguous); mirrored below
    }
    for (Index k = 0; k < p; ++k) {  // Kcc-Kca: 2 w_ij #_a(x_i x_j x_k = 1)
      s[0] = i, s[1] = j, s[2] = k;
      const int n = sort_unique(s, 3);
      const Count* cnt = tam.by_action(s, n);    // #_a(x_i x_j x_k = 1) for a = 0..m-1
      double* g = &G(layout.ca_index(k, 0), u);  // rows ca_index(k, a) = ca_index(k, 0) + a
      for (Index a = 0; a < m; ++a) g[a] += 2.0 * wu * cnt[a];
    }
    s[0] = i, s[1] = j;
    const int n = sort_unique(s, 2);
    const Count* cnt = tam.by_action(s, n);
    double bu = 0.0;
    for (Index a = 0; a < m; ++a) {  // Kcc-Kaa: w_ij #_a(x_i x_j = 1)
      const double val = wu * cnt[a];
      const Index col = layout.aa_index(a, a);
      G(col, u) += val;
      bu += K.reward_sum(a, s, n);
    }
    b[u] += wu * bu;  // b_ij = w_ij Σ r x_i x_j
  }
}

// The rows ca_index(i, a) of the context-action block (quadratic Kca: z = 2ψc_i; bilinear B: z = ψc_i, i.e.
// w = 2 or 1), block-diagonal across actions: w² #_a(x_i x_k = 1), b = w Σ_a r x_i; for the quadratic design
// also Kca-Kaa 2 #_a(x_i = 1) (both triangles).
void add_context_action_rows(const RewardStatistics& layout, const SubsetCounts& K, bool quad, Matrix& G, Vector& b,
                             int n_threads) {
  const Index p = layout.n_context_features(), m = layout.n_action_features();
  const double w = quad ? 2.0 : 1.0;
#pragma omp parallel for schedule(static) num_threads(n_threads)
  for (Index i = 0; i < p; ++i) {
    std::int64_t s[4];
    for (Index a = 0; a < m; ++a) {
      const Index row = layout.ca_index(i, a);
      for (Index k = 0; k < p; ++k) {  // Kca-Kca (B-B), block-diagonal across actions: w² #_a(x_i x_k = 1)
        s[0] = i, s[1] = k;
        const int n = sort_unique(s, 2);
        G(row, layout.ca_index(k, a)) += w * w * K.of_action(a, s, n);
      }
      s[0] = i;
      if (quad) {
        const double val = 2.0 * K.of_action(a, s, 1);  // Kca-Kaa: 2 #_a(x_i = 1)
        G(row, layout.aa_index(a, a)) += val;
        G(layout.aa_index(a, a), row) += val;
      }
      b[row] += w * K.reward_sum(a, s, 1);
    }
  }
}

// Quadratic design, Kaa-Kaa: N_a on the diagonal; b_aa = Σ_a r.
void add_action_diagonal(const RewardStatistics& layout, const SubsetCounts& K, Matrix& G, Vector& b) {
  for (Index a = 0; a < layout.n_action_features(); ++a) {
    G(layout.aa_index(a, a), layout.aa_index(a, a)) += K.of_action(a, nullptr, 0);
    b[layout.aa_index(a, a)] += K.reward_sum(a, nullptr, 0);
  }
}

// Σψc += #(x_i = 1), Σψcψcᵀ += #(x_i x_j = 1) (x_i² = x_i).
void add_context_moments(const SubsetCounts& K, Index p, Vector& c_sum, Matrix& c_gram) {
  std::int64_t s[2];
  for (Index i = 0; i < p; ++i) {
    s[0] = i;
    const double ni = K.all(s, 1);
    c_sum[i] += ni;
    c_gram(i, i) += ni;
    for (Index j = i + 1; j < p; ++j) {
      s[1] = j;
      const double nij = K.all(s, 2);
      c_gram(i, j) += nij;
      c_gram(j, i) += nij;
    }
  }
}

}  // namespace

// Counts of binary one-hot batches not yet added into G (see the header): the numbering they were counted
// with, their summed subset counts and their reward sums, continued in event order.
struct RewardStatistics::PendingCounts {
  std::vector<std::int64_t> numbering;  // FeatureNumbering::g
  Index n_counted;                      // FeatureNumbering::n
  std::vector<Count> tables;
  RewardSums sums;
  std::int64_t n_events = 0;
  int n_threads = 1;
};

void RewardStatistics::accumulate_binary_one_hot(const ContextBatch& C, const ActionBatch& A, const double* r,
                                                 int n_threads) {
  const Index N = C.rows(), p = p_, m = m_;
  if (N > kMaxCountedEvents) {  // beyond the range of the counts (more than 4·10⁹ events in one batch)
    settle();
    accumulate_generic(C, A, r, n_threads);
    return;
  }
  const bool quad = design_ == RewardDesign::Quadratic;
  const int TA = thread_count(n_threads);
  const Binomials bin(p);
  const FeatureNumbering F(C, TA);
  // The pending counts of earlier batches continue when this batch is counted alike and the counts stay in
  // range; otherwise they are added into G first.
  if (pending_ && (pending_->numbering != F.g || pending_->n_events > kMaxCountedEvents - N)) settle();
  if (pending_ && pending_.use_count() > 1)  // shared with a copy, which keeps the original
    pending_ = std::make_shared<PendingCounts>(*pending_);
  const SubsetTables L(F.n, m, quad, bin);
  int T = static_cast<int>(std::min<Index>(TA, std::max<Index>(1, N / 256)));
  // Allocated here, outside the parallel region, so that std::bad_alloc reaches the caller (before the
  // pending counts are touched).
  std::vector<std::vector<Count>> tab(T);
  for (int t = 1; t < T; ++t) tab[t].assign(L.total, 0);
  if (!pending_)
    pending_ = std::make_shared<PendingCounts>(
        PendingCounts{F.g, F.n, std::vector<Count>(L.total, 0), RewardSums(L, quad, m), 0, TA});
  tab[0].swap(pending_->tables);  // thread 0 counts on top of the pending counts
#pragma omp parallel num_threads(T)
  {
    const int t = this_thread();
    SubsetCounter counter(C, A, F, L, bin, quad, tab[t].data());
    constexpr Index kChunk = 16384;
    Index lo_t, hi_t;
    thread_range(N, t, lo_t, hi_t);
    for (Index c0 = lo_t; c0 < hi_t; c0 += kChunk) counter.add_chunk(c0, std::min(hi_t, c0 + kChunk));
  }
  merge_thread_tables(tab, L.total);
  tab[0].swap(pending_->tables);
  pending_->sums.add(C, A, r, F, bin, quad, sum_r2_, sum_r_);
  pending_->n_events += N;
  pending_->n_threads = TA;
  n_ += N;
}

void RewardStatistics::settle() const {
  if (!pending_) return;
  const std::shared_ptr<PendingCounts> pc = std::move(pending_);
  pending_.reset();
  const bool quad = design_ == RewardDesign::Quadratic;
  const Binomials bin(p_);
  const FeatureNumbering F(pc->numbering, pc->n_counted);
  const SubsetTables L(F.n, m_, quad, bin);
  const SubsetCounts K(F, L, pc->tables.data(), pc->sums, bin, pc->n_events, m_);
  const int TA = pc->n_threads;
  if (quad) {
    add_kcc_columns(*this, K, G_, b_, TA);
    // G_ was symmetric before these counts, so mirroring the updated lower part of the Kcc columns gives
    // the upper part exactly what adding the same values there would have given.
    mirror_lower_columns(G_, p_ * (p_ + 1) / 2, TA);
  }
  add_context_action_rows(*this, K, quad, G_, b_, TA);
  if (quad) add_action_diagonal(*this, K, G_, b_);
  add_context_moments(K, p_, c_sum_, c_gram_);
}

void RewardStatistics::merge(const RewardStatistics& o) {
  require(o.design_ == design_, "other must use the same design ('", to_string(design_), "'), got '",
          to_string(o.design_), "'");
  require(o.p_ == p_ && o.m_ == m_ && o.one_hot_ == one_hot_, "other must have the same dimensions (p' = ", p_,
          ", m' = ", m_, ", one-hot = ", one_hot_, "), got (", o.p_, ", ", o.m_, ", ", o.one_hot_, ")");
  settle();
  o.settle();
  G_ += o.G_;
  b_ += o.b_;
  sum_r2_ += o.sum_r2_;
  sum_r_ += o.sum_r_;
  c_sum_ += o.c_sum_;
  c_gram_ += o.c_gram_;
  n_ += o.n_;
}

RewardStatistics RewardStatistics::bilinear_part() const {
  require(design_ == RewardDesign::Quadratic && one_hot_,
          "bilinear_part needs quadratic statistics with one-hot actions, got design '", to_string(design_),
          "' with one-hot = ", one_hot_);
  settle();
  RewardStatistics out(RewardDesign::Bilinear, p_, m_, true);
  const Index o = ca_offset(), nq = p_ * m_;  // bilinear θ index i·m + k = quadratic ca_index(i, k) − o
#pragma omp parallel for schedule(static) if (nq > 2048)
  for (Index j = 0; j < nq; ++j) out.G_.col(j) = 0.25 * G_.col(o + j).segment(o, nq);  // z_B = z_ca / 2
  out.b_ = 0.5 * b_.segment(o, nq);
  out.sum_r2_ = sum_r2_;
  out.sum_r_ = sum_r_;
  out.c_sum_ = c_sum_;
  out.c_gram_ = c_gram_;
  out.n_ = n_;
  return out;
}

Index RewardStatistics::constant_feature() const {
  if (n_ == 0) return -1;
  settle();
  const double n = static_cast<double>(n_), tol = 1e-12 * n;
  for (Index i = 0; i < p_; ++i)
    if (std::abs(c_sum_[i] - n) <= tol && std::abs(c_gram_(i, i) - n) <= tol) return i;
  return -1;
}

double RewardStatistics::loss(const Vector& theta) const {
  require(theta.size() == q_, "theta must have ", q_, " entries, got ", theta.size());
  require(n_ > 0, "the statistics are empty (no events accumulated)");
  settle();
  const double quad = theta.dot(G_.selfadjointView<Eigen::Lower>() * theta);
  return std::max(0.0, quad - 2.0 * b_.dot(theta) + sum_r2_) / (2.0 * static_cast<double>(n_));
}

// ---- serialisation -----------------------------------------------------------------------------------
namespace {
constexpr char kMagic[8] = {'L', 'G', 'A', 'R', 'S', 'T', 'A', 'T'};
constexpr std::uint32_t kVersion = 1;
}  // namespace

std::string RewardStatistics::to_bytes() const {
  settle();
  ByteWriter w;
  w.reserve(64 + sizeof(double) * (q_ * (q_ + 1) / 2 + q_ + p_ * (p_ + 3) / 2 + 4));
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint32_t>(design_));
  w.put(static_cast<std::int64_t>(p_));
  w.put(static_cast<std::int64_t>(m_));
  w.put(static_cast<std::uint32_t>(one_hot_ ? 1 : 0));
  w.put(static_cast<std::int64_t>(n_));
  w.put(sum_r2_);
  w.put(sum_r_);
  w.put_raw_doubles(b_.data(), q_);
  for (Index j = 0; j < q_; ++j) w.put_raw_doubles(G_.col(j).data(), j + 1);  // upper triangle, column by column
  w.put_raw_doubles(c_sum_.data(), p_);
  for (Index j = 0; j < p_; ++j) w.put_raw_doubles(c_gram_.col(j).data(), j + 1);
  w.put(fnv1a64(w.str().data(), w.str().size()));
  return w.take();
}

RewardStatistics RewardStatistics::from_bytes(const std::string& bytes) {
  const char* head = "RewardStatistics.from_bytes: ";
  require(bytes.size() >= 8 && std::memcmp(bytes.data(), kMagic, 8) == 0, head,
          "not a RewardStatistics buffer (bad magic, ", bytes.size(), " bytes)");
  ByteReader r(bytes, "RewardStatistics.from_bytes");
  r.skip(sizeof kMagic, "the magic");
  const auto version = r.get<std::uint32_t>("the version");
  require(version == kVersion, head, "unsupported version ", version, " (this build reads version ", kVersion, ")");
  const auto design = r.get<std::uint32_t>("the design");
  require(design <= 1, head, "corrupt buffer: design code ", design);
  const auto p = r.get<std::int64_t>("n_context_features");
  const auto m = r.get<std::int64_t>("n_action_features");
  const auto one_hot = r.get<std::uint32_t>("one_hot_actions");
  const auto n = r.get<std::int64_t>("n_events");
  require(p >= 1 && p <= 1000000 && m >= 1 && m <= 1000000 && one_hot <= 1 && n >= 0, head,
          "corrupt buffer: dimensions p' = ", p, ", m' = ", m, ", one-hot = ", one_hot, ", N = ", n);
  // The declared dimensions must match the buffer's length before anything of their size is allocated.
  const double qd =
      parameter_count(static_cast<RewardDesign>(design), static_cast<double>(p), static_cast<double>(m), one_hot == 1);
  const double expected_d =
      static_cast<double>(r.position()) + 16 + 8 * (qd + qd * (qd + 1) / 2 + p + p * (p + 1) / 2.0) + 8;
  require(static_cast<double>(bytes.size()) == expected_d, head, "buffer truncated or corrupt: ", bytes.size(),
          " bytes, but p' = ", p, ", m' = ", m, " declare ", expected_d, " bytes");
  RewardStatistics s(static_cast<RewardDesign>(design), p, m, one_hot == 1);
  const std::size_t q = static_cast<std::size_t>(s.q_);
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  require(stored == fnv1a64(bytes.data(), bytes.size() - 8), head, "checksum mismatch (corrupt buffer)");
  s.n_ = n;
  s.sum_r2_ = r.get<double>("sum of squared rewards");
  s.sum_r_ = r.get<double>("sum of rewards");
  r.get_raw_doubles(s.b_.data(), q, "b");
  for (Index j = 0; j < s.q_; ++j) r.get_raw_doubles(s.G_.col(j).data(), j + 1, "G");
  for (Index j = 0; j < s.q_; ++j)
    for (Index i = j + 1; i < s.q_; ++i) s.G_(i, j) = s.G_(j, i);
  r.get_raw_doubles(s.c_sum_.data(), p, "the context sum");
  for (Index j = 0; j < p; ++j) r.get_raw_doubles(s.c_gram_.col(j).data(), j + 1, "the context Gram matrix");
  for (Index j = 0; j < p; ++j)
    for (Index i = j + 1; i < p; ++i) s.c_gram_(i, j) = s.c_gram_(j, i);
  return s;
}

}  // namespace lga

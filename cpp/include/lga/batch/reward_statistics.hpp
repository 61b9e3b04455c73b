// Sufficient statistics of the reward regressions of batch LGA (paper Sec. III, docs/design/lga_batch.md §4-5).
//
// The reward model is linear in a parameter vector θ: r ≈ z·θ. Two designs:
//  * Quadratic r = φᵀKφ, φ = [ψc; ψa]: θ = the upper triangle of K, z_ij = φiφj (i = j) or 2φiφj (i < j).
//    Layout of θ (and of z, b, G): [Kcc upper triangle, row-major (i ≤ j)] [Kca row-major (i, k)]
//    [Kaa: with one-hot actions only the diagonal (the off-diagonal z are identically 0 and are dropped),
//    otherwise the upper triangle, row-major].
//  * Bilinear r = ψcᵀBψa: θ = vec(B) row-major (i, k), z = vec(ψcψaᵀ).
// Statistics: G = ZᵀZ (q×q, stored full and symmetric), b = Zᵀr, Σr², Σr, N, and the context moments
// Σψc, Σψcψcᵀ (for the constant-feature detection and the whitening of solver="paper"). All float64.
// Statistics of shards add up: merge(other) equals the statistics of the concatenated data.
//
// Accumulation of one-hot actions with binary contexts (dense 0/1 or CSR without values) takes a fast
// path: per event, counts of the subsets of its active features of size ≤ 4 (action independent) and
// ≤ 3 (per action) are accumulated (x_i² = x_i makes every entry of G such a count), then G is
// assembled from them. The counts are 32-bit integers (OpenMP over the events, one table per thread,
// summed exactly); features active in every event of the batch (the constant feature) are left out of
// the subsets, whose counts they do not change. The reward sums (b, Σr², Σr) run over the events in their
// order, per action: the statistics are the same on any number of threads. The assembly (adding the
// counts into G, b and the context moments: ≈ 0.4 s for a day of R6B) happens once, when the statistics
// are first read after accumulating: consecutive binary batches with the same features active in every
// event add to the same pending counts and continue the same reward sums, so accumulating a log batch by
// batch gives the statistics of one accumulate over the whole log, bit for bit, at the cost of one.
// One-hot actions with dense (non-binary, mostly non-zero) contexts — e.g. the PCA-reduced contexts of
// the PCA&QR baseline — take a second fast path: the events are grouped by action, and for each action
// the non-zero part of z, w = [upper-tri(ψcψcᵀ)·w_ij; 2ψc; 1] (quadratic) or w = ψc (bilinear), is
// stacked in chunks W so that Σ wwᵀ = WWᵀ is one matrix product (BLAS-3 speed instead of scattered
// rank-1 updates); the per-action blocks are then scattered into G.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "lga/batch/reward_features.hpp"
#include "lga/exclusive_use.hpp"
#include "lga/types.hpp"

namespace lga {

enum class RewardDesign { Quadratic = 0, Bilinear = 1 };

// "quadratic" / "bilinear" -> RewardDesign (std::invalid_argument naming `design` otherwise).
RewardDesign parse_reward_design(const std::string& name);
std::string to_string(RewardDesign d);

class RewardStatistics {
 public:
  // p' = n_context_features, m' = n_action_features (= number of actions when one_hot_actions).
  RewardStatistics(RewardDesign design, Index n_context_features, Index n_action_features, bool one_hot_actions);

  // Adds a batch. contexts.cols() must be p', actions must match (one-hot with m' actions or dense m').
  // n_threads ≤ 0: OpenMP default.
  void accumulate(const ContextBatch& contexts, const ActionBatch& actions, const double* rewards, Index n_rewards,
                  int n_threads = 0);
  // this += other (same design and dimensions, else std::invalid_argument).
  void merge(const RewardStatistics& other);

  // The statistics of the bilinear design r = ψcᵀBψa on the same events, read off quadratic statistics
  // with one-hot actions (std::invalid_argument otherwise): with ψa = e_a the bilinear z = ψc ⊗ e_a is
  // the quadratic Kca part of z divided by 2, so G_B = G[ca, ca]/4 and b_B = b[ca]/2 (the Kca-Kca block
  // is already block-diagonal across actions). Powers of two: bit-identical to accumulating the bilinear
  // design on binary contexts (whose counts are exact), equal to rounding otherwise.
  RewardStatistics bilinear_part() const;

  // Versioned binary form: magic, version, design, dimensions, payload (G packed upper), FNV-1a checksum.
  std::string to_bytes() const;
  // Inverse of to_bytes; a truncated or corrupt buffer throws std::invalid_argument.
  static RewardStatistics from_bytes(const std::string& bytes);

  RewardDesign design() const noexcept { return design_; }
  Index n_context_features() const noexcept { return p_; }
  Index n_action_features() const noexcept { return m_; }
  bool one_hot_actions() const noexcept { return one_hot_; }
  Index n_parameters() const noexcept { return q_; }
  std::int64_t n_events() const noexcept { return n_; }
  // Adds the pending counts of binary one-hot batches into G, b and the context moments (see the file
  // comment); the accessors below and every reader of the statistics call it first.
  void settle() const;
  // The accessors of G, b and the context moments add pending counts first (see the file comment).
  const Matrix& gram() const {  // G = ZᵀZ
    settle();
    return G_;
  }
  const Vector& moment() const {  // b = Zᵀr
    settle();
    return b_;
  }
  double sum_squared_rewards() const noexcept { return sum_r2_; }
  double sum_rewards() const noexcept { return sum_r_; }
  const Vector& context_sum() const {  // Σψc
    settle();
    return c_sum_;
  }
  const Matrix& context_gram() const {  // Σψcψcᵀ
    settle();
    return c_gram_;
  }

  // Smallest index of a context feature equal to 1 in every event so far, -1 if none.
  Index constant_feature() const;
  // Mean squared error part of the objective: (θᵀGθ − 2bᵀθ + Σr²)/(2N) (= (1/2N)‖Zθ − r‖²).
  double loss(const Vector& theta) const;

  // Layout of θ (see the file comment).
  Index cc_index(Index i, Index j) const;  // quadratic, i ≤ j < p'
  Index ca_index(Index i, Index k) const;  // quadratic: Kca(i,k); bilinear: B(i,k)
  Index aa_index(Index k, Index l) const;  // quadratic, k ≤ l (one-hot: k == l only)
  Index ca_offset() const noexcept { return design_ == RewardDesign::Quadratic ? p_ * (p_ + 1) / 2 : 0; }
  Index aa_offset() const noexcept { return ca_offset() + p_ * m_; }

  // Busy flag of the one-caller-at-a-time contract of the bindings (lga/exclusive_use.hpp).
  const ExclusiveUse& exclusive_use() const noexcept { return in_use_; }

 private:
  ExclusiveUse in_use_;
  void accumulate_generic(const ContextBatch& c, const ActionBatch& a, const double* r, int n_threads);
  void accumulate_binary_one_hot(const ContextBatch& c, const ActionBatch& a, const double* r, int n_threads);
  void accumulate_dense_one_hot(const ContextBatch& c, const ActionBatch& a, const double* r, int n_threads);

  // Counts of binary one-hot batches not yet added into G, b and the context moments (defined in the
  // .cpp). Copies share it until one of them accumulates (which settles its own first) or settles.
  struct PendingCounts;

  RewardDesign design_;
  Index p_, m_;
  bool one_hot_;
  Index q_;
  std::int64_t n_ = 0;
  // Assembled lazily from pending_ by the const accessors (settle), hence mutable.
  mutable Matrix G_;
  mutable Vector b_;
  double sum_r2_ = 0.0, sum_r_ = 0.0;
  mutable Vector c_sum_;
  mutable Matrix c_gram_;
  mutable std::shared_ptr<PendingCounts> pending_;
};

}  // namespace lga

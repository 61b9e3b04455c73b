// The greedy recommendation policy of the news experiment (paper Sec. IV; docs/design/lga_batch.md §5):
//   π(c_t) = argmax_{a ∈ A(t)} score(c_t, a),
// batched over visits. A(t) (the pool of visit t) is row t of a CSR matrix of article indices
// (indptr of length N+1, indices into the columns of the score matrix). Ties go to the lowest
// article index, whatever the order of the pool row, so the policy is deterministic.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>

#include "lga/types.hpp"

namespace lga {

// scores: N×m (row t = the model's score of every article for visit t; NaN is an error).
// pool_indptr: N+1 non-decreasing offsets starting at 0; pool_indices: article indices in [0, m).
// Returns the chosen article index per visit. Throws std::invalid_argument for shape mismatch,
// an empty pool or a non-finite score in a pool, std::out_of_range for an article index outside
// [0, m).
IndexVector recommend(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& pool_indptr,
                      const Eigen::Ref<const IndexVector>& pool_indices);

// The same as a boolean match against the displayed articles: out[t] = (π(c_t) == displayed[t]).
// Used by the replay (nCTR) evaluation; validates as above and that displayed[t] is in pool t.
Eigen::Matrix<bool, Eigen::Dynamic, 1> recommend_matches(const Eigen::Ref<const RowMatrix>& scores,
                                                         const Eigen::Ref<const IndexVector>& pool_indptr,
                                                         const Eigen::Ref<const IndexVector>& pool_indices,
                                                         const Eigen::Ref<const IndexVector>& displayed);

// The greedy policy of a model whose score is affine in the context features (every model of the
// news experiment with one-hot actions: LGA r̂_n, LGA without ê_a, BLR-SVD, PCA&QR, PCA&BLR,
// popularity): score(c_t, a) = ψc(t)ᵀ W[:, a] + bias[a], computed only for what the policy needs
// (no N×m score matrix). ψc(t) is row t of a CSR matrix (indptr N+1, column indices in
// [0, p), values `data` of the same length as indices, or empty for a binary matrix of ones).
// W: p×m, bias: m. Returns π(c_t) per visit, ties to the lowest article index. Validation as in
// recommend(); additionally std::out_of_range for a context column outside [0, p) and
// std::invalid_argument for non-finite W, bias or data.
IndexVector recommend_linear(const Eigen::Ref<const IndexVector>& context_indptr,
                             const Eigen::Ref<const IndexVector>& context_indices,
                             const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& W,
                             const Eigen::Ref<const Vector>& bias, const Eigen::Ref<const IndexVector>& pool_indptr,
                             const Eigen::Ref<const IndexVector>& pool_indices);

// Choices of several policies, one row per visit (int32 article indices: N·P entries can be many).
using ChoiceMatrix = Eigen::Matrix<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A read-only view of an index array held as int64 or as int32 (SciPy's CSR index arrays and the pools
// of a click log are int32), so that a VisitPlan reads it where it lies: a widened copy of a day's
// pools and context indices is 0.56 GB of fresh memory. The viewed memory must outlive the view.
class IndexSpan {
 public:
  IndexSpan(const IndexVector& v) noexcept : p64_(v.data()), n_(v.size()) {}                    // NOLINT
  IndexSpan(const Eigen::Ref<const IndexVector>& v) noexcept : p64_(v.data()), n_(v.size()) {}  // NOLINT
  IndexSpan(const Eigen::Map<const IndexVector>& v) noexcept : p64_(v.data()), n_(v.size()) {}  // NOLINT
  IndexSpan(const std::int64_t* data, Index size) noexcept : p64_(data), n_(size) {}
  IndexSpan(const std::int32_t* data, Index size) noexcept : p32_(data), n_(size) {}
  Index size() const noexcept { return n_; }
  Index operator()(Index k) const noexcept { return p32_ != nullptr ? Index{p32_[k]} : Index{p64_[k]}; }

 private:
  const std::int64_t* p64_ = nullptr;
  const std::int32_t* p32_ = nullptr;
  Index n_ = 0;
};

namespace detail {
struct PlanData;
}

// The preparation shared by the batched evaluations of policies on the same visits
// (recommend_linear_many, recommend_low_rank_many): the contexts ψc(t) and pools A(t) validated (as in
// recommend_linear, for n_features context columns and n_articles articles), the distinct pools, the
// visits sorted by (context row, pool) with the reuse of repeated (context, pool) visits and the shared
// prefixes of consecutive contexts, and the balanced shards of n_threads threads (≤ 0: OpenMP default).
// deduplicate = false: every visit on its own (the same results). Holds no reference to its inputs.
class VisitPlan {
 public:
  VisitPlan(IndexSpan context_indptr, IndexSpan context_indices, const Eigen::Ref<const Vector>& context_data,
            IndexSpan pool_indptr, IndexSpan pool_indices, Index n_features, Index n_articles, int n_threads = 0,
            bool deduplicate = true);
  Index n_visits() const;
  Index n_features() const;
  Index n_articles() const;
  // The distinct pools (rows of pool_indices equal entry by entry) and their total length.
  Index n_pools() const;
  Index n_pool_entries() const;
  const detail::PlanData& data() const { return *data_; }

 private:
  std::shared_ptr<const detail::PlanData> data_;
};

// P affine policies on the same visits in one pass: out(t, k) = π_k(c_t) (int32) = argmax_{a ∈ A(t)}
// ψc(t)ᵀ W_k[:, a] + bias_k[a], with W_k = rows [k·p, (k+1)·p) of W_stacked ((P·p)×m) and bias_k = row k
// of biases (P×m). Exactly recommend_linear per policy (the same additions in the same order, the same
// tie rule), but the work is shared:
//  * the visits are sorted by (context row, pool); a visit whose context and pool equal the previous
//    one's reuses its choices (anonymous R6B visits share one context and ~24 pools exist per day);
//  * the score vectors are accumulated along the prefix tree of the sorted context rows:
//    s(j1..jd) = s(j1..jd-1) + x_d W[jd, :], starting from bias, so a prefix shared by consecutive
//    visits is added once (the order of the additions is the row's stored order, as in recommend_linear);
//  * policies are processed in blocks that keep their W in cache; visits in n_threads contiguous
//    shards of the sorted order (n_threads ≤ 0: OpenMP default). Results do not depend on n_threads.
// deduplicate = false disables the reuse of equal (context, pool) visits and the prefix sharing (every
// visit accumulated from bias; for tests and measurements: the results are the same).
// Validation as recommend_linear (shapes, finite W/biases/data, index ranges, non-empty pools).
ChoiceMatrix recommend_linear_many(
    const Eigen::Ref<const IndexVector>& context_indptr, const Eigen::Ref<const IndexVector>& context_indices,
    const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& W_stacked,
    const Eigen::Ref<const RowMatrix>& biases, const Eigen::Ref<const IndexVector>& pool_indptr,
    const Eigen::Ref<const IndexVector>& pool_indices, int n_threads = 0, bool deduplicate = true);

// The same on the visits of a plan: W_stacked (P·plan.n_features() × plan.n_articles()), biases
// (P × plan.n_articles()). Equal to the call above on the plan's inputs.
ChoiceMatrix recommend_linear_many(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& W_stacked,
                                   const Eigen::Ref<const RowMatrix>& biases);

// The same, written into columns of a choice matrix shared with other passes: out(t, columns[k]) =
// π_k(c_t) (out: plan.n_visits() rows; columns: P distinct column indices of out). Other columns are
// not touched. std::invalid_argument for a wrong shape, std::out_of_range for a column outside out.
void recommend_linear_many_into(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& W_stacked,
                                const Eigen::Ref<const RowMatrix>& biases, Eigen::Ref<ChoiceMatrix> out,
                                const Eigen::Ref<const IndexVector>& columns);

namespace detail {
// Validation of `columns` (P entries, distinct, in [0, out.cols())) and of out's rows (n).
void check_choice_columns(Index n, Index P, const Eigen::Ref<ChoiceMatrix>& out,
                          const Eigen::Ref<const IndexVector>& columns);
}  // namespace detail

}  // namespace lga

// The greedy policies of a nested low-rank family on the same visits (paper Sec. IV): the truncations
// of one factored score, as LGA r̂_n (with or without the action cost ê_a) and BLR-SVD are for
// n = 0..N (python/lga_cpp/recommend/methods.py):
//   score_j(c_t, a) = bias_j[a] + Σ_{k < r_j} (U[:, k]ᵀ ψc(t)) · V[k, a],
// i.e. W_j = U[:, :r_j] V[:r_j, :] (U: p×R, V: R×m with the singular values and constant factors folded
// in). One projection u(t) = Uᵀψc(t) (nnz(ψc(t))·R multiply-adds) and one running sum over k per pool
// article, s_k(a) = s_{k−1}(a) + u_k(t) V[k, a] (|A(t)|·R), score every truncation of the family.
#pragma once

#include <Eigen/Core>

#include "lga/recommend/greedy_policy.hpp"
#include "lga/types.hpp"

namespace lga {

// out(t, j) = argmax_{a ∈ A(t)} score_j(c_t, a) (int32 article indices), ties to the lowest article index.
// Contexts ψc(t) and pools A(t) as for recommend_linear_many (CSR; context_data empty: binary). U: p×R,
// V: R×m, biases: J×m (row j the bias of policy j), ranks: J entries in [0, R] (r_j, the components
// policy j uses). The scores equal ψc(t)ᵀ W_j[:, a] + bias_j[a] of recommend_linear_many with
// W_j = U[:, :r_j] V[:r_j, :] up to rounding: u(t) = Σ x U[j, :] over the row's entries in their
// stored order, then the running sum over k in increasing k, then + bias_j[a]. Articles whose V column
// and bias are equal get equal scores (the same operations in the same order), hence the same tie rule.
// The visits are ordered and deduplicated as in recommend_linear_many: a visit with the context and
// pool of the previous one (sorted by (context, pool)) reuses its choices, and consecutive contexts
// share the partial sums of u over their common prefix of features (deduplicate = false: every visit
// on its own; the same results). n_threads ≤ 0: OpenMP default; the results do not depend on it.
// Each distinct pool's V columns and biases are gathered once, padded to a multiple of 4 articles:
// (R + J)·(n_pool_entries + 3·n_pools) doubles (VisitPlan), small when few distinct pools repeat.
// Throws std::invalid_argument for inconsistent shapes, non-finite U, V, biases or context_data, a
// rank outside [0, R] or an empty pool; std::out_of_range for a feature or article index out of range.
ChoiceMatrix recommend_low_rank_many(const Eigen::Ref<const IndexVector>& context_indptr,
                                     const Eigen::Ref<const IndexVector>& context_indices,
                                     const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& U,
                                     const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                     const Eigen::Ref<const IndexVector>& ranks,
                                     const Eigen::Ref<const IndexVector>& pool_indptr,
                                     const Eigen::Ref<const IndexVector>& pool_indices, int n_threads = 0,
                                     bool deduplicate = true);

// The same on the visits of a plan (U: plan.n_features() rows; V, biases: plan.n_articles() columns).
ChoiceMatrix recommend_low_rank_many(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& U,
                                     const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                     const Eigen::Ref<const IndexVector>& ranks);

// The same, written into columns of a choice matrix shared with other passes (as
// recommend_linear_many_into): out(t, columns[j]) = π_j(c_t); other columns are not touched.
void recommend_low_rank_many_into(const VisitPlan& plan, const Eigen::Ref<const RowMatrix>& U,
                                  const Eigen::Ref<const RowMatrix>& V, const Eigen::Ref<const RowMatrix>& biases,
                                  const Eigen::Ref<const IndexVector>& ranks, Eigen::Ref<ChoiceMatrix> out,
                                  const Eigen::Ref<const IndexVector>& columns);

}  // namespace lga

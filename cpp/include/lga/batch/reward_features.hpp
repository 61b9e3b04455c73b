// Reward features of batch LGA (paper Sec. III): the context features ψc (N×p') and the action
// features ψa (N×m') of a batch of logged events, as non-owning, validated views.
//
// Contexts: dense row-major N×p', or sparse CSR (indptr, indices, optional data) -- the
// active-feature index lists of click logs. Without data (or with data all ones) the batch is
// binary, which RewardStatistics exploits (x_i² = x_i). Actions: one-hot indices in [0, m) or
// dense row-major N×m'. The views do not copy: the memory must outlive the batch.
#pragma once

#include <cstdint>
#include <string>

#include "lga/types.hpp"

namespace lga {

// A batch of context feature vectors ψc. Rows are read through nonzeros(), which yields the
// non-zero entries of one row in increasing column order for both storages.
class ContextBatch {
 public:
  // Dense row-major N×p view. Validates: N ≥ 1, p ≥ 1, all finite (the message names `name`).
  static ContextBatch dense(const double* data, Index n_rows, Index n_cols, const std::string& name = "contexts");
  // CSR view: indptr has N+1 entries (indptr[0] = 0, non-decreasing, indptr[N] = nnz), indices
  // strictly increasing within a row and in [0, n_cols), data (nullptr = all ones) finite.
  static ContextBatch csr(const std::int64_t* indptr, Index n_rows, const std::int64_t* indices, const double* data,
                          Index nnz, Index n_cols, const std::string& name = "contexts");

  Index rows() const noexcept { return n_rows_; }
  Index cols() const noexcept { return n_cols_; }
  bool is_sparse() const noexcept { return indptr_ != nullptr; }
  // True when every stored value is 0 or 1 (CSR without data is binary).
  bool is_binary() const noexcept { return binary_; }

  // Non-zero entries of row r: writes column indices into idx and values into val (both of
  // capacity ≥ cols()); returns their number. Columns come in increasing order.
  Index nonzeros(Index r, std::int64_t* idx, double* val) const;
  // Stored entries: indptr[N] for CSR, N·p for dense storage (a measure of density, zeros included).
  Index stored_entries() const noexcept { return indptr_ ? static_cast<Index>(indptr_[n_rows_]) : n_rows_ * n_cols_; }
  // Row r as a dense vector of length cols().
  Vector dense_row(Index r) const;

 private:
  ContextBatch() = default;
  const double* dense_ = nullptr;
  const std::int64_t* indptr_ = nullptr;
  const std::int64_t* indices_ = nullptr;
  const double* data_ = nullptr;
  Index n_rows_ = 0, n_cols_ = 0;
  bool binary_ = false;
};

// A batch of action feature vectors ψa: one-hot indices (ψa = e_a, m' = n_actions) or dense rows.
class ActionBatch {
 public:
  // One-hot: indices in [0, n_actions) (std::out_of_range naming `name`, position and value).
  static ActionBatch one_hot(const std::int64_t* indices, Index n_rows, Index n_actions,
                             const std::string& name = "actions");
  // Dense row-major N×m' view, all finite.
  static ActionBatch dense(const double* data, Index n_rows, Index n_cols, const std::string& name = "actions");

  Index rows() const noexcept { return n_rows_; }
  Index dim() const noexcept { return dim_; }  // m'
  bool is_one_hot() const noexcept { return indices_ != nullptr; }
  std::int64_t index(Index r) const noexcept { return indices_[r]; }       // one-hot only
  const double* row(Index r) const noexcept { return dense_ + r * dim_; }  // dense only
  // Non-zero entries of row r (see ContextBatch::nonzeros).
  Index nonzeros(Index r, std::int64_t* idx, double* val) const;
  Vector dense_row(Index r) const;

 private:
  ActionBatch() = default;
  const std::int64_t* indices_ = nullptr;
  const double* dense_ = nullptr;
  Index n_rows_ = 0, dim_ = 0;
};

// Rewards r: length N, finite.
void validate_rewards(const double* rewards, Index n, Index expected_rows, const std::string& name = "rewards");

// The events a fitted reward model is applied to: p context feature columns, one action per event, of the
// kind the model was fitted on (one-hot with m actions or m dense feature columns).
void validate_model_inputs(const ContextBatch& contexts, const ActionBatch& actions, Index p, Index m, bool one_hot);

}  // namespace lga

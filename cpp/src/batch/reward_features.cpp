// Reward features of batch LGA: validated, non-owning views of ψc (contexts) and ψa (actions).
#include "lga/batch/reward_features.hpp"

#include <cmath>
#include <stdexcept>

#include "lga/errors.hpp"

namespace lga {

ContextBatch ContextBatch::dense(const double* data, Index n_rows, Index n_cols, const std::string& name) {
  require(n_rows >= 1, name, " must contain at least one row (event), got ", n_rows);
  require(n_cols >= 1, name, " must have at least one feature column, got ", n_cols);
  require(data != nullptr, name, " has no data");
  ContextBatch b;
  b.dense_ = data;
  b.n_rows_ = n_rows;
  b.n_cols_ = n_cols;
  bool binary = true;
  for (Index r = 0; r < n_rows; ++r)
    for (Index c = 0; c < n_cols; ++c) {
      const double v = data[r * n_cols + c];
      if (!std::isfinite(v))
        throw std::invalid_argument(msg(name, " contains a non-finite value (", v, ") at [", r, ", ", c, "]"));
      if (v != 0.0 && v != 1.0) binary = false;
    }
  b.binary_ = binary;
  return b;
}

ContextBatch ContextBatch::csr(const std::int64_t* indptr, Index n_rows, const std::int64_t* indices,
                               const double* data, Index nnz, Index n_cols, const std::string& name) {
  require(n_rows >= 1, name, " must contain at least one row (event), got ", n_rows);
  require(n_cols >= 1, name, " must have at least one feature column, got ", n_cols);
  require(nnz >= 0, name, ".indices must not be negative in length, got ", nnz);
  require(indptr != nullptr, name, ".indptr is missing");
  require(indptr[0] == 0, name, ".indptr[0] must be 0, got ", indptr[0]);
  require(indptr[n_rows] == nnz, name, ".indptr[-1] must equal the number of stored entries (", nnz, "), got ",
          indptr[n_rows]);
  bool binary = true;
  for (Index r = 0; r < n_rows; ++r) {
    const std::int64_t lo = indptr[r], hi = indptr[r + 1];
    require(hi >= lo, name, ".indptr must be non-decreasing, got indptr[", r, "] = ", lo, " > indptr[", r + 1,
            "] = ", hi);
    for (std::int64_t k = lo; k < hi; ++k) {
      const std::int64_t c = indices[k];
      require(c >= 0 && c < n_cols, name, ".indices[", k, "] = ", c, " is out of range [0, ", n_cols, ") in row ", r);
      require(k == lo || c > indices[k - 1], name,
              ".indices must be strictly increasing within a row (sorted, no "
              "duplicates): row ",
              r, " has ", indices[k - 1], " before ", c, " (call sort_indices()/sum_duplicates())");
      if (data) {
        const double v = data[k];
        if (!std::isfinite(v))
          throw std::invalid_argument(msg(name, ".data contains a non-finite value (", v, ") at position ", k));
        if (v != 1.0 && v != 0.0) binary = false;
      }
    }
  }
  ContextBatch b;
  b.indptr_ = indptr;
  b.indices_ = indices;
  b.data_ = data;
  b.n_rows_ = n_rows;
  b.n_cols_ = n_cols;
  b.binary_ = binary;
  return b;
}

namespace {
// The non-zero entries (column, value) of a dense row of n values; returns their number.
inline Index dense_nonzeros(const double* row, Index n, std::int64_t* idx, double* val) {
  Index k = 0;
  for (Index c = 0; c < n; ++c)
    if (row[c] != 0.0) {
      idx[k] = c;
      val[k++] = row[c];
    }
  return k;
}
}  // namespace

Index ContextBatch::nonzeros(Index r, std::int64_t* idx, double* val) const {
  if (!indptr_) return dense_nonzeros(dense_ + r * n_cols_, n_cols_, idx, val);
  Index n = 0;
  for (std::int64_t k = indptr_[r]; k < indptr_[r + 1]; ++k) {
    const double v = data_ ? data_[k] : 1.0;
    if (v == 0.0) continue;  // explicit zeros contribute nothing
    idx[n] = indices_[k];
    val[n++] = v;
  }
  return n;
}

Vector ContextBatch::dense_row(Index r) const {
  Vector x = Vector::Zero(n_cols_);
  if (indptr_) {
    for (std::int64_t k = indptr_[r]; k < indptr_[r + 1]; ++k) x[indices_[k]] = data_ ? data_[k] : 1.0;
  } else {
    for (Index c = 0; c < n_cols_; ++c) x[c] = dense_[r * n_cols_ + c];
  }
  return x;
}

ActionBatch ActionBatch::one_hot(const std::int64_t* indices, Index n_rows, Index n_actions, const std::string& name) {
  require(n_rows >= 1, name, " must contain at least one event, got ", n_rows);
  require(n_actions >= 1, "n_actions must be >= 1, got ", n_actions);
  for (Index r = 0; r < n_rows; ++r)
    if (indices[r] < 0 || indices[r] >= n_actions)
      throw std::out_of_range(msg(name, "[", r, "] = ", indices[r], " is out of range [0, ", n_actions, ")"));
  ActionBatch b;
  b.indices_ = indices;
  b.n_rows_ = n_rows;
  b.dim_ = n_actions;
  return b;
}

ActionBatch ActionBatch::dense(const double* data, Index n_rows, Index n_cols, const std::string& name) {
  require(n_rows >= 1, name, " must contain at least one event, got ", n_rows);
  require(n_cols >= 1, name, " must have at least one feature column, got ", n_cols);
  for (Index r = 0; r < n_rows; ++r)
    for (Index c = 0; c < n_cols; ++c) {
      const double v = data[r * n_cols + c];
      if (!std::isfinite(v))
        throw std::invalid_argument(msg(name, " contains a non-finite value (", v, ") at [", r, ", ", c, "]"));
    }
  ActionBatch b;
  b.dense_ = data;
  b.n_rows_ = n_rows;
  b.dim_ = n_cols;
  return b;
}

Index ActionBatch::nonzeros(Index r, std::int64_t* idx, double* val) const {
  if (indices_) {
    idx[0] = indices_[r];
    val[0] = 1.0;
    return 1;
  }
  return dense_nonzeros(dense_ + r * dim_, dim_, idx, val);
}

Vector ActionBatch::dense_row(Index r) const {
  Vector x = Vector::Zero(dim_);
  if (indices_)
    x[indices_[r]] = 1.0;
  else
    for (Index c = 0; c < dim_; ++c) x[c] = dense_[r * dim_ + c];
  return x;
}

void validate_rewards(const double* rewards, Index n, Index expected_rows, const std::string& name) {
  require(n == expected_rows, name, " must have one entry per event (", expected_rows, "), got ", n);
  for (Index i = 0; i < n; ++i)
    if (!std::isfinite(rewards[i]))
      throw std::invalid_argument(msg(name, " contains a non-finite value (", rewards[i], ") at [", i, "]"));
}

void validate_model_inputs(const ContextBatch& C, const ActionBatch& A, Index p, Index m, bool one_hot) {
  require(C.cols() == p, "contexts must have ", p, " feature columns, got ", C.cols());
  require(A.rows() == C.rows(), "actions must have one entry per event (", C.rows(), "), got ", A.rows());
  require(A.is_one_hot() == one_hot, "actions must be ",
          one_hot ? "integer indices (one-hot)" : "a 2-D array of features", " as in fit");
  require(A.dim() == m, "actions must have ", m, one_hot ? " actions" : " feature columns", ", got ", A.dim());
}

}  // namespace lga

// Conversions of the reward-regression bindings: NumPy / scipy.sparse CSR contexts and one-hot or
// dense actions to lga::ContextBatch / lga::ActionBatch views (the holders keep the arrays alive).
#pragma once

#include <optional>
#include <string>

#include "common.hpp"
#include "lga/batch/reward_features.hpp"

namespace lga_py {

struct ContextHolder {
  DoubleArray dense, data;
  Int64Array indptr, indices;
  std::optional<lga::ContextBatch> batch;
};

// contexts: a 2-D float array (N×p') or a scipy.sparse CSR matrix (anything with indptr, indices, data,
// shape; format must be "csr" if given). Values of a CSR matrix that are all 1 select the binary path.
inline void make_contexts(py::handle obj, ContextHolder& h, const char* name = "contexts") {
  if (py::hasattr(obj, "indptr") && py::hasattr(obj, "indices") && py::hasattr(obj, "shape")) {
    if (py::hasattr(obj, "format")) {
      const std::string fmt = py::str(obj.attr("format"));
      if (fmt != "csr")
        throw std::invalid_argument(lga::msg(name, " must be a dense array or a CSR sparse matrix, got format '", fmt,
                                             "' (convert with .tocsr())"));
    }
    py::tuple shape = obj.attr("shape");
    if (shape.size() != 2)
      throw std::invalid_argument(lga::msg(name, " must be 2-D, got ", shape.size(), " dimension(s)"));
    const auto n_rows = shape[0].cast<lga::Index>(), n_cols = shape[1].cast<lga::Index>();
    h.indptr = Int64Array::ensure(obj.attr("indptr"));
    h.indices = Int64Array::ensure(obj.attr("indices"));
    if (!h.indptr || !h.indices) throw std::invalid_argument(lga::msg(name, ".indptr/.indices must be integer arrays"));
    if (h.indptr.ndim() != 1 || h.indptr.shape(0) != n_rows + 1)
      throw std::invalid_argument(lga::msg(name, ".indptr must have N + 1 = ", n_rows + 1, " entries, got ",
                                           h.indptr.ndim() == 1 ? h.indptr.shape(0) : -1));
    const lga::Index nnz = h.indices.ndim() == 1 ? h.indices.shape(0) : -1;
    if (nnz < 0) throw std::invalid_argument(lga::msg(name, ".indices must be 1-D"));
    const double* data = nullptr;
    if (py::hasattr(obj, "data") && !obj.attr("data").is_none()) {
      h.data = DoubleArray::ensure(obj.attr("data"));
      if (!h.data || h.data.ndim() != 1 || h.data.shape(0) != nnz)
        throw std::invalid_argument(
            lga::msg(name, ".data must be a 1-D numeric array with one value per index (", nnz, ")"));
      data = h.data.data();
    }
    if (n_rows < 1) throw std::invalid_argument(lga::msg(name, " must contain at least one row (event), got 0"));
    h.batch = lga::ContextBatch::csr(h.indptr.data(), n_rows, h.indices.data(), data, nnz, n_cols, name);
    return;
  }
  h.dense = DoubleArray::ensure(obj);
  if (!h.dense) throw std::invalid_argument(lga::msg(name, " must be a numeric array or a CSR sparse matrix"));
  if (h.dense.ndim() != 2)
    throw std::invalid_argument(lga::msg(name, " must be a 2-D array (N x p'), got ", h.dense.ndim(), " dimension(s)"));
  h.batch = lga::ContextBatch::dense(h.dense.data(), h.dense.shape(0), h.dense.shape(1), name);
}

struct ActionHolder {
  Int64Array index;
  DoubleArray dense;
  std::optional<lga::ActionBatch> batch;
};

// actions: a 1-D integer array of one-hot indices in [0, n_actions) or a 2-D float array (N×m').
inline void make_actions(py::handle obj, lga::Index n_actions, ActionHolder& h, const char* name = "actions") {
  py::array arr = py::array::ensure(obj);
  if (!arr) throw std::invalid_argument(lga::msg(name, " must be an array"));
  const char kind = arr.dtype().kind();
  if (kind == 'i' || kind == 'u') {
    if (arr.ndim() != 1)
      throw std::invalid_argument(lga::msg(name, " as integer indices must be 1-D, got ", arr.ndim(), " dimension(s)"));
    h.index = Int64Array::ensure(arr);
    h.batch = lga::ActionBatch::one_hot(h.index.data(), h.index.shape(0), n_actions, name);
    return;
  }
  if (kind != 'f')
    throw std::invalid_argument(
        lga::msg(name, " must be integer indices (one-hot) or a 2-D float array, got dtype kind '", kind, "'"));
  if (arr.ndim() != 2)
    throw std::invalid_argument(lga::msg(name, " as features must be a 2-D float array (N x m'), got ", arr.ndim(),
                                         " dimension(s); pass integer indices for one-hot actions"));
  h.dense = DoubleArray::ensure(arr);
  h.batch = lga::ActionBatch::dense(h.dense.data(), h.dense.shape(0), h.dense.shape(1), name);
}

inline DoubleArray to_numpy(const lga::Matrix& M) {
  DoubleArray out({M.rows(), M.cols()});
  Eigen::Map<lga::RowMatrix>(out.mutable_data(), M.rows(), M.cols()) = M;
  return out;
}

}  // namespace lga_py

// Bindings of lga/recommend.hpp: the batched greedy policy over a score matrix and a pool CSR.
#include "common.hpp"
#include "lga/recommend.hpp"

namespace lga_py {

void bind_recommend(py::module_& m) {
  m.def(
      "recommend_from_scores",
      [](const DoubleArray& scores, const Int64Array& pool_indptr, const Int64Array& pool_indices) {
        auto s = as_matrix(scores, "scores");
        auto p = as_index_vector(pool_indptr, "pool_indptr");
        auto i = as_index_vector(pool_indices, "pool_indices");
        lga::IndexVector out;
        {
          py::gil_scoped_release release;
          out = lga::recommend(s, p, i);
        }
        return py::array_t<std::int64_t>(out.size(), out.data());
      },
      py::arg("scores"), py::arg("pool_indptr"), py::arg("pool_indices"),
      R"doc(Greedy policy π(c_t) = argmax over the pool A(t) of scores[t, a], for every visit t.

scores: (N, m) float array; pool_indptr (N+1,) and pool_indices: the pools as CSR rows of article
indices. Ties go to the lowest article index. Returns an int64 array of N article indices.
Raises ValueError for an empty pool, a non-finite score in a pool or inconsistent shapes, and
IndexError for an article index outside [0, m).)doc");
  m.def(
      "recommend_matches",
      [](const DoubleArray& scores, const Int64Array& pool_indptr, const Int64Array& pool_indices,
         const Int64Array& displayed) {
        auto s = as_matrix(scores, "scores");
        auto p = as_index_vector(pool_indptr, "pool_indptr");
        auto i = as_index_vector(pool_indices, "pool_indices");
        auto d = as_index_vector(displayed, "displayed");
        Eigen::Matrix<bool, Eigen::Dynamic, 1> out;
        {
          py::gil_scoped_release release;
          out = lga::recommend_matches(s, p, i, d);
        }
        return py::array_t<bool>(out.size(), out.data());
      },
      py::arg("scores"), py::arg("pool_indptr"), py::arg("pool_indices"), py::arg("displayed"),
      R"doc(Replay match mask: out[t] = (argmax over pool t of scores[t] == displayed[t]).

Validates as recommend_from_scores and that each displayed article is in its visit's pool
(ValueError naming the visit otherwise).)doc");
  m.def(
      "recommend_linear",
      [](const Int64Array& context_indptr, const Int64Array& context_indices, const DoubleArray& context_data,
         const DoubleArray& W, const DoubleArray& bias, const Int64Array& pool_indptr,
         const Int64Array& pool_indices) {
        auto ci = as_index_vector(context_indptr, "context_indptr");
        auto cj = as_index_vector(context_indices, "context_indices");
        auto cd = as_vector(context_data, "context_data");
        auto w = as_matrix(W, "W");
        auto b = as_vector(bias, "bias");
        auto p = as_index_vector(pool_indptr, "pool_indptr");
        auto i = as_index_vector(pool_indices, "pool_indices");
        lga::IndexVector out;
        {
          py::gil_scoped_release release;
          out = lga::recommend_linear(ci, cj, cd, w, b, p, i);
        }
        return py::array_t<std::int64_t>(out.size(), out.data());
      },
      py::arg("context_indptr"), py::arg("context_indices"), py::arg("context_data"), py::arg("W"), py::arg("bias"),
      py::arg("pool_indptr"), py::arg("pool_indices"),
      R"doc(Greedy policy of an affine score, without an N×m score matrix:
π(c_t) = argmax_{a ∈ A(t)} ψc(t)ᵀ W[:, a] + bias[a], ties to the lowest article index.

Contexts ψc as CSR (context_indptr (N+1,), context_indices, context_data: same length as the
indices or empty for binary ones); W (p, m); bias (m,); pools as CSR of article indices.
Returns an int64 array of N article indices. ValueError for inconsistent shapes, an empty pool
or non-finite inputs; IndexError for a feature or article index out of range.)doc");
}

}  // namespace lga_py

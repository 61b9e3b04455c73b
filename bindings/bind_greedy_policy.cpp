// Bindings of lga/recommend/greedy_policy.hpp: the batched greedy policy over a score matrix and a pool CSR.
#include <string>
#include <vector>

#include "common.hpp"
#include "lga/recommend/greedy_policy.hpp"
#include "lga/recommend/low_rank_policy.hpp"

namespace lga_py {

namespace {

// The contexts (CSR) and pools (CSR of article indices) of an evaluation, viewed without copies; a
// bad array raises an error that names its argument.
struct VisitViews {
  Eigen::Map<const lga::IndexVector> ci, cj;
  Eigen::Map<const lga::Vector> cd;
  Eigen::Map<const lga::IndexVector> p, i;
  VisitViews(const Int64Array& context_indptr, const Int64Array& context_indices, const DoubleArray& context_data,
             const Int64Array& pool_indptr, const Int64Array& pool_indices)
      : ci(as_index_vector(context_indptr, "context_indptr")),
        cj(as_index_vector(context_indices, "context_indices")),
        cd(as_vector(context_data, "context_data")),
        p(as_index_vector(pool_indptr, "pool_indptr")),
        i(as_index_vector(pool_indices, "pool_indices")) {}
};

// An index array of a VisitPlan as an IndexSpan: an int32 or int64 C-contiguous 1-D array where it
// lies, any other array converted to int64 (kept alive in `held`), as the Int64Array arguments are.
lga::IndexSpan index_span(const py::array& a, const char* name, std::vector<Int64Array>& held) {
  if (a.ndim() == 1 && (a.flags() & py::array::c_style) && a.dtype().is(py::dtype::of<std::int32_t>()))
    return lga::IndexSpan(static_cast<const std::int32_t*>(a.data()), a.shape(0));
  held.push_back(Int64Array::ensure(a));
  if (!held.back()) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + " must be an array of integer indices");
  }
  const Int64Array& v = held.back();
  if (v.ndim() != 1)
    throw py::value_error(std::string(name) + " must be 1-D, got " + std::to_string(v.ndim()) + " dimensions");
  return lga::IndexSpan(v.data(), v.shape(0));
}

// Hand a choice matrix to NumPy without a copy (N·P entries: ~0.7 GB for a day of visits and 105 policies).
py::array_t<std::int32_t> choice_array(lga::ChoiceMatrix&& out) {
  auto* held = new lga::ChoiceMatrix(std::move(out));
  py::capsule owner(held, [](void* q) { delete static_cast<lga::ChoiceMatrix*>(q); });
  const py::ssize_t rows = held->rows(), cols = held->cols();
  return py::array_t<std::int32_t>(
      {rows, cols}, {cols * py::ssize_t(sizeof(std::int32_t)), py::ssize_t(sizeof(std::int32_t))}, held->data(), owner);
}

// A writable C-contiguous int32 (N, P) NumPy array as an Eigen map (no conversion: the writes must
// reach the caller's array).
Eigen::Map<lga::ChoiceMatrix> writable_choices(py::array& out) {
  if (!out.dtype().is(py::dtype::of<std::int32_t>()) || out.ndim() != 2 || !(out.flags() & py::array::c_style) ||
      !out.writeable())
    throw py::value_error("out must be a writable C-contiguous int32 array of shape (N, P)");
  return Eigen::Map<lga::ChoiceMatrix>(static_cast<std::int32_t*>(out.mutable_data()), out.shape(0), out.shape(1));
}

}  // namespace

void bind_greedy_policy(py::module_& m) {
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
         const DoubleArray& W, const DoubleArray& bias, const Int64Array& pool_indptr, const Int64Array& pool_indices) {
        const VisitViews x(context_indptr, context_indices, context_data, pool_indptr, pool_indices);
        auto w = as_matrix(W, "W");
        auto b = as_vector(bias, "bias");
        lga::IndexVector out;
        {
          py::gil_scoped_release release;
          out = lga::recommend_linear(x.ci, x.cj, x.cd, w, b, x.p, x.i);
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
  m.def(
      "recommend_linear_many",
      [](const Int64Array& context_indptr, const Int64Array& context_indices, const DoubleArray& context_data,
         const DoubleArray& W_stacked, const DoubleArray& biases, const Int64Array& pool_indptr,
         const Int64Array& pool_indices, int n_threads, bool deduplicate) {
        const VisitViews x(context_indptr, context_indices, context_data, pool_indptr, pool_indices);
        auto w = as_matrix(W_stacked, "W_stacked");
        auto b = as_matrix(biases, "biases");
        lga::ChoiceMatrix out;
        {
          py::gil_scoped_release release;
          out = lga::recommend_linear_many(x.ci, x.cj, x.cd, w, b, x.p, x.i, n_threads, deduplicate);
        }
        return choice_array(std::move(out));
      },
      py::arg("context_indptr"), py::arg("context_indices"), py::arg("context_data"), py::arg("W_stacked"),
      py::arg("biases"), py::arg("pool_indptr"), py::arg("pool_indices"), py::arg("n_threads") = 0,
      py::arg("deduplicate") = true,
      R"doc(Greedy choices of P affine policies in one pass (exactly recommend_linear per policy):
out[t, k] = argmax_{a ∈ A(t)} ψc(t)ᵀ W_k[:, a] + biases[k, a], ties to the lowest article index.

W_stacked: (P·p, m), policy k's W in rows k·p … (k+1)·p − 1; biases: (P, m). Contexts and pools as
for recommend_linear. The visits are sorted by (context, pool): equal (context, pool) visits share
their choices and consecutive contexts share the sums of their common prefix (deduplicate=False:
every visit computed on its own; the same result). n_threads ≤ 0: OpenMP default; the result does
not depend on it. Returns an int32 array (N, P) of article indices.)doc");
  py::class_<lga::VisitPlan>(m, "VisitPlan",
                             R"doc(The preparation shared by batched evaluations of policies on the same visits:
the contexts (CSR: context_indptr (N+1,), context_indices, context_data of the same length or empty
for binary contexts) and pools (CSR of article indices) validated for n_features context columns and
n_articles articles, the distinct pools, the visits sorted by (context, pool) with the reuse of
repeated visits and the shared prefixes of consecutive contexts, the shards of n_threads threads
(≤ 0: OpenMP default). ``recommend_linear(W_stacked, biases)`` and ``recommend_low_rank(U, V,
biases, ranks)`` score policies on it (equal to recommend_linear_many / recommend_low_rank_many on
the same inputs). ValueError / IndexError as recommend_linear.)doc")
      .def(py::init([](const py::array& context_indptr, const py::array& context_indices,
                       const DoubleArray& context_data, const py::array& pool_indptr, const py::array& pool_indices,
                       lga::Index n_features, lga::Index n_articles, int n_threads, bool deduplicate) {
             std::vector<Int64Array> held;
             held.reserve(4);
             const lga::IndexSpan ci = index_span(context_indptr, "context_indptr", held);
             const lga::IndexSpan cj = index_span(context_indices, "context_indices", held);
             const lga::IndexSpan pi = index_span(pool_indptr, "pool_indptr", held);
             const lga::IndexSpan pj = index_span(pool_indices, "pool_indices", held);
             const auto cd = as_vector(context_data, "context_data");
             py::gil_scoped_release release;
             return new lga::VisitPlan(ci, cj, cd, pi, pj, n_features, n_articles, n_threads, deduplicate);
           }),
           py::arg("context_indptr"), py::arg("context_indices"), py::arg("context_data"), py::arg("pool_indptr"),
           py::arg("pool_indices"), py::arg("n_features"), py::arg("n_articles"), py::arg("n_threads") = 0,
           py::arg("deduplicate") = true)
      .def_property_readonly("n_visits", &lga::VisitPlan::n_visits)
      .def_property_readonly("n_features", &lga::VisitPlan::n_features)
      .def_property_readonly("n_articles", &lga::VisitPlan::n_articles)
      .def_property_readonly("n_pools", &lga::VisitPlan::n_pools, "the distinct pools (rows equal entry by entry)")
      .def_property_readonly("n_pool_entries", &lga::VisitPlan::n_pool_entries,
                             "the total length of the distinct pools")
      .def(
          "recommend_linear",
          [](const lga::VisitPlan& plan, const DoubleArray& W_stacked, const DoubleArray& biases) {
            auto w = as_matrix(W_stacked, "W_stacked");
            auto b = as_matrix(biases, "biases");
            lga::ChoiceMatrix out;
            {
              py::gil_scoped_release release;
              out = lga::recommend_linear_many(plan, w, b);
            }
            return choice_array(std::move(out));
          },
          py::arg("W_stacked"), py::arg("biases"),
          "recommend_linear_many on the plan's visits: W_stacked (P·n_features, n_articles), biases (P, n_articles); "
          "int32 (N, P).")
      .def(
          "recommend_linear_into",
          [](const lga::VisitPlan& plan, const DoubleArray& W_stacked, const DoubleArray& biases, py::array& out,
             const Int64Array& columns) {
            auto w = as_matrix(W_stacked, "W_stacked");
            auto b = as_matrix(biases, "biases");
            auto o = writable_choices(out);
            auto c = as_index_vector(columns, "columns");
            py::gil_scoped_release release;
            lga::recommend_linear_many_into(plan, w, b, o, c);
          },
          py::arg("W_stacked"), py::arg("biases"), py::arg("out"), py::arg("columns"),
          "recommend_linear, written into out[:, columns] (out: a writable C-contiguous int32 (N, Q) array; "
          "columns: P distinct column indices); the other columns are not touched.")
      .def(
          "recommend_low_rank_into",
          [](const lga::VisitPlan& plan, const DoubleArray& U, const DoubleArray& V, const DoubleArray& biases,
             const Int64Array& ranks, py::array& out, const Int64Array& columns) {
            auto u = as_matrix(U, "U");
            auto v = as_matrix(V, "V");
            auto b = as_matrix(biases, "biases");
            auto r = as_index_vector(ranks, "ranks");
            auto o = writable_choices(out);
            auto c = as_index_vector(columns, "columns");
            py::gil_scoped_release release;
            lga::recommend_low_rank_many_into(plan, u, v, b, r, o, c);
          },
          py::arg("U"), py::arg("V"), py::arg("biases"), py::arg("ranks"), py::arg("out"), py::arg("columns"),
          "recommend_low_rank, written into out[:, columns] (as recommend_linear_into).")
      .def(
          "recommend_low_rank",
          [](const lga::VisitPlan& plan, const DoubleArray& U, const DoubleArray& V, const DoubleArray& biases,
             const Int64Array& ranks) {
            auto u = as_matrix(U, "U");
            auto v = as_matrix(V, "V");
            auto b = as_matrix(biases, "biases");
            auto r = as_index_vector(ranks, "ranks");
            lga::ChoiceMatrix out;
            {
              py::gil_scoped_release release;
              out = lga::recommend_low_rank_many(plan, u, v, b, r);
            }
            return choice_array(std::move(out));
          },
          py::arg("U"), py::arg("V"), py::arg("biases"), py::arg("ranks"),
          "recommend_low_rank_many on the plan's visits: U (n_features, R), V (R, n_articles), biases (J, n_articles), "
          "ranks (J,) in [0, R]; int32 (N, J).");
  m.def(
      "recommend_low_rank_many",
      [](const Int64Array& context_indptr, const Int64Array& context_indices, const DoubleArray& context_data,
         const DoubleArray& U, const DoubleArray& V, const DoubleArray& biases, const Int64Array& ranks,
         const Int64Array& pool_indptr, const Int64Array& pool_indices, int n_threads, bool deduplicate) {
        const VisitViews x(context_indptr, context_indices, context_data, pool_indptr, pool_indices);
        auto u = as_matrix(U, "U");
        auto v = as_matrix(V, "V");
        auto b = as_matrix(biases, "biases");
        auto r = as_index_vector(ranks, "ranks");
        lga::ChoiceMatrix out;
        {
          py::gil_scoped_release release;
          out = lga::recommend_low_rank_many(x.ci, x.cj, x.cd, u, v, b, r, x.p, x.i, n_threads, deduplicate);
        }
        return choice_array(std::move(out));
      },
      py::arg("context_indptr"), py::arg("context_indices"), py::arg("context_data"), py::arg("U"), py::arg("V"),
      py::arg("biases"), py::arg("ranks"), py::arg("pool_indptr"), py::arg("pool_indices"), py::arg("n_threads") = 0,
      py::arg("deduplicate") = true,
      R"doc(Greedy choices of the truncations of one nested low-rank family in one pass:
out[t, j] = argmax_{a ∈ A(t)} biases[j, a] + Σ_{k < ranks[j]} (U[:, k]ᵀψc(t)) V[k, a], ties to the
lowest article index (W_j = U[:, :ranks[j]] V[:ranks[j]], up to rounding).

U: (p, R); V: (R, m); biases: (J, m); ranks: (J,) in [0, R]. Contexts and pools as for
recommend_linear_many (the same ordering and reuse of repeated visits). n_threads ≤ 0: OpenMP
default; the result does not depend on it. Returns an int32 array (N, J) of article indices.
ValueError for inconsistent shapes, non-finite inputs or a rank out of range; IndexError for a
feature or article index out of range.)doc");
}

}  // namespace lga_py

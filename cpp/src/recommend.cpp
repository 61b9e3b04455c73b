// π(c_t) = argmax over the pool A(t) of the score matrix row t; ties to the lowest article index.
#include "lga/recommend.hpp"

#include <cmath>
#include <stdexcept>

#include "lga/errors.hpp"

namespace lga {

namespace {

void check_pool_rows(Index n, Index m, const Eigen::Ref<const IndexVector>& indptr,
                     const Eigen::Ref<const IndexVector>& indices) {
  require(indptr.size() == n + 1, "pool_indptr must have length scores.shape[0] + 1 = ", n + 1, ", got ",
          indptr.size());
  require(indptr.size() == 0 || indptr(0) == 0, "pool_indptr[0] must be 0, got ", indptr.size() ? indptr(0) : 0);
  require(indptr.size() == 0 || indptr(n) == indices.size(), "pool_indptr[-1] must equal len(pool_indices) = ",
          indices.size(), ", got ", indptr.size() ? indptr(n) : 0);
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

void check_pool(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& indptr,
                const Eigen::Ref<const IndexVector>& indices) {
  check_pool_rows(scores.rows(), scores.cols(), indptr, indices);
}

// argmax of scores(t, ·) over the pool row; ties to the lowest article index.
std::int64_t argmax_row(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& indptr,
                        const Eigen::Ref<const IndexVector>& indices, Index t) {
  std::int64_t best = -1;
  double best_score = 0.0;
  for (Index k = indptr(t); k < indptr(t + 1); ++k) {
    const std::int64_t a = indices(k);
    const double s = scores(t, a);
    if (!std::isfinite(s))
      throw std::invalid_argument(msg("scores[", t, ", ", a, "] is not finite (", s, ")"));
    if (best < 0 || s > best_score || (s == best_score && a < best)) {
      best = a;
      best_score = s;
    }
  }
  return best;
}

}  // namespace

IndexVector recommend_linear(const Eigen::Ref<const IndexVector>& context_indptr,
                             const Eigen::Ref<const IndexVector>& context_indices,
                             const Eigen::Ref<const Vector>& context_data, const Eigen::Ref<const RowMatrix>& W,
                             const Eigen::Ref<const Vector>& bias, const Eigen::Ref<const IndexVector>& pool_indptr,
                             const Eigen::Ref<const IndexVector>& pool_indices) {
  const Index n = context_indptr.size() - 1;
  require(context_indptr.size() >= 1, "context_indptr must have at least one entry (N+1 offsets), got 0");
  require(context_indptr(0) == 0, "context_indptr[0] must be 0, got ", context_indptr(0));
  require(context_indptr(n) == context_indices.size(), "context_indptr[-1] must equal len(context_indices) = ",
          context_indices.size(), ", got ", context_indptr(n));
  for (Index t = 0; t < n; ++t)
    require(context_indptr(t + 1) >= context_indptr(t), "context_indptr must be non-decreasing, but context_indptr[",
            t + 1, "] = ", context_indptr(t + 1), " < context_indptr[", t, "] = ", context_indptr(t));
  const bool binary = context_data.size() == 0;
  require(binary || context_data.size() == context_indices.size(),
          "context_data must be empty (binary contexts) or have len(context_indices) = ", context_indices.size(),
          " entries, got ", context_data.size());
  if (!binary) require_finite(context_data, "context_data");
  const Index p = W.rows(), m = W.cols();
  require(m >= 1, "W must have at least one column (article), got shape (", p, ", ", m, ")");
  require(bias.size() == m, "bias must have length W.shape[1] = ", m, ", got ", bias.size());
  require_finite(W, "W");
  require_finite(bias, "bias");
  for (Index k = 0; k < context_indices.size(); ++k)
    if (context_indices(k) < 0 || context_indices(k) >= p)
      throw std::out_of_range(msg("context_indices[", k, "] = ", context_indices(k),
                                  " is not a feature index in [0, ", p, ") (W has ", p, " rows)"));
  check_pool_rows(n, m, pool_indptr, pool_indices);

  IndexVector out(n);
  // Scores of all m articles of one visit: bias + Σ_j x_j W[j, :] (a few sparse rows, vectorised);
  // then the argmax over the pool only. Events are independent: parallel over t.
#pragma omp parallel
  {
    Eigen::Matrix<double, 1, Eigen::Dynamic> s(m);
#pragma omp for schedule(static)
    for (Index t = 0; t < n; ++t) {
      s = bias.transpose();
      for (Index k = context_indptr(t); k < context_indptr(t + 1); ++k) {
        const double x = binary ? 1.0 : context_data(k);
        s.noalias() += x * W.row(context_indices(k));
      }
      std::int64_t best = -1;
      double best_score = 0.0;
      for (Index k = pool_indptr(t); k < pool_indptr(t + 1); ++k) {
        const std::int64_t a = pool_indices(k);
        const double v = s(a);
        if (best < 0 || v > best_score || (v == best_score && a < best)) {
          best = a;
          best_score = v;
        }
      }
      out(t) = best;
    }
  }
  return out;
}

IndexVector recommend(const Eigen::Ref<const RowMatrix>& scores, const Eigen::Ref<const IndexVector>& pool_indptr,
                      const Eigen::Ref<const IndexVector>& pool_indices) {
  check_pool(scores, pool_indptr, pool_indices);
  IndexVector out(scores.rows());
  for (Index t = 0; t < scores.rows(); ++t) out(t) = argmax_row(scores, pool_indptr, pool_indices, t);
  return out;
}

Eigen::Matrix<bool, Eigen::Dynamic, 1> recommend_matches(const Eigen::Ref<const RowMatrix>& scores,
                                                         const Eigen::Ref<const IndexVector>& pool_indptr,
                                                         const Eigen::Ref<const IndexVector>& pool_indices,
                                                         const Eigen::Ref<const IndexVector>& displayed) {
  require(displayed.size() == scores.rows(), "displayed must have length scores.shape[0] = ", scores.rows(),
          ", got ", displayed.size());
  check_pool(scores, pool_indptr, pool_indices);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> out(scores.rows());
  for (Index t = 0; t < scores.rows(); ++t) {
    bool in_pool = false;
    for (Index k = pool_indptr(t); k < pool_indptr(t + 1) && !in_pool; ++k) in_pool = pool_indices(k) == displayed(t);
    if (!in_pool)
      throw std::invalid_argument(
          msg("displayed[", t, "] = ", displayed(t), " is not in the pool of visit ", t,
              " (the logged article must be one of the pool's articles)"));
    out(t) = argmax_row(scores, pool_indptr, pool_indices, t) == displayed(t);
  }
  return out;
}

}  // namespace lga

// Bindings of the dense solver functions of lga/batch/reward_solver.hpp: the minimum-norm least-squares
// solve on (G, b) and the numerical rank that LatentGoalAnalysis checks on Kca.
#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "common.hpp"
#include "lga/batch/reward_solver.hpp"
#include "lga/batch/reward_statistics.hpp"

namespace lga_py {
namespace {

// The groups passed as `blocks` must not be coupled in G (G[I_a, I_b] = 0 for a != b): the solver
// eliminates each on its own and would otherwise return a wrong θ without noticing.
void require_uncoupled_blocks(const lga::Matrix& G, const std::vector<std::vector<lga::Index>>& groups) {
  if (groups.empty()) return;
  const lga::Index q = G.rows();
  std::vector<lga::Index> label(static_cast<std::size_t>(q), -1);
  for (std::size_t a = 0; a < groups.size(); ++a)
    for (lga::Index t : groups[a]) {
      lga::require(t >= 0 && t < q, "blocks must hold parameter indices in [0, ", q, "), got ", t);
      lga::require(label[static_cast<std::size_t>(t)] < 0, "blocks must be disjoint: parameter ", t, " is in two");
      label[static_cast<std::size_t>(t)] = static_cast<lga::Index>(a);
    }
  for (lga::Index c = 0; c < q; ++c) {
    const lga::Index lc = label[static_cast<std::size_t>(c)];
    if (lc < 0) continue;
    for (lga::Index r = 0; r < q; ++r) {
      const lga::Index lr = label[static_cast<std::size_t>(r)];
      lga::require(lr < 0 || lr == lc || G(r, c) == 0.0, "blocks must be uncoupled in G: G[", r, ", ", c,
                   "] = ", G(r, c), " joins blocks ", lr, " and ", lc);
    }
  }
}

}  // namespace

void bind_reward_solver(py::module_& m) {
  m.def(
      "solve_min_norm",
      [](const DoubleArray& G, const DoubleArray& b, double ridge, std::optional<DoubleArray> penalty, double rtol,
         std::optional<std::vector<Int64Array>> blocks) {
        const auto Gm = as_matrix(G, "G");
        const auto bv = as_vector(b, "b");
        lga::require(Gm.rows() == Gm.cols(), "G must be square, got ", Gm.rows(), "x", Gm.cols());
        lga::require(bv.size() == Gm.rows(), "b must have one entry per row of G (", Gm.rows(), "), got ", bv.size());
        lga::require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
        lga::Vector w;
        if (penalty) {
          const auto wv = as_vector(*penalty, "penalty");
          lga::require(wv.size() == Gm.rows(), "penalty must have one entry per row of G (", Gm.rows(), "), got ",
                       wv.size());
          w = wv;
        }
        std::vector<std::vector<lga::Index>> groups;
        if (blocks) {
          groups.reserve(blocks->size());
          for (std::size_t a = 0; a < blocks->size(); ++a) {
            const Int64Array& B = (*blocks)[a];
            lga::require(B.ndim() == 1, "blocks[", a, "] must be a 1-D array of parameter indices, got ", B.ndim(),
                         " dimensions");
            groups.emplace_back(B.data(), B.data() + B.size());
          }
        }
        lga::Vector theta;
        {
          py::gil_scoped_release release;  // G and b stay alive: the caller holds the arrays
          lga::require_finite(Gm, "G");
          lga::require_finite(bv, "b");
          const double scale = Gm.size() > 0 ? Gm.cwiseAbs().maxCoeff() : 0.0;
          const double asym = Gm.size() > 0 ? (Gm - Gm.transpose()).cwiseAbs().maxCoeff() : 0.0;
          lga::require(asym <= 1e-10 * scale, "G must be symmetric: max |G - G^T| = ", asym,
                       " exceeds 1e-10 * max |G| = ", 1e-10 * scale);
          const lga::Matrix Gc = Gm;
          require_uncoupled_blocks(Gc, groups);
          theta = lga::solve_min_norm(Gc, lga::Vector(bv), ridge, groups, w, rtol).theta;
        }
        DoubleArray out(theta.size());
        std::copy(theta.data(), theta.data() + theta.size(), out.mutable_data());
        return out;
      },
      py::arg("G"), py::arg("b"), py::arg("ridge") = 0.0, py::arg("penalty") = py::none(),
      py::arg("rtol") = lga::kRankRtol, py::arg("blocks") = py::none(),
      "The minimum-norm θ minimising ½θᵀGθ − bᵀθ + (ridge/2)Σ_t w_t θ_t² for symmetric PSD G (e.g. G = ZᵀZ,\n"
      "b = Zᵀr; w = penalty, default all 1): the minimum-norm least-squares solution of H = G + ridge·diag(w)\n"
      "with a relative rank cut-off (docs/design/lga_batch.md §4), the solve of solver='exact'. A pivoted\n"
      "Cholesky keeps a parameter in the basis while its Schur diagonal exceeds rtol·max_t H_tt; the\n"
      "directions below are null (0), the others are solved exactly. Parameters with G_tt = 0 are 0.\n"
      "blocks: optional disjoint groups of parameter indices with G[I_a, I_b] = 0 for a != b (checked), e.g.\n"
      "the per-action parameters of one-hot actions: each is factored on its own and only the others form\n"
      "a dense Schur complement (the same solution, up to rounding, at a fraction of the cost).\n"
      "ValueError for bad shapes or non-finite input, RuntimeError if the factorisation breaks down.");
  m.def(
      "solve_statistics_min_norm",
      [](const lga::RewardStatistics& stats, double ridge, lga::Index constant_feature, double rtol,
         const std::string& null_space) {
        lga::require(null_space == "per-block" || null_space == "whole",
                     "null_space must be 'per-block' or 'whole', got '", null_space, "'");
        lga::require(constant_feature >= -1 && constant_feature < stats.n_context_features(),
                     "constant_feature must be -1 or a column in [0, ", stats.n_context_features(), "), got ",
                     constant_feature);
        lga::MinNormSolution sol;
        stats.settle();  // under the GIL: pending counts are added once, by one thread
        {
          py::gil_scoped_release release;  // the caller holds the statistics
          sol = lga::solve_min_norm(stats, ridge, constant_feature, rtol,
                                    null_space == "whole" ? lga::NullSpaceBasis::Whole : lga::NullSpaceBasis::PerBlock);
        }
        DoubleArray theta(sol.theta.size());
        std::copy(sol.theta.data(), sol.theta.data() + sol.theta.size(), theta.mutable_data());
        py::dict out;
        out["theta"] = theta;
        out["rank"] = sol.rank;
        out["n_active"] = sol.n_active;
        out["n_null_in_blocks"] = sol.n_null_in_blocks;
        out["n_null_in_rest"] = sol.n_null_in_rest;
        out["factor_seconds"] = sol.factor_seconds;
        out["project_seconds"] = sol.project_seconds;
        return out;
      },
      py::arg("statistics"), py::arg("ridge") = 0.0, py::arg("constant_feature") = -1, py::arg("rtol") = lga::kRankRtol,
      py::arg("null_space") = "per-block",
      "The exact solve of solver='exact' on the statistics: θ minimising (1/2N)‖Zθ − r‖² + (ridge/2)Σ_t w_t θ_t²\n"
      "(w: ridge_penalty(statistics, constant_feature)), minimum-norm among the minimisers, with the\n"
      "per-action blocks of G eliminated first (docs/design/lga_batch.md §4). null_space: 'per-block' (the\n"
      "default: a parameter dropped inside a block gets its block's null direction) or 'whole' (every null\n"
      "direction solved against the whole basis, the reference). Returns {'theta', 'rank', 'n_active',\n"
      "'n_null_in_blocks', 'n_null_in_rest', 'factor_seconds', 'project_seconds'} (the seconds: the\n"
      "factorisation with the basic solve, and the null-space projection).");
  m.def(
      "ridge_penalty",
      [](const lga::RewardStatistics& stats, lga::Index constant_feature) {
        const lga::Vector w = lga::ridge_penalty(stats, constant_feature);
        DoubleArray out(w.size());
        std::copy(w.data(), w.data() + w.size(), out.mutable_data());
        return out;
      },
      py::arg("statistics"), py::arg("constant_feature") = -1,
      "The ridge weights w (one per parameter, in the layout of the statistics) of solver='exact' and\n"
      "'paper': 0 for the per-article terms (Kaa[a,a], Kca[c0,a]; bilinear B[c0,a]) and the constant\n"
      "feature's terms (Kcc[c0,i]), 1 otherwise (docs/design/lga_batch.md §4). constant_feature -1: none.");
  m.def(
      "numerical_rank",
      [](const DoubleArray& A, double rtol) {
        const auto Am = as_matrix(A, "A");
        lga::require(std::isfinite(rtol) && rtol >= 0.0, "rtol must be a finite number >= 0, got ", rtol);
        py::gil_scoped_release release;
        return lga::numerical_rank(lga::Matrix(Am), rtol);
      },
      py::arg("A"), py::arg("rtol") = 1e-10,
      "number of singular values of A above rtol·σ₁ (0 for a zero or empty A): the rank check of\n"
      "LatentGoalAnalysis on Kca (n_components may not exceed it)");
}

}  // namespace lga_py

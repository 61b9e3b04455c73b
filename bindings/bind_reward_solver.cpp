// Bindings of the dense solver functions of lga/batch/reward_solver.hpp: the minimum-norm least-squares
// solve on (G, b) and the numerical rank that LatentGoalAnalysis checks on Kca.
#include <algorithm>
#include <cmath>

#include "common.hpp"
#include "lga/batch/reward_solver.hpp"

namespace lga_py {

void bind_reward_solver(py::module_& m) {
  m.def(
      "solve_min_norm",
      [](const DoubleArray& G, const DoubleArray& b, double ridge) {
        const auto Gm = as_matrix(G, "G");
        const auto bv = as_vector(b, "b");
        lga::require(Gm.rows() == Gm.cols(), "G must be square, got ", Gm.rows(), "x", Gm.cols());
        lga::require(bv.size() == Gm.rows(), "b must have one entry per row of G (", Gm.rows(), "), got ", bv.size());
        lga::require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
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
          theta = lga::solve_min_norm(Gc, lga::Vector(bv), ridge).theta;
        }
        DoubleArray out(theta.size());
        std::copy(theta.data(), theta.data() + theta.size(), out.mutable_data());
        return out;
      },
      py::arg("G"), py::arg("b"), py::arg("ridge") = 0.0,
      "θ minimising ½θᵀGθ − bᵀθ + (ridge/2)‖θ‖² for symmetric PSD G (e.g. G = ZᵀZ, b = Zᵀr): with ridge\n"
      "below 1e-8·λmax(G) the minimum-norm least-squares solution (docs/design/lga_batch.md §4), the solve of\n"
      "solver='exact'. Parameters with G_tt = 0 are 0. ValueError for bad shapes or non-finite input,\n"
      "RuntimeError if the factorisation breaks down.");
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

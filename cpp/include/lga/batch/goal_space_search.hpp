// The constrained gradient search of LGA (paper Sec. III-C; docs/design/lga_batch.md §3): choose the
// latent-space factors v (orthonormal n×n) and s (positive diagonal) that minimise the size of the
// cost matrices Rc⁽ⁿ⁾, Ra⁽ⁿ⁾.
//
// v and s enter only through X = v s² vᵀ (any SPD n×n matrix):
//   Rc⁽ⁿ⁾(X) = A + D X⁻¹ D,   Ra⁽ⁿ⁾(X) = B + X,   A = U'ᵀKccU',  B = V'ᵀKaaV',  D = S'.
// Objective E(X) = N_c(Rc⁽ⁿ⁾) + N_a(Ra⁽ⁿ⁾) with
//   squared Frobenius  N(R) = o + ‖R‖²_F        (gradient G = 2R)
//   Frobenius          N(R) = sqrt(o + ‖R‖²_F)  (gradient G = R / N(R))
// where the offset o = 0 for the paper's n-dim projections E_R⁽ⁿ⁾ and o = ‖Kcc‖² − ‖A‖² (resp.
// ‖Kaa‖² − ‖B‖²) for the norms of the full Rc, Ra (both differ only inside span U', V').
// Gradients: ∇_X E = Ga − X⁻¹ D Gc D X⁻¹; with X = LLᵀ, ∇_L E = 2·tril(∇_X E · L);
// in the paper's (v, s) form (Pc = s⁻¹vᵀD, Pa = s vᵀ, v treated as free):
//   ∂E/∂v = 2(D Gc D v s⁻² + Ga v s²),  ∂E/∂s_k = 2(s_k[vᵀGa v]_kk − s_k⁻³[vᵀD Gc D v]_kk).
// Stationarity: X Ga X = D Gc D.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lga/types.hpp"

namespace lga {

enum class CostNorm { SquaredFrobenius, Frobenius };

// "squared-frobenius" or "frobenius"; anything else (including "spectral"/"l2") is an
// std::invalid_argument naming `norm`.
CostNorm parse_cost_norm(const std::string& name);
std::string cost_norm_name(CostNorm norm);

// The n-dimensional problem min_X E(X). Holds A, B (symmetric n×n), d = diag(D) > 0 and offsets.
class GoalSpaceProblem {
 public:
  GoalSpaceProblem() = default;
  // Validates shapes, finiteness, symmetry of A and B, d > 0, offsets >= 0.
  GoalSpaceProblem(const Matrix& A, const Matrix& B, const Vector& d, CostNorm norm, double offset_c = 0.0,
                   double offset_a = 0.0);

  Index n() const { return d_.size(); }
  const Matrix& A() const { return A_; }
  const Matrix& B() const { return B_; }
  const Vector& d() const { return d_; }
  CostNorm norm() const { return norm_; }
  double offset_c() const { return offset_c_; }
  double offset_a() const { return offset_a_; }

  // The same problem in units of c > 0: A/c, B/c, d/c, offsets/c². Its minimiser is X*/c, its
  // objective E/c² (squared norm) or E/c (Frobenius).
  GoalSpaceProblem scaled(double c) const;

  // Rc⁽ⁿ⁾ = A + D X⁻¹ D and Ra⁽ⁿ⁾ = B + X. Throws std::invalid_argument if X is not SPD.
  std::pair<Matrix, Matrix> cost_matrices(const Matrix& X) const;
  // E(X); +inf if X is not (numerically) SPD — a barrier for line searches. Validates the shape.
  double objective(const Matrix& X) const;
  // ∇_X E (symmetric). Throws std::invalid_argument if X is not SPD.
  Matrix gradient(const Matrix& X) const;
  // Both at once; returns false (and leaves grad untouched) if X is not SPD.
  bool objective_and_gradient(const Matrix& X, double& value, Matrix& grad) const;
  // E(LLᵀ) and ∇_L E = 2·tril(∇_X E · L) (L lower triangular; the upper part is ignored).
  double objective_L(const Matrix& L) const;
  Matrix gradient_L(const Matrix& L) const;
  // The paper's parametrisation: E(v, s) = N(A + D v s⁻² vᵀ D) + N(B + v s² vᵀ) (v free, s > 0);
  // equals E(v s² vᵀ) for orthonormal v. Returns (∂E/∂v, ∂E/∂s).
  double objective_vs(const Matrix& v, const Vector& s) const;
  std::pair<Matrix, Vector> gradient_vs(const Matrix& v, const Vector& s) const;
  // The two sides of the stationarity condition X Ga X = D Gc D.
  std::pair<Matrix, Matrix> stationarity(const Matrix& X) const;
  // ∂N/∂R of the cost norm N(R) (with its offset): 2R (squared Frobenius) or R / N(R) (Frobenius; 0 at
  // N(R) = 0, a subgradient).
  Matrix norm_gradient(const Matrix& R, double offset) const;

 private:
  double norm_value(const Matrix& R, double offset) const;

  Matrix A_, B_;
  Vector d_;
  CostNorm norm_ = CostNorm::SquaredFrobenius;
  double offset_c_ = 0.0, offset_a_ = 0.0;
};

struct LbfgsOptions {
  double gradient_tol = 1e-10;  // stop when ‖∇_X E‖_F ≤ tol·max(1e-300-floor, ‖Ga‖_F + ‖X⁻¹DGcDX⁻¹‖_F)
  int max_iter = 1000;          // per start
  int history = 10;             // L-BFGS memory
  int n_starts = 1;             // total starts: X₀ = D̂ first, then seeded random SPD matrices
  std::uint64_t seed = 0;
};

struct PaperSolverOptions {
  double step = 1e-3;  // the paper's fixed step width on (v, s)
  double tol = 1e-12;  // stop when |E_t − E_{t−1}| ≤ tol·max(|E_t|, 1e-300)
  long long max_iter = 1000000;
};

// One outcome of a search. X = v s² vᵀ; v has orthonormal columns sorted by descending s.
struct GoalSpaceSolution {
  Matrix X;
  Matrix v;
  Vector s;
  double objective = 0.0;                // E(X) of the problem as given (not normalised)
  double gradient_norm = 0.0;            // ‖∇_X E‖_F at X (unnormalised units)
  double relative_gradient = 0.0;        // ‖∇_X E‖_F / (‖Ga‖_F + ‖X⁻¹DGcDX⁻¹‖_F)
  long long iterations = 0;              // of the best start (L-BFGS) or of the paper's descent
  long long total_iterations = 0;        // over all starts
  int starts = 1;                        // starts used
  int best_start = 0;                    // index of the start that won (0 = X₀ = D̂)
  std::vector<double> start_objectives;  // final E of each start
  bool converged = false;
  bool diverged = false;  // paper solver: E non-finite or growing, or some s_k reached 0
  std::string solver;
  std::string message;
};

// True unless A has an eigenvalue < −tol·scale (i.e. numerically positive semidefinite).
bool is_positive_semidefinite(const Matrix& A, double scale, double tol = 1e-12);

// Eigendecomposition X = v s² vᵀ with s descending and the sign gauge (largest-|entry| of each
// column of v positive). Throws std::invalid_argument if X is not symmetric positive definite.
void factor_spd(const Matrix& X, Matrix& v, Vector& s);

// The default solver: normalise by c = max(d), minimise over X = LLᵀ with L-BFGS (strong-Wolfe line
// search) from X₀ = D̂ and opts.n_starts − 1 further seeded random SPD starts; keep the best.
GoalSpaceSolution solve_lbfgs(const GoalSpaceProblem& problem, const LbfgsOptions& opts = {});

// The paper's solver: v = s = I, fixed-step gradient descent on (v, s), polar re-orthonormalisation
// of v after each step, stop when E stops changing. Divergence (non-finite or growing E, s_k ≤ 0) is
// reported in the solution (diverged = true, message) with the last finite iterate, never NaNs.
GoalSpaceSolution solve_paper(const GoalSpaceProblem& problem, const PaperSolverOptions& opts = {});

}  // namespace lga

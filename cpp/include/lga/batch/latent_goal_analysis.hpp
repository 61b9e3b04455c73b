// Latent Goal Analysis (paper Sec. III; docs/design/lga_batch.md §1–3, §5): decompose a quadratic reward
// r(c, a) = φᵀKφ, φ = [ψ_c; ψ_a], into goal detection and self detection,
//   r̂ = −‖Hψ_c − Mψ_a‖² + ψ_cᵀRcψ_c + ψ_aᵀRaψ_a,
// with the goal ĥ(c) = Hψ_c, the outcome f̂(a) = Mψ_a and the cost terms ê_c, ê_a.
//
// The block matrix of r̂ is [[Rc − HᵀH, HᵀM], [MᵀH, Ra − MᵀM]] (the paper prints "Ra − MᵀH": a
// typo). Matching: Kca = HᵀM, Rc = Kcc + HᵀH, Ra = Kaa + MᵀM (full, untruncated Kcc, Kaa).
// Thin SVD Kca = U S Vᵀ, keep n components: U' (p'×n), S' = D, V' (m'×n), sign gauge = the
// largest-|entry| of each column of U' positive. H = Pc U'ᵀ, M = Pa V'ᵀ with Pa = s vᵀ,
// Pc = s⁻¹ vᵀ D (u = I). v, s enter only through X = v s² vᵀ, chosen by the constrained gradient
// search (goal_space_search.hpp).
#pragma once

#include <Eigen/SparseCore>
#include <cstdint>
#include <string>
#include <vector>

#include "lga/batch/goal_space_search.hpp"
#include "lga/types.hpp"

namespace lga {

using SparseRowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, std::int64_t>;

enum class GoalSolver { Lbfgs, Paper };
// "lbfgs" or "paper"; anything else is an std::invalid_argument naming `solver`.
GoalSolver parse_goal_solver(const std::string& name);
std::string goal_solver_name(GoalSolver solver);

// Which cost matrices the norm measures: the paper's n-dim projections Rc⁽ⁿ⁾, Ra⁽ⁿ⁾ (E_R⁽ⁿ⁾, eq. of
// Sec. III-C) or the full Rc, Ra (E_R). Equivalent under the squared Frobenius norm (they differ by a
// constant); different minimisers under the plain Frobenius norm.
enum class CostScope { Projected, Full };
CostScope parse_cost_scope(const std::string& name);
std::string cost_scope_name(CostScope scope);

struct LatentGoalAnalysisOptions {
  Index n_components = 1;  // n (0 allowed: only the cost terms remain)
  CostNorm norm = CostNorm::SquaredFrobenius;
  CostScope scope = CostScope::Projected;
  GoalSolver solver = GoalSolver::Lbfgs;
  int n_restarts = 4;        // extra seeded random SPD starts when A and B are both indefinite
  std::uint64_t seed = 0;    // seeds the random starts and the self-check samples
  long long max_iter = -1;   // −1: solver default (1000 per L-BFGS start, 10⁶ for "paper")
  double tol = -1;           // −1: solver default (1e-10 relative ‖∇_X‖; 1e-12 relative ΔE)
  double paper_step = 1e-3;  // the paper's fixed step width
  int n_check_samples = 8;   // random φ for the self-check r̂ = φᵀK_nφ
};

// Residuals of the cheap self-checks after a fit.
struct LgaSelfCheck {
  double factorization = 0.0;  // ‖HᵀM − U'S'V'ᵀ‖_F / σ₁   (0 when n = 0 or σ₁ = 0)
  double reward = 0.0;         // max_i |r̂(φ_i) − φ_iᵀK_nφ_i| / (‖K‖_F ‖φ_i‖²) on random φ_i
  double stationarity = 0.0;   // ‖X Ga X − D Gc D‖_F / max(‖D Gc D‖_F, tiny)  (0 when n = 0)
};

class LatentGoalAnalysis {
 public:
  explicit LatentGoalAnalysis(LatentGoalAnalysisOptions options = {});

  // Validates K (square, symmetric to 1e-10 relative, finite), 0 ≤ p' ≤ d, n ≤ rank(Kca); then the
  // SVD, the search for X and the self-checks. Returns *this.
  LatentGoalAnalysis& fit(const Eigen::Ref<const Matrix>& K, Index n_context_features);
  // Replace the latent basis of a fitted model by the given v (orthonormal n×n) and s (> 0): H, M, Rc,
  // Ra and the self-checks are recomputed; the solver report is left as it was.
  void set_latent_basis(const Matrix& v, const Vector& s);

  bool fitted() const { return fitted_; }
  const LatentGoalAnalysisOptions& options() const { return opt_; }

  // Learned state (NotFittedError before fit).
  const Matrix& K() const;
  Index n_context_features() const;  // p'
  Index n_action_features() const;   // m'
  Index n_components() const;        // n
  Index rank() const;                // numerical rank of Kca (σ_i > 1e-10 σ₁)
  Matrix Kcc() const;
  Matrix Kca() const;
  Matrix Kaa() const;
  const Vector& singular_values() const;  // all min(p', m') singular values of Kca, descending
  const Matrix& U() const;                // U' (p'×n), gauged
  const Matrix& V() const;                // V' (m'×n)
  const Matrix& X() const;                // X = v s² vᵀ
  const Matrix& v() const;
  const Vector& s() const;
  const Matrix& H() const;                    // goal-detection matrix (n×p')
  const Matrix& M() const;                    // outcome (self-detection) matrix (n×m')
  const Matrix& Rc() const;                   // context cost matrix (p'×p')
  const Matrix& Ra() const;                   // action cost matrix (m'×m')
  const GoalSpaceSolution& solution() const;  // iterations, objective, gradient norm, winning start
  const LgaSelfCheck& self_check() const;
  // The problem that was solved (A = U'ᵀKccU', B = V'ᵀKaaV', d = diag S').
  const GoalSpaceProblem& problem() const;

  // Row-wise maps of N samples (rows). Dense and CSR inputs.
  RowMatrix goals(const Eigen::Ref<const RowMatrix>& psi_c) const;  // ĥ = Hψ_c  (N×n)
  RowMatrix goals(const SparseRowMatrix& psi_c) const;
  RowMatrix outcomes(const Eigen::Ref<const RowMatrix>& psi_a) const;   // f̂ = Mψ_a  (N×n)
  Vector context_cost(const Eigen::Ref<const RowMatrix>& psi_c) const;  // ê_c = ψ_cᵀRcψ_c
  Vector context_cost(const SparseRowMatrix& psi_c) const;
  Vector action_cost(const Eigen::Ref<const RowMatrix>& psi_a) const;  // ê_a = ψ_aᵀRaψ_a
  // r̂ for row-wise pairs (ψ_c[i], ψ_a[i]).
  Vector reward(const Eigen::Ref<const RowMatrix>& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const;
  Vector reward(const SparseRowMatrix& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const;
  // Scores of every context (N) against every action (rows of psi_a, m): with the action cost the
  // score is r̂(c, a) = −‖ĥ − f̂‖² + ê_c + ê_a; without it −‖ĥ − f̂‖² + ê_c (the policy
  // argmin_a ‖ĥ(c) − f̂(a)‖). For one-hot actions pass psi_a = I (m×m).
  RowMatrix policy_scores(const Eigen::Ref<const RowMatrix>& psi_c, const Eigen::Ref<const RowMatrix>& psi_a,
                          bool with_action_cost = true) const;
  RowMatrix policy_scores(const SparseRowMatrix& psi_c, const Eigen::Ref<const RowMatrix>& psi_a,
                          bool with_action_cost = true) const;
  // The truncated model's φᵀK_nφ = ψ_cᵀKccψ_c + 2ψ_cᵀU'S'V'ᵀψ_a + ψ_aᵀKaaψ_a (docs/design/lga_batch.md §2 fact 2).
  Vector truncated_reward(const Eigen::Ref<const RowMatrix>& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const;

 private:
  void require_fitted() const;
  void fit_impl(const Eigen::Ref<const Matrix>& K, Index n_context_features);
  void build_factors();  // H, M, Rc, Ra from U', V', D, v, s; then the self-checks
  template <class C>
  RowMatrix goals_impl(const C& psi_c) const;
  template <class C>
  Vector context_cost_impl(const C& psi_c) const;
  template <class C>
  Vector reward_impl(const C& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const;
  template <class C>
  RowMatrix policy_impl(const C& psi_c, const Eigen::Ref<const RowMatrix>& psi_a, bool with_action_cost) const;

  LatentGoalAnalysisOptions opt_;
  bool fitted_ = false;
  Matrix K_;
  Index p_ = 0, m_ = 0, rank_ = 0;
  Vector sigma_;
  Matrix U_, V_, X_, v_, H_, M_, Rc_, Ra_;
  Vector s_;
  GoalSpaceProblem problem_;
  GoalSpaceSolution solution_;
  LgaSelfCheck check_;
};

}  // namespace lga

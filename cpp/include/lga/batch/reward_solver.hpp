// Solvers of the reward regressions on sufficient statistics (docs/design/lga_batch.md §4): the minimum-norm
// least-squares solve (solver="exact") and the paper's batch gradient descent (solver="paper").
// Both act on (G, b, N) only: an epoch of gradient descent costs O(q²), never O(events).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "lga/batch/reward_statistics.hpp"
#include "lga/types.hpp"

namespace lga {

// y = G x for a symmetric G (parallel over columns).
Vector symmetric_matvec(const Matrix& G, const Vector& x);
// Power-iteration estimate (a lower bound, close after a few iterations) of λmax of a symmetric PSD G.
double estimate_lambda_max(const Matrix& G, int iterations = 30);

// Default relative rank cut-off of the exact solve: a parameter leaves the basis when its Schur
// diagonal (the part of its column of H that the basis chosen so far does not explain) is at most
// kRankRtol·max_t H_tt. For H = ZᵀZ that is a direction whose singular value of Z is below about
// √kRankRtol = 1e-5 of the largest (docs/design/lga_batch.md §4).
inline constexpr double kRankRtol = 1e-10;

// How the exact solve spans the numerical null space of H (docs/design/lga_batch.md §4).
// PerBlock: a parameter dropped inside an independent block gets the null direction of its block alone,
// n_f = e_f − H[J_a,J_a]⁻¹H[J_a,f] (supported on the block, so the projection costs per-block work);
// only a parameter dropped from the Schur complement gets a direction solved against the whole basis.
// Whole: every dropped parameter's direction is solved against the whole basis J (the reference: the
// same null space wherever the dropped directions are exactly null, at a cost of O(q²) per dropped
// parameter).
enum class NullSpaceBasis { PerBlock, Whole };

struct MinNormSolution {
  Vector theta;                  // in the layout of the statistics
  double lambda = 0.0;           // λ added to the penalised diagonal of G (the statistics path: ridge·N)
  Index n_active = 0;            // parameters with G_tt > 0 (the others are 0: invisible to the data)
  Index rank = 0;                // parameters in the basis (numerical rank of H = G + λ·diag(w))
  Index n_null_in_blocks = 0;    // active parameters dropped inside the blocks (local null directions)
  Index n_null_in_rest = 0;      // active parameters dropped from the Schur complement
  double factor_seconds = 0.0;   // wall time of the factorisation and the basic solve
  double project_seconds = 0.0;  // wall time of the null-space projection
};

// Minimises ½θᵀHθ − bᵀθ over the minimum-norm solutions, H = G + λ·diag(w) symmetric PSD: the
// minimum-norm least-squares solution H⁺b with a relative rank cut-off. A pivoted Cholesky picks a
// basis J of the parameters (pivots above rtol·max_t H_tt); θ_J solves H[J,J]θ_J = b_J exactly (one step
// of iterative refinement), and θ is then projected onto the complement of the numerical null space
// {n_f = e_f − H[J,J]⁻¹H[J,f] : f ∉ J}. Directions above the cut-off are solved, not shrunk; those below
// get 0. blocks (optional): groups of parameter indices with G[I_a, I_b] = 0 for a ≠ b, eliminated first;
// the other active parameters form the Schur complement. penalty: the weights w (empty: all 1).
// null_space: how the null directions of parameters dropped inside a block are spanned (NullSpaceBasis).
// Parameters with G_tt = 0 are 0. std::invalid_argument for mismatched shapes, a bad ridge, penalty,
// rtol or an index out of range.
MinNormSolution solve_min_norm(const Matrix& G, const Vector& b, double ridge,
                               const std::vector<std::vector<Index>>& blocks = {}, const Vector& penalty = {},
                               double rtol = kRankRtol, NullSpaceBasis null_space = NullSpaceBasis::PerBlock);

// The ridge weights w of a regression (docs/design/lga_batch.md §4): 0 for the per-article terms
// (quadratic one-hot: Kaa[a,a]; Kca[c0,a], bilinear: B[c0,a]) and the constant feature's terms
// (quadratic: Kcc[c0,i] for every i), 1 for every other parameter. constant_feature -1: none.
Vector ridge_penalty(const RewardStatistics& stats, Index constant_feature);

// The exact solve of (1/2N)‖Zθ − r‖² + (ridge/2)Σ_t w_t θ_t² from the statistics (w: ridge_penalty),
// minimum-norm among the minimisers. With one-hot actions the per-action blocks of G are mutually
// uncoupled: they are eliminated first and only the Schur complement on the Kcc block is dense.
MinNormSolution solve_min_norm(const RewardStatistics& stats, double ridge, Index constant_feature = -1,
                               double rtol = kRankRtol, NullSpaceBasis null_space = NullSpaceBasis::PerBlock);

// Numerical rank: the number of singular values σ_i > rtol·σ₁ (0 if σ₁ = 0), the rank check of
// LatentGoalAnalysis on Kca. rank_of_singular_values takes σ in decreasing order.
Index rank_of_singular_values(const Vector& sigma, double rtol = 1e-10);
Index numerical_rank(const Matrix& A, double rtol = 1e-10);

// Batch gradient descent θ ← θ − η·P(∇θ), ∇θ = (Gθ − b)/N + ridge·θ, for `epochs` epochs. P maps the
// gradient to the update direction (identity if empty). Divergence (a non-finite or growing loss)
// throws std::runtime_error naming the step and the stability bound 2/λmax(G/N). losses (if given)
// receives the loss after every epoch.
// penalty: the ridge weights w (empty: all 1), the gradient's ridge term being ridge·w∘θ.
Vector gradient_descent(const RewardStatistics& stats, Vector theta, double step, long epochs, double ridge,
                        const std::function<void(Vector&)>& precondition, std::vector<double>* losses,
                        const std::string& phase, const Vector& penalty = {});

// Whitening of the contexts from the statistics: T (p'×p') with ψc' = Tψc. With a constant feature c0:
// ψc'[c0] = 1, the other features centred and whitened, Σ^{-1/2}(x − μ) (pseudo-inverse square root
// with relative cut-off 1e-12). Without one: ψc' = M^{-1/2}ψc, M = E[ψcψcᵀ].
Matrix context_whitening(const RewardStatistics& stats, Index constant_feature);

}  // namespace lga

namespace lga {

// Options shared by QuadraticRewardModel and BilinearRewardModel.
struct RewardFitOptions {
  std::string solver = "exact";        // "exact" (minimum-norm least squares) or "paper" (batch GD)
  double ridge = 0.0;                  // (ridge/2)Σ w_t θ_t² added to (1/2N)‖Zθ − r‖² (w: ridge_penalty)
  std::string gauge = "minimum-norm";  // quadratic only: "minimum-norm" or "ranking"
  Index constant_feature = -2;         // -2: detect from the statistics, -1: none, ≥ 0: that column
  double step = 0.01;                  // solver="paper": 10000 epochs with step 0.01 from θ = 0,
  long epochs = 10000;
  double whitened_step = 1e-4;  // then whitened contexts, 1000 epochs with step 0.0001
  long whitened_epochs = 1000;
};

// Validates solver and gauge names (std::invalid_argument naming the option) and resolves the constant
// context feature against the statistics (a given column must be constant in the data).
Index resolve_constant_feature(const RewardStatistics& stats, Index requested);
void validate_fit_options(const RewardFitOptions& opt, bool gauge_allowed);

// θ of a reward model from its statistics, shared by both models. solver "exact": solve_min_norm;
// "paper": the paper's first phase from θ = 0, then the context whitening T and the whitened phase
// with the update direction make_precondition(T) (which maps a gradient to the whitened update).
struct ParameterFit {
  Vector theta;
  double lambda = 0.0;
  Index n_active = 0;
  Matrix whitening;  // T (solver "paper" only)
  std::vector<double> losses;
};
ParameterFit fit_parameters(const RewardStatistics& stats, const RewardFitOptions& opt, Index constant_feature,
                            const std::function<std::function<void(Vector&)>(const Matrix& T)>& make_precondition);

}  // namespace lga

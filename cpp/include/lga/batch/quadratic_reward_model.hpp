// The quadratic reward model of batch LGA (paper Sec. III, docs/design/lga_batch.md §1, §4):
//   r(c, a) = φᵀKφ = ψcᵀKccψc + 2ψcᵀKcaψa + ψaᵀKaaψa,   φ = [ψc; ψa],  K symmetric (d×d, d = p' + m'),
// fitted from RewardStatistics (design "quadratic") by solver "exact" (minimum-norm least squares) or
// "paper" (10000 epochs of batch GD, step 0.01, from 0; whitened contexts; 1000 epochs, step 0.0001).
// Gauges (same predictions, different Kca, which LGA truncates):
//   "minimum-norm": the minimum-norm θ (what gradient descent from zero converges to);
//   "ranking" (one-hot actions, constant context feature c0): Kaa off-diagonals 0, 2·Kca[c0,a] moved into
//   Kaa[a,a] and Kca[c0,:] = 0, each other row of Kca centred over the actions with its mean μ_i moved
//   into Kcc[c0,i] = Kcc[i,c0] (+= μ_i): ψcᵀKccψc gains 2x_iμ_i, exactly what 2ψcᵀKcaψa lost.
#pragma once

#include <string>
#include <vector>

#include "lga/batch/reward_features.hpp"
#include "lga/batch/reward_solver.hpp"
#include "lga/batch/reward_statistics.hpp"
#include "lga/types.hpp"

namespace lga {

class QuadraticRewardModel {
 public:
  QuadraticRewardModel() = default;

  // Fits K from statistics of design "quadratic". Returns *this.
  QuadraticRewardModel& fit(const RewardStatistics& stats, const RewardFitOptions& options = {});
  // A model with a given K (d×d symmetric, d = n_context_features + m'): for unpickling and tests.
  static QuadraticRewardModel from_matrix(const Matrix& K, Index n_context_features, bool one_hot_actions,
                                          const std::string& solver = "given", const std::string& gauge = "given");

  bool fitted() const noexcept { return fitted_; }
  const Matrix& K() const;
  Matrix Kcc() const;
  Matrix Kca() const;
  Matrix Kaa() const;
  Index n_context_features() const;
  Index n_action_features() const;
  bool one_hot_actions() const;
  const std::string& solver() const;
  const std::string& gauge() const;
  Index constant_feature() const;   // -1 if none
  double train_rmse() const;        // √((1/N)‖Zθ − r‖²) on the statistics it was fitted to
  const Matrix& whitening() const;  // solver="paper": the context whitening T (ψc' = Tψc); else empty
  const std::vector<double>& loss_history() const noexcept { return losses_; }  // solver="paper"
  double ridge_lambda() const noexcept { return lambda_; }                      // solver="exact": λN used
  Index n_active_parameters() const noexcept { return n_active_; }

  // θ in the layout of `stats` (upper triangle of K; with one-hot actions the Kaa diagonal only).
  Vector theta(const RewardStatistics& layout) const;

  // r̂ = φᵀKφ for every event.
  Vector predict(const ContextBatch& contexts, const ActionBatch& actions) const;
  // One-hot actions: score(c, a) = 2ψcᵀKca e_a + Kaa[a,a] (N×m; the Kcc term is constant over actions).
  RowMatrix scores(const ContextBatch& contexts) const;

  // Applies the ranking gauge to K (requires one-hot actions and a constant feature c0).
  static void apply_ranking_gauge(Matrix& K, Index p, Index c0);

 private:
  void require_fitted(const char* what) const;
  bool fitted_ = false;
  Matrix K_;
  Index p_ = 0, m_ = 0;
  bool one_hot_ = true;
  std::string solver_, gauge_;
  Index c0_ = -1;
  double rmse_ = 0.0, lambda_ = 0.0;
  Index n_active_ = 0;
  Matrix T_;
  std::vector<double> losses_;
};

// K (d×d) from θ in the layout of a quadratic RewardStatistics (and back).
Matrix theta_to_K(const RewardStatistics& layout, const Vector& theta);
Vector K_to_theta(const RewardStatistics& layout, const Matrix& K);

}  // namespace lga

// The bilinear reward model (baseline of paper Sec. IV, docs/design/lga_batch.md §5): r(c, a) = ψcᵀBψa,
// B p'×m', fitted from RewardStatistics of design "bilinear" (z = vec(ψcψaᵀ)) by solver "exact"
// (minimum-norm least squares) or "paper" (the same batch GD schedule as the quadratic model, the
// whitened phase mapped back by ΔB = −η TcᵀTc Γ_B).
// Gauge: only "minimum-norm". The ranking gauge of the quadratic model moves action-independent parts
// of Kca into Kcc; the bilinear model has no context-only term to receive them (and its per-action
// bias, the constant row of B, is a visible direction), so no gauge freedom is exercised beyond the
// minimum-norm choice among parameters the data cannot see.
#pragma once

#include <string>
#include <vector>

#include "lga/batch/reward_features.hpp"
#include "lga/batch/reward_solver.hpp"
#include "lga/batch/reward_statistics.hpp"
#include "lga/types.hpp"

namespace lga {

class BilinearRewardModel {
 public:
  BilinearRewardModel() = default;
  BilinearRewardModel& fit(const RewardStatistics& stats, const RewardFitOptions& options = {});
  static BilinearRewardModel from_matrix(const Matrix& B, bool one_hot_actions, const std::string& solver = "given");

  bool fitted() const noexcept { return fitted_; }
  const Matrix& B() const;
  Index n_context_features() const;
  Index n_action_features() const;
  bool one_hot_actions() const;
  const std::string& solver() const;
  Index constant_feature() const;
  double train_rmse() const;
  const Matrix& whitening() const;
  const std::vector<double>& loss_history() const noexcept { return losses_; }
  double ridge_lambda() const noexcept { return lambda_; }
  Index n_active_parameters() const noexcept { return n_active_; }
  Vector theta() const;  // vec(B) row-major = the layout of bilinear statistics

  Vector predict(const ContextBatch& contexts, const ActionBatch& actions) const;  // ψcᵀBψa
  RowMatrix scores(const ContextBatch& contexts) const;  // one-hot: score(c, a) = ψcᵀB e_a (N×m)

 private:
  void require_fitted(const char* what) const;
  bool fitted_ = false;
  Matrix B_;
  bool one_hot_ = true;
  std::string solver_;
  Index c0_ = -1;
  double rmse_ = 0.0, lambda_ = 0.0;
  Index n_active_ = 0;
  Matrix T_;
  std::vector<double> losses_;
};

}  // namespace lga

// The bilinear reward model r = ψcᵀBψa fitted from sufficient statistics.
#include "lga/batch/bilinear_reward_model.hpp"

#include <cmath>

#include "lga/errors.hpp"

namespace lga {

namespace {
Matrix unvec(const Vector& theta, Index p, Index m) {
  Matrix B(p, m);
  for (Index i = 0; i < p; ++i)
    for (Index k = 0; k < m; ++k) B(i, k) = theta[i * m + k];
  return B;
}
Vector vec(const Matrix& B) {
  Vector t(B.size());
  for (Index i = 0; i < B.rows(); ++i)
    for (Index k = 0; k < B.cols(); ++k) t[i * B.cols() + k] = B(i, k);
  return t;
}
}  // namespace

BilinearRewardModel& BilinearRewardModel::fit(const RewardStatistics& stats, const RewardFitOptions& opt) {
  require(stats.design() == RewardDesign::Bilinear,
          "statistics must be of design 'bilinear' for BilinearRewardModel, got '", to_string(stats.design()), "'");
  validate_fit_options(opt, false);
  require(stats.n_events() > 0, "cannot fit: the statistics are empty (no events accumulated)");
  const Index c0 = resolve_constant_feature(stats, opt.constant_feature);
  const Index p = stats.n_context_features(), m = stats.n_action_features();
  // Whitened phase: B = TcᵀB' ⇒ ΔB = Tcᵀ ΔB' = −η TcᵀTc Γ_B.
  ParameterFit fit = fit_parameters(stats, opt, c0, [&](const Matrix& T) -> std::function<void(Vector&)> {
    Matrix P = T.transpose() * T;
    return [P, p, m](Vector& grad) { grad = vec(P * unvec(grad, p, m)); };
  });
  const Vector& theta = fit.theta;
  B_ = unvec(theta, p, m);
  one_hot_ = stats.one_hot_actions();
  solver_ = opt.solver;
  c0_ = c0;
  lambda_ = fit.lambda;
  n_active_ = fit.n_active;
  T_ = std::move(fit.whitening);
  losses_ = std::move(fit.losses);
  rmse_ = std::sqrt(2.0 * stats.loss(theta));
  fitted_ = true;
  return *this;
}

BilinearRewardModel BilinearRewardModel::from_matrix(const Matrix& B, bool one_hot, const std::string& solver) {
  require(B.rows() >= 1 && B.cols() >= 1, "B must be non-empty, got ", B.rows(), "x", B.cols());
  require_finite(B, "B");
  BilinearRewardModel mdl;
  mdl.B_ = B;
  mdl.one_hot_ = one_hot;
  mdl.solver_ = solver;
  mdl.fitted_ = true;
  return mdl;
}

void BilinearRewardModel::require_fitted(const char* what) const {
  if (!fitted_) throw NotFittedError(msg("BilinearRewardModel.", what, ": the model is not fitted; call fit first"));
}
const Matrix& BilinearRewardModel::B() const {
  require_fitted("B");
  return B_;
}
Index BilinearRewardModel::n_context_features() const {
  require_fitted("n_context_features");
  return B_.rows();
}
Index BilinearRewardModel::n_action_features() const {
  require_fitted("n_action_features");
  return B_.cols();
}
bool BilinearRewardModel::one_hot_actions() const {
  require_fitted("one_hot_actions");
  return one_hot_;
}
const std::string& BilinearRewardModel::solver() const {
  require_fitted("solver");
  return solver_;
}
Index BilinearRewardModel::constant_feature() const {
  require_fitted("constant_feature");
  return c0_;
}
double BilinearRewardModel::train_rmse() const {
  require_fitted("train_rmse");
  return rmse_;
}
const Matrix& BilinearRewardModel::whitening() const {
  require_fitted("whitening");
  return T_;
}
Vector BilinearRewardModel::theta() const {
  require_fitted("theta");
  return vec(B_);
}

Vector BilinearRewardModel::predict(const ContextBatch& C, const ActionBatch& A) const {
  require_fitted("predict");
  const Index p = B_.rows(), m = B_.cols();
  validate_model_inputs(C, A, p, m, one_hot_);
  const Index N = C.rows();
  Vector out(N);
#pragma omp parallel
  {
    std::vector<std::int64_t> ci(p), ai(m);
    std::vector<double> cv(p), av(m);
#pragma omp for schedule(static)
    for (Index e = 0; e < N; ++e) {
      const Index nc = C.nonzeros(e, ci.data(), cv.data());
      const Index na = A.nonzeros(e, ai.data(), av.data());
      double r = 0.0;
      for (Index u = 0; u < nc; ++u)
        for (Index k = 0; k < na; ++k) r += cv[u] * B_(ci[u], ai[k]) * av[k];
      out[e] = r;
    }
  }
  return out;
}

RowMatrix BilinearRewardModel::scores(const ContextBatch& C) const {
  require_fitted("scores");
  require(one_hot_, "scores needs a model fitted with one-hot actions (integer action indices)");
  const Index p = B_.rows(), m = B_.cols();
  require(C.cols() == p, "contexts must have ", p, " feature columns, got ", C.cols());
  const Index N = C.rows();
  RowMatrix S(N, m);
#pragma omp parallel
  {
    std::vector<std::int64_t> ci(p);
    std::vector<double> cv(p);
#pragma omp for schedule(static)
    for (Index e = 0; e < N; ++e) {
      const Index nc = C.nonzeros(e, ci.data(), cv.data());
      Eigen::RowVectorXd s = Eigen::RowVectorXd::Zero(m);
      for (Index u = 0; u < nc; ++u) s += cv[u] * B_.row(ci[u]);
      S.row(e) = s;
    }
  }
  return S;
}

}  // namespace lga

// The quadratic reward model r = φᵀKφ fitted from sufficient statistics.
#include "lga/batch/quadratic_reward_model.hpp"

#include <cmath>
#include <stdexcept>

#include "lga/errors.hpp"

namespace lga {

Matrix theta_to_K(const RewardStatistics& s, const Vector& theta) {
  require(s.design() == RewardDesign::Quadratic, "statistics must be of design 'quadratic'");
  require(theta.size() == s.n_parameters(), "theta must have ", s.n_parameters(), " entries, got ", theta.size());
  const Index p = s.n_context_features(), m = s.n_action_features(), d = p + m;
  Matrix K = Matrix::Zero(d, d);
  for (Index i = 0; i < p; ++i)
    for (Index j = i; j < p; ++j) K(i, j) = K(j, i) = theta[s.cc_index(i, j)];
  for (Index i = 0; i < p; ++i)
    for (Index k = 0; k < m; ++k) K(i, p + k) = K(p + k, i) = theta[s.ca_index(i, k)];
  for (Index k = 0; k < m; ++k)
    for (Index l = k; l < m; ++l) {
      if (s.one_hot_actions() && l != k) continue;
      K(p + k, p + l) = K(p + l, p + k) = theta[s.aa_index(k, l)];
    }
  return K;
}

Vector K_to_theta(const RewardStatistics& s, const Matrix& K) {
  const Index p = s.n_context_features(), m = s.n_action_features();
  require(K.rows() == p + m && K.cols() == p + m, "K must be ", p + m, "x", p + m, ", got ", K.rows(), "x", K.cols());
  Vector theta(s.n_parameters());
  for (Index i = 0; i < p; ++i)
    for (Index j = i; j < p; ++j) theta[s.cc_index(i, j)] = K(i, j);
  for (Index i = 0; i < p; ++i)
    for (Index k = 0; k < m; ++k) theta[s.ca_index(i, k)] = K(i, p + k);
  for (Index k = 0; k < m; ++k)
    for (Index l = k; l < m; ++l) {
      if (s.one_hot_actions() && l != k) continue;
      theta[s.aa_index(k, l)] = K(p + k, p + l);
    }
  return theta;
}

void QuadraticRewardModel::apply_ranking_gauge(Matrix& K, Index p, Index c0) {
  const Index m = K.rows() - p;
  require(c0 >= 0 && c0 < p,
          "gauge='ranking' needs a constant context feature (a column equal to 1 in every "
          "event); none was found or given (constant_feature = ",
          c0, ")");
  for (Index k = 0; k < m; ++k)  // Kaa off-diagonals: invisible with one-hot actions
    for (Index l = 0; l < m; ++l)
      if (k != l) K(p + k, p + l) = 0.0;
  for (Index a = 0; a < m; ++a) {  // 2·Kca[c0,a]·1 becomes part of Kaa[a,a]
    K(p + a, p + a) += 2.0 * K(c0, p + a);
    K(c0, p + a) = K(p + a, c0) = 0.0;
  }
  for (Index i = 0; i < p; ++i) {
    if (i == c0) continue;
    double mu = 0.0;  // μ_i = mean over actions of Kca[i,:]
    for (Index a = 0; a < m; ++a) mu += K(i, p + a);
    mu /= static_cast<double>(m);
    for (Index a = 0; a < m; ++a) K(i, p + a) = K(p + a, i) = K(i, p + a) - mu;
    K(c0, i) += mu;  // 2·x_i·μ_i = x_c0 x_i (Kcc[c0,i] + Kcc[i,c0]) gains
    K(i, c0) += mu;
  }
}

QuadraticRewardModel& QuadraticRewardModel::fit(const RewardStatistics& stats, const RewardFitOptions& opt) {
  require(stats.design() == RewardDesign::Quadratic,
          "statistics must be of design 'quadratic' for QuadraticRewardModel, got '", to_string(stats.design()), "'");
  validate_fit_options(opt, true);
  require(stats.n_events() > 0, "cannot fit: the statistics are empty (no events accumulated)");
  if (opt.gauge == "ranking")
    require(stats.one_hot_actions(), "gauge='ranking' needs one-hot actions (integer action indices)");
  const Index c0 = resolve_constant_feature(stats, opt.constant_feature);
  const Index p = stats.n_context_features(), m = stats.n_action_features();
  ParameterFit fit = fit_parameters(stats, opt, c0, [&](const Matrix& T) -> std::function<void(Vector&)> {
    // Whitened contexts ψc' = Tcψc, φ' = T̃φ with T̃ = blockdiag(Tc, I). Gradient descent on θ' of the
    // whitened design, mapped back to K = T̃ᵀK'T̃: ΔK = −η T̃ᵀ(W∘(T̃ Γ T̃ᵀ))T̃, where Γ_ij = ∇θ_ij / w_ij
    // is (1/N)Σ residual·φφᵀ and w_ij = 1 (i = j) or 2 (i < j). Needs only T̃, not its inverse.
    const Index d = p + m;
    Matrix Tt = Matrix::Identity(d, d);
    Tt.topLeftCorner(p, p) = T;
    return [&stats, Tt](Vector& grad) {
      Matrix Gam = theta_to_K(stats, grad);
      Gam.array() *= 0.5;
      Gam.diagonal() *= 2.0;  // Γ = ∇θ / w
      Matrix X = Tt * Gam * Tt.transpose();
      X.array() *= 2.0;
      X.diagonal() *= 0.5;  // W ∘ (T̃ΓT̃ᵀ)
      grad = K_to_theta(stats, Tt.transpose() * X * Tt);
    };
  });
  const Vector& theta = fit.theta;
  Matrix K = theta_to_K(stats, theta);
  if (opt.gauge == "ranking") apply_ranking_gauge(K, p, c0);
  K_ = std::move(K);
  p_ = p;
  m_ = m;
  one_hot_ = stats.one_hot_actions();
  solver_ = opt.solver;
  gauge_ = opt.gauge;
  c0_ = c0;
  lambda_ = fit.lambda;
  n_active_ = fit.n_active;
  T_ = std::move(fit.whitening);
  losses_ = std::move(fit.losses);
  rmse_ = std::sqrt(2.0 * stats.loss(K_to_theta(stats, K_)));
  fitted_ = true;
  return *this;
}

QuadraticRewardModel QuadraticRewardModel::from_matrix(const Matrix& K, Index p, bool one_hot,
                                                       const std::string& solver, const std::string& gauge) {
  require(K.rows() == K.cols(), "K must be square, got ", K.rows(), "x", K.cols());
  require(p >= 1 && p < K.rows(), "n_context_features must be in [1, ", K.rows(), "), got ", p);
  require_finite(K, "K");
  require((K - K.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * std::max(1.0, K.cwiseAbs().maxCoeff()),
          "K must be symmetric");
  QuadraticRewardModel mdl;
  mdl.K_ = K;
  mdl.p_ = p;
  mdl.m_ = K.rows() - p;
  mdl.one_hot_ = one_hot;
  mdl.solver_ = solver;
  mdl.gauge_ = gauge;
  mdl.fitted_ = true;
  return mdl;
}

void QuadraticRewardModel::require_fitted(const char* what) const {
  if (!fitted_) throw NotFittedError(msg("QuadraticRewardModel.", what, ": the model is not fitted; call fit first"));
}

const Matrix& QuadraticRewardModel::K() const {
  require_fitted("K");
  return K_;
}
Matrix QuadraticRewardModel::Kcc() const {
  require_fitted("Kcc");
  return K_.topLeftCorner(p_, p_);
}
Matrix QuadraticRewardModel::Kca() const {
  require_fitted("Kca");
  return K_.topRightCorner(p_, m_);
}
Matrix QuadraticRewardModel::Kaa() const {
  require_fitted("Kaa");
  return K_.bottomRightCorner(m_, m_);
}
Index QuadraticRewardModel::n_context_features() const {
  require_fitted("n_context_features");
  return p_;
}
Index QuadraticRewardModel::n_action_features() const {
  require_fitted("n_action_features");
  return m_;
}
bool QuadraticRewardModel::one_hot_actions() const {
  require_fitted("one_hot_actions");
  return one_hot_;
}
const std::string& QuadraticRewardModel::solver() const {
  require_fitted("solver");
  return solver_;
}
const std::string& QuadraticRewardModel::gauge() const {
  require_fitted("gauge");
  return gauge_;
}
Index QuadraticRewardModel::constant_feature() const {
  require_fitted("constant_feature");
  return c0_;
}
double QuadraticRewardModel::train_rmse() const {
  require_fitted("train_rmse");
  return rmse_;
}
const Matrix& QuadraticRewardModel::whitening() const {
  require_fitted("whitening");
  return T_;
}

Vector QuadraticRewardModel::theta(const RewardStatistics& layout) const {
  require_fitted("theta");
  require(layout.design() == RewardDesign::Quadratic && layout.n_context_features() == p_ &&
              layout.n_action_features() == m_ && layout.one_hot_actions() == one_hot_,
          "layout statistics must have the model's design and dimensions");
  return K_to_theta(layout, K_);
}

Vector QuadraticRewardModel::predict(const ContextBatch& C, const ActionBatch& A) const {
  require_fitted("predict");
  validate_model_inputs(C, A, p_, m_, one_hot_);
  const Index N = C.rows();
  Vector out(N);
#pragma omp parallel
  {
    std::vector<std::int64_t> ci(p_), ai(m_);
    std::vector<double> cv(p_), av(m_);
#pragma omp for schedule(static)
    for (Index e = 0; e < N; ++e) {
      const Index nc = C.nonzeros(e, ci.data(), cv.data());
      const Index na = A.nonzeros(e, ai.data(), av.data());
      double r = 0.0;
      for (Index u = 0; u < nc; ++u) {
        double row = 0.0;  // ψcᵀKccψc
        for (Index v = 0; v < nc; ++v) row += K_(ci[u], ci[v]) * cv[v];
        for (Index k = 0; k < na; ++k) row += 2.0 * K_(ci[u], p_ + ai[k]) * av[k];  // 2ψcᵀKcaψa
        r += cv[u] * row;
      }
      for (Index k = 0; k < na; ++k)  // ψaᵀKaaψa
        for (Index l = 0; l < na; ++l) r += av[k] * K_(p_ + ai[k], p_ + ai[l]) * av[l];
      out[e] = r;
    }
  }
  return out;
}

RowMatrix QuadraticRewardModel::scores(const ContextBatch& C) const {
  require_fitted("scores");
  require(one_hot_, "scores needs a model fitted with one-hot actions (integer action indices)");
  require(C.cols() == p_, "contexts must have ", p_, " feature columns, got ", C.cols());
  const Index N = C.rows();
  RowMatrix S(N, m_);
  const Matrix Kca2 = 2.0 * K_.topRightCorner(p_, m_);
  const Vector kaa = K_.bottomRightCorner(m_, m_).diagonal();
#pragma omp parallel
  {
    std::vector<std::int64_t> ci(p_);
    std::vector<double> cv(p_);
#pragma omp for schedule(static)
    for (Index e = 0; e < N; ++e) {
      const Index nc = C.nonzeros(e, ci.data(), cv.data());
      Eigen::RowVectorXd s = kaa.transpose();  // score(c,a) = 2ψcᵀKca e_a + Kaa[a,a]
      for (Index u = 0; u < nc; ++u) s += cv[u] * Kca2.row(ci[u]);
      S.row(e) = s;
    }
  }
  return S;
}

}  // namespace lga

// Latent Goal Analysis: SVD decomposition of Kca and the choice of v, s (docs/design/lga_batch.md §1–3).
#include "lga/batch/latent_goal_analysis.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <exception>
#include <random>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "lga/batch/reward_solver.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {

// Fitting works on small matrices (d ≈ 200, n ≤ 20). Run it inside an OpenMP team of one whose
// nthreads ICV is 1, so that Eigen's GEMM (nbThreads() = omp_get_max_threads()) and SVD stay
// single-threaded here: on a loaded machine a thread team for a 136×136×20 product spun for ~50×
// the CPU time of the whole fit (bench/bench_lga.py). The ICV is local to this region: no global
// state is touched (Eigen::setNbThreads would be). Exceptions cannot leave an OpenMP region.
template <class F>
void run_serial(F&& f) {
#ifdef _OPENMP
  std::exception_ptr error;
#pragma omp parallel num_threads(1)
  {
    omp_set_num_threads(1);  // the nthreads ICV of this region's task only
    try {
      f();
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
#else
  f();
#endif
}

}  // namespace

GoalSolver parse_goal_solver(const std::string& name) {
  if (name == "lbfgs" || name == "l-bfgs") return GoalSolver::Lbfgs;
  if (name == "paper") return GoalSolver::Paper;
  throw std::invalid_argument(msg("solver must be 'lbfgs' or 'paper', got '", name, "'"));
}

std::string goal_solver_name(GoalSolver solver) { return solver == GoalSolver::Lbfgs ? "lbfgs" : "paper"; }

CostScope parse_cost_scope(const std::string& name) {
  if (name == "projected") return CostScope::Projected;
  if (name == "full") return CostScope::Full;
  throw std::invalid_argument(msg("scope must be 'projected' or 'full', got '", name, "'"));
}

std::string cost_scope_name(CostScope scope) { return scope == CostScope::Projected ? "projected" : "full"; }

LatentGoalAnalysis::LatentGoalAnalysis(LatentGoalAnalysisOptions options) : opt_(options) {}

void LatentGoalAnalysis::require_fitted() const {
  if (!fitted_)
    throw NotFittedError("this LatentGoalAnalysis is not fitted yet: call fit(K, n_context_features) first");
}

LatentGoalAnalysis& LatentGoalAnalysis::fit(const Eigen::Ref<const Matrix>& K, Index n_context_features) {
  run_serial([&] { fit_impl(K, n_context_features); });
  return *this;
}

void LatentGoalAnalysis::fit_impl(const Eigen::Ref<const Matrix>& K, Index n_context_features) {
  // --- options
  require(opt_.n_components >= 0, "n_components must be >= 0, got ", opt_.n_components);
  require(opt_.n_restarts >= 0, "n_restarts must be >= 0, got ", opt_.n_restarts);
  require(opt_.max_iter == -1 || opt_.max_iter >= 0, "max_iter must be >= 0 (or -1 for the default), got ",
          opt_.max_iter);
  require(opt_.tol == -1 || (std::isfinite(opt_.tol) && opt_.tol >= 0),
          "tol must be >= 0 (or -1 for the default), got ", opt_.tol);
  require(std::isfinite(opt_.paper_step) && opt_.paper_step > 0, "paper_step must be positive, got ", opt_.paper_step);
  require(opt_.n_check_samples >= 0, "n_check_samples must be >= 0, got ", opt_.n_check_samples);
  // --- K
  require(K.rows() == K.cols(), "K must be square, got ", K.rows(), "x", K.cols());
  const Index d = K.rows();
  require(d >= 1, "K must not be empty");
  require_finite(K, "K");
  const double kscale = std::max(K.cwiseAbs().maxCoeff(), 1e-300);
  const double asym = (K - K.transpose()).cwiseAbs().maxCoeff();
  require(asym <= 1e-10 * kscale, "K must be symmetric: max |K - K^T| = ", asym,
          " exceeds 1e-10 * max |K| = ", 1e-10 * kscale);
  // Kca (p'×m') needs at least one context and one action feature.
  require(n_context_features >= 1 && n_context_features < d, "n_context_features must be in [1, ", d - 1, "] (K has ",
          d, " rows: at least one context and one action feature), got ", n_context_features);
  fitted_ = false;
  K_ = 0.5 * (K + K.transpose());
  p_ = n_context_features;
  m_ = d - p_;
  const Index n = opt_.n_components;
  const Matrix Kca = K_.topRightCorner(p_, m_);
  // --- thin SVD Kca = U S Vᵀ
  const Index kmin = std::min(p_, m_);
  Matrix Ufull(p_, kmin), Vfull(m_, kmin);
  sigma_.resize(kmin);
  if (kmin > 0) {
    Eigen::BDCSVD<Matrix> svd(Kca, Eigen::ComputeThinU | Eigen::ComputeThinV);
    require(svd.info() == Eigen::Success, "the SVD of Kca failed");
    sigma_ = svd.singularValues();
    Ufull = svd.matrixU();
    Vfull = svd.matrixV();
  }
  const double s1 = kmin > 0 ? sigma_(0) : 0.0;
  rank_ = rank_of_singular_values(sigma_, 1e-10);  // numerical rank: σ_i > 1e-10·σ₁
  require(n <= rank_, "n_components = ", n, " exceeds the numerical rank of Kca (", rank_,
          " singular values above 1e-10 * sigma_1 = ", 1e-10 * s1, ")");
  U_ = Ufull.leftCols(n);          // U'
  V_ = Vfull.leftCols(n);          // V'
  for (Index j = 0; j < n; ++j) {  // sign gauge: largest-|entry| of each column of U' positive
    Index imax = 0;
    U_.col(j).cwiseAbs().maxCoeff(&imax);
    if (U_(imax, j) < 0) U_.col(j) *= -1.0, V_.col(j) *= -1.0;
  }
  // --- the n-dim problem: A = U'ᵀKccU', B = V'ᵀKaaV', D = S'
  const Matrix Kcc = K_.topLeftCorner(p_, p_), Kaa = K_.bottomRightCorner(m_, m_);
  Matrix A = U_.transpose() * Kcc * U_, B = V_.transpose() * Kaa * V_;
  A = 0.5 * (A + A.transpose()).eval();
  B = 0.5 * (B + B.transpose()).eval();
  const Vector D = sigma_.head(n);
  double off_c = 0.0, off_a = 0.0;
  if (opt_.scope == CostScope::Full) {  // ‖Rc‖² = ‖Kcc‖² − ‖A‖² + ‖Rc⁽ⁿ⁾‖²  (same for Ra)
    off_c = std::max(0.0, Kcc.squaredNorm() - A.squaredNorm());
    off_a = std::max(0.0, Kaa.squaredNorm() - B.squaredNorm());
  }
  problem_ = GoalSpaceProblem(A, B, D, opt_.norm, off_c, off_a);
  // --- choose X = v s² vᵀ
  if (opt_.solver == GoalSolver::Lbfgs) {
    LbfgsOptions lo;
    if (opt_.tol >= 0) lo.gradient_tol = opt_.tol;
    if (opt_.max_iter >= 0) lo.max_iter = static_cast<int>(std::min<long long>(opt_.max_iter, 1 << 30));
    lo.seed = opt_.seed;
    // Spurious stationary points exist when A and B are both indefinite: add seeded random starts.
    const bool indefinite = n > 0 && !is_positive_semidefinite(A, s1) && !is_positive_semidefinite(B, s1);
    lo.n_starts = indefinite ? 1 + opt_.n_restarts : 1;
    solution_ = solve_lbfgs(problem_, lo);
  } else {
    PaperSolverOptions po;
    po.step = opt_.paper_step;
    if (opt_.tol >= 0) po.tol = opt_.tol;
    if (opt_.max_iter >= 0) po.max_iter = opt_.max_iter;
    solution_ = solve_paper(problem_, po);
  }
  X_ = solution_.X;
  v_ = solution_.v;
  s_ = solution_.s;
  fitted_ = true;
  build_factors();
}

void LatentGoalAnalysis::set_latent_basis(const Matrix& v, const Vector& s) {
  require_fitted();
  const Index n = U_.cols();
  require(v.rows() == n && v.cols() == n, "v must be ", n, "x", n, ", got ", v.rows(), "x", v.cols());
  require(s.size() == n, "s must have length ", n, ", got ", s.size());
  require_finite(v, "v");
  require_finite(s, "s");
  for (Index k = 0; k < n; ++k) require(s(k) > 0, "s must be positive, got s[", k, "] = ", s(k));
  const double orth = n > 0 ? (v.transpose() * v - Matrix::Identity(n, n)).cwiseAbs().maxCoeff() : 0.0;
  require(orth <= 1e-8, "v must be orthonormal, max |v^T v - I| = ", orth);
  v_ = v;
  s_ = s;
  X_ = v * s.array().square().matrix().asDiagonal() * v.transpose();  // X = v s² vᵀ
  X_ = 0.5 * (X_ + X_.transpose()).eval();
  run_serial([&] { build_factors(); });
}

void LatentGoalAnalysis::build_factors() {
  const Index n = U_.cols();
  const Vector D = sigma_.head(n);
  // Pa = s vᵀ, Pc = s⁻¹ vᵀ D (u = I);  H = Pc U'ᵀ, M = Pa V'ᵀ
  const Matrix Pa = s_.asDiagonal() * v_.transpose();
  const Matrix Pc = s_.cwiseInverse().asDiagonal() * v_.transpose() * D.asDiagonal();
  H_ = Pc * U_.transpose();
  M_ = Pa * V_.transpose();
  // Rc = Kcc + HᵀH, Ra = Kaa + MᵀM (full, untruncated Kcc, Kaa)
  Rc_ = K_.topLeftCorner(p_, p_) + H_.transpose() * H_;
  Ra_ = K_.bottomRightCorner(m_, m_) + M_.transpose() * M_;
  Rc_ = 0.5 * (Rc_ + Rc_.transpose()).eval();
  Ra_ = 0.5 * (Ra_ + Ra_.transpose()).eval();
  // --- self-checks
  const double s1 = sigma_.size() > 0 ? sigma_(0) : 0.0;
  check_ = LgaSelfCheck{};
  if (n > 0 && s1 > 0) {
    const Matrix Kn = U_ * D.asDiagonal() * V_.transpose();  // U'S'V'ᵀ
    check_.factorization = (H_.transpose() * M_ - Kn).norm() / s1;
  }
  if (opt_.n_check_samples > 0) {
    std::mt19937_64 rng(opt_.seed ^ 0x9e3779b97f4a7c15ULL);
    std::normal_distribution<double> normal(0.0, 1.0);
    RowMatrix pc(opt_.n_check_samples, p_), pa(opt_.n_check_samples, m_);
    for (Index i = 0; i < pc.rows(); ++i) {
      for (Index j = 0; j < p_; ++j) pc(i, j) = normal(rng);
      for (Index j = 0; j < m_; ++j) pa(i, j) = normal(rng);
    }
    const Vector r = reward(pc, pa), rn = truncated_reward(pc, pa);
    const double kn = std::max(K_.norm(), 1e-300);
    double worst = 0.0;
    for (Index i = 0; i < r.size(); ++i) {
      const double phi2 = std::max(pc.row(i).squaredNorm() + pa.row(i).squaredNorm(), 1e-300);
      worst = std::max(worst, std::abs(r(i) - rn(i)) / (kn * phi2));
    }
    check_.reward = worst;
  }
  if (n > 0) {
    auto [lhs, rhs] = problem_.stationarity(X_);  // X Ga X vs D Gc D
    check_.stationarity = (lhs - rhs).norm() / std::max(rhs.norm(), 1e-300);
  }
}

// --- accessors
const Matrix& LatentGoalAnalysis::K() const { return require_fitted(), K_; }
Index LatentGoalAnalysis::n_context_features() const { return require_fitted(), p_; }
Index LatentGoalAnalysis::n_action_features() const { return require_fitted(), m_; }
Index LatentGoalAnalysis::n_components() const { return require_fitted(), U_.cols(); }
Index LatentGoalAnalysis::rank() const { return require_fitted(), rank_; }
Matrix LatentGoalAnalysis::Kcc() const { return require_fitted(), Matrix(K_.topLeftCorner(p_, p_)); }
Matrix LatentGoalAnalysis::Kca() const { return require_fitted(), Matrix(K_.topRightCorner(p_, m_)); }
Matrix LatentGoalAnalysis::Kaa() const { return require_fitted(), Matrix(K_.bottomRightCorner(m_, m_)); }
const Vector& LatentGoalAnalysis::singular_values() const { return require_fitted(), sigma_; }
const Matrix& LatentGoalAnalysis::U() const { return require_fitted(), U_; }
const Matrix& LatentGoalAnalysis::V() const { return require_fitted(), V_; }
const Matrix& LatentGoalAnalysis::X() const { return require_fitted(), X_; }
const Matrix& LatentGoalAnalysis::v() const { return require_fitted(), v_; }
const Vector& LatentGoalAnalysis::s() const { return require_fitted(), s_; }
const Matrix& LatentGoalAnalysis::H() const { return require_fitted(), H_; }
const Matrix& LatentGoalAnalysis::M() const { return require_fitted(), M_; }
const Matrix& LatentGoalAnalysis::Rc() const { return require_fitted(), Rc_; }
const Matrix& LatentGoalAnalysis::Ra() const { return require_fitted(), Ra_; }
const GoalSpaceSolution& LatentGoalAnalysis::solution() const { return require_fitted(), solution_; }
const LgaSelfCheck& LatentGoalAnalysis::self_check() const { return require_fitted(), check_; }
const GoalSpaceProblem& LatentGoalAnalysis::problem() const { return require_fitted(), problem_; }

// --- row-wise maps
namespace {

template <class C>
void check_cols(const C& x, Index cols, const char* name, const char* what) {
  require(x.cols() == cols, name, " must have ", cols, " columns (", what, "), got ", x.cols());
}

void check_dense(const Eigen::Ref<const RowMatrix>& x, Index cols, const char* name, const char* what) {
  check_cols(x, cols, name, what);
  require_finite(x, name);
}

// A CSR matrix from outside (scipy's constructor accepts any indices) is checked before any product
// reads through its index arrays: row pointers within [0, nnz] and non-decreasing, columns in [0, cols).
void check_sparse(const SparseRowMatrix& x, Index cols, const char* name, const char* what) {
  check_cols(x, cols, name, what);
  if (x.isCompressed()) {
    const auto* outer = x.outerIndexPtr();
    require(outer[0] == 0 && outer[x.outerSize()] == x.nonZeros(), name,
            " has inconsistent row pointers (indptr[0] = ", outer[0], ", indptr[-1] = ", outer[x.outerSize()],
            ", nnz = ", x.nonZeros(), ")");
    for (Index i = 0; i < x.outerSize(); ++i)
      require(outer[i + 1] >= outer[i], name, " has decreasing row pointers at row ", i, " (indptr ", outer[i], " > ",
              outer[i + 1], ")");
  }
  for (Index i = 0; i < x.outerSize(); ++i)
    for (SparseRowMatrix::InnerIterator it(x, i); it; ++it)
      if (it.col() < 0 || it.col() >= cols)
        throw std::out_of_range(
            msg(name, " has a column index ", it.col(), " outside 0..", cols - 1, " (row ", i, ")"));
  for (Index k = 0; k < x.nonZeros(); ++k)
    require(std::isfinite(x.valuePtr()[k]), name, " contains a non-finite value (", x.valuePtr()[k], ")");
}

// Row-wise quadratic forms x_iᵀ R x_i.
Vector quad_rows(const Eigen::Ref<const RowMatrix>& x, const Matrix& R) {
  const RowMatrix T = x * R;
  return T.cwiseProduct(x).rowwise().sum();
}

Vector quad_rows(const SparseRowMatrix& x, const Matrix& R) {
  const RowMatrix T = x * R;
  Vector out = Vector::Zero(x.rows());
  for (Index i = 0; i < x.outerSize(); ++i)
    for (SparseRowMatrix::InnerIterator it(x, i); it; ++it) out(i) += it.value() * T(i, it.col());
  return out;
}

void check(const Eigen::Ref<const RowMatrix>& x, Index cols, const char* name, const char* what) {
  check_dense(x, cols, name, what);
}
void check(const SparseRowMatrix& x, Index cols, const char* name, const char* what) {
  check_sparse(x, cols, name, what);
}

}  // namespace

template <class C>
RowMatrix LatentGoalAnalysis::goals_impl(const C& psi_c) const {
  require_fitted();
  check(psi_c, p_, "psi_c", "n_context_features");
  return RowMatrix(psi_c * H_.transpose());  // ĥ(c) = Hψ_c, row-wise
}

template <class C>
Vector LatentGoalAnalysis::context_cost_impl(const C& psi_c) const {
  require_fitted();
  check(psi_c, p_, "psi_c", "n_context_features");
  return quad_rows(psi_c, Rc_);  // ê_c = ψ_cᵀRcψ_c
}

template <class C>
Vector LatentGoalAnalysis::reward_impl(const C& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const {
  require_fitted();
  check(psi_c, p_, "psi_c", "n_context_features");
  check_dense(psi_a, m_, "psi_a", "n_action_features");
  require(psi_c.rows() == psi_a.rows(), "psi_c and psi_a must have the same number of rows, got ", psi_c.rows(),
          " and ", psi_a.rows());
  const RowMatrix h = psi_c * H_.transpose(), f = psi_a * M_.transpose();
  // r̂ = −‖ĥ − f̂‖² + ê_c + ê_a
  return -(h - f).rowwise().squaredNorm() + quad_rows(psi_c, Rc_) + quad_rows(psi_a, Ra_);
}

template <class C>
RowMatrix LatentGoalAnalysis::policy_impl(const C& psi_c, const Eigen::Ref<const RowMatrix>& psi_a,
                                          bool with_action_cost) const {
  require_fitted();
  check(psi_c, p_, "psi_c", "n_context_features");
  check_dense(psi_a, m_, "psi_a", "n_action_features");
  const RowMatrix h = psi_c * H_.transpose();  // ĥ (N×n)
  const RowMatrix f = psi_a * M_.transpose();  // f̂ (m×n)
  const Vector ec = quad_rows(psi_c, Rc_);     // ê_c
  // −‖ĥ − f̂‖² = −‖ĥ‖² + 2ĥ·f̂ − ‖f̂‖²
  RowMatrix S = 2.0 * h * f.transpose();
  const Vector hn = h.rowwise().squaredNorm();
  Vector col = -f.rowwise().squaredNorm();
  if (with_action_cost) col += quad_rows(psi_a, Ra_);  // + ê_a
  S.colwise() += ec - hn;
  S.rowwise() += col.transpose();
  return S;
}

RowMatrix LatentGoalAnalysis::goals(const Eigen::Ref<const RowMatrix>& psi_c) const { return goals_impl(psi_c); }
RowMatrix LatentGoalAnalysis::goals(const SparseRowMatrix& psi_c) const { return goals_impl(psi_c); }
RowMatrix LatentGoalAnalysis::outcomes(const Eigen::Ref<const RowMatrix>& psi_a) const {
  require_fitted();
  check_dense(psi_a, m_, "psi_a", "n_action_features");
  return RowMatrix(psi_a * M_.transpose());  // f̂(a) = Mψ_a
}
Vector LatentGoalAnalysis::context_cost(const Eigen::Ref<const RowMatrix>& psi_c) const {
  return context_cost_impl(psi_c);
}
Vector LatentGoalAnalysis::context_cost(const SparseRowMatrix& psi_c) const { return context_cost_impl(psi_c); }
Vector LatentGoalAnalysis::action_cost(const Eigen::Ref<const RowMatrix>& psi_a) const {
  require_fitted();
  check_dense(psi_a, m_, "psi_a", "n_action_features");
  return quad_rows(psi_a, Ra_);  // ê_a = ψ_aᵀRaψ_a
}
Vector LatentGoalAnalysis::reward(const Eigen::Ref<const RowMatrix>& psi_c,
                                  const Eigen::Ref<const RowMatrix>& psi_a) const {
  return reward_impl(psi_c, psi_a);
}
Vector LatentGoalAnalysis::reward(const SparseRowMatrix& psi_c, const Eigen::Ref<const RowMatrix>& psi_a) const {
  return reward_impl(psi_c, psi_a);
}
RowMatrix LatentGoalAnalysis::policy_scores(const Eigen::Ref<const RowMatrix>& psi_c,
                                            const Eigen::Ref<const RowMatrix>& psi_a, bool with_action_cost) const {
  return policy_impl(psi_c, psi_a, with_action_cost);
}
RowMatrix LatentGoalAnalysis::policy_scores(const SparseRowMatrix& psi_c, const Eigen::Ref<const RowMatrix>& psi_a,
                                            bool with_action_cost) const {
  return policy_impl(psi_c, psi_a, with_action_cost);
}

Vector LatentGoalAnalysis::truncated_reward(const Eigen::Ref<const RowMatrix>& psi_c,
                                            const Eigen::Ref<const RowMatrix>& psi_a) const {
  require_fitted();
  check_dense(psi_c, p_, "psi_c", "n_context_features");
  check_dense(psi_a, m_, "psi_a", "n_action_features");
  require(psi_c.rows() == psi_a.rows(), "psi_c and psi_a must have the same number of rows, got ", psi_c.rows(),
          " and ", psi_a.rows());
  const Index n = U_.cols();
  // φᵀK_nφ = ψ_cᵀKccψ_c + 2ψ_cᵀU'S'V'ᵀψ_a + ψ_aᵀKaaψ_a
  const RowMatrix cu = psi_c * U_, av = psi_a * V_;
  Vector cross = Vector::Zero(psi_c.rows());
  if (n > 0) cross = (cu * sigma_.head(n).asDiagonal()).cwiseProduct(av).rowwise().sum();
  return quad_rows(psi_c, Matrix(K_.topLeftCorner(p_, p_))) + 2.0 * cross +
         quad_rows(psi_a, Matrix(K_.bottomRightCorner(m_, m_)));
}

}  // namespace lga

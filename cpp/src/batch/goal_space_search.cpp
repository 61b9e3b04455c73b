// The constrained gradient search for v and s (paper Sec. III-C; docs/design/lga_batch.md §3).
#include "lga/batch/goal_space_search.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include "lga/errors.hpp"

namespace lga {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require_square(const Matrix& M, Index n, const char* name) {
  require(M.rows() == n && M.cols() == n, name, " must be ", n, "x", n, ", got ", M.rows(), "x", M.cols());
}

void require_symmetric(const Matrix& M, const char* name) {
  if (M.size() == 0) return;
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff());
  const double asym = (M - M.transpose()).cwiseAbs().maxCoeff();
  require(asym <= 1e-10 * scale, name, " must be symmetric, max |", name, " - ", name, "^T| = ", asym);
}

// Pack / unpack the lower triangle of an n×n matrix (column-major order).
Vector pack_lower(const Matrix& L) {
  const Index n = L.rows();
  Vector x(n * (n + 1) / 2);
  Index k = 0;
  for (Index j = 0; j < n; ++j)
    for (Index i = j; i < n; ++i) x(k++) = L(i, j);
  return x;
}

Matrix unpack_lower(const Vector& x, Index n) {
  Matrix L = Matrix::Zero(n, n);
  Index k = 0;
  for (Index j = 0; j < n; ++j)
    for (Index i = j; i < n; ++i) L(i, j) = x(k++);
  return L;
}

// Sign gauge of eigen/singular vectors: the largest-|entry| of each column positive (first on ties).
template <class M>
void gauge_columns(M& v, M* partner = nullptr) {
  for (Index j = 0; j < v.cols(); ++j) {
    Index imax = 0;
    v.col(j).cwiseAbs().maxCoeff(&imax);
    if (v(imax, j) < 0) {
      v.col(j) *= -1.0;
      if (partner) partner->col(j) *= -1.0;
    }
  }
}

}  // namespace

CostNorm parse_cost_norm(const std::string& name) {
  if (name == "squared-frobenius" || name == "squared_frobenius") return CostNorm::SquaredFrobenius;
  if (name == "frobenius") return CostNorm::Frobenius;
  if (name == "spectral" || name == "l2" || name == "2")
    throw std::invalid_argument(msg("norm '", name,
                                    "' is not supported: the minimiser of the spectral norm is not unique; "
                                    "use 'squared-frobenius' (default) or 'frobenius'"));
  throw std::invalid_argument(msg("norm must be 'squared-frobenius' or 'frobenius', got '", name, "'"));
}

std::string cost_norm_name(CostNorm norm) {
  return norm == CostNorm::SquaredFrobenius ? "squared-frobenius" : "frobenius";
}

GoalSpaceProblem::GoalSpaceProblem(const Matrix& A, const Matrix& B, const Vector& d, CostNorm norm, double offset_c,
                                   double offset_a)
    : A_(A), B_(B), d_(d), norm_(norm), offset_c_(offset_c), offset_a_(offset_a) {
  const Index n = d.size();
  require_square(A, n, "A");
  require_square(B, n, "B");
  require_finite(A, "A");
  require_finite(B, "B");
  require_finite(d, "d");
  require_symmetric(A, "A");
  require_symmetric(B, "B");
  for (Index i = 0; i < n; ++i)
    require(d(i) > 0, "d (the singular values S') must be positive, got d[", i, "] = ", d(i));
  require_finite(offset_c, "offset_c");
  require_finite(offset_a, "offset_a");
  require(offset_c >= 0 && offset_a >= 0, "offsets must be >= 0, got offset_c = ", offset_c, ", offset_a = ", offset_a);
  A_ = 0.5 * (A_ + A_.transpose()).eval();
  B_ = 0.5 * (B_ + B_.transpose()).eval();
}

GoalSpaceProblem GoalSpaceProblem::scaled(double c) const {
  require(std::isfinite(c) && c > 0, "scale c must be positive and finite, got ", c);
  GoalSpaceProblem p = *this;
  p.A_ /= c;
  p.B_ /= c;
  p.d_ /= c;
  p.offset_c_ /= c * c;
  p.offset_a_ /= c * c;
  return p;
}

double GoalSpaceProblem::norm_value(const Matrix& R, double offset) const {
  const double sq = offset + R.squaredNorm();
  return norm_ == CostNorm::SquaredFrobenius ? sq : std::sqrt(sq);
}

Matrix GoalSpaceProblem::norm_gradient(const Matrix& R, double offset) const {
  if (norm_ == CostNorm::SquaredFrobenius) return 2.0 * R;  // G = 2R
  const double nv = std::sqrt(offset + R.squaredNorm());
  if (nv == 0.0) return Matrix::Zero(R.rows(), R.cols());  // a subgradient at R = 0
  return R / nv;                                           // G = R / ‖R‖_F
}

std::pair<Matrix, Matrix> GoalSpaceProblem::cost_matrices(const Matrix& X) const {
  require_square(X, n(), "X");
  require_finite(X, "X");
  Eigen::LLT<Matrix> llt(0.5 * (X + X.transpose()));
  require(llt.info() == Eigen::Success, "X must be symmetric positive definite");
  const Matrix DXiD = d_.asDiagonal() * llt.solve(Matrix(d_.asDiagonal()));  // D X⁻¹ D
  Matrix Rc = A_ + 0.5 * (DXiD + DXiD.transpose());                          // Rc⁽ⁿ⁾ = A + D X⁻¹ D
  Matrix Ra = B_ + X;                                                        // Ra⁽ⁿ⁾ = B + X
  return {Rc, Ra};
}

bool GoalSpaceProblem::objective_and_gradient(const Matrix& X, double& value, Matrix& grad) const {
  if (X.rows() != n() || X.cols() != n() || !X.allFinite()) return false;
  const Matrix Xs = 0.5 * (X + X.transpose());
  Eigen::LLT<Matrix> llt(Xs);
  if (llt.info() != Eigen::Success) return false;
  const Matrix Xi = llt.solve(Matrix::Identity(n(), n()));
  Matrix Rc = A_ + d_.asDiagonal() * Xi * d_.asDiagonal();  // A + D X⁻¹ D
  Rc = 0.5 * (Rc + Rc.transpose()).eval();
  const Matrix Ra = B_ + Xs;  // B + X
  const double v = norm_value(Rc, offset_c_) + norm_value(Ra, offset_a_);
  if (!std::isfinite(v)) return false;
  const Matrix Gc = norm_gradient(Rc, offset_c_), Ga = norm_gradient(Ra, offset_a_);
  Matrix g = Ga - Xi * d_.asDiagonal() * Gc * d_.asDiagonal() * Xi;  // ∇_X E = Ga − X⁻¹DGcDX⁻¹
  g = 0.5 * (g + g.transpose()).eval();
  if (!g.allFinite()) return false;
  value = v;
  grad = g;
  return true;
}

double GoalSpaceProblem::objective(const Matrix& X) const {
  require_square(X, n(), "X");
  double v;
  Matrix g;
  return objective_and_gradient(X, v, g) ? v : kInf;
}

Matrix GoalSpaceProblem::gradient(const Matrix& X) const {
  require_square(X, n(), "X");
  double v;
  Matrix g;
  require(objective_and_gradient(X, v, g), "X must be finite, symmetric positive definite");
  return g;
}

double GoalSpaceProblem::objective_L(const Matrix& L) const {
  require_square(L, n(), "L");
  const Matrix Lt = L.triangularView<Eigen::Lower>();
  return objective(Lt * Lt.transpose());
}

Matrix GoalSpaceProblem::gradient_L(const Matrix& L) const {
  require_square(L, n(), "L");
  const Matrix Lt = L.triangularView<Eigen::Lower>();
  const Matrix G = gradient(Lt * Lt.transpose());
  return Matrix((2.0 * G * Lt).triangularView<Eigen::Lower>());  // ∇_L E = 2·tril(∇_X E · L)
}

double GoalSpaceProblem::objective_vs(const Matrix& v, const Vector& s) const {
  require_square(v, n(), "v");
  require(s.size() == n(), "s must have length ", n(), ", got ", s.size());
  if (!v.allFinite() || !s.allFinite() || (s.array() == 0).any()) return kInf;
  const Vector s2 = s.array().square();
  const Matrix Dv = d_.asDiagonal() * v;
  const Matrix Rc = A_ + Dv * s2.cwiseInverse().asDiagonal() * Dv.transpose();  // A + D v s⁻² vᵀ D
  const Matrix Ra = B_ + v * s2.asDiagonal() * v.transpose();                   // B + v s² vᵀ
  const double e = norm_value(Rc, offset_c_) + norm_value(Ra, offset_a_);
  return std::isfinite(e) ? e : kInf;
}

std::pair<Matrix, Vector> GoalSpaceProblem::gradient_vs(const Matrix& v, const Vector& s) const {
  require_square(v, n(), "v");
  require(s.size() == n(), "s must have length ", n(), ", got ", s.size());
  require_finite(v, "v");
  require_finite(s, "s");
  require(!(s.array() == 0).any(), "s must have no zero entry");
  const Vector s2 = s.array().square();
  const Matrix Dv = d_.asDiagonal() * v;
  const Matrix Rc = A_ + Dv * s2.cwiseInverse().asDiagonal() * Dv.transpose();
  const Matrix Ra = B_ + v * s2.asDiagonal() * v.transpose();
  const Matrix Gc = norm_gradient(Rc, offset_c_), Ga = norm_gradient(Ra, offset_a_);
  const Matrix DGcD = d_.asDiagonal() * Gc * d_.asDiagonal();
  // ∂E/∂v = 2(D Gc D v s⁻² + Ga v s²)
  Matrix gv = 2.0 * (DGcD * v * s2.cwiseInverse().asDiagonal() + Ga * v * s2.asDiagonal());
  // ∂E/∂s_k = 2(s_k [vᵀ Ga v]_kk − s_k⁻³ [vᵀ D Gc D v]_kk)
  const Vector ga = (v.transpose() * Ga * v).diagonal();
  const Vector gc = (v.transpose() * DGcD * v).diagonal();
  Vector gs(n());
  for (Index k = 0; k < n(); ++k) gs(k) = 2.0 * (s(k) * ga(k) - gc(k) / (s(k) * s(k) * s(k)));
  return {gv, gs};
}

std::pair<Matrix, Matrix> GoalSpaceProblem::stationarity(const Matrix& X) const {
  auto [Rc, Ra] = cost_matrices(X);
  const Matrix Gc = norm_gradient(Rc, offset_c_), Ga = norm_gradient(Ra, offset_a_);
  return {X * Ga * X, d_.asDiagonal() * Gc * d_.asDiagonal()};  // X Ga X  vs  D Gc D
}

bool is_positive_semidefinite(const Matrix& A, double scale, double tol) {
  if (A.rows() == 0) return true;
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (A + A.transpose()), Eigen::EigenvaluesOnly);
  return es.eigenvalues().minCoeff() >= -tol * std::max(scale, std::numeric_limits<double>::min());
}

void factor_spd(const Matrix& X, Matrix& v, Vector& s) {
  require(X.rows() == X.cols(), "X must be square, got ", X.rows(), "x", X.cols());
  require_finite(X, "X");
  const Index n = X.rows();
  Eigen::SelfAdjointEigenSolver<Matrix> es(0.5 * (X + X.transpose()));
  require(es.info() == Eigen::Success, "eigendecomposition of X failed");
  const Vector lam = es.eigenvalues();  // ascending
  v.resize(n, n);
  s.resize(n);
  for (Index k = 0; k < n; ++k) {
    const Index src = n - 1 - k;  // descending s
    require(lam(src) > 0, "X must be positive definite, got eigenvalue ", lam(src));
    s(k) = std::sqrt(lam(src));  // s = √eigenvalues
    v.col(k) = es.eigenvectors().col(src);
  }
  gauge_columns(v);
}

namespace {

// Evaluate Ê and its gradient in the packed-L variables; false if X = LLᵀ is not SPD.
// E as a function of the packed lower triangle of L̃, with X = LLᵀ and L = L̃W, W = diag(w): a
// fixed diagonal preconditioner. With w_j = d̂_j^{-1/2} the map dL̃ ↦ dX is the identity
// (dX = dL̃ + dL̃ᵀ) at X = D̂, where the Hessian of E in X is well conditioned (A = B = 0: X* = D̂):
// the plain X = LLᵀ form has a Hessian conditioned like d₁/dₙ (σ₁/σₙ of Kca), which stalled L-BFGS
// at max_iter for σ₈/σ₁ ≈ 6e-4.
struct LForm {
  const GoalSpaceProblem& p;
  Index n;
  Vector w;
  Matrix L_of(const Vector& x) const { return unpack_lower(x, n) * w.asDiagonal(); }
  bool eval(const Vector& x, double& f, Vector& g, Matrix* gradX = nullptr) const {
    const Matrix L = L_of(x);
    Matrix G;
    if (!p.objective_and_gradient(L * L.transpose(), f, G)) return false;
    // ∇_L = 2·tril(∇_X L), ∇_L̃ = ∇_L W
    g = pack_lower(Matrix(Matrix((2.0 * G * L).triangularView<Eigen::Lower>()) * w.asDiagonal()));
    if (gradX) *gradX = G;
    return true;
  }
};

// ‖∇_X E‖_F relative to the size of its two terms Ga and X⁻¹DGcDX⁻¹ (scale-free cancellation measure).
double relative_gradient(const GoalSpaceProblem& p, const Matrix& X, const Matrix& gradX) {
  const Matrix Rc = p.cost_matrices(X).first;
  const Matrix Xi = Eigen::LLT<Matrix>(X).solve(Matrix::Identity(X.rows(), X.cols()));
  const Matrix Gc = p.norm_gradient(Rc, p.offset_c());
  const Matrix term_c = Xi * p.d().asDiagonal() * Gc * p.d().asDiagonal() * Xi;
  const Matrix term_a = gradX + term_c;  // = Ga
  const double den = term_a.norm() + term_c.norm();
  return den > 0 ? gradX.norm() / den : 0.0;
}

// ---- the strong-Wolfe line search, in steps ----------------------------------------------------------------
// φ(α) = Ê(x + α·dir) and φ'(α) = ∇Ê(x + α·dir)·dir; counts the evaluations (evals over the whole search,
// local_evals of this line search). φ = φ' = +inf where X = LLᵀ is not SPD.
struct LineFunction {
  const LForm& F;
  const Vector& x;
  const Vector& dir;
  int& evals;
  int local_evals = 0;
  bool operator()(double a, double& fa, Vector& ga, double& dfa) {
    ++evals;
    ++local_evals;
    Vector xa = x + a * dir;
    if (!F.eval(xa, fa, ga)) {
      fa = kInf;
      dfa = kInf;
      return false;
    }
    dfa = ga.dot(dir);
    return true;
  }
};

// The acceptance tests relative to φ(0) = f0, φ'(0) = dphi0 < 0; eps_f: the round-off level of φ.
struct WolfeTests {
  static constexpr double c1 = 1e-4, c2 = 0.9, delta_hz = 0.1;
  double f0, dphi0, eps_f;
  // Sufficient decrease: Armijo, or approximately (flat E, derivative not yet strongly positive).
  bool sufficient_decrease(double a, double fa, double da) const {
    if (!std::isfinite(fa)) return false;
    if (fa <= f0 + c1 * a * dphi0) return true;
    return fa <= f0 + eps_f && da <= (2 * delta_hz - 1) * dphi0;
  }
  // "a is no better than b": by value, or by the derivative sign when both values are flat.
  bool not_better(double fa, double da, double fb) const {
    if (!std::isfinite(fa)) return true;
    if (std::abs(fa - fb) <= eps_f) return da >= 0;
    return fa >= fb;
  }
  // Strong curvature condition |φ'(α)| ≤ c2 |φ'(0)|.
  bool curvature(double da) const { return std::abs(da) <= -c2 * dphi0; }
};

// Minimiser of the cubic through (a, fa, da), (b, fb, db), safeguarded into the middle 80% of [a, b]; else
// the secant on the derivative (the only information left when f is flat); else the midpoint.
double safeguarded_cubic_min(double a, double fa, double da, double b, double fb, double db) {
  const double lo = std::min(a, b), hi = std::max(a, b);
  if (std::isfinite(fb) && std::isfinite(db)) {
    const double d1 = da + db - 3.0 * (fa - fb) / (a - b);
    const double disc = d1 * d1 - da * db;
    if (disc >= 0) {
      const double d2 = std::copysign(std::sqrt(disc), b - a);
      const double t = b - (b - a) * (db + d2 - d1) / (db - da + 2.0 * d2);
      if (std::isfinite(t) && t > lo + 0.1 * (hi - lo) && t < hi - 0.1 * (hi - lo)) return t;
    }
    if (std::isfinite(da) && da != db) {
      const double t = a - da * (b - a) / (db - da);
      if (std::isfinite(t) && t > lo + 0.1 * (hi - lo) && t < hi - 0.1 * (hi - lo)) return t;
    }
  }
  return 0.5 * (a + b);
}

// The step of the smallest φ seen (the fallback when no strong-Wolfe point is found).
struct BestStep {
  double a, f;
  Vector g;
  void remember(double at, double fa, const Vector& ga) {
    if (fa < f) {
      a = at;
      f = fa;
      g = ga;
    }
  }
};

// An interval [lo, hi] (either order) known to contain acceptable steps, with φ and φ' at both ends.
struct Bracket {
  double lo, flo, dlo, hi, fhi, dhi;
};

// Phase 1 (Alg. 3.5): α = alpha0, 2.5 α, ... until a step is accepted (true, in a, fa, ga) or an interval
// is bracketed (false with bracketed = true) or the evaluations run out (false).
bool extrapolate(LineFunction& phi, const WolfeTests& W, BestStep& best, double alpha0, int max_evals, Bracket& br,
                 bool& bracketed, double& a, double& fa, Vector& ga) {
  double a_prev = 0.0, f_prev = W.f0, d_prev = W.dphi0;
  a = alpha0;
  for (int it = 0; phi.local_evals < max_evals; ++it) {
    double da;
    phi(a, fa, ga, da);
    if (std::isfinite(fa)) best.remember(a, fa, ga);
    if (!W.sufficient_decrease(a, fa, da) || (it > 0 && W.not_better(fa, da, f_prev))) {
      br = Bracket{a_prev, f_prev, d_prev, a, fa, da};
      bracketed = true;
      return false;
    }
    if (W.curvature(da)) return true;
    if (da >= 0) {
      br = Bracket{a, fa, da, a_prev, f_prev, d_prev};
      bracketed = true;
      return false;
    }
    a_prev = a, f_prev = fa, d_prev = da;
    a *= 2.5;  // extrapolate
  }
  return false;
}

// Phase 2 (Alg. 3.6, "zoom"): shrink the bracket by safeguarded cubic steps until a step is accepted (true,
// in a, fa, ga) or the bracket collapses or the evaluations run out (false, br the last bracket).
bool zoom(LineFunction& phi, const WolfeTests& W, BestStep& best, int max_evals, Bracket& br, double& a, double& fa,
          Vector& ga) {
  while (phi.local_evals < max_evals && std::abs(br.hi - br.lo) > 1e-16 * std::max(1.0, std::abs(br.lo))) {
    const double aj = safeguarded_cubic_min(br.lo, br.flo, br.dlo, br.hi, br.fhi, br.dhi);
    double fj, dj;
    Vector gj;
    phi(aj, fj, gj, dj);
    if (std::isfinite(fj)) best.remember(aj, fj, gj);
    if (!W.sufficient_decrease(aj, fj, dj) || W.not_better(fj, dj, br.flo)) {
      br.hi = aj, br.fhi = fj, br.dhi = dj;
    } else {
      if (W.curvature(dj)) {
        a = aj, fa = fj, ga = gj;
        return true;
      }
      if (dj * (br.hi - br.lo) >= 0) br.hi = br.lo, br.fhi = br.flo, br.dhi = br.dlo;
      br.lo = aj, br.flo = fj, br.dlo = dj;
    }
  }
  return false;
}

// Strong-Wolfe line search (Nocedal & Wright, Alg. 3.5/3.6) with safeguarded cubic interpolation and
// Hager–Zhang's approximate-Wolfe acceptance: once E is flat to round-off (|φ(α) − φ(0)| ≤ ε|φ(0)|)
// the function values carry no information and the search is steered by the sign of φ'(α) alone,
// which lets L-BFGS drive the relative gradient to 1e-10 (a value-based search stalls near √eps).
// Returns the accepted step (0 if none was found); updates x_new, f_new, g_new.
double wolfe_line_search(const LForm& F, const Vector& x, double f0, const Vector& g0, const Vector& dir, double alpha0,
                         Vector& x_new, double& f_new, Vector& g_new, int& evals) {
  constexpr int kMaxEvals = 40;
  const double dphi0 = g0.dot(dir);
  if (!(dphi0 < 0)) return 0.0;
  const WolfeTests W{f0, dphi0, 1e-12 * std::max(std::abs(f0), 1e-300)};
  LineFunction phi{F, x, dir, evals};
  BestStep best{0.0, f0, g0};
  Bracket br{0, f0, dphi0, 0, 0, 0};
  bool bracketed = false;
  double a, fa;
  Vector ga;
  if (extrapolate(phi, W, best, alpha0, kMaxEvals, br, bracketed, a, fa, ga) ||
      (bracketed && zoom(phi, W, best, kMaxEvals, br, a, fa, ga))) {
    x_new = x + a * dir, f_new = fa, g_new = ga;
    return a;
  }
  // Flat E: accept the bracket end with the smallest |φ'| that still decreases approximately.
  if (bracketed && br.lo > 0 && std::isfinite(br.flo) && br.flo <= f0 + W.eps_f && std::abs(br.dlo) < -dphi0) {
    x_new = x + br.lo * dir, f_new = br.flo;
    double fd;
    F.eval(x_new, fd, g_new);
    return br.lo;
  }
  // No strong-Wolfe point found: accept the best decrease seen (Armijo-type fallback).
  if (best.a > 0 && best.f < f0) {
    x_new = x + best.a * dir, f_new = best.f, g_new = best.g;
    return best.a;
  }
  return 0.0;
}

struct StartResult {
  Matrix X;
  double f = kInf;  // normalised objective
  double rel_grad = kInf;
  long long iterations = 0;
  bool converged = false;
  std::string message;
};

StartResult run_lbfgs(const GoalSpaceProblem& P, const Matrix& X0, const LbfgsOptions& opts) {
  const Index n = P.n();
  const Vector w = P.d().cwiseSqrt().cwiseInverse();  // w_j = d̂_j^{-1/2}
  LForm F{P, n, w};
  Eigen::LLT<Matrix> chol(X0);
  Vector x = pack_lower(Matrix(Matrix(chol.matrixL()) * w.cwiseInverse().asDiagonal()));  // L̃₀ = L₀ W⁻¹
  double f;
  Vector g;
  Matrix gX;
  StartResult r;
  if (!F.eval(x, f, g, &gX)) {
    r.message = "start is not positive definite";
    return r;
  }
  const int m = std::max(1, opts.history);
  std::vector<Vector> S, Y;
  std::vector<double> rho;
  long long it = 0;
  int evals = 0;
  auto current_X = [&]() {
    const Matrix L = F.L_of(x);
    return Matrix(L * L.transpose());
  };
  double rel = relative_gradient(P, current_X(), gX);
  bool stalled = false;
  while (true) {
    if (rel <= opts.gradient_tol) {
      r.converged = true;
      r.message = "converged: relative gradient <= gradient_tol";
      break;
    }
    if (it >= opts.max_iter) {
      r.message = msg("stopped: max_iter = ", opts.max_iter, " reached");
      break;
    }
    // Two-loop recursion: dir = −H g.
    Vector q = g;
    std::vector<double> alpha(S.size());
    for (int i = static_cast<int>(S.size()) - 1; i >= 0; --i) {
      alpha[i] = rho[i] * S[i].dot(q);
      q -= alpha[i] * Y[i];
    }
    double gamma = 1.0;
    if (!S.empty())
      gamma = S.back().dot(Y.back()) / Y.back().squaredNorm();
    else
      gamma = 1.0 / std::max(1.0, g.norm());
    Vector dir = -gamma * q;
    for (size_t i = 0; i < S.size(); ++i) {
      const double beta = rho[i] * Y[i].dot(dir);
      dir += (-alpha[i] - beta) * S[i];
    }
    if (!(g.dot(dir) < 0)) {  // not a descent direction: reset memory
      S.clear(), Y.clear(), rho.clear();
      dir = -g / std::max(1.0, g.norm());
    }
    Vector x_new, g_new;
    double f_new = f;
    double step = wolfe_line_search(F, x, f, g, dir, 1.0, x_new, f_new, g_new, evals);
    if (step == 0.0 && !S.empty()) {  // retry once along steepest descent with fresh memory
      S.clear(), Y.clear(), rho.clear();
      dir = -g / std::max(1.0, g.norm());
      step = wolfe_line_search(F, x, f, g, dir, 1.0, x_new, f_new, g_new, evals);
    }
    ++it;
    if (step == 0.0) {
      stalled = true;
      break;
    }
    const Vector s_k = x_new - x, y_k = g_new - g;
    const double sy = s_k.dot(y_k);
    if (sy > 1e-16 * s_k.norm() * y_k.norm()) {
      if (static_cast<int>(S.size()) == m) S.erase(S.begin()), Y.erase(Y.begin()), rho.erase(rho.begin());
      S.push_back(s_k), Y.push_back(y_k), rho.push_back(1.0 / sy);
    }
    x = x_new, f = f_new, g = g_new;
    Matrix Xc = current_X();
    double fv;
    P.objective_and_gradient(Xc, fv, gX);
    rel = relative_gradient(P, Xc, gX);
  }
  if (stalled)
    r.message = msg("stopped: no further decrease of E possible at relative gradient ", rel,
                    " (E is flat to machine precision)");
  r.X = current_X();
  r.X = 0.5 * (r.X + r.X.transpose()).eval();
  r.f = f;
  r.rel_grad = rel;
  r.iterations = it;
  return r;
}

Matrix random_spd(Index n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Matrix G(n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) G(i, j) = normal(rng);
  const Matrix Q = Eigen::HouseholderQR<Matrix>(G).householderQ();
  Vector lam(n);
  for (Index i = 0; i < n; ++i) lam(i) = std::exp(1.5 * normal(rng));  // log-normal spread around 1
  return Q * lam.asDiagonal() * Q.transpose();
}

// The solution of an n = 0 problem: empty X, v, s; converged.
void empty_solution(const GoalSpaceProblem& P, GoalSpaceSolution& sol) {
  sol.X = Matrix(0, 0), sol.v = Matrix(0, 0), sol.s = Vector(0);
  sol.objective = P.objective(sol.X);
  sol.converged = true;
  sol.message = "n = 0: nothing to optimise";
}

void finish(const GoalSpaceProblem& P, GoalSpaceSolution& sol) {
  factor_spd(sol.X, sol.v, sol.s);
  sol.objective = P.objective(sol.X);
  double f;
  Matrix g;
  if (P.objective_and_gradient(sol.X, f, g)) {
    sol.gradient_norm = g.norm();
    sol.relative_gradient = relative_gradient(P, sol.X, g);
  }
}

}  // namespace

GoalSpaceSolution solve_lbfgs(const GoalSpaceProblem& problem, const LbfgsOptions& opts) {
  require(opts.gradient_tol >= 0 && std::isfinite(opts.gradient_tol), "tol must be finite and >= 0, got ",
          opts.gradient_tol);
  require(opts.max_iter >= 0, "max_iter must be >= 0, got ", opts.max_iter);
  require(opts.history >= 1, "history must be >= 1, got ", opts.history);
  require(opts.n_starts >= 1, "n_starts must be >= 1, got ", opts.n_starts);
  GoalSpaceSolution sol;
  sol.solver = "lbfgs";
  const Index n = problem.n();
  if (n == 0) {
    empty_solution(problem, sol);
    sol.starts = 0;
    return sol;
  }
  const double c = problem.d().maxCoeff();       // c = σ₁
  const GoalSpaceProblem P = problem.scaled(c);  // Â, B̂, D̂
  std::mt19937_64 rng(opts.seed);
  StartResult best;
  for (int k = 0; k < opts.n_starts; ++k) {
    const Matrix X0 = k == 0 ? Matrix(P.d().asDiagonal()) : random_spd(n, rng);  // X₀ = D̂, then random SPD
    StartResult r = run_lbfgs(P, X0, opts);
    sol.start_objectives.push_back(r.f);
    sol.total_iterations += r.iterations;
    if (k == 0 || r.f < best.f * (1 - 1e-12)) {  // later starts must win clearly
      best = r;
      sol.best_start = k;
    }
  }
  sol.starts = opts.n_starts;
  require(best.X.size() > 0 && std::isfinite(best.f), "L-BFGS found no finite objective value");
  // Undo the normalisation: start objectives back in the problem's units.
  const double unit = problem.norm() == CostNorm::SquaredFrobenius ? c * c : c;
  for (double& e : sol.start_objectives) e *= unit;
  sol.X = c * best.X;  // X* = c·X̂*
  sol.iterations = best.iterations;
  sol.converged = best.converged;
  sol.message = best.message;
  finish(problem, sol);
  return sol;
}

GoalSpaceSolution solve_paper(const GoalSpaceProblem& problem, const PaperSolverOptions& opts) {
  require(std::isfinite(opts.step) && opts.step > 0, "step must be positive and finite, got ", opts.step);
  require(std::isfinite(opts.tol) && opts.tol >= 0, "tol must be finite and >= 0, got ", opts.tol);
  require(opts.max_iter >= 0, "max_iter must be >= 0, got ", opts.max_iter);
  GoalSpaceSolution sol;
  sol.solver = "paper";
  const Index n = problem.n();
  if (n == 0) {
    empty_solution(problem, sol);
    return sol;
  }
  Matrix v = Matrix::Identity(n, n);  // v = I
  Vector s = Vector::Ones(n);         // s = I
  double E = problem.objective_vs(v, s);
  require(std::isfinite(E), "the objective at v = s = I is not finite");
  long long it = 0;
  while (true) {
    if (it >= opts.max_iter) {
      sol.message = msg("stopped: max_iter = ", opts.max_iter, " reached before E stopped changing");
      break;
    }
    auto [gv, gs] = problem.gradient_vs(v, s);
    Matrix v_new = v - opts.step * gv;
    Vector s_new = s - opts.step * gs;
    ++it;
    if (!v_new.allFinite() || !s_new.allFinite()) {
      sol.diverged = true;
      sol.message = msg("diverged at iteration ", it, ": the step produced non-finite v or s (step ", opts.step,
                        " is too large for this K; use solver='lbfgs')");
      break;
    }
    if ((s_new.array() <= 0).any()) {
      sol.diverged = true;
      sol.message = msg("diverged at iteration ", it, ": an entry of s reached ", s_new.minCoeff(), " <= 0 (step ",
                        opts.step, " is too large for this K; use solver='lbfgs')");
      break;
    }
    Eigen::JacobiSVD<Matrix> svd(v_new, Eigen::ComputeFullU | Eigen::ComputeFullV);
    v_new = svd.matrixU() * svd.matrixV().transpose();  // polar re-orthonormalisation: singular values → 1
    const double E_new = problem.objective_vs(v_new, s_new);
    if (!std::isfinite(E_new)) {
      sol.diverged = true;
      sol.message = msg("diverged at iteration ", it, ": E became non-finite (step ", opts.step,
                        " is too large for this K; use solver='lbfgs')");
      break;
    }
    if (E_new > E + 1e-9 * std::abs(E)) {
      sol.diverged = true;
      sol.message = msg("diverged at iteration ", it, ": E grew from ", E, " to ", E_new, " (step ", opts.step,
                        " is too large for this K; use solver='lbfgs')");
      break;
    }
    const double change = std::abs(E - E_new);
    v = v_new, s = s_new, E = E_new;
    if (change <= opts.tol * std::max(std::abs(E), 1e-300)) {
      sol.converged = true;
      sol.message = "converged: E stopped changing (relative change <= tol)";
      break;
    }
  }
  // The last finite iterate (never NaNs). Sort by descending s with the sign gauge on v.
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](Index a, Index b) { return s(a) > s(b); });
  sol.v.resize(n, n);
  sol.s.resize(n);
  for (Index k = 0; k < n; ++k) sol.v.col(k) = v.col(order[k]), sol.s(k) = s(order[k]);
  gauge_columns(sol.v);
  sol.X = sol.v * sol.s.array().square().matrix().asDiagonal() * sol.v.transpose();  // X = v s² vᵀ
  sol.X = 0.5 * (sol.X + sol.X.transpose()).eval();
  sol.iterations = sol.total_iterations = it;
  sol.starts = 1;
  sol.objective = problem.objective(sol.X);
  sol.start_objectives = {sol.objective};
  double f;
  Matrix g;
  if (problem.objective_and_gradient(sol.X, f, g)) {
    sol.gradient_norm = g.norm();
    sol.relative_gradient = relative_gradient(problem, sol.X, g);
  }
  return sol;
}

}  // namespace lga

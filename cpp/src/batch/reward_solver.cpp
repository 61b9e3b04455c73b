// Minimum-norm least squares and the paper's batch gradient descent on sufficient statistics.
#include "lga/batch/reward_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lga/errors.hpp"

namespace lga {

Vector symmetric_matvec(const Matrix& G, const Vector& x) {
  const Index q = G.rows();
  Vector y(q);
#pragma omp parallel for schedule(static) if (q > 256)
  for (Index j = 0; j < q; ++j) y[j] = G.col(j).dot(x);  // G symmetric: (Gx)_j = G(:,j)·x
  return y;
}

double estimate_lambda_max(const Matrix& G, int iterations) {
  const Index q = G.rows();
  if (q == 0) return 0.0;
  Vector x(q);
  for (Index i = 0; i < q; ++i) x[i] = 1.0 + 0.01 * static_cast<double>(i % 7);  // deterministic start
  x.normalize();
  double lam = 0.0;
  for (int it = 0; it < iterations; ++it) {
    Vector y = symmetric_matvec(G, x);
    lam = x.dot(y);  // Rayleigh quotient (≤ λmax)
    const double ny = y.norm();
    if (!(ny > 0.0)) return std::max(lam, 0.0);
    x = y / ny;
  }
  return std::max(lam, G.diagonal().maxCoeff());
}

namespace {

// Factorisation of G + λI restricted to the active parameters: independent blocks (eliminated first)
// and the rest (Schur complement S, factorised densely).
struct BlockFactor {
  std::vector<std::vector<Index>> blocks;
  std::vector<Index> rest;
  std::vector<Index> block_row;       // first row of block a in W
  std::vector<Eigen::LLT<Matrix>> L;  // D_a + λI = L_a L_aᵀ
  Matrix W;                           // rows of block a: L_a⁻¹ C_a, C_a = G[I_a, R]
  Eigen::LLT<Matrix> S;               // G[R,R] + λI − WᵀW

  bool factorise(const Matrix& G, double lam) {
    const Index nb = static_cast<Index>(blocks.size()), nr = static_cast<Index>(rest.size());
    block_row.assign(nb + 1, 0);
    for (Index a = 0; a < nb; ++a) block_row[a + 1] = block_row[a] + static_cast<Index>(blocks[a].size());
    W.resize(block_row[nb], nr);
    L.clear();
    L.resize(nb);  // default-constructed in place (copying an unfactorised LLT reads its unset info)
    bool ok = true;
#pragma omp parallel for schedule(dynamic) reduction(&& : ok)
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (na == 0) continue;  // an action never seen: its parameters are all invisible
      Matrix D(na, na);
      for (Index c = 0; c < na; ++c)
        for (Index r = 0; r < na; ++r) D(r, c) = G(I[r], I[c]);
      D.diagonal().array() += lam;
      L[a].compute(D);
      if (L[a].info() != Eigen::Success) {
        ok = false;
        continue;
      }
      if (nr == 0 || na == 0) continue;  // (bilinear one-hot: G is fully block-diagonal)
      Matrix C(na, nr);
      for (Index c = 0; c < nr; ++c)
        for (Index r = 0; r < na; ++r) C(r, c) = G(I[r], rest[c]);
      L[a].matrixL().solveInPlace(C);
      W.middleRows(block_row[a], na) = C;
    }
    if (!ok) return false;
    if (nr == 0) return true;
    Matrix Sm(nr, nr);
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < nr; ++c)
      for (Index r = c; r < nr; ++r) Sm(r, c) = G(rest[r], rest[c]);
    Sm.diagonal().array() += lam;
    if (W.rows() > 0) {
      // Lower triangle of S −= WᵀW in column panels (parallel over panels, one GEMM each).
      const Index panel = 192, np = (nr + panel - 1) / panel;
#pragma omp parallel for schedule(dynamic)
      for (Index k = 0; k < np; ++k) {
        const Index j0 = k * panel, w = std::min(panel, nr - j0);
        Sm.block(j0, j0, nr - j0, w).noalias() -= W.middleCols(j0, nr - j0).transpose() * W.middleCols(j0, w);
      }
    }
    S.compute(Sm);  // reads the lower triangle
    return S.info() == Eigen::Success;
  }

  // Solves (G + λI) x = rhs on the active parameters (x is 0 elsewhere).
  Vector solve(const Vector& rhs, Index q) const {
    const Index nb = static_cast<Index>(blocks.size()), nr = static_cast<Index>(rest.size());
    Vector y(W.rows());
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      if (I.empty()) continue;
      Vector v(static_cast<Index>(I.size()));
      for (Index r = 0; r < v.size(); ++r) v[r] = rhs[I[r]];
      L[a].matrixL().solveInPlace(v);
      y.segment(block_row[a], v.size()) = v;
    }
    Vector xr(nr);
    if (nr > 0) {
      Vector rr(nr);
      for (Index r = 0; r < nr; ++r) rr[r] = rhs[rest[r]];
      if (W.rows() > 0) rr.noalias() -= W.transpose() * y;
      xr = S.solve(rr);
    }
    Vector x = Vector::Zero(q);
    for (Index r = 0; r < nr; ++r) x[rest[r]] = xr[r];
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (na == 0) continue;
      Vector v = y.segment(block_row[a], na);
      if (nr > 0) v.noalias() -= W.middleRows(block_row[a], na) * xr;
      L[a].matrixU().solveInPlace(v);
      for (Index r = 0; r < na; ++r) x[I[r]] = v[r];
    }
    return x;
  }
};

}  // namespace

MinNormSolution solve_min_norm(const Matrix& G, const Vector& b, double ridge,
                               const std::vector<std::vector<Index>>& blocks) {
  require(G.rows() == G.cols(), "G must be square, got ", G.rows(), "x", G.cols());
  require(b.size() == G.rows(), "b must have one entry per row of G (", G.rows(), "), got ", b.size());
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
  const Index q = G.rows();
  auto active = [&](Index t) { return G(t, t) > 0.0; };

  BlockFactor f;
  std::vector<char> in_block(static_cast<std::size_t>(q), 0);
  f.blocks.resize(blocks.size());
  for (std::size_t a = 0; a < blocks.size(); ++a)
    for (Index t : blocks[a]) {
      require(t >= 0 && t < q, "blocks must hold parameter indices in [0, ", q, "), got ", t);
      require(!in_block[static_cast<std::size_t>(t)], "blocks must be disjoint: parameter ", t, " is in two");
      in_block[static_cast<std::size_t>(t)] = 1;
      if (active(t)) f.blocks[a].push_back(t);
    }
  for (Index t = 0; t < q; ++t)
    if (!in_block[static_cast<std::size_t>(t)] && active(t)) f.rest.push_back(t);
  MinNormSolution out;
  out.n_active = static_cast<Index>(f.rest.size());
  for (const auto& B : f.blocks) out.n_active += static_cast<Index>(B.size());
  if (out.n_active == 0) {
    out.theta = Vector::Zero(q);
    return out;
  }
  const double floor = 1e-8 * estimate_lambda_max(G, 8);
  double lam = std::max(ridge, floor);
  const bool min_norm = ridge < floor;
  bool ok = false;
  for (int attempt = 0; attempt < 4 && !ok; ++attempt) {
    ok = f.factorise(G, lam);
    if (!ok) lam *= 100.0;
  }
  if (!ok)
    throw std::runtime_error(msg("solver='exact': the Cholesky factorisation of G + λN·I failed even with λN = ", lam,
                                 " (statistics not positive semi-definite: corrupt or non-finite?)"));
  out.lambda = lam;
  out.theta = f.solve(b, q);
  if (min_norm) {
    // Iterated Tikhonov: θ += (G + λI)⁻¹(b − Gθ) converges to the minimum-norm solution; the error along
    // an eigenvalue μ of G shrinks by λ/(λ+μ) per step.
    for (int k = 0; k < 2; ++k) {
      Vector res = b - symmetric_matvec(G, out.theta);
      for (Index t = 0; t < q; ++t)
        if (!active(t)) res[t] = 0.0;
      out.theta += f.solve(res, q);
      ++out.refinements;
    }
  }
  if (!out.theta.allFinite())
    throw std::runtime_error("solver='exact': the solution is not finite (numerical breakdown)");
  return out;
}

MinNormSolution solve_min_norm(const RewardStatistics& stats, double ridge) {
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
  require(stats.n_events() > 0, "cannot fit: the statistics are empty (no events accumulated)");
  const Index p = stats.n_context_features(), m = stats.n_action_features();
  const double N = static_cast<double>(stats.n_events());
  std::vector<std::vector<Index>> blocks;
  if (stats.one_hot_actions()) {
    // With ψa = e_a, parameters of different actions never appear in the same event: G is block-diagonal
    // across actions on them (Kca column a and Kaa[a,a]; bilinear: B column a). The rest (Kcc) is dense.
    blocks.resize(m);
    for (Index a = 0; a < m; ++a) {
      for (Index i = 0; i < p; ++i) blocks[a].push_back(stats.ca_index(i, a));
      if (stats.design() == RewardDesign::Quadratic) blocks[a].push_back(stats.aa_index(a, a));
    }
  }
  return solve_min_norm(stats.gram(), stats.moment(), ridge * N, blocks);
}

Index rank_of_singular_values(const Vector& sigma, double rtol) {
  require(std::isfinite(rtol) && rtol >= 0.0, "rtol must be a finite number >= 0, got ", rtol);
  const double s1 = sigma.size() > 0 ? sigma(0) : 0.0;
  Index rank = 0;
  for (Index i = 0; i < sigma.size(); ++i)
    if (s1 > 0 && sigma(i) > rtol * s1) ++rank;  // numerical rank: σ_i > rtol·σ₁
  return rank;
}

Index numerical_rank(const Matrix& A, double rtol) {
  require(std::isfinite(rtol) && rtol >= 0.0, "rtol must be a finite number >= 0, got ", rtol);
  if (std::min(A.rows(), A.cols()) == 0) return 0;
  require_finite(A, "A");
  // The SVD LatentGoalAnalysis computes of Kca (thin U and V too: the same singular values).
  Eigen::BDCSVD<Matrix> svd(A, Eigen::ComputeThinU | Eigen::ComputeThinV);
  require(svd.info() == Eigen::Success, "the SVD of A failed");
  return rank_of_singular_values(svd.singularValues(), rtol);
}

Vector gradient_descent(const RewardStatistics& stats, Vector theta, double step, long epochs, double ridge,
                        const std::function<void(Vector&)>& precondition, std::vector<double>* losses,
                        const std::string& phase) {
  require(std::isfinite(step) && step > 0.0, "step must be a finite number > 0, got ", step);
  require(epochs >= 0, "epochs must be >= 0, got ", epochs);
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
  require(stats.n_events() > 0, "cannot fit: the statistics are empty (no events accumulated)");
  const Matrix& G = stats.gram();
  const Vector& b = stats.moment();
  const double N = static_cast<double>(stats.n_events());
  auto objective = [&](const Vector& th, const Vector& Gth) {
    return (th.dot(Gth) - 2.0 * b.dot(th) + stats.sum_squared_rewards()) / (2.0 * N) + 0.5 * ridge * th.squaredNorm();
  };
  Vector Gt = symmetric_matvec(G, theta);
  double prev = objective(theta, Gt);
  const double scale = std::max(std::abs(prev), 1e-300);
  for (long e = 0; e < epochs; ++e) {
    Vector grad = (Gt - b) / N + ridge * theta;  // ∇θ of (1/2N)‖Zθ − r‖² + (ridge/2)‖θ‖²
    if (precondition) precondition(grad);
    theta -= step * grad;
    Gt = symmetric_matvec(G, theta);
    const double cur = objective(theta, Gt);
    if (!std::isfinite(cur) || cur > prev + 1e-10 * scale) {
      const double lmax = estimate_lambda_max(G, 50) / N;
      throw std::runtime_error(msg(
          "solver='paper': gradient descent diverged in the ", phase, " at epoch ", e + 1, " (loss ", prev, " -> ", cur,
          "): the step ", step, " exceeds the stability bound 2/λmax = ", 2.0 / lmax, " (λmax of G/N = ", lmax,
          (precondition ? ", before whitening" : ""), "); use a smaller step, normalised features or solver='exact'"));
    }
    prev = cur;
    if (losses) losses->push_back(cur);
  }
  return theta;
}

Matrix context_whitening(const RewardStatistics& stats, Index c0) {
  const Index p = stats.n_context_features();
  require(stats.n_events() > 0, "cannot whiten: the statistics are empty");
  const double N = static_cast<double>(stats.n_events());
  const Vector mu = stats.context_sum() / N;
  const Matrix M2 = stats.context_gram() / N;
  auto inv_sqrt = [](const Matrix& S) {
    Eigen::SelfAdjointEigenSolver<Matrix> es(S);
    const Vector& ev = es.eigenvalues();
    const double cut = 1e-12 * std::max(ev.maxCoeff(), 0.0);
    Vector d(ev.size());
    for (Index k = 0; k < ev.size(); ++k) d[k] = ev[k] > cut && ev[k] > 0.0 ? 1.0 / std::sqrt(ev[k]) : 0.0;
    return Matrix(es.eigenvectors() * d.asDiagonal() * es.eigenvectors().transpose());
  };
  if (c0 < 0) return inv_sqrt(M2);
  require(c0 < p, "constant_feature must be < n_context_features (", p, "), got ", c0);
  std::vector<Index> J;
  for (Index i = 0; i < p; ++i)
    if (i != c0) J.push_back(i);
  const Index nj = static_cast<Index>(J.size());
  Matrix Sigma(nj, nj);  // covariance of the non-constant features
  for (Index a = 0; a < nj; ++a)
    for (Index c = 0; c < nj; ++c) Sigma(a, c) = M2(J[a], J[c]) - mu[J[a]] * mu[J[c]];
  Matrix T = Matrix::Zero(p, p);
  T(c0, c0) = 1.0;
  if (nj > 0) {
    const Matrix Wj = inv_sqrt(Sigma);
    Vector muj(nj);
    for (Index a = 0; a < nj; ++a) muj[a] = mu[J[a]];
    const Vector shift = -Wj * muj;
    for (Index a = 0; a < nj; ++a) {
      for (Index c = 0; c < nj; ++c) T(J[a], J[c]) = Wj(a, c);
      T(J[a], c0) = shift[a];  // ψc'_J = Σ^{-1/2}(x_J − μ_J), using ψc[c0] = 1
    }
  }
  return T;
}

}  // namespace lga

namespace lga {

Index resolve_constant_feature(const RewardStatistics& stats, Index requested) {
  const Index p = stats.n_context_features();
  if (requested == -2) return stats.constant_feature();
  if (requested == -1) return -1;
  require(requested >= 0 && requested < p, "constant_feature must be None, -1 or a column in [0, ", p, "), got ",
          requested);
  const double n = static_cast<double>(stats.n_events()), tol = 1e-12 * n;
  require(std::abs(stats.context_sum()[requested] - n) <= tol &&
              std::abs(stats.context_gram()(requested, requested) - n) <= tol,
          "constant_feature = ", requested, " is not 1 in every event (mean ", stats.context_sum()[requested] / n, ")");
  return requested;
}

void validate_fit_options(const RewardFitOptions& opt, bool gauge_allowed) {
  require(opt.solver == "exact" || opt.solver == "paper", "solver must be 'exact' or 'paper', got '", opt.solver, "'");
  if (gauge_allowed)
    require(opt.gauge == "minimum-norm" || opt.gauge == "ranking", "gauge must be 'minimum-norm' or 'ranking', got '",
            opt.gauge, "'");
  else
    require(opt.gauge == "minimum-norm", "gauge must be 'minimum-norm' for the bilinear model, got '", opt.gauge, "'");
  require(std::isfinite(opt.ridge) && opt.ridge >= 0.0, "ridge must be a finite number >= 0, got ", opt.ridge);
  require(std::isfinite(opt.step) && opt.step > 0.0, "step must be a finite number > 0, got ", opt.step);
  require(std::isfinite(opt.whitened_step) && opt.whitened_step > 0.0,
          "whitened_step must be a finite number > 0, got ", opt.whitened_step);
  require(opt.epochs >= 0, "epochs must be >= 0, got ", opt.epochs);
  require(opt.whitened_epochs >= 0, "whitened_epochs must be >= 0, got ", opt.whitened_epochs);
}

}  // namespace lga

namespace lga {

ParameterFit fit_parameters(const RewardStatistics& stats, const RewardFitOptions& opt, Index constant_feature,
                            const std::function<std::function<void(Vector&)>(const Matrix& T)>& make_precondition) {
  ParameterFit fit;
  fit.n_active = stats.n_parameters();
  if (opt.solver == "exact") {
    MinNormSolution sol = solve_min_norm(stats, opt.ridge);
    fit.theta = std::move(sol.theta);
    fit.lambda = sol.lambda;
    fit.n_active = sol.n_active;
    return fit;
  }
  fit.theta = gradient_descent(stats, Vector::Zero(stats.n_parameters()), opt.step, opt.epochs, opt.ridge, {},
                               &fit.losses, msg("first phase (", opt.epochs, " epochs, step ", opt.step, ")"));
  fit.whitening = context_whitening(stats, constant_feature);
  fit.theta = gradient_descent(stats, fit.theta, opt.whitened_step, opt.whitened_epochs, opt.ridge,
                               make_precondition(fit.whitening), &fit.losses,
                               msg("whitened phase (", opt.whitened_epochs, " epochs, step ", opt.whitened_step, ")"));
  return fit;
}

}  // namespace lga

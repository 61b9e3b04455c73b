// Minimum-norm least squares and the paper's batch gradient descent on sufficient statistics.
#include "lga/batch/reward_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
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

// Swaps parameters j < p of a symmetric matrix kept in its lower triangle (rows and columns), as in
// LAPACK's pivoted Cholesky: the rows of the factor already computed move with them.
void swap_lower(Matrix& A, Index j, Index p) {
  const Index n = A.rows();
  std::swap(A(j, j), A(p, p));
  A.row(j).head(j).swap(A.row(p).head(j));
  if (p + 1 < n) A.col(j).tail(n - p - 1).swap(A.col(p).tail(n - p - 1));
  for (Index i = j + 1; i < p; ++i) std::swap(A(i, j), A(p, i));
}

// Pivoted Cholesky (diagonal pivoting) of the symmetric PSD A, read from and overwritten in its lower
// triangle: A[piv, piv] = L Lᵀ on the first r pivots, stopping when the largest remaining Schur
// diagonal is ≤ cut. Returns r; piv receives the permutation, the first r entries being the basis. The
// factor L (r×r, lower) is A.topLeftCorner(r, r). Blocked: left-looking within a panel of nb columns,
// then one parallel rank-nb update of the trailing matrix.
Index pivoted_cholesky(Matrix& A, std::vector<Index>& piv, double cut) {
  const Index n = A.rows();
  piv.resize(static_cast<std::size_t>(n));
  for (Index i = 0; i < n; ++i) piv[static_cast<std::size_t>(i)] = i;
  Vector d = A.diagonal();  // the Schur diagonal of the not-yet-chosen parameters
  const Index nb = 64;
  for (Index j0 = 0; j0 < n; j0 += nb) {
    const Index jb = std::min(nb, n - j0);
    for (Index j = j0; j < j0 + jb; ++j) {
      Index p = j;
      d.tail(n - j).maxCoeff(&p);
      p += j;
      if (!(d[p] > cut)) {
        return j;  // every remaining direction is numerically null
      }
      if (p != j) {
        swap_lower(A, j, p);
        std::swap(d[j], d[p]);
        std::swap(piv[static_cast<std::size_t>(j)], piv[static_cast<std::size_t>(p)]);
      }
      if (j > j0)  // the panel's earlier columns (earlier panels are already in the trailing matrix)
        A.col(j).tail(n - j).noalias() -= A.block(j, j0, n - j, j - j0) * A.row(j).segment(j0, j - j0).transpose();
      const double ljj = std::sqrt(d[j]);
      A(j, j) = ljj;
      if (j + 1 < n) {
        A.col(j).tail(n - j - 1) /= ljj;
        d.tail(n - j - 1) -= A.col(j).tail(n - j - 1).cwiseAbs2();
      }
    }
    const Index t0 = j0 + jb, t = n - t0;
    if (t == 0) break;
    // lower triangle of the trailing matrix −= Lp Lpᵀ, in column panels (one GEMM each)
    const auto Lp = A.block(t0, j0, t, jb);
    const Index panel = 192, np = (t + panel - 1) / panel;
#pragma omp parallel for schedule(dynamic) if (t > 256)
    for (Index k = 0; k < np; ++k) {
      const Index c0 = k * panel, w = std::min(panel, t - c0);
      A.block(t0 + c0, t0 + c0, t - c0, w).noalias() -= Lp.middleRows(c0, t - c0) * Lp.middleRows(c0, w).transpose();
    }
  }
  return n;
}

// M.col(k) ← M.col(perm[k]) for every k (perm a permutation of the columns), in place: one cycle of the
// permutation at a time through one column of scratch.
void permute_columns(Matrix& M, const std::vector<Index>& perm) {
  const Index n = M.cols();
  std::vector<char> done(static_cast<std::size_t>(n), 0);
  Vector first(M.rows());
  for (Index s = 0; s < n; ++s) {
    if (done[static_cast<std::size_t>(s)] || perm[static_cast<std::size_t>(s)] == s) continue;
    first = M.col(s);
    Index j = s;
    for (;;) {
      done[static_cast<std::size_t>(j)] = 1;
      const Index next = perm[static_cast<std::size_t>(j)];
      if (next == s) {
        M.col(j) = first;
        break;
      }
      M.col(j) = M.col(next);
      j = next;
    }
  }
}

// Factorisation of H = G + diag(shift) on a basis of the active parameters: independent blocks
// (eliminated first) and the rest (Schur complement S). Within each block, then within the Schur
// complement, a pivoted Cholesky picks the basis; a parameter whose Schur diagonal is ≤ cut is not
// in it (its direction is numerically null). H[J, J] (J: the basis) is then positive definite.
struct BlockFactor {
  std::vector<std::vector<Index>> blocks;  // in: the active parameters of each block; out: the basis, pivot order
  std::vector<Index> rest;                 // likewise for the rest
  std::vector<Index> dropped;              // active parameters outside the basis (those of the blocks first)
  std::vector<std::vector<Index>> lost;    // the ones of each block (dropped by its own pivoted Cholesky)
  std::vector<Index> block_row;            // first row of block a in W
  std::vector<Matrix> L;                   // H[J_a, J_a] = L_a L_aᵀ (lower triangles)
  Matrix W;                                // rows of block a: L_a⁻¹ C_a, C_a = H[J_a, R]
  Matrix S;                                // lower triangle: H[R,R] − WᵀW = L_S L_Sᵀ
  std::vector<Index> rest_lost;            // the rest's dropped parameters F_R, in pivot order
  Matrix L21;                              // S[F_R, R] = L21 L_Sᵀ (the factor's rows of F_R)
  Matrix Wd;                               // the columns of W of F_R

  void factorise(const Matrix& G, const Vector& shift, double cut) {
    const Index nb = static_cast<Index>(blocks.size());
    L.clear();
    L.resize(nb);
    lost.assign(nb, {});
#pragma omp parallel for schedule(dynamic)
    for (Index a = 0; a < nb; ++a) {
      auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (na == 0) continue;  // an action never seen: its parameters are all invisible
      Matrix D(na, na);
      for (Index c = 0; c < na; ++c)
        for (Index r = c; r < na; ++r) D(r, c) = G(I[r], I[c]) + (r == c ? shift[I[r]] : 0.0);
      std::vector<Index> piv;
      const Index rank = pivoted_cholesky(D, piv, cut);
      std::vector<Index> J(static_cast<std::size_t>(rank));
      for (Index k = 0; k < na; ++k) {
        const Index t = I[piv[static_cast<std::size_t>(k)]];
        if (k < rank)
          J[static_cast<std::size_t>(k)] = t;
        else
          lost[a].push_back(t);
      }
      L[a] = D.topLeftCorner(rank, rank).triangularView<Eigen::Lower>();
      I = std::move(J);
    }
    for (const auto& l : lost) dropped.insert(dropped.end(), l.begin(), l.end());
    block_row.assign(nb + 1, 0);
    for (Index a = 0; a < nb; ++a) block_row[a + 1] = block_row[a] + static_cast<Index>(blocks[a].size());
    const Index nr = static_cast<Index>(rest.size());
    W.resize(block_row[nb], nr);
#pragma omp parallel for schedule(dynamic)
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (nr == 0 || na == 0) continue;  // (bilinear one-hot: G is fully block-diagonal)
      Matrix C(na, nr);
      for (Index c = 0; c < nr; ++c)
        for (Index r = 0; r < na; ++r) C(r, c) = G(I[r], rest[c]);
      L[a].triangularView<Eigen::Lower>().solveInPlace(C);
      W.middleRows(block_row[a], na) = C;
    }
    if (nr == 0) return;
    S.resize(nr, nr);
#pragma omp parallel for schedule(static)
    for (Index c = 0; c < nr; ++c)
      for (Index r = c; r < nr; ++r) S(r, c) = G(rest[r], rest[c]);
    for (Index r = 0; r < nr; ++r) S(r, r) += shift[rest[r]];
    if (W.rows() > 0) {
      // Lower triangle of S −= WᵀW in column panels (parallel over panels, one GEMM each).
      const Index panel = 192, np = (nr + panel - 1) / panel;
#pragma omp parallel for schedule(dynamic)
      for (Index k = 0; k < np; ++k) {
        const Index j0 = k * panel, w = std::min(panel, nr - j0);
        S.block(j0, j0, nr - j0, w).noalias() -= W.middleCols(j0, nr - j0).transpose() * W.middleCols(j0, w);
      }
    }
    std::vector<Index> piv;
    const Index rank = pivoted_cholesky(S, piv, cut);
    std::vector<Index> R(static_cast<std::size_t>(rank));
    Wd.resize(W.rows(), nr - rank);
    rest_lost.clear();
    for (Index k = 0; k < nr; ++k) {
      const Index t = rest[piv[static_cast<std::size_t>(k)]];
      if (k < rank) {
        R[static_cast<std::size_t>(k)] = t;
      } else {
        dropped.push_back(t);
        rest_lost.push_back(t);
        Wd.col(k - rank) = W.col(piv[static_cast<std::size_t>(k)]);
      }
    }
    rest = std::move(R);
    // W's columns in pivot order, in place (column k ← column piv[k], cycle by cycle), then its first
    // rank columns kept: the values of a copy W[:, piv[:rank]] without a second W (Σ|J_a| × nr doubles).
    permute_columns(W, piv);
    W.conservativeResize(Eigen::NoChange, rank);  // column-major, rows unchanged: a shrinking realloc
    L21 = S.block(rank, 0, nr - rank, rank);
    S.conservativeResize(rank, rank);
  }

  Index rank() const { return static_cast<Index>(rest.size()) + W.rows(); }

  // X = H[J,J]⁻¹H[J,F_R] (q×|F_R|, rows outside J zero) from the factor alone: with S[J_R,F_R] = L_S L21ᵀ
  // the rest's part is X[J_R] = L_S⁻ᵀL21ᵀ, and block a's part is L_a⁻ᵀ(W_a[:,F_R] − W_a X[J_R]) (block
  // elimination, as solve() on the columns H[J,F_R], whose first stage gives exactly W[:,F_R] and S[J_R,F_R]).
  Matrix solve_rest_lost(Index q) const {
    const Index nr = static_cast<Index>(rest.size());
    const Index k = static_cast<Index>(rest_lost.size());
    Matrix X = Matrix::Zero(q, k);
    if (k == 0) return X;
    Matrix xr = L21.transpose();  // rank × k
    if (nr > 0) S.triangularView<Eigen::Lower>().transpose().solveInPlace(xr);
    for (Index r = 0; r < nr; ++r) X.row(rest[r]) = xr.row(r);
    back_substitute_blocks(Wd, xr, X);
    return X;
  }

  // The blocks' part of a block elimination: X[J_a] = L_a⁻ᵀ(Y_a − W_a xr) for every block a, with Y
  // holding W's rows (Y_a = Y[block_row[a] .. block_row[a+1]]) and xr the rest's solution. The
  // blocks are independent, so they run in parallel and the result does not depend on the threads.
  void back_substitute_blocks(const Matrix& Y, const Matrix& xr, Matrix& X) const {
    const Index nb = static_cast<Index>(blocks.size()), nr = static_cast<Index>(rest.size());
#pragma omp parallel for schedule(dynamic)
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (na == 0) continue;
      Matrix v = Y.middleRows(block_row[a], na);
      if (nr > 0) v.noalias() -= W.middleRows(block_row[a], na) * xr;
      L[a].triangularView<Eigen::Lower>().transpose().solveInPlace(v);
      for (Index r = 0; r < na; ++r) X.row(I[r]) = v.row(r);
    }
  }

  // Solves H[J, J] X[J] = RHS[J] column by column (X is 0 outside the basis J).
  Matrix solve(const Matrix& rhs) const {
    const Index nb = static_cast<Index>(blocks.size()), nr = static_cast<Index>(rest.size()), k = rhs.cols();
    Matrix Y(W.rows(), k);
    for (Index a = 0; a < nb; ++a) {
      const auto& I = blocks[a];
      const Index na = static_cast<Index>(I.size());
      if (na == 0) continue;
      Matrix v(na, k);
      for (Index r = 0; r < na; ++r) v.row(r) = rhs.row(I[r]);
      L[a].triangularView<Eigen::Lower>().solveInPlace(v);
      Y.middleRows(block_row[a], na) = v;
    }
    Matrix xr(nr, k);
    if (nr > 0) {
      for (Index r = 0; r < nr; ++r) xr.row(r) = rhs.row(rest[r]);
      if (W.rows() > 0) xr.noalias() -= W.transpose() * Y;
      S.triangularView<Eigen::Lower>().solveInPlace(xr);
      S.triangularView<Eigen::Lower>().transpose().solveInPlace(xr);
    }
    Matrix X = Matrix::Zero(rhs.rows(), k);
    for (Index r = 0; r < nr; ++r) X.row(rest[r]) = xr.row(r);
    back_substitute_blocks(Y, xr, X);
    return X;
  }
};

// (H x)_t = (G x)_t + shift_t x_t.
Vector shifted_matvec(const Matrix& G, const Vector& shift, const Vector& x) {
  Vector y = symmetric_matvec(G, x);
  y.array() += shift.array() * x.array();
  return y;
}

// Marks the parameters of the basis J (the blocks' and the rest's).
std::vector<char> basis_mask(const BlockFactor& f, Index q) {
  std::vector<char> basis(static_cast<std::size_t>(q), 0);
  for (const auto& B : f.blocks)
    for (Index t : B) basis[static_cast<std::size_t>(t)] = 1;
  for (Index t : f.rest) basis[static_cast<std::size_t>(t)] = 1;
  return basis;
}

// X = H[J,J]⁻¹H[J,F] (q×|F|, rows outside J zero) for the parameters F outside the basis.
Matrix solve_against_basis(const Matrix& G, const BlockFactor& f, const std::vector<Index>& F) {
  const Index q = G.rows(), k = static_cast<Index>(F.size());
  const std::vector<char> basis = basis_mask(f, q);
  Matrix Hf = Matrix::Zero(q, k);
#pragma omp parallel for schedule(static)
  for (Index j = 0; j < k; ++j)
    for (Index t = 0; t < q; ++t)
      if (basis[static_cast<std::size_t>(t)]) Hf(t, j) = G(t, F[static_cast<std::size_t>(j)]);
  return f.solve(Hf);  // H[J,F] = G[J,F]: the shift is on the diagonal only
}

// θ ← θ − N(NᵀN)⁻¹Nᵀθ with n_f = e_f − H[J,J]⁻¹H[J,f] for every dropped f, each solved against the whole
// basis (NullSpaceBasis::Whole; the reference of the per-block projection).
void project_whole(const Matrix& G, const BlockFactor& f, Vector& theta) {
  const Index k = static_cast<Index>(f.dropped.size());
  if (k == 0) return;
  Matrix N = -solve_against_basis(G, f, f.dropped);
  for (Index j = 0; j < k; ++j) N(f.dropped[static_cast<std::size_t>(j)], j) = 1.0;
  Matrix NtN = Matrix::Zero(k, k);
  NtN.selfadjointView<Eigen::Lower>().rankUpdate(N.transpose());
  Eigen::LLT<Matrix> llt(NtN.selfadjointView<Eigen::Lower>());  // NᵀN ⪰ I: well conditioned
  if (llt.info() != Eigen::Success)
    throw std::runtime_error("solver='exact': the null-space projection failed (numerical breakdown)");
  theta -= N * llt.solve(N.transpose() * theta);
}

// The same projection with the null directions of the parameters F_a dropped inside block a taken from
// the block alone: n_f = e_f − C_a[:, f], C_a = H[J_a,J_a]⁻¹H[J_a,F_a] (H[J_a,J_a] = L_a L_aᵀ), supported
// on J_a ∪ F_a. Those dropped from the Schur complement (F_R) keep n_g = e_g − X[:, g],
// X = H[J,J]⁻¹H[J,F_R] (from the factor: BlockFactor::solve_rest_lost). NᵀN is then block-diagonal
// over the blocks except for the coupling to F_R:
//   M_a = I + C_aᵀC_a,  E_a = N_aᵀN_R = C_aᵀX[J_a,:],  M_R = N_RᵀN_R,
// solved by its Schur complement on F_R, S₂ = M_R − Σ_a E_aᵀM_a⁻¹E_a (⪰ I, as NᵀN ⪰ I).
// The work is Σ_a |J_a|·|F_a|² plus one triangular solve with L_S, a product with W and q·|F_R|² for F_R.
void project_per_block(const Matrix& G, const BlockFactor& f, Vector& theta) {
  const Index nb = static_cast<Index>(f.blocks.size()), q = G.rows();
  const std::vector<Index>& FR = f.rest_lost;
  const Index kr = static_cast<Index>(FR.size());
  Matrix NR;  // N_R = [−X; I] (q×k_R)
  if (kr > 0) {
    NR = -f.solve_rest_lost(q);
    for (Index j = 0; j < kr; ++j) NR(FR[static_cast<std::size_t>(j)], j) = 1.0;
  }
  std::vector<Matrix> C(nb), K(nb), Kr(nb);  // C_a; K_a = M_a⁻¹E_a; Kr_a = M_a⁻¹r_a
  std::vector<Eigen::LLT<Matrix>> Ma(nb);
  std::vector<Matrix> E(nb);
  std::vector<Vector> ra(nb);
  bool failed = false;
#pragma omp parallel for schedule(dynamic) reduction(|| : failed)
  for (Index a = 0; a < nb; ++a) {
    const auto& F = f.lost[a];
    const Index ka = static_cast<Index>(F.size());
    if (ka == 0) continue;
    const auto& J = f.blocks[a];
    const Index na = static_cast<Index>(J.size());
    Matrix Ca(na, ka);
    for (Index j = 0; j < ka; ++j)
      for (Index r = 0; r < na; ++r) Ca(r, j) = G(J[r], F[static_cast<std::size_t>(j)]);
    if (na > 0) {
      f.L[a].triangularView<Eigen::Lower>().solveInPlace(Ca);
      f.L[a].triangularView<Eigen::Lower>().transpose().solveInPlace(Ca);
    }
    Matrix M = Matrix::Identity(ka, ka);
    if (na > 0) M.noalias() += Ca.transpose() * Ca;
    Ma[a].compute(M);
    if (Ma[a].info() != Eigen::Success) {
      failed = true;
      continue;
    }
    Vector th(na), tf(ka);
    for (Index r = 0; r < na; ++r) th[r] = theta[J[r]];
    for (Index j = 0; j < ka; ++j) tf[j] = theta[F[static_cast<std::size_t>(j)]];
    ra[a] = tf;
    if (na > 0) ra[a].noalias() -= Ca.transpose() * th;  // N_aᵀθ
    Kr[a] = Ma[a].solve(ra[a]);
    if (kr > 0) {
      Matrix XJ(na, kr);  // X[J_a, :] = −N_R[J_a, :]
      for (Index r = 0; r < na; ++r) XJ.row(r) = -NR.row(J[r]);
      E[a].noalias() = Ca.transpose() * XJ;
      K[a] = Ma[a].solve(E[a]);
    }
    C[a] = std::move(Ca);
  }
  if (failed) throw std::runtime_error("solver='exact': the null-space projection failed (numerical breakdown)");
  Vector yr;
  if (kr > 0) {
    Matrix S2 = Matrix::Zero(kr, kr);
    S2.selfadjointView<Eigen::Lower>().rankUpdate(NR.transpose());  // M_R (lower)
    Vector z = NR.transpose() * theta;                              // r_R
    for (Index a = 0; a < nb; ++a) {
      if (f.lost[a].empty()) continue;
      S2.triangularView<Eigen::Lower>() -= E[a].transpose() * K[a];
      z.noalias() -= E[a].transpose() * Kr[a];
    }
    Eigen::LLT<Matrix> llt(S2.selfadjointView<Eigen::Lower>());
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("solver='exact': the null-space projection failed (numerical breakdown)");
    yr = llt.solve(z);
    theta.noalias() -= NR * yr;
  }
  for (Index a = 0; a < nb; ++a) {  // y_a = M_a⁻¹(r_a − E_a y_R); θ −= N_a y_a
    const auto& F = f.lost[a];
    if (F.empty()) continue;
    Vector ya = Kr[a];
    if (kr > 0) ya.noalias() -= K[a] * yr;
    const auto& J = f.blocks[a];
    if (!J.empty()) {
      const Vector d = C[a] * ya;
      for (std::size_t r = 0; r < J.size(); ++r) theta[J[r]] += d[static_cast<Index>(r)];
    }
    for (std::size_t j = 0; j < F.size(); ++j) theta[F[j]] -= ya[static_cast<Index>(j)];
  }
}

}  // namespace

MinNormSolution solve_min_norm(const Matrix& G, const Vector& b, double ridge,
                               const std::vector<std::vector<Index>>& blocks, const Vector& penalty, double rtol,
                               NullSpaceBasis null_space) {
  require(G.rows() == G.cols(), "G must be square, got ", G.rows(), "x", G.cols());
  require(b.size() == G.rows(), "b must have one entry per row of G (", G.rows(), "), got ", b.size());
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
  require(std::isfinite(rtol) && rtol > 0.0 && rtol < 1.0, "rtol must be a number in (0, 1), got ", rtol);
  const Index q = G.rows();
  require(penalty.size() == 0 || penalty.size() == q, "penalty must be empty or have one entry per row of G (", q,
          "), got ", penalty.size());
  if (penalty.size() > 0)
    require(penalty.allFinite() && penalty.minCoeff() >= 0.0, "penalty must hold finite weights >= 0");
  // H = G + ridge·diag(w): the ridge of (1/2)θᵀGθ − bᵀθ + (ridge/2)Σ_t w_t θ_t² (w = 1 if not given)
  Vector shift = penalty.size() > 0 ? Vector(ridge * penalty) : Vector::Constant(q, ridge);
  auto active = [&](Index t) { return G(t, t) > 0.0; };  // a parameter no event ever moves stays 0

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
  out.lambda = ridge;
  out.n_active = static_cast<Index>(f.rest.size());
  for (const auto& B : f.blocks) out.n_active += static_cast<Index>(B.size());
  out.theta = Vector::Zero(q);
  if (out.n_active == 0) return out;
  double scale = 0.0;
  for (Index t = 0; t < q; ++t)
    if (active(t)) scale = std::max(scale, G(t, t) + shift[t]);
  const double cut = rtol * scale;  // the relative rank cut-off (docs/design/lga_batch.md §4)
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  f.factorise(G, shift, cut);
  out.rank = f.rank();
  // The basic solution: H[J,J] θ_J = b_J, θ = 0 elsewhere; one step of iterative refinement.
  Vector bj = Vector::Zero(q);
  for (const auto& B : f.blocks)
    for (Index t : B) bj[t] = b[t];
  for (Index t : f.rest) bj[t] = b[t];
  Vector theta = f.solve(bj);
  {
    const Vector res = bj - shifted_matvec(G, shift, theta);
    Vector rj = Vector::Zero(q);
    for (const auto& B : f.blocks)
      for (Index t : B) rj[t] = res[t];
    for (Index t : f.rest) rj[t] = res[t];
    theta += f.solve(rj);
  }
  // The minimum-norm solution: project the basic one onto the orthogonal complement of the numerical
  // null space (NullSpaceBasis says how it is spanned).
  const auto t1 = Clock::now();
  for (const auto& l : f.lost) out.n_null_in_blocks += static_cast<Index>(l.size());
  out.n_null_in_rest = static_cast<Index>(f.dropped.size()) - out.n_null_in_blocks;
  if (null_space == NullSpaceBasis::Whole)
    project_whole(G, f, theta);
  else
    project_per_block(G, f, theta);
  out.factor_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.project_seconds = std::chrono::duration<double>(Clock::now() - t1).count();
  out.theta = std::move(theta);
  if (!out.theta.allFinite())
    throw std::runtime_error("solver='exact': the solution is not finite (numerical breakdown)");
  return out;
}

Vector ridge_penalty(const RewardStatistics& stats, Index constant_feature) {
  const Index p = stats.n_context_features(), m = stats.n_action_features();
  Vector w = Vector::Ones(stats.n_parameters());
  const bool quadratic = stats.design() == RewardDesign::Quadratic;
  if (quadratic && stats.one_hot_actions())
    for (Index a = 0; a < m; ++a) w[stats.aa_index(a, a)] = 0.0;  // the per-article terms Kaa[a,a]
  if (constant_feature >= 0) {
    require(constant_feature < p, "constant_feature must be < n_context_features (", p, "), got ", constant_feature);
    for (Index a = 0; a < m; ++a) w[stats.ca_index(constant_feature, a)] = 0.0;  // Kca[c0,a] / B[c0,a]
    if (quadratic)
      for (Index i = 0; i < p; ++i)  // Kcc[c0,i]: the context-only linear terms and the constant
        w[stats.cc_index(std::min(i, constant_feature), std::max(i, constant_feature))] = 0.0;
  }
  return w;
}

MinNormSolution solve_min_norm(const RewardStatistics& stats, double ridge, Index constant_feature, double rtol,
                               NullSpaceBasis null_space) {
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
  const Vector w = ridge > 0.0 ? ridge_penalty(stats, constant_feature) : Vector();
  return solve_min_norm(stats.gram(), stats.moment(), ridge * N, blocks, w, rtol, null_space);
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
                        const std::string& phase, const Vector& penalty) {
  require(std::isfinite(step) && step > 0.0, "step must be a finite number > 0, got ", step);
  require(epochs >= 0, "epochs must be >= 0, got ", epochs);
  require(std::isfinite(ridge) && ridge >= 0.0, "ridge must be a finite number >= 0, got ", ridge);
  require(stats.n_events() > 0, "cannot fit: the statistics are empty (no events accumulated)");
  const Matrix& G = stats.gram();
  const Vector& b = stats.moment();
  const double N = static_cast<double>(stats.n_events());
  require(penalty.size() == 0 || penalty.size() == b.size(), "penalty must be empty or have one entry per parameter (",
          b.size(), "), got ", penalty.size());
  const Vector w = penalty.size() > 0 ? penalty : Vector::Ones(b.size());
  auto objective = [&](const Vector& th, const Vector& Gth) {
    return (th.dot(Gth) - 2.0 * b.dot(th) + stats.sum_squared_rewards()) / (2.0 * N) +
           0.5 * ridge * th.dot(w.cwiseProduct(th));
  };
  Vector Gt = symmetric_matvec(G, theta);
  double prev = objective(theta, Gt);
  const double scale = std::max(std::abs(prev), 1e-300);
  for (long e = 0; e < epochs; ++e) {
    Vector grad = (Gt - b) / N + ridge * w.cwiseProduct(theta);  // ∇θ of (1/2N)‖Zθ − r‖² + (ridge/2)Σ w_t θ_t²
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
    MinNormSolution sol = solve_min_norm(stats, opt.ridge, constant_feature);
    fit.theta = std::move(sol.theta);
    fit.lambda = sol.lambda;
    fit.n_active = sol.n_active;
    return fit;
  }
  const Vector w = ridge_penalty(stats, constant_feature);
  fit.theta = gradient_descent(stats, Vector::Zero(stats.n_parameters()), opt.step, opt.epochs, opt.ridge, {},
                               &fit.losses, msg("first phase (", opt.epochs, " epochs, step ", opt.step, ")"), w);
  fit.whitening = context_whitening(stats, constant_feature);
  fit.theta = gradient_descent(
      stats, fit.theta, opt.whitened_step, opt.whitened_epochs, opt.ridge, make_precondition(fit.whitening),
      &fit.losses, msg("whitened phase (", opt.whitened_epochs, " epochs, step ", opt.whitened_step, ")"), w);
  return fit;
}

}  // namespace lga

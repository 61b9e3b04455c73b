#include "lga/local_linear_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {
constexpr std::uint32_t kFormatVersion = 2;
}

LocalLinearMap::LocalLinearMap(Index input_dim, Index output_dim, double radius, double cutoff)
    : din_(input_dim), dout_(output_dim), r_(radius), cutoff_(cutoff) {
  require(input_dim >= 1, "LocalLinearMap: input_dim must be >= 1, got ", input_dim);
  require(output_dim >= 1, "LocalLinearMap: output_dim must be >= 1, got ", output_dim);
  require(std::isfinite(radius) && radius > 0, "LocalLinearMap: radius must be a positive finite number, got ",
          radius);
  require(std::isfinite(cutoff) && cutoff > 1, "LocalLinearMap: cutoff must be a finite number > 1 (in units of "
          "the radius), got ", cutoff);
  inv_r2_ = 1.0 / (r_ * r_);
  R2_ = (cutoff_ * r_) * (cutoff_ * r_);
  use_grid_ = din_ <= kMaxGridDim;
  if (use_grid_) {
    bits_ = static_cast<int>(64 / din_);
    if (bits_ > 31) bits_ = 31;
    // Keep one cell of margin so that neighbour offsets of any stored cell stay packable.
    coord_hi_ = (std::int32_t(1) << (bits_ - 1)) - 2;
    coord_lo_ = -coord_hi_;
    Index n3 = 1;
    for (Index i = 0; i < din_; ++i) n3 *= 3;
    offsets3_.resize(n3);
    for (Index j = 0; j < n3; ++j) {
      Index t = j;
      offsets3_[j].fill(0);
      for (Index i = 0; i < din_; ++i) {
        offsets3_[j][i] = static_cast<std::int32_t>(t % 3) - 1;
        t /= 3;
      }
    }
  }
  y_.assign(dout_, 0.0);
  dx_.assign(din_, 0.0);
  cache_x_.assign(din_, 0.0);
  init_value_ = Vector::Zero(dout_);
}

void LocalLinearMap::set_init(const Eigen::Ref<const Vector>& init_value, double init_sd, std::uint64_t seed) {
  require(init_value.size() == dout_, "LocalLinearMap: init_value must have length output_dim = ", dout_, ", got ",
          init_value.size());
  require_finite(init_value, "init_value");
  require(std::isfinite(init_sd) && init_sd >= 0, "LocalLinearMap: init_sd must be finite and >= 0, got ", init_sd);
  init_value_ = init_value;
  init_sd_ = init_sd;
  rng_ = RandomStream(seed);
}

void LocalLinearMap::check_x(const Eigen::Ref<const Vector>& x, const char* name) const {
  require(x.size() == din_, "LocalLinearMap: ", name, " must have length input_dim = ", din_, ", got ", x.size());
  require_finite(x, name);
}

Vector LocalLinearMap::centre(Index k) const {
  if (k < 0 || k >= n_) throw std::out_of_range(msg("LocalLinearMap: model index ", k, " out of range [0, ", n_, ")"));
  return Eigen::Map<const Vector>(c_ptr(k), din_);
}
Vector LocalLinearMap::offset(Index k) const {
  if (k < 0 || k >= n_) throw std::out_of_range(msg("LocalLinearMap: model index ", k, " out of range [0, ", n_, ")"));
  return Eigen::Map<const Vector>(o_ptr(k), dout_);
}
RowMatrix LocalLinearMap::matrix(Index k) const {
  if (k < 0 || k >= n_) throw std::out_of_range(msg("LocalLinearMap: model index ", k, " out of range [0, ", n_, ")"));
  return Eigen::Map<const RowMatrix>(m_ptr(k), dout_, din_);
}
RowMatrix LocalLinearMap::centres() const {
  return Eigen::Map<const RowMatrix>(centres_.data(), n_, din_);
}

void LocalLinearMap::add_model(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& o,
                               const Eigen::Ref<const RowMatrix>& M) {
  check_x(c, "centre");
  require(o.size() == dout_, "LocalLinearMap: offset must have length output_dim = ", dout_, ", got ", o.size());
  require(M.rows() == dout_ && M.cols() == din_, "LocalLinearMap: matrix must have shape (", dout_, ", ", din_,
          "), got (", M.rows(), ", ", M.cols(), ")");
  require_finite(o, "offset");
  require_finite(M, "matrix");
  require(n_ < std::numeric_limits<std::int32_t>::max(), "LocalLinearMap: too many models");
  centres_.insert(centres_.end(), c.data(), c.data() + din_);
  offsets_.insert(offsets_.end(), o.data(), o.data() + dout_);
  for (Index i = 0; i < dout_; ++i)
    for (Index j = 0; j < din_; ++j) mats_.push_back(M(i, j));
  grid_insert(static_cast<std::int32_t>(n_));
  ++n_;
  cache_valid_ = false;
}

void LocalLinearMap::set_model(Index k, const Eigen::Ref<const Vector>& o, const Eigen::Ref<const RowMatrix>& M) {
  if (k < 0 || k >= n_) throw std::out_of_range(msg("LocalLinearMap: model index ", k, " out of range [0, ", n_, ")"));
  require(o.size() == dout_, "LocalLinearMap: offset must have length output_dim = ", dout_, ", got ", o.size());
  require(M.rows() == dout_ && M.cols() == din_, "LocalLinearMap: matrix must have shape (", dout_, ", ", din_,
          "), got (", M.rows(), ", ", M.cols(), ")");
  require_finite(o, "offset");
  require_finite(M, "matrix");
  Eigen::Map<Vector>(o_ptr(k), dout_) = o;
  Eigen::Map<RowMatrix>(m_ptr(k), dout_, din_) = M;
}

// ---- spatial grid -------------------------------------------------------------------------------

bool LocalLinearMap::cell_of(const double* x, std::array<std::int32_t, kMaxGridDim>& cell) const {
  const double inv = 1.0 / (cutoff_ * r_);
  cell.fill(0);
  for (Index i = 0; i < din_; ++i) {
    const double f = std::floor(x[i] * inv);
    if (!(f >= coord_lo_ && f <= coord_hi_)) return false;
    cell[i] = static_cast<std::int32_t>(f);
  }
  return true;
}

std::uint64_t LocalLinearMap::pack(const std::array<std::int32_t, kMaxGridDim>& cell) const {
  std::uint64_t key = 0;
  const std::uint64_t mask = (bits_ >= 64) ? ~0ULL : ((1ULL << bits_) - 1);
  for (Index i = 0; i < din_; ++i)
    key = (key << bits_) | (static_cast<std::uint64_t>(static_cast<std::int64_t>(cell[i])) & mask);
  return key;
}

void LocalLinearMap::grid_insert(std::int32_t k) {
  if (!use_grid_) return;
  std::array<std::int32_t, kMaxGridDim> cell;
  if (!cell_of(c_ptr(k), cell)) {
    outside_.push_back(k);
    return;
  }
  const std::uint64_t key = pack(cell);
  auto it = cell_index_.find(key);
  if (it == cell_index_.end()) {
    cell_index_.emplace(key, static_cast<std::int32_t>(cells_.size()));
    cells_.push_back(Cell{cell, {k}});
  } else {
    cells_[it->second].members.push_back(k);
  }
}

void LocalLinearMap::rebuild_grid() {
  cache_valid_ = false;
  cells_.clear();
  cell_index_.clear();
  outside_.clear();
  for (Index k = 0; k < n_; ++k) grid_insert(static_cast<std::int32_t>(k));
}

// ---- evaluation -----------------------------------------------------------------------------------

void LocalLinearMap::gather_all(const double* x, bool exact) const {
  cache_valid_ = false;
  cand_.clear();
  z_.clear();
  double d2min = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < n_; ++k) {
    const double* c = c_ptr(k);
    double d2 = 0;
    for (Index i = 0; i < din_; ++i) d2 += (x[i] - c[i]) * (x[i] - c[i]);
    cand_.push_back(static_cast<std::int32_t>(k));
    z_.push_back(d2);
    d2min = std::min(d2min, d2);
  }
  if (!exact) {
    // The same set as the grid path: d^2 <= R^2 when a centre lies within r of x, else the
    // relative bound d^2 <= d_min^2 + R^2 - r^2 (same ratio to the largest kernel).
    const double lim = (d2min <= r_ * r_) ? R2_ : d2min + R2_ - r_ * r_;
    std::size_t m = 0;
    for (std::size_t j = 0; j < cand_.size(); ++j)
      if (z_[j] <= lim) {
        cand_[m] = cand_[j];
        z_[m] = z_[j];
        ++m;
      }
    cand_.resize(m);
    z_.resize(m);
  }
}

void LocalLinearMap::gather(const double* x) const {
  if (cache_valid_ && std::memcmp(x, cache_x_.data(), sizeof(double) * din_) == 0) return;
  cand_.clear();
  z_.clear();
  if (n_ == 0) {
    phi_.clear();
    return;
  }
  std::array<std::int32_t, kMaxGridDim> q;
  if (!use_grid_ || search_ == NeighbourSearch::Brute || !cell_of(x, q)) {
    gather_all(x, false);
    finish_weights();
    std::memcpy(cache_x_.data(), x, sizeof(double) * din_);
    cache_valid_ = true;
    return;
  }
  double d2min = std::numeric_limits<double>::infinity();
  auto consider = [&](std::int32_t k) {
    const double* c = c_ptr(k);
    double d2 = 0;
    for (Index i = 0; i < din_; ++i) d2 += (x[i] - c[i]) * (x[i] - c[i]);
    if (d2 <= R2_) {
      cand_.push_back(k);
      z_.push_back(d2);
      d2min = std::min(d2min, d2);
    }
  };
  const bool scan_cells = search_ == NeighbourSearch::OccupiedCells ||
                          (search_ == NeighbourSearch::Auto && cells_.size() <= offsets3_.size());
  if (scan_cells) {
    for (const Cell& cell : cells_) {
      bool near = true;
      for (Index i = 0; i < din_ && near; ++i) near = std::abs(cell.coord[i] - q[i]) <= 1;
      if (near)
        for (std::int32_t k : cell.members) consider(k);
    }
  } else {
    std::array<std::int32_t, kMaxGridDim> nb;
    nb.fill(0);
    for (const auto& off : offsets3_) {
      for (Index i = 0; i < din_; ++i) nb[i] = q[i] + off[i];
      auto it = cell_index_.find(pack(nb));
      if (it != cell_index_.end())
        for (std::int32_t k : cells_[it->second].members) consider(k);
    }
  }
  for (std::int32_t k : outside_) consider(k);
  if (!(d2min <= r_ * r_)) {
    // No centre within r: the cutoff bound does not hold here; scan everything (rare, exact bound).
    gather_all(x, false);
  }
  // Visiting order is deterministic in every mode (cells in insertion order, or the fixed 3^d
  // offsets looked up by key; members in insertion order), so results do not depend on hashing.
  finish_weights();
  std::memcpy(cache_x_.data(), x, sizeof(double) * din_);
  cache_valid_ = true;
}

void LocalLinearMap::finish_weights() const {
  // z_ holds squared distances; convert to exponents z_k = -d^2/r^2 and softmax.
  const std::size_t m = cand_.size();
  phi_.resize(m);
  if (m == 0) return;
  double zmax = -std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < m; ++j) {
    z_[j] = -z_[j] * inv_r2_;
    zmax = std::max(zmax, z_[j]);
  }
  double s = 0;
  for (std::size_t j = 0; j < m; ++j) {
    phi_[j] = std::exp(z_[j] - zmax);
    s += phi_[j];
  }
  const double inv = 1.0 / s;
  for (std::size_t j = 0; j < m; ++j) phi_[j] *= inv;
}

void LocalLinearMap::local_outputs(const double* x) const {
  const std::size_t m = cand_.size();
  yk_.resize(m * dout_);
  if (m == 0) {  // empty map: the constant init_value
    for (Index a = 0; a < dout_; ++a) y_[a] = init_value_[a];
    return;
  }
  std::fill(y_.begin(), y_.end(), 0.0);
  for (std::size_t j = 0; j < m; ++j) {
    const Index k = cand_[j];
    const double* c = c_ptr(k);
    const double* o = o_ptr(k);
    const double* M = m_ptr(k);
    for (Index i = 0; i < din_; ++i) dx_[i] = x[i] - c[i];
    double* yk = yk_.data() + j * dout_;
    for (Index a = 0; a < dout_; ++a) {
      double v = o[a];
      const double* Ma = M + a * din_;
      for (Index i = 0; i < din_; ++i) v += Ma[i] * dx_[i];
      yk[a] = v;
      y_[a] += phi_[j] * v;
    }
  }
}

void LocalLinearMap::predict_into(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> y) const {
  check_x(x, "x");
  require(y.size() == dout_, "LocalLinearMap: output must have length output_dim = ", dout_, ", got ", y.size());
  gather(x.data());
  local_outputs(x.data());
  for (Index a = 0; a < dout_; ++a) y[a] = y_[a];
}

Vector LocalLinearMap::predict(const Eigen::Ref<const Vector>& x) const {
  Vector y(dout_);
  predict_into(x, y);
  return y;
}

RowMatrix LocalLinearMap::predict_many(const Eigen::Ref<const RowMatrix>& X) const {
  require(X.cols() == din_, "LocalLinearMap: X must have input_dim = ", din_, " columns, got ", X.cols());
  require_finite(X, "X");
  RowMatrix Y(X.rows(), dout_);
  Vector x(din_), y(dout_);
  for (Index i = 0; i < X.rows(); ++i) {
    x = X.row(i).transpose();
    predict_into(x, y);
    Y.row(i) = y.transpose();
  }
  return Y;
}

void LocalLinearMap::jacobian_into(const Eigen::Ref<const Vector>& x, Eigen::Ref<RowMatrix> J) const {
  check_x(x, "x");
  require(J.rows() == dout_ && J.cols() == din_, "LocalLinearMap: jacobian output must have shape (", dout_, ", ",
          din_, ")");
  gather(x.data());
  local_outputs(x.data());
  J.setZero();
  for (std::size_t j = 0; j < cand_.size(); ++j) {
    const Index k = cand_[j];
    const double* c = c_ptr(k);
    const double* M = m_ptr(k);
    const double* yk = yk_.data() + j * dout_;
    const double p = phi_[j];
    for (Index a = 0; a < dout_; ++a) {
      const double dy = yk[a] - y_[a];
      for (Index i = 0; i < din_; ++i) {
        const double g = -2.0 * (x[i] - c[i]) * inv_r2_;  // g_k = dz_k/dx
        J(a, i) += p * (M[a * din_ + i] + dy * g);
      }
    }
  }
}

RowMatrix LocalLinearMap::jacobian(const Eigen::Ref<const Vector>& x) const {
  RowMatrix J(dout_, din_);
  jacobian_into(x, J);
  return J;
}

Vector LocalLinearMap::weights(const Eigen::Ref<const Vector>& x) const {
  check_x(x, "x");
  gather(x.data());
  Vector w = Vector::Zero(n_);
  for (std::size_t j = 0; j < cand_.size(); ++j) w[cand_[j]] = phi_[j];
  return w;
}

Vector LocalLinearMap::predict_exact(const Eigen::Ref<const Vector>& x) const {
  check_x(x, "x");
  Vector y = init_value_;
  if (n_ == 0) return y;
  gather_all(x.data(), true);
  finish_weights();
  local_outputs(x.data());
  for (Index a = 0; a < dout_; ++a) y[a] = y_[a];
  return y;
}

std::vector<Index> LocalLinearMap::neighbours(const Eigen::Ref<const Vector>& x) const {
  check_x(x, "x");
  gather(x.data());
  std::vector<Index> out(cand_.begin(), cand_.end());
  std::sort(out.begin(), out.end());
  return out;
}

double LocalLinearMap::nearest_distance(const Eigen::Ref<const Vector>& x) const {
  check_x(x, "x");
  double d2min = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < n_; ++k) {
    const double* c = c_ptr(k);
    double d2 = 0;
    for (Index i = 0; i < din_; ++i) d2 += (x[i] - c[i]) * (x[i] - c[i]);
    d2min = std::min(d2min, d2);
  }
  return std::sqrt(d2min);
}

// ---- learning ---------------------------------------------------------------------------------------

bool LocalLinearMap::ensure_model(const Eigen::Ref<const Vector>& x) {
  check_x(x, "x");
  if (n_ > 0) {
    gather(x.data());
    double d2min = std::numeric_limits<double>::infinity();
    // z_ holds exponents -d^2/r^2 now; the nearest centre is among the candidates when within r.
    for (double z : z_) d2min = std::min(d2min, -z * r_ * r_);
    if (d2min <= r_ * r_) return false;
  }
  // o = y(x), M = dy/dx at x: value- and slope-preserving initialisation.
  Vector o(dout_);
  RowMatrix M(dout_, din_);
  if (n_ > 0) {
    jacobian_into(x, M);  // also leaves y_ = y(x)
    for (Index a = 0; a < dout_; ++a) o[a] = y_[a];
  } else {
    // First model: init_value plus N(0, init_sd^2) parameters (symmetry breaking), see the header.
    o = init_value_;
    M.setZero();
    if (init_sd_ > 0) {
      for (Index a = 0; a < dout_; ++a) o[a] += init_sd_ * rng_.normal();
      for (Index a = 0; a < dout_; ++a)
        for (Index i = 0; i < din_; ++i) M(a, i) = init_sd_ * rng_.normal();
    }
  }
  add_model(x, o, M);
  return true;
}

void LocalLinearMap::update(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u, double eta) {
  check_x(x, "x");
  require(u.size() == dout_, "LocalLinearMap: learning signal u must have length output_dim = ", dout_, ", got ",
          u.size());
  require_finite(u, "u");
  require_finite(eta, "eta");
  ensure_model(x);
  gather(x.data());
  step(x.data(), u.data(), eta);
}

void LocalLinearMap::train(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& target, double eta) {
  check_x(x, "x");
  require(target.size() == dout_, "LocalLinearMap: target must have length output_dim = ", dout_, ", got ",
          target.size());
  require_finite(target, "target");
  require_finite(eta, "eta");
  ensure_model(x);
  gather(x.data());
  local_outputs(x.data());
  // u = target - y(x); the step itself is update()'s (the gather is cached).
  u_.resize(dout_);
  for (Index a = 0; a < dout_; ++a) u_[a] = target[a] - y_[a];
  step(x.data(), u_.data(), eta);
}

void LocalLinearMap::step(const double* x, const double* u, double eta) {
  for (std::size_t j = 0; j < cand_.size(); ++j) {
    const Index k = cand_[j];
    const double* c = c_ptr(k);
    double* o = o_ptr(k);
    double* M = m_ptr(k);
    const double s = eta * phi_[j];
    for (Index a = 0; a < dout_; ++a) {
      const double sa = s * u[a];
      o[a] += sa;  // o_k += eta phi_k u
      for (Index i = 0; i < din_; ++i) M[a * din_ + i] += sa * (x[i] - c[i]);  // M_k += eta phi_k u (x - c_k)^T
    }
  }
}

Vector LocalLinearMap::parameters() const {
  Vector theta(n_parameters());
  Index p = 0;
  for (Index k = 0; k < n_; ++k) {
    for (Index a = 0; a < dout_; ++a) theta[p++] = o_ptr(k)[a];
    for (Index a = 0; a < dout_ * din_; ++a) theta[p++] = m_ptr(k)[a];
  }
  return theta;
}

void LocalLinearMap::set_parameters(const Eigen::Ref<const Vector>& theta) {
  require(theta.size() == n_parameters(), "LocalLinearMap: theta must have length n_parameters = ", n_parameters(),
          ", got ", theta.size());
  require_finite(theta, "theta");
  Index p = 0;
  for (Index k = 0; k < n_; ++k) {
    for (Index a = 0; a < dout_; ++a) o_ptr(k)[a] = theta[p++];
    for (Index a = 0; a < dout_ * din_; ++a) m_ptr(k)[a] = theta[p++];
  }
}

Vector LocalLinearMap::parameter_gradient(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u) const {
  check_x(x, "x");
  require(u.size() == dout_, "LocalLinearMap: u must have length output_dim = ", dout_, ", got ", u.size());
  Vector g = Vector::Zero(n_parameters());
  gather(x.data());
  const Index per = dout_ * (1 + din_);
  for (std::size_t j = 0; j < cand_.size(); ++j) {
    const Index k = cand_[j];
    const double* c = c_ptr(k);
    Index p = k * per;
    for (Index a = 0; a < dout_; ++a) g[p++] = phi_[j] * u[a];  // dy/do_k = phi_k I
    for (Index a = 0; a < dout_; ++a)
      for (Index i = 0; i < din_; ++i) g[p++] = phi_[j] * u[a] * (x[i] - c[i]);  // dy_a/d(M_k)_ai = phi_k (x-c_k)_i
  }
  return g;
}

// ---- serialisation ------------------------------------------------------------------------------------

void LocalLinearMap::save(ByteWriter& w) const {
  w.put_tag("LocalLinearMap");
  w.put<std::uint32_t>(kFormatVersion);
  w.put<std::int64_t>(din_);
  w.put<std::int64_t>(dout_);
  w.put<double>(r_);
  w.put<double>(cutoff_);
  w.put<std::int64_t>(n_);
  w.put_vector(centres_);
  w.put_vector(offsets_);
  w.put_vector(mats_);
  w.put_eigen(init_value_);
  w.put<double>(init_sd_);
  w.put<std::int32_t>(static_cast<std::int32_t>(search_));
  rng_.save(w);
}

void LocalLinearMap::load(ByteReader& r) {
  r.expect_tag("LocalLinearMap");
  const auto ver = r.get<std::uint32_t>("version");
  if (ver != kFormatVersion) r.fail("version", msg("unsupported LocalLinearMap format ", ver));
  const auto din = r.get<std::int64_t>("input_dim");
  const auto dout = r.get<std::int64_t>("output_dim");
  const double rad = r.get<double>("radius");
  const double cut = r.get<double>("cutoff");
  const auto n = r.get<std::int64_t>("size");
  if (din < 1 || dout < 1 || din > 4096 || dout > 4096 || n < 0) r.fail("shape", "implausible dimensions");
  LocalLinearMap m = [&] {
    try {
      return LocalLinearMap(din, dout, rad, cut);
    } catch (const std::invalid_argument& e) {
      r.fail("parameters", e.what());
    }
  }();
  m.centres_ = r.get_vector("centres");
  m.offsets_ = r.get_vector("offsets");
  m.mats_ = r.get_vector("matrices");
  if (m.centres_.size() != std::size_t(n * din) || m.offsets_.size() != std::size_t(n * dout) ||
      m.mats_.size() != std::size_t(n * dout * din))
    r.fail("models", "array sizes do not match the model count");
  for (const auto* v : {&m.centres_, &m.offsets_, &m.mats_})
    for (double d : *v)
      if (!std::isfinite(d)) r.fail("models", "non-finite parameter");
  const Eigen::MatrixXd iv = r.get_eigen("init_value");
  if (iv.rows() != dout || iv.cols() != 1 || !iv.allFinite()) r.fail("init_value", "wrong shape or non-finite");
  m.init_value_ = iv.col(0);
  m.init_sd_ = r.get<double>("init_sd");
  if (!(std::isfinite(m.init_sd_) && m.init_sd_ >= 0)) r.fail("init_sd", "negative or non-finite");
  const auto mode = r.get<std::int32_t>("neighbour_search");
  if (mode < 0 || mode > 3) r.fail("neighbour_search", msg("unknown mode ", mode));
  m.search_ = static_cast<NeighbourSearch>(mode);
  m.rng_.load(r);
  m.n_ = n;
  m.rebuild_grid();
  *this = std::move(m);
}

std::string LocalLinearMap::to_bytes() const {
  ByteWriter w;
  save(w);
  return w.take();
}

LocalLinearMap LocalLinearMap::from_bytes(const std::string& data) {
  ByteReader r(data, "LocalLinearMap.from_bytes");
  LocalLinearMap m(1, 1, 1.0);
  m.load(r);
  if (!r.at_end()) r.fail("end", "trailing bytes");
  return m;
}

bool LocalLinearMap::operator==(const LocalLinearMap& o) const {
  return din_ == o.din_ && dout_ == o.dout_ && r_ == o.r_ && cutoff_ == o.cutoff_ && n_ == o.n_ &&
         centres_ == o.centres_ && offsets_ == o.offsets_ && mats_ == o.mats_ && init_value_ == o.init_value_ &&
         init_sd_ == o.init_sd_ && rng_ == o.rng_;
}

}  // namespace lga

#include "lga/online/local_linear_map.hpp"

#include <algorithm>
#include <cmath>
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif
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
  require(std::isfinite(radius) && radius > 0, "LocalLinearMap: radius must be a positive finite number, got ", radius);
  require(std::isfinite(cutoff) && cutoff > 1,
          "LocalLinearMap: cutoff must be a finite number > 1 (in units of "
          "the radius), got ",
          cutoff);
  inv_r2_ = 1.0 / (r_ * r_);
  stride_ = record_stride(din_, dout_);
  moff_ = matrix_offset(din_, dout_);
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
  hash_reset();
  y_.assign(dout_, 0.0);
  dx_.assign(din_, 0.0);
  cache_x_.assign(din_, 0.0);
  init_value_ = Vector::Zero(dout_);
}

namespace {
// Bitwise equality of two inputs (memcmp semantics: -0 != +0, a NaN equals itself), inline: the
// replay compares its input with the cached one a dozen times per step.
inline bool same_bits(const double* a, const double* b, Index n) {
  std::uint64_t diff = 0;
  for (Index i = 0; i < n; ++i) {
    std::uint64_t u, v;
    std::memcpy(&u, a + i, sizeof u);
    std::memcpy(&v, b + i, sizeof v);
    diff |= u ^ v;
  }
  return diff == 0;
}

std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
}  // namespace

void LocalLinearMap::hash_reset() {
  centres_hash_ = mix64(static_cast<std::uint64_t>(din_) ^ mix64(bits_of(r_)) ^ (mix64(bits_of(cutoff_)) << 1));
}

void LocalLinearMap::hash_centre(Index k) {
  const double* c = c_ptr(k);
  for (Index i = 0; i < din_; ++i) centres_hash_ = mix64(centres_hash_ ^ bits_of(c[i]) ^ 0x9E3779B97F4A7C15ULL);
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
  RowMatrix C(n_, din_);
  for (Index k = 0; k < n_; ++k) C.row(k) = Eigen::Map<const Eigen::RowVectorXd>(c_ptr(k), din_);
  return C;
}

void LocalLinearMap::append_record(const double* c, const double* o, const double* M) {
  models_.resize(models_.size() + static_cast<std::size_t>(stride_ / 8), Line{});
  double* p = rec(static_cast<Index>(models_.size() / static_cast<std::size_t>(stride_ / 8)) - 1);
  std::memcpy(p, c, sizeof(double) * din_);
  std::memcpy(p + din_, o, sizeof(double) * dout_);
  std::memcpy(p + moff_, M, sizeof(double) * dout_ * din_);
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
  const RowMatrix Mr = M;  // row-major, contiguous
  append_record(c.data(), o.data(), Mr.data());
  grid_insert(static_cast<std::int32_t>(n_));
  ++n_;
  transpose_append(n_ - 1);
  hash_centre(n_ - 1);
  cache_valid_ = false;
}

void LocalLinearMap::transpose_append(Index k) {
  // centres_t_[i * cap_t_ + k] = c_k[i]; capacity doubles (amortised O(1) per model).
  if (k >= cap_t_) {
    const Index cap = std::max<Index>(16, 2 * cap_t_);
    std::vector<double> t(static_cast<std::size_t>(cap * din_), 0.0);
    for (Index i = 0; i < din_; ++i)
      for (Index j = 0; j < k; ++j) t[i * cap + j] = centres_t_[i * cap_t_ + j];
    centres_t_.swap(t);
    cap_t_ = cap;
  }
  for (Index i = 0; i < din_; ++i) centres_t_[i * cap_t_ + k] = c_ptr(k)[i];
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
    cells_.push_back(Cell{cell, {k}, std::vector<double>(c_ptr(k), c_ptr(k) + din_)});
  } else {
    Cell& c = cells_[it->second];
    c.members.push_back(k);
    c.centres.insert(c.centres.end(), c_ptr(k), c_ptr(k) + din_);
  }
}

void LocalLinearMap::rebuild_grid() {
  cache_valid_ = false;
  hash_reset();
  for (Index k = 0; k < n_; ++k) hash_centre(k);
  centres_t_.clear();
  cap_t_ = 0;
  for (Index k = 0; k < n_; ++k) transpose_append(k);
  cells_.clear();
  cell_index_.clear();
  outside_.clear();
  for (Index k = 0; k < n_; ++k) grid_insert(static_cast<std::int32_t>(k));
}

// ---- evaluation -----------------------------------------------------------------------------------

// Fixed-size kernels. D (input dim) and O (output dim) are compile-time for the experiment's
// shapes (6->2, 3->2, 6->1, 3->1, 2->3) and 0 (= runtime din_/dout_) otherwise; the loops then unroll.
namespace {
template <int D>
inline double sq_dist(const double* x, const double* c, Index din) {
  const Index n = D > 0 ? D : din;
  double s = 0;
  for (Index i = 0; i < n; ++i) {
    const double d = x[i] - c[i];
    s += d * d;
  }
  return s;
}
// The candidates' records are scattered over the map; fetching the one kPrefetchAhead positions
// ahead while this one is computed hides the cache latency (candidates are in index order).
constexpr std::size_t kPrefetchAhead = 8;
inline void prefetch_record(const double* r, Index stride) {
  for (Index l = 0; l < stride; l += 8) __builtin_prefetch(r + l);
}
}  // namespace

#define LGA_LLM_DISPATCH_D(CALL) \
  switch (din_) {                \
    case 2:                      \
      CALL(2);                   \
      break;                     \
    case 3:                      \
      CALL(3);                   \
      break;                     \
    case 6:                      \
      CALL(6);                   \
      break;                     \
    default:                     \
      CALL(0);                   \
      break;                     \
  }
#define LGA_LLM_DISPATCH_DO(CALL)   \
  if (din_ == 6 && dout_ == 2)      \
    CALL(6, 2);                     \
  else if (din_ == 3 && dout_ == 2) \
    CALL(3, 2);                     \
  else if (din_ == 6 && dout_ == 1) \
    CALL(6, 1);                     \
  else if (din_ == 3 && dout_ == 1) \
    CALL(3, 1);                     \
  else if (din_ == 2 && dout_ == 3) \
    CALL(2, 3);                     \
  else                              \
    CALL(0, 0);

template <int D>
void LocalLinearMap::gather_all_impl(const double* x, bool exact) const {
  const std::size_t n = static_cast<std::size_t>(n_);
  const Index din = D > 0 ? D : din_;
  cand_.resize(n);
  z_.resize(n);
  // Dense squared distances over the dimension-major copy of the centres (vectorises over k).
  double* z = z_.data();
  for (std::size_t k = 0; k < n; ++k) z[k] = 0.0;
  for (Index i = 0; i < din; ++i) {
    const double xi = x[i];
    const double* ci = centres_t_.data() + static_cast<std::size_t>(i) * cap_t_;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = xi - ci[k];
      z[k] += d * d;
    }
  }
  // min over k with 8 independent accumulators (a single running min is latency-bound).
  constexpr int kAcc = 8;
  double acc[kAcc];
  for (int a = 0; a < kAcc; ++a) acc[a] = std::numeric_limits<double>::infinity();
  std::size_t k = 0;
  for (; k + kAcc <= n; k += kAcc)
    for (int a = 0; a < kAcc; ++a) acc[a] = z[k + a] < acc[a] ? z[k + a] : acc[a];
  for (; k < n; ++k) acc[0] = z[k] < acc[0] ? z[k] : acc[0];
  double d2min = acc[0];
  for (int a = 1; a < kAcc; ++a) d2min = acc[a] < d2min ? acc[a] : d2min;
  cand_d2min_ = d2min;
  // The same set as the grid path: d^2 <= R^2 when a centre lies within r of x, else the
  // relative bound d^2 <= d_min^2 + R^2 - r^2 (same ratio to the largest kernel); exact: all.
  const double lim =
      exact ? std::numeric_limits<double>::infinity() : ((d2min <= r_ * r_) ? R2_ : d2min + R2_ - r_ * r_);
  std::size_t m = 0;
  for (std::size_t j = 0; j < n; ++j) {  // branch-free compaction (the test is unpredictable)
    const double d2 = z[j];
    cand_[m] = static_cast<std::int32_t>(j);
    z[m] = d2;
    m += (d2 <= lim);
  }
  cand_.resize(m);
  z_.resize(m);
}

void LocalLinearMap::gather_all(const double* x, bool exact) const {
  cache_valid_ = false;
  borrowed_ = false;
#define LGA_CALL(D) gather_all_impl<D>(x, exact)
  LGA_LLM_DISPATCH_D(LGA_CALL)
#undef LGA_CALL
}

template <int D>
void LocalLinearMap::gather_grid_impl(const double* x, const std::array<std::int32_t, kMaxGridDim>& q) const {
  const Index din = D > 0 ? D : din_;
  double d2min = std::numeric_limits<double>::infinity();
  const double R2 = R2_;
  const double s = cutoff_ * r_;  // cell size
  // Squared distance from x to the box of cell coordinates cc: cells farther than R are skipped
  // (in 6-D most of the 3^d neighbour cells are, which is what makes the grid pay).
  auto box_d2 = [&](const std::int32_t* cc) {
    double b = 0;
    for (Index i = 0; i < din; ++i) {
      const double lo = cc[i] * s, hi = lo + s;
      const double g = x[i] < lo ? lo - x[i] : (x[i] > hi ? x[i] - hi : 0.0);
      b += g * g;
    }
    return b;
  };
  auto consider_cell = [&](const Cell& cell) {
    // Two passes: the distances of all members (a dense loop over contiguous centres), then the
    // members within R.
    const std::size_t nm = cell.members.size();
    const double* cc = cell.centres.data();
    if (d2buf_.size() < nm) d2buf_.resize(nm);
    double* d2s = d2buf_.data();
    for (std::size_t j = 0; j < nm; ++j) d2s[j] = sq_dist<D>(x, cc + j * din, din);
    // Branch-free append of the members within R.
    std::size_t m = cand_.size();
    cand_.resize(m + nm);
    z_.resize(m + nm);
    for (std::size_t j = 0; j < nm; ++j) {
      const double d2 = d2s[j];
      const bool in = d2 <= R2;
      cand_[m] = cell.members[j];
      z_[m] = d2;
      d2min = in && d2 < d2min ? d2 : d2min;
      m += in;
    }
    cand_.resize(m);
    z_.resize(m);
  };
  if (search_ == NeighbourSearch::OccupiedCells) {
    for (const Cell& cell : cells_) {
      bool near = true;
      for (Index i = 0; i < din && near; ++i) near = std::abs(cell.coord[i] - q[i]) <= 1;
      if (near && box_d2(cell.coord.data()) <= R2) consider_cell(cell);
    }
  } else {
    std::array<std::int32_t, kMaxGridDim> nb;
    nb.fill(0);
    for (const auto& off : offsets3_) {
      for (Index i = 0; i < din; ++i) nb[i] = q[i] + off[i];
      if (box_d2(nb.data()) > R2) continue;
      auto it = cell_index_.find(pack(nb));
      if (it != cell_index_.end()) consider_cell(cells_[it->second]);
    }
  }
  for (std::int32_t k : outside_) {
    const double d2 = sq_dist<D>(x, c_ptr(k), din);
    if (d2 <= R2) {
      cand_.push_back(k);
      z_.push_back(d2);
      d2min = std::min(d2min, d2);
    }
  }
  cand_d2min_ = d2min;
}

void LocalLinearMap::gather(const double* x) const {
  if (cache_valid_ && same_bits(x, cache_x_.data(), din_)) return;
  borrowed_ = false;
  cand_.clear();
  z_.clear();
  cand_d2min_ = std::numeric_limits<double>::infinity();
  if (n_ == 0) {
    phi_.clear();
    std::memcpy(cache_x_.data(), x, sizeof(double) * din_);
    cache_valid_ = true;
    return;
  }
  std::array<std::int32_t, kMaxGridDim> q;
  // Auto (measured, see docs/online_lga.md): the dense scan of all centres for small maps and
  // whenever the occupied cells are fewer than the 3^d neighbour cells (the data then fill only
  // a few cells, most of them near x: e^_c in 6-D); else the 3^d neighbour-cell lookups (f^).
  // The choice depends on the model population only, so a restored map chooses the same.
  const bool brute = search_ == NeighbourSearch::Brute ||
                     (search_ == NeighbourSearch::Auto && (n_ < kAutoBruteBelow || cells_.size() <= offsets3_.size()));
  if (!use_grid_ || brute || !cell_of(x, q)) {
    gather_all(x, false);
  } else {
#define LGA_CALL(D) gather_grid_impl<D>(x, q)
    LGA_LLM_DISPATCH_D(LGA_CALL)
#undef LGA_CALL
    // No centre within r: the cutoff bound does not hold here; scan everything (rare, exact bound).
    if (!(cand_d2min_ <= r_ * r_)) gather_all(x, false);
  }
  // Visiting order is deterministic in every mode (cells in insertion order, or the fixed 3^d
  // offsets looked up by key; members in insertion order), so results do not depend on hashing.
  finish_weights();
  std::memcpy(cache_x_.data(), x, sizeof(double) * din_);
  cache_valid_ = true;
}

namespace {
// exp(z) for z <= 0 (clamped below at -700, exp(-700) ~ 1e-304): Cody-Waite reduction z = n ln2 + r,
// |r| <= ln2/2, degree-13 Taylor polynomial (truncation < 2e-17 relative), 2^n by exponent bits.
// Written as a plain loop the compiler vectorises; unlike Eigen's exp() (which peels to the first
// aligned address and does the head with std::exp) every element gets exactly the same operations
// wherever the buffer lies in memory, so a model restored from a checkpoint continues bit-identically.
void exp_nonpositive(const double* z, double* out, Index m) {
  constexpr double kLog2e = 1.4426950408889634074;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShifter = 6755399441055744.0;  // 1.5 * 2^52: t = x log2e + shifter rounds to an integer
  std::int64_t shifter_bits;
  std::memcpy(&shifter_bits, &kShifter, sizeof(double));
  for (Index j = 0; j < m; ++j) {
    const double x = z[j] < -700.0 ? -700.0 : z[j];
    const double t = x * kLog2e + kShifter;
    const double n = t - kShifter;
    const double r = (x - n * kLn2Hi) - n * kLn2Lo;
    double p = 1.0 / 6227020800.0;  // 1/13!
    p = p * r + 1.0 / 479001600.0;
    p = p * r + 1.0 / 39916800.0;
    p = p * r + 1.0 / 3628800.0;
    p = p * r + 1.0 / 362880.0;
    p = p * r + 1.0 / 40320.0;
    p = p * r + 1.0 / 5040.0;
    p = p * r + 1.0 / 720.0;
    p = p * r + 1.0 / 120.0;
    p = p * r + 1.0 / 24.0;
    p = p * r + 1.0 / 6.0;
    p = p * r + 0.5;
    p = p * r + 1.0;
    p = p * r + 1.0;
    std::int64_t tb;
    std::memcpy(&tb, &t, sizeof(double));
    const std::int64_t sb = (tb - shifter_bits + 1023) << 52;  // 2^n
    double scale;
    std::memcpy(&scale, &sb, sizeof(double));
    out[j] = p * scale;
  }
}
}  // namespace

void LocalLinearMap::finish_weights() const {
  // z_ holds squared distances (overwritten by the shifted exponents); z_k = -d^2/r^2,
  // phi = softmax(z) (largest subtracted
  // first, so far from every centre phi is still a proper convex combination).
  const Index m = static_cast<Index>(cand_.size());
  phi_.resize(m);
  if (m == 0) return;
  const double zmax = -cand_d2min_ * inv_r2_;
  for (Index j = 0; j < m; ++j) z_[j] = -z_[j] * inv_r2_ - zmax;
  exp_nonpositive(z_.data(), phi_.data(), m);
  double s = 0;
  for (Index j = 0; j < m; ++j) s += phi_[j];  // in order (deterministic)
  const double inv = 1.0 / s;
  for (Index j = 0; j < m; ++j) phi_[j] *= inv;
}

template <int D, int O, bool kLocal>
void LocalLinearMap::local_outputs_impl(const double* x) const {
  const Index din = D > 0 ? D : din_;
  const Index dout = O > 0 ? O : dout_;
  const std::size_t m = g_size();
  if (kLocal) yk_.resize(m * dout);
  double y[O > 0 ? O : 1];
  double* yacc = O > 0 ? y : y_.data();
  for (Index a = 0; a < dout; ++a) yacc[a] = 0.0;
  double dx[D > 0 ? D : 1];
  double* __restrict d = D > 0 ? dx : dx_.data();
  // x in a local array (fixed D: registers), so the stores below cannot alias it.
  double xl[D > 0 ? D : 1];
  if (D > 0) {
    for (Index i = 0; i < din; ++i) xl[i] = x[i];
    x = xl;
  }
  const std::int32_t* __restrict cand = g_cand();
  const double* __restrict phi = g_phi();
  double* __restrict ykall = yk_.data();
  const Index stride = D > 0 ? record_stride(D, O) : stride_;
  std::size_t j0 = 0;
#if defined(__AVX2__) && defined(__FMA__)
  if constexpr (D == 6 && O == 1 && !kLocal) {
    // e^_c, the largest map: four candidates at a time, one per vector lane (records transposed in
    // registers). Each lane does exactly the loop's operations below (d_i = x_i - c_i, v = o_k,
    // v = fma(M_i, d_i, v) for i = 0..5) and y accumulates the four v in candidate order, so the
    // result is bit for bit the loop's; the lanes only take the six-step chains of v off the
    // critical path.
    constexpr Index S = record_stride(6, 1), MO = matrix_offset(6, 1);
    const double* base = rec(0);
    __m256d xb[6];
    for (int i = 0; i < 6; ++i) xb[i] = _mm256_set1_pd(x[i]);
    // The 4 x 4 transpose of rows a0..a3 (four doubles of four records) into columns.
    const auto transpose = [](__m256d a0, __m256d a1, __m256d a2, __m256d a3, __m256d* col) {
      const __m256d t0 = _mm256_unpacklo_pd(a0, a1), t1 = _mm256_unpackhi_pd(a0, a1);
      const __m256d t2 = _mm256_unpacklo_pd(a2, a3), t3 = _mm256_unpackhi_pd(a2, a3);
      col[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
      col[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
      col[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
      col[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
    };
    double acc = 0.0;
    for (; j0 + 4 <= m; j0 += 4) {
      for (std::size_t q = j0 + kPrefetchAhead; q < j0 + kPrefetchAhead + 4 && q < m; ++q)
        prefetch_record(base + cand[q] * S, S);
      const double* r0 = base + cand[j0] * S;
      const double* r1 = base + cand[j0 + 1] * S;
      const double* r2 = base + cand[j0 + 2] * S;
      const double* r3 = base + cand[j0 + 3] * S;
      __m256d c[8], M[8];  // c[0..5] = c_i, c[6] = o; M[0..5] = M_i (lane q: record r_q)
      transpose(_mm256_loadu_pd(r0), _mm256_loadu_pd(r1), _mm256_loadu_pd(r2), _mm256_loadu_pd(r3), c);
      transpose(_mm256_loadu_pd(r0 + 4), _mm256_loadu_pd(r1 + 4), _mm256_loadu_pd(r2 + 4), _mm256_loadu_pd(r3 + 4),
                c + 4);
      transpose(_mm256_loadu_pd(r0 + MO), _mm256_loadu_pd(r1 + MO), _mm256_loadu_pd(r2 + MO), _mm256_loadu_pd(r3 + MO),
                M);
      transpose(_mm256_loadu_pd(r0 + MO + 4), _mm256_loadu_pd(r1 + MO + 4), _mm256_loadu_pd(r2 + MO + 4),
                _mm256_loadu_pd(r3 + MO + 4), M + 4);
      __m256d v = c[6];
      for (int i = 0; i < 6; ++i) v = _mm256_fmadd_pd(M[i], _mm256_sub_pd(xb[i], c[i]), v);
      alignas(32) double vq[4];
      _mm256_store_pd(vq, v);
      for (int q = 0; q < 4; ++q) acc = std::fma(phi[j0 + q], vq[q], acc);  // y += phi_k y_k
    }
    yacc[0] = acc;
  }
#endif
  const double* const base0 = rec(0);
  const Index MO0 = D > 0 ? matrix_offset(D, O) : moff_;
  for (std::size_t j = j0; j < m; ++j) {
    if (j + kPrefetchAhead < m) prefetch_record(base0 + cand[j + kPrefetchAhead] * stride, stride);
    const double* const r = base0 + cand[j] * stride;
    const double* __restrict c = r;
    const double* __restrict o = r + din;
    const double* __restrict M = r + MO0;
    for (Index i = 0; i < din; ++i) d[i] = x[i] - c[i];
    double* __restrict yk = kLocal ? ykall + j * dout : nullptr;
    const double p = phi[j];
    for (Index a = 0; a < dout; ++a) {
      double v = o[a];
      const double* Ma = M + a * din;
      for (Index i = 0; i < din; ++i) v += Ma[i] * d[i];
      if (kLocal) yk[a] = v;
      yacc[a] += p * v;
    }
  }
  if (O > 0)
    for (Index a = 0; a < dout; ++a) y_[a] = yacc[a];
}

void LocalLinearMap::local_outputs(const double* x, bool local) const {
  if (g_size() == 0) {  // empty map: the constant init_value
    for (Index a = 0; a < dout_; ++a) y_[a] = init_value_[a];
    return;
  }
  if (local) {
#define LGA_CALL(D, O) local_outputs_impl<D, O, true>(x)
    LGA_LLM_DISPATCH_DO(LGA_CALL)
#undef LGA_CALL
  } else {
#define LGA_CALL(D, O) local_outputs_impl<D, O, false>(x)
    LGA_LLM_DISPATCH_DO(LGA_CALL)
#undef LGA_CALL
  }
}

template <int D, int O>
void LocalLinearMap::step_impl(const double* x, const double* u, double eta) {
  const Index din = D > 0 ? D : din_;
  const Index dout = O > 0 ? O : dout_;
  // x and u in local arrays (fixed shapes: registers) and x - c_k computed before the stores, so
  // nothing written can alias what is read and the row updates vectorise; every element gets the
  // same operations as written out in the formula (bit for bit the same results).
  double xl[D > 0 ? D : 1], ul[O > 0 ? O : 1], dl[D > 0 ? D : 1];
  if (D > 0) {
    for (Index i = 0; i < din; ++i) xl[i] = x[i];
    x = xl;
  }
  if (O > 0) {
    for (Index a = 0; a < dout; ++a) ul[a] = u[a];
    u = ul;
  }
  double* __restrict d = D > 0 ? dl : dx_.data();
  const std::int32_t* __restrict cand = g_cand();
  const double* __restrict phi = g_phi();
  const std::size_t m = g_size();
  // Record layout as constants for the fixed shapes (and in locals: the stores below cannot alias them).
  double* const base = rec(0);
  const Index S = D > 0 ? record_stride(D, O) : stride_;
  const Index MO = D > 0 ? matrix_offset(D, O) : moff_;
#if defined(__AVX2__) && defined(__FMA__)
  if constexpr (D == 6 && O == 1) {
    // e^_c, the largest map: its 6-wide rows as one 4-lane and one 2-lane FMA (the compiler does not
    // vectorise 6). Lane by lane the same operations as the loop below: d = x - c, M = fma(sa, d, M).
    const __m256d x4 = _mm256_loadu_pd(x);
    const __m128d x2 = _mm_loadu_pd(x + 4);
    const double u0 = u[0];
    for (std::size_t j = 0; j < m; ++j) {
      if (j + kPrefetchAhead < m) prefetch_record(base + cand[j + kPrefetchAhead] * S, S);
      double* __restrict c = base + cand[j] * S;  // c_k, then o_k at c + 6
      double* __restrict M = c + MO;
      const __m256d d4 = _mm256_sub_pd(x4, _mm256_loadu_pd(c));
      const __m128d d2 = _mm_sub_pd(x2, _mm_loadu_pd(c + 4));
      const double sa = (eta * phi[j]) * u0;
      c[6] += sa;  // o_k += eta phi_k u
      _mm256_storeu_pd(M, _mm256_fmadd_pd(_mm256_set1_pd(sa), d4, _mm256_loadu_pd(M)));
      _mm_storeu_pd(M + 4, _mm_fmadd_pd(_mm_set1_pd(sa), d2, _mm_loadu_pd(M + 4)));
    }
    return;
  }
#endif
  for (std::size_t j = 0; j < m; ++j) {
    if (j + kPrefetchAhead < m) prefetch_record(base + cand[j + kPrefetchAhead] * S, S);
    const Index k = cand[j];
    const double* __restrict c = c_ptr(k);
    double* __restrict o = o_ptr(k);
    double* __restrict M = m_ptr(k);
    for (Index i = 0; i < din; ++i) d[i] = x[i] - c[i];
    const double s = eta * phi[j];
    for (Index a = 0; a < dout; ++a) {
      const double sa = s * u[a];
      o[a] += sa;  // o_k += eta phi_k u
      double* __restrict Ma = M + a * din;
      for (Index i = 0; i < din; ++i) Ma[i] += sa * d[i];  // M_k += eta phi_k u (x - c_k)^T
    }
  }
}

void LocalLinearMap::step(const double* x, const double* u, double eta) {
#define LGA_CALL(D, O) step_impl<D, O>(x, u, eta)
  LGA_LLM_DISPATCH_DO(LGA_CALL)
#undef LGA_CALL
}

void LocalLinearMap::predict_into(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> y) const {
  check_x(x, "x");
  require(y.size() == dout_, "LocalLinearMap: output must have length output_dim = ", dout_, ", got ", y.size());
  predict_unchecked(x, y);
}

void LocalLinearMap::predict_unchecked(const Eigen::Ref<const Vector>& x, Eigen::Ref<Vector> y) const {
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
  require(J.rows() == dout_ && J.cols() == din_, "LocalLinearMap: jacobian output must have shape (", dout_, ", ", din_,
          ")");
  gather(x.data());
  local_outputs(x.data(), true);
  J.setZero();
  const std::int32_t* cand = g_cand();
  const double* phi = g_phi();
  for (std::size_t j = 0; j < g_size(); ++j) {
    const Index k = cand[j];
    const double* c = c_ptr(k);
    const double* M = m_ptr(k);
    const double* yk = yk_.data() + j * dout_;
    const double p = phi[j];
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
  for (std::size_t j = 0; j < g_size(); ++j) w[g_cand()[j]] = g_phi()[j];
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
  std::vector<Index> out(g_cand(), g_cand() + g_size());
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
  return ensure_model_unchecked(x);
}

bool LocalLinearMap::ensure_model_unchecked(const Eigen::Ref<const Vector>& x) {
  if (n_ > 0) {
    gather(x.data());
    // The nearest centre is among the candidates whenever it lies within r.
    if (cand_d2min_ <= r_ * r_) return false;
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
  update_unchecked(x, u, eta);
}

void LocalLinearMap::update_unchecked(const Eigen::Ref<const Vector>& x, const Eigen::Ref<const Vector>& u,
                                      double eta) {
  ensure_model_unchecked(x);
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
  const std::int32_t* cand = g_cand();
  const double* phi = g_phi();
  for (std::size_t j = 0; j < g_size(); ++j) {
    const Index k = cand[j];
    const double* c = c_ptr(k);
    Index p = k * per;
    for (Index a = 0; a < dout_; ++a) g[p++] = phi[j] * u[a];  // dy/do_k = phi_k I
    for (Index a = 0; a < dout_; ++a)
      for (Index i = 0; i < din_; ++i) g[p++] = phi[j] * u[a] * (x[i] - c[i]);  // dy_a/d(M_k)_ai = phi_k (x-c_k)_i
  }
  return g;
}

// ---- neighbour memo (replay) -----------------------------------------------------------------------

void LocalLinearMap::NeighbourMemo::reset(Index slots) {
  require(slots >= 0, "NeighbourMemo: slots must be >= 0, got ", slots);
  slot_.assign(static_cast<std::size_t>(slots), Slot{});
  cand_.clear();
  num_.clear();
  live_words_ = 0;
  hash_ = 0;
  n_models_ = -1;
  din_ = 0;
  mode_ = -1;
  filled_ = 0;
}

void LocalLinearMap::NeighbourMemo::prepare(Index slots) {
  require(slots >= 0, "NeighbourMemo: slots must be >= 0, got ", slots);
  if (slots != this->slots()) {
    reset(slots);
    return;
  }
  if (cand_.size() + num_.size() > 2 * live_words_ + 4096) {  // mostly dead: drop all (the map stays)
    std::fill(slot_.begin(), slot_.end(), Slot{});
    cand_.clear();
    num_.clear();
    live_words_ = 0;
    filled_ = 0;
  }
}

bool LocalLinearMap::NeighbourMemo::belongs_to(const LocalLinearMap& map) const noexcept {
  return hash_ == map.centres_hash_ && n_models_ == map.n_ && din_ == map.din_ &&
         mode_ == static_cast<int>(map.search_);
}

void LocalLinearMap::NeighbourMemo::clear_entries(const LocalLinearMap& map) {
  std::fill(slot_.begin(), slot_.end(), Slot{});
  cand_.clear();
  num_.clear();
  live_words_ = 0;
  hash_ = map.centres_hash_;
  n_models_ = map.n_;
  din_ = map.din_;
  mode_ = static_cast<int>(map.search_);
  filled_ = 0;
}

void LocalLinearMap::NeighbourMemo::prefetch(Index slot) const noexcept {
  if (slot < 0 || slot >= slots()) return;
  const Slot& s = slot_[slot];
  if (s.num_at < 0) return;
  constexpr std::size_t kLine = 64;
  const auto touch = [](const void* p, std::size_t bytes) {
    const char* c = static_cast<const char*>(p);
    for (std::size_t o = 0; o < bytes; o += kLine) __builtin_prefetch(c + o);
    if (bytes > 0) __builtin_prefetch(c + bytes - 1);
  };
  const std::size_t m = static_cast<std::size_t>(s.count);
  touch(num_.data() + s.num_at, sizeof(double) * (1 + static_cast<std::size_t>(din_) + m));
  touch(cand_.data() + s.cand_at, sizeof(std::int32_t) * m);
}

void LocalLinearMap::prime(const Eigen::Ref<const Vector>& x, NeighbourMemo& memo, Index slot) const {
  check_x(x, "x");
  if (slot < 0 || slot >= memo.slots())
    throw std::out_of_range(msg("LocalLinearMap::prime: slot ", slot, " out of range [0, ", memo.slots(), ")"));
  prime_unchecked(x.data(), memo, slot, false);
}

void LocalLinearMap::prime_unchecked(const double* xp, NeighbourMemo& memo, Index slot, bool borrow) const {
  release_borrowed();  // never read a memo entry while this memo may grow below
  if (!memo.belongs_to(*this)) memo.clear_entries(*this);
  NeighbourMemo::Slot& s = memo.slot_[slot];
  if (s.num_at >= 0 && same_bits(memo.num_.data() + s.num_at + 1, xp, din_)) {
    // The stored gather result: the same candidates in the same order, the same phi, read in place
    // (borrow) or copied.
    const double* num = memo.num_.data() + s.num_at;
    const std::int32_t* cand = memo.cand_.data() + s.cand_at;
    const double* phi = num + 1 + din_;
    const std::size_t m = static_cast<std::size_t>(s.count);
    if (borrow) {
      vcand_ = cand;
      vphi_ = phi;
      vm_ = m;
      borrowed_ = true;
    } else {
      cand_.assign(cand, cand + m);
      phi_.assign(phi, phi + m);
    }
    cand_d2min_ = num[0];
    std::memcpy(cache_x_.data(), xp, sizeof(double) * static_cast<std::size_t>(din_));
    cache_valid_ = true;
    return;
  }
  gather(xp);
  if (memo.cand_.size() + cand_.size() > memo.max_entries_) return;  // over budget: not stored
  const std::size_t words = 2 * cand_.size() + 1 + static_cast<std::size_t>(din_);
  if (s.num_at < 0)
    ++memo.filled_;
  else
    memo.live_words_ -= 2 * static_cast<std::size_t>(s.count) + 1 + static_cast<std::size_t>(din_);
  memo.live_words_ += words;
  s.num_at = static_cast<std::int64_t>(memo.num_.size());
  s.cand_at = static_cast<std::int64_t>(memo.cand_.size());
  s.count = static_cast<std::int64_t>(cand_.size());
  memo.num_.push_back(cand_d2min_);
  memo.num_.insert(memo.num_.end(), xp, xp + din_);
  memo.num_.insert(memo.num_.end(), phi_.begin(), phi_.end());
  memo.cand_.insert(memo.cand_.end(), cand_.begin(), cand_.end());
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
  // Three arrays (centres, offsets, matrices), each model after model.
  std::vector<double> cs, os, ms;
  cs.reserve(static_cast<std::size_t>(n_ * din_));
  os.reserve(static_cast<std::size_t>(n_ * dout_));
  ms.reserve(static_cast<std::size_t>(n_ * dout_ * din_));
  for (Index k = 0; k < n_; ++k) {
    cs.insert(cs.end(), c_ptr(k), c_ptr(k) + din_);
    os.insert(os.end(), o_ptr(k), o_ptr(k) + dout_);
    ms.insert(ms.end(), m_ptr(k), m_ptr(k) + dout_ * din_);
  }
  w.put_vector(cs);
  w.put_vector(os);
  w.put_vector(ms);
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
  const std::vector<double> cs = r.get_vector("centres");
  const std::vector<double> os = r.get_vector("offsets");
  const std::vector<double> ms = r.get_vector("matrices");
  if (cs.size() != std::size_t(n * din) || os.size() != std::size_t(n * dout) ||
      ms.size() != std::size_t(n * dout * din))
    r.fail("models", "array sizes do not match the model count");
  for (const auto* v : {&cs, &os, &ms})
    for (double d : *v)
      if (!std::isfinite(d)) r.fail("models", "non-finite parameter");
  m.models_.reserve(static_cast<std::size_t>(n * (m.stride_ / 8)));
  for (Index k = 0; k < n; ++k) m.append_record(cs.data() + k * din, os.data() + k * dout, ms.data() + k * dout * din);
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

std::string LocalLinearMap::to_bytes() const { return save_to_bytes(*this); }

LocalLinearMap LocalLinearMap::from_bytes(const std::string& data) {
  LocalLinearMap m(1, 1, 1.0);
  load_from_bytes(m, data, "LocalLinearMap.from_bytes");
  return m;
}

bool LocalLinearMap::operator==(const LocalLinearMap& o) const {
  return din_ == o.din_ && dout_ == o.dout_ && r_ == o.r_ && cutoff_ == o.cutoff_ && n_ == o.n_ &&
         std::equal(rec(0), rec(n_), o.rec(0)) && init_value_ == o.init_value_ && init_sd_ == o.init_sd_ &&
         rng_ == o.rng_;
}

}  // namespace lga

#include "lga/online/online_lga.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {
constexpr std::uint32_t kFormatVersion = 1;

void check_radius(double r, const char* name) {
  require(std::isfinite(r) && r > 0, "OnlineLGA: ", name, " must be a positive finite number, got ", r);
}

LocalLinearMap make_map(Index din, Index dout, double radius, double cutoff, double init_sd, std::uint64_t seed) {
  LocalLinearMap m(din, dout, radius, cutoff);
  m.set_init(Vector::Zero(dout), init_sd, seed);
  return m;
}

// Independent, reproducible seeds of the four maps from the one seed (splitmix64 steps).
std::uint64_t sub_seed(std::uint64_t seed, std::uint64_t k) { return mix64(seed + 0x9E3779B97F4A7C15ULL * (k + 1)); }
}  // namespace

void OnlineLGAParams::validate() const {
  require(context_dim >= 1, "OnlineLGA: context_dim must be >= 1, got ", context_dim);
  require(action_dim >= 1, "OnlineLGA: action_dim must be >= 1, got ", action_dim);
  require(latent_dim >= 1, "OnlineLGA: latent_dim must be >= 1, got ", latent_dim);
  check_radius(radius_h, "radius_h");
  check_radius(radius_f, "radius_f");
  check_radius(radius_ec, "radius_ec");
  check_radius(radius_ea, "radius_ea");
  require(std::isfinite(eta_d) && eta_d >= 0, "OnlineLGA: eta_d must be finite and >= 0, got ", eta_d);
  require(std::isfinite(eta_c) && eta_c >= 0, "OnlineLGA: eta_c must be finite and >= 0, got ", eta_c);
  require(std::isfinite(epsilon) && epsilon >= 0, "OnlineLGA: epsilon must be finite and >= 0, got ", epsilon);
  require(std::isfinite(init_sd) && init_sd >= 0, "OnlineLGA: init_sd must be finite and >= 0, got ", init_sd);
  require(std::isfinite(cutoff) && cutoff > 1, "OnlineLGA: cutoff must be a finite number > 1, got ", cutoff);
}

OnlineLGA::OnlineLGA(const OnlineLGAParams& params)
    : p_((params.validate(), params)),
      h_(make_map(p_.context_dim, p_.latent_dim, p_.radius_h, p_.cutoff, p_.init_sd, sub_seed(p_.seed, 0))),
      f_(make_map(p_.action_dim, p_.latent_dim, p_.radius_f, p_.cutoff, p_.init_sd, sub_seed(p_.seed, 1))),
      ec_(make_map(p_.context_dim, 1, p_.radius_ec, p_.cutoff, 0.0, sub_seed(p_.seed, 2))),
      ea_(make_map(p_.action_dim, 1, p_.radius_ea, p_.cutoff, 0.0, sub_seed(p_.seed, 3))),
      xs_(p_.latent_dim),
      xh_(p_.latent_dim),
      diff_(p_.latent_dim),
      u_(p_.latent_dim),
      s1_(1) {}

void OnlineLGA::check_c(const Eigen::Ref<const Vector>& c) const {
  require(c.size() == p_.context_dim, "OnlineLGA: context c must have length context_dim = ", p_.context_dim, ", got ",
          c.size());
  require_finite(c, "c");
}
void OnlineLGA::check_a(const Eigen::Ref<const Vector>& a) const {
  require(a.size() == p_.action_dim, "OnlineLGA: action a must have length action_dim = ", p_.action_dim, ", got ",
          a.size());
  require_finite(a, "a");
}

void OnlineLGA::goal_into(const Eigen::Ref<const Vector>& c, Eigen::Ref<Vector> out) const {
  check_c(c);
  h_.predict_into(c, out);
}
void OnlineLGA::outcome_into(const Eigen::Ref<const Vector>& a, Eigen::Ref<Vector> out) const {
  check_a(a);
  f_.predict_into(a, out);
}
Vector OnlineLGA::goal(const Eigen::Ref<const Vector>& c) const {
  Vector g(p_.latent_dim);
  goal_into(c, g);
  return g;
}
Vector OnlineLGA::outcome(const Eigen::Ref<const Vector>& a) const {
  Vector x(p_.latent_dim);
  outcome_into(a, x);
  return x;
}
double OnlineLGA::effort_context(const Eigen::Ref<const Vector>& c) const {
  check_c(c);
  return ec_.predict(c)[0];
}
double OnlineLGA::effort_action(const Eigen::Ref<const Vector>& a) const {
  check_a(a);
  return ea_.predict(a)[0];
}

double OnlineLGA::predict(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a) const {
  check_c(c);
  check_a(a);
  Vector xs(p_.latent_dim), xh(p_.latent_dim), e1(1), e2(1);
  h_.predict_into(c, xs);
  f_.predict_into(a, xh);
  ec_.predict_into(c, e1);
  ea_.predict_into(a, e2);
  // r^ = -||h^(c) - f^(a)||^2 + e^_c(c) + e^_a(a) + k
  return -(xs - xh).squaredNorm() + e1[0] + e2[0] + k_;
}

void OnlineLGA::set_bias(double k) {
  require_finite(k, "k");
  k_ = k;
}

double OnlineLGA::update(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r) {
  check_c(c);
  check_a(a);
  require_finite(r, "r");
  return step(c, a, r);
}

double OnlineLGA::step(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r) {
  // (c, a, r) were checked by the caller; the maps' own input checks are skipped (the *_unchecked forms).
  // Insertion before the update (leaves every output at c, a unchanged).
  h_.ensure_model_unchecked(c);
  f_.ensure_model_unchecked(a);
  ec_.ensure_model_unchecked(c);
  ea_.ensure_model_unchecked(a);
  // Forward pass (the maps cache their neighbour sets, so the steps below gather no more). The
  // maps are independent, so their order is free: the updates run in the reverse order of the
  // evaluations, each map's models still in cache from its evaluation (e^_c, the largest, last
  // evaluated and first updated).
  h_.predict_unchecked(c, xs_);  // x^*_t = h^(c_t)
  f_.predict_unchecked(a, xh_);  // x^_t = f^(a_t)
  ea_.predict_unchecked(a, s1_);
  const double eha = s1_[0];  // e^_a(a_t)
  ec_.predict_unchecked(c, s1_);
  const double ehc = s1_[0];  // e^_c(c_t)
  diff_ = xs_ - xh_;          // x^*_t - x^_t
  const double rhat = -diff_.squaredNorm() + ehc + eha + k_;
  const double e = r - rhat;  // e_t
  const double s = e + p_.epsilon * (eha + ehc);
  // d theta_c = eta_c (e - eps e^_c) de^_c/dtheta_c ; d theta_a = eta_c (e - eps e^_a) de^_a/dtheta_a
  s1_[0] = e - p_.epsilon * ehc;
  ec_.update_unchecked(c, s1_, p_.eta_c);
  s1_[0] = e - p_.epsilon * eha;
  ea_.update_unchecked(a, s1_, p_.eta_c);
  // d theta_f = +eta_d s (x^* - x^)^T df^/dtheta_f ; d theta_h = -eta_d s (x^* - x^)^T dh^/dtheta_h
  u_ = s * diff_;
  f_.update_unchecked(a, u_, p_.eta_d);
  u_ = -u_;
  h_.update_unchecked(c, u_, p_.eta_d);
  k_ += p_.eta_c * e;  // dk = eta_c e
  ++n_updates_;
  return e;
}

double OnlineLGA::update(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r,
                         ReplayMemo& memo, Index slot) {
  check_c(c);
  check_a(a);
  require_finite(r, "r");
  for (const LocalLinearMap::NeighbourMemo* m : {&memo.h, &memo.f, &memo.ec, &memo.ea})
    if (slot < 0 || slot >= m->slots())
      throw std::out_of_range(msg("OnlineLGA.update: slot ", slot, " out of range [0, ", m->slots(), ")"));
  return replay_step(c, a, r, memo, slot);
}

double OnlineLGA::replay_step(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r,
                              ReplayMemo& memo, Index slot) {
  // (c, a) and slot were checked by the caller. The maps read their memo entries in place for this
  // one step (borrow) and drop them after it, before the memo can change.
  h_.prime_unchecked(c.data(), memo.h, slot, true);
  f_.prime_unchecked(a.data(), memo.f, slot, true);
  ec_.prime_unchecked(c.data(), memo.ec, slot, true);
  ea_.prime_unchecked(a.data(), memo.ea, slot, true);
  const double e = step(c, a, r);
  h_.release_borrowed();
  f_.release_borrowed();
  ec_.release_borrowed();
  ea_.release_borrowed();
  return e;
}

double OnlineLGA::replay(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A,
                         const Eigen::Ref<const Vector>& R, Index passes, RandomStream& rng, ReplayMemo& memo,
                         std::vector<Index>& order) {
  require(C.cols() == p_.context_dim, "OnlineLGA.replay: C must have context_dim = ", p_.context_dim, " columns, got ",
          C.cols());
  require(A.cols() == p_.action_dim, "OnlineLGA.replay: A must have action_dim = ", p_.action_dim, " columns, got ",
          A.cols());
  require(A.rows() == C.rows() && R.size() == C.rows(),
          "OnlineLGA.replay: C, A, r must have the same number of rows, got ", C.rows(), ", ", A.rows(), ", ",
          R.size());
  require(passes >= 0, "OnlineLGA.replay: passes must be >= 0, got ", passes);
  require_finite(C, "C");
  require_finite(A, "A");
  require_finite(R, "r");
  const Index m = C.rows();
  if (m == 0 || passes == 0) return 0.0;
  memo.prepare(m);
  double sse = 0.0;
  for (Index pass = 0; pass < passes; ++pass) {
    rng.permutation(order, m);
    for (Index k = 0; k < m; ++k) {
      const Index s = order[k];
      if (k + 2 < m) memo.prefetch_index(order[k + 2]);  // where the entry after next lies
      if (k + 1 < m) memo.prefetch(order[k + 1]);        // the next sample's memo entry, while this one runs
      const double e = replay_step(C.row(s).transpose(), A.row(s).transpose(), R(s), memo, s);  // rows checked above
      sse += e * e;
    }
  }
  return sse / static_cast<double>(m * passes);
}

Vector OnlineLGA::update_many(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A,
                              const Eigen::Ref<const Vector>& R) {
  require(C.cols() == p_.context_dim, "OnlineLGA: C must have context_dim = ", p_.context_dim, " columns, got ",
          C.cols());
  require(A.cols() == p_.action_dim, "OnlineLGA: A must have action_dim = ", p_.action_dim, " columns, got ", A.cols());
  require(A.rows() == C.rows() && R.size() == C.rows(), "OnlineLGA: C, A, R must have the same number of rows, got ",
          C.rows(), ", ", A.rows(), ", ", R.size());
  require_finite(C, "C");
  require_finite(A, "A");
  require_finite(R, "R");
  Vector err(C.rows());
  Vector c(p_.context_dim), a(p_.action_dim);
  for (Index i = 0; i < C.rows(); ++i) {
    c = C.row(i).transpose();
    a = A.row(i).transpose();
    err[i] = update(c, a, R[i]);
  }
  return err;
}

RowMatrix OnlineLGA::goals(const Eigen::Ref<const RowMatrix>& C) const {
  require(C.cols() == p_.context_dim, "OnlineLGA: C must have context_dim = ", p_.context_dim, " columns, got ",
          C.cols());
  require_finite(C, "C");
  return h_.predict_many(C);  // x̂* = ĥ(c) per row
}

RowMatrix OnlineLGA::outcomes(const Eigen::Ref<const RowMatrix>& A) const {
  require(A.cols() == p_.action_dim, "OnlineLGA: A must have action_dim = ", p_.action_dim, " columns, got ", A.cols());
  require_finite(A, "A");
  return f_.predict_many(A);  // x̂ = f̂(a) per row
}

Vector OnlineLGA::predict_many(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A) const {
  require(C.cols() == p_.context_dim, "OnlineLGA: C must have context_dim = ", p_.context_dim, " columns, got ",
          C.cols());
  require(A.cols() == p_.action_dim, "OnlineLGA: A must have action_dim = ", p_.action_dim, " columns, got ", A.cols());
  require(A.rows() == C.rows(), "OnlineLGA: C and A must have the same number of rows, got ", C.rows(), " and ",
          A.rows());
  Vector out(C.rows());
  Vector c(p_.context_dim), a(p_.action_dim);
  for (Index i = 0; i < C.rows(); ++i) {
    c = C.row(i).transpose();
    a = A.row(i).transpose();
    out[i] = predict(c, a);
  }
  return out;
}

void OnlineLGA::save(ByteWriter& w) const {
  w.put_tag("OnlineLGA");
  w.put<std::uint32_t>(kFormatVersion);
  w.put<std::int64_t>(p_.context_dim);
  w.put<std::int64_t>(p_.action_dim);
  w.put<std::int64_t>(p_.latent_dim);
  for (double v :
       {p_.radius_h, p_.radius_f, p_.radius_ec, p_.radius_ea, p_.eta_d, p_.eta_c, p_.epsilon, p_.init_sd, p_.cutoff})
    w.put<double>(v);
  w.put<std::uint64_t>(p_.seed);
  h_.save(w);
  f_.save(w);
  ec_.save(w);
  ea_.save(w);
  w.put<double>(k_);
  w.put<std::int64_t>(n_updates_);
}

void OnlineLGA::load(ByteReader& r) {
  r.expect_tag("OnlineLGA");
  const auto ver = r.get<std::uint32_t>("version");
  if (ver != kFormatVersion) r.fail("version", msg("unsupported OnlineLGA format ", ver));
  OnlineLGAParams p;
  p.context_dim = r.get<std::int64_t>("context_dim");
  p.action_dim = r.get<std::int64_t>("action_dim");
  p.latent_dim = r.get<std::int64_t>("latent_dim");
  for (double* v :
       {&p.radius_h, &p.radius_f, &p.radius_ec, &p.radius_ea, &p.eta_d, &p.eta_c, &p.epsilon, &p.init_sd, &p.cutoff})
    *v = r.get<double>("params");
  p.seed = r.get<std::uint64_t>("seed");
  // The maps are built from these before their own (bounded) loads: a corrupt count must not allocate.
  if (p.context_dim > 4096 || p.action_dim > 4096 || p.latent_dim > 4096)
    r.fail("params", msg("implausible dimensions (", p.context_dim, ", ", p.action_dim, ", ", p.latent_dim, ")"));
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    r.fail("params", e.what());
  }
  OnlineLGA m(p);
  m.h_.load(r);
  m.f_.load(r);
  m.ec_.load(r);
  m.ea_.load(r);
  auto dims_ok = [](const LocalLinearMap& l, Index din, Index dout) {
    return l.input_dim() == din && l.output_dim() == dout;
  };
  if (!dims_ok(m.h_, p.context_dim, p.latent_dim) || !dims_ok(m.f_, p.action_dim, p.latent_dim) ||
      !dims_ok(m.ec_, p.context_dim, 1) || !dims_ok(m.ea_, p.action_dim, 1))
    r.fail("maps", "map dimensions do not match the parameters");
  m.k_ = r.get<double>("k");
  if (!std::isfinite(m.k_)) r.fail("k", "non-finite");
  m.n_updates_ = r.get<std::int64_t>("n_updates");
  *this = std::move(m);
}

std::string OnlineLGA::to_bytes() const { return save_to_bytes(*this); }

OnlineLGA OnlineLGA::from_bytes(const std::string& data) {
  OnlineLGA m;
  load_from_bytes(m, data, "OnlineLGA.from_bytes");
  return m;
}

bool OnlineLGA::operator==(const OnlineLGA& o) const {
  return h_ == o.h_ && f_ == o.f_ && ec_ == o.ec_ && ea_ == o.ea_ && k_ == o.k_ && n_updates_ == o.n_updates_;
}

}  // namespace lga

#include "lga/online/goal_babbling.hpp"

#include <algorithm>
#include <cmath>

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {
constexpr std::uint32_t kFormatVersion = 1;

Vector default_home(Index action_dim) {
  if (action_dim == 3) return (Vector(3) << 0.0, kPi / 4, kPi / 4).finished();  // a_home = (0, pi/4, pi/4)
  return Vector::Zero(action_dim);
}
}  // namespace

void GoalBabblingParams::validate() const {
  require(latent_dim >= 1, "GoalBabbling: latent_dim must be >= 1, got ", latent_dim);
  require(action_dim >= 1, "GoalBabbling: action_dim must be >= 1, got ", action_dim);
  require(std::isfinite(radius) && radius > 0, "GoalBabbling: radius must be a positive finite number, got ", radius);
  require(std::isfinite(eta) && eta >= 0, "GoalBabbling: eta must be finite and >= 0, got ", eta);
  require(std::isfinite(sigma) && sigma >= 0, "GoalBabbling: sigma must be finite and >= 0, got ", sigma);
  require(std::isfinite(sigma_delta_ratio) && sigma_delta_ratio >= 0,
          "GoalBabbling: sigma_delta_ratio must be finite and >= 0, got ", sigma_delta_ratio);
  require(std::isfinite(cutoff) && cutoff > 1, "GoalBabbling: cutoff must be a finite number > 1, got ", cutoff);
  require(home.size() == 0 || home.size() == action_dim,
          "GoalBabbling: home must have length action_dim = ", action_dim, ", got ", home.size());
  require_finite(home, "home");
  require(lower.size() == 0 || lower.size() == action_dim,
          "GoalBabbling: lower must have length action_dim = ", action_dim, ", got ", lower.size());
  require(upper.size() == 0 || upper.size() == action_dim,
          "GoalBabbling: upper must have length action_dim = ", action_dim, ", got ", upper.size());
  for (Index i = 0; i < lower.size(); ++i)
    require(!std::isnan(lower[i]), "GoalBabbling: lower contains NaN at [", i, "]");
  for (Index i = 0; i < upper.size(); ++i)
    require(!std::isnan(upper[i]), "GoalBabbling: upper contains NaN at [", i, "]");
  if (lower.size() && upper.size())
    for (Index i = 0; i < action_dim; ++i)
      require(lower[i] <= upper[i], "GoalBabbling: lower[", i, "] = ", lower[i], " exceeds upper[", i,
              "] = ", upper[i]);
  require(std::isfinite(home_probability) && home_probability >= 0 && home_probability <= 1,
          "GoalBabbling: home_probability must be in [0, 1], got ", home_probability);
  require(home_interval >= 1, "GoalBabbling: home_interval must be >= 1, got ", home_interval);
  require(home_steps >= 1, "GoalBabbling: home_steps must be >= 1, got ", home_steps);
}

GoalBabbling::GoalBabbling(const GoalBabblingParams& params)
    : p_((params.validate(), params)),
      home_(p_.home.size() ? p_.home : default_home(p_.action_dim)),
      lower_(p_.lower.size() ? p_.lower : Vector::Constant(p_.action_dim, -INFINITY)),
      upper_(p_.upper.size() ? p_.upper : Vector::Constant(p_.action_dim, INFINITY)),
      nu_(1.0),
      sigma_delta_(p_.sigma_delta_ratio * p_.sigma),
      g_(p_.latent_dim, p_.action_dim, p_.radius, p_.cutoff),
      rng_(p_.seed),
      A_(p_.action_dim, p_.latent_dim),
      b_(p_.action_dim),
      home_from_(Vector::Zero(p_.action_dim)),
      last_action_(Vector::Zero(p_.action_dim)) {
  require((home_.array() >= lower_.array()).all() && (home_.array() <= upper_.array()).all(),
          "GoalBabbling: home must lie within [lower, upper]");
  // g starts as the constant a_home: one model (M = 0) created at the first training input.
  g_.set_init(home_, 0.0, 0);
  // nu = sqrt(sigma^2 / (sigma^2 + sigma_D^2)) keeps the stationary variance at sigma^2.
  const double s2 = p_.sigma * p_.sigma, d2 = sigma_delta_ * sigma_delta_;
  nu_ = (s2 + d2 > 0) ? std::sqrt(s2 / (s2 + d2)) : 1.0;
  // Every entry of A_0, b_0 ~ N(0, sigma^2).
  for (Index i = 0; i < A_.rows(); ++i)
    for (Index j = 0; j < A_.cols(); ++j) A_(i, j) = p_.sigma * rng_.normal();
  for (Index i = 0; i < b_.size(); ++i) b_[i] = p_.sigma * rng_.normal();
}

void GoalBabbling::check(const Eigen::Ref<const Vector>& v, Index n, const char* name) const {
  require(v.size() == n, "GoalBabbling: ", name, " must have length ", n, ", got ", v.size());
  require_finite(v, name);
}

void GoalBabbling::clip(Vector& a) const { a = a.cwiseMax(lower_).cwiseMin(upper_); }

Vector GoalBabbling::noise(const Eigen::Ref<const Vector>& goal) const {
  check(goal, p_.latent_dim, "goal");
  return A_ * goal + b_;  // E_t(x*) = A_t x* + b_t
}

void GoalBabbling::advance_noise() {
  // e <- nu (e + N(0, sigma_D^2)) for every entry of A_t and b_t
  for (Index i = 0; i < A_.rows(); ++i)
    for (Index j = 0; j < A_.cols(); ++j) A_(i, j) = nu_ * (A_(i, j) + sigma_delta_ * rng_.normal());
  for (Index i = 0; i < b_.size(); ++i) b_[i] = nu_ * (b_[i] + sigma_delta_ * rng_.normal());
}

Vector GoalBabbling::action(const Eigen::Ref<const Vector>& goal) {
  check(goal, p_.latent_dim, "goal");
  Vector a(p_.action_dim);
  if (home_left_ > 0) {
    // Noise-free straight path in joint space from the action before the return to a_home.
    const double t = static_cast<double>(home_total_ - home_left_ + 1) / static_cast<double>(home_total_);
    a = home_from_ + t * (home_ - home_from_);
    --home_left_;
    last_home_step_ = true;
  } else {
    g_.predict_into(goal, a);       // g(x*_t)
    a.noalias() += A_ * goal + b_;  // + E_t(x*_t)
    clip(a);
    last_home_step_ = false;
  }
  advance_noise();
  ++n_actions_;
  if (p_.home_probability > 0 && home_left_ == 0 && n_actions_ % p_.home_interval == 0 &&
      rng_.uniform() < p_.home_probability) {
    home_from_ = a;
    home_left_ = home_total_ = p_.home_steps;
  }
  last_action_ = a;
  return a;
}

Vector GoalBabbling::inverse(const Eigen::Ref<const Vector>& goal) const {
  check(goal, p_.latent_dim, "goal");
  Vector a = g_.predict(goal);
  clip(a);
  return a;
}

RowMatrix GoalBabbling::inverse_many(const Eigen::Ref<const RowMatrix>& goals) const {
  require(goals.cols() == p_.latent_dim, "GoalBabbling: goals must have latent_dim = ", p_.latent_dim, " columns, got ",
          goals.cols());
  require_finite(goals, "goals");
  RowMatrix out(goals.rows(), p_.action_dim);
  Vector x(p_.latent_dim), a(p_.action_dim);
  for (Index i = 0; i < goals.rows(); ++i) {
    x = goals.row(i).transpose();
    g_.predict_into(x, a);
    clip(a);
    out.row(i) = a.transpose();
  }
  return out;
}

std::pair<double, double> GoalBabbling::weights(const Eigen::Ref<const Vector>& x_hat,
                                                const Eigen::Ref<const Vector>& x_hat_prev,
                                                const Eigen::Ref<const Vector>& goal,
                                                const Eigen::Ref<const Vector>& goal_prev,
                                                const Eigen::Ref<const Vector>& a,
                                                const Eigen::Ref<const Vector>& a_prev) {
  require(x_hat.size() == x_hat_prev.size() && goal.size() == x_hat.size() && goal_prev.size() == x_hat.size(),
          "GoalBabbling: x_hat, x_hat_prev, goal, goal_prev must have the same length, got ", x_hat.size(), ", ",
          x_hat_prev.size(), ", ", goal.size(), ", ", goal_prev.size());
  require(a.size() == a_prev.size(), "GoalBabbling: a and a_prev must have the same length, got ", a.size(), " and ",
          a_prev.size());
  const double dx = (x_hat - x_hat_prev).norm();  // ||x^_t - x^_{t-1}||
  const double dg = (goal - goal_prev).norm();    // ||x^*_t - x^*_{t-1}||
  const double da = (a - a_prev).norm();          // ||a_t - a_{t-1}||
  // w_dir = 1/2 (1 + cos angle(dx, dg)); 1/2 when either movement has zero length
  double w_dir = 0.5;
  if (dx > 0 && dg > 0) {
    const double cosang = (x_hat - x_hat_prev).dot(goal - goal_prev) / (dx * dg);
    w_dir = 0.5 * (1.0 + std::clamp(cosang, -1.0, 1.0));
  }
  // w_eff = ||dx^|| / ||da||; 0 when ||da|| = 0
  const double w_eff = da > 0 ? dx / da : 0.0;
  return {w_dir, w_eff};
}

GoalBabbling::Step GoalBabbling::train_pair(const CRef& x_hat, const CRef& x_hat_prev, const CRef& goal,
                                            const CRef& goal_prev, const CRef& a, const CRef& a_prev, bool home_step) {
  auto [w_dir, w_eff] = weights(x_hat, x_hat_prev, goal, goal_prev, a, a_prev);
  if (home_step) w_dir = 1.0;  // home returns: w = w_eff
  bool clipped = false;
  if (w_eff > 1.0) {
    w_eff = 1.0;
    clipped = true;
  }
  const double w = w_dir * w_eff;
  if (w > 0) g_.train(x_hat, a, p_.eta * w);  // g <- g + eta w (a - g(x^)) at x^
  return {w, w_dir, w_eff, clipped};
}

double GoalBabbling::train(const Eigen::Ref<const Vector>& x_hat, const Eigen::Ref<const Vector>& x_hat_prev,
                           const Eigen::Ref<const Vector>& goal, const Eigen::Ref<const Vector>& goal_prev,
                           const Eigen::Ref<const Vector>& a, const Eigen::Ref<const Vector>& a_prev) {
  check(x_hat, p_.latent_dim, "x_hat");
  check(x_hat_prev, p_.latent_dim, "x_hat_prev");
  check(goal, p_.latent_dim, "goal");
  check(goal_prev, p_.latent_dim, "goal_prev");
  check(a, p_.action_dim, "a");
  check(a_prev, p_.action_dim, "a_prev");
  const Step s = train_pair(x_hat, x_hat_prev, goal, goal_prev, a, a_prev, last_home_step_);
  if (s.clipped) ++n_clipped_;
  last_w_dir_ = s.w_dir;
  last_w_eff_ = s.w_eff;
  if (s.w > 0) ++n_trained_;
  return s.w;
}

double GoalBabbling::replay(const Eigen::Ref<const RowMatrix>& x_hat, const Eigen::Ref<const RowMatrix>& x_hat_prev,
                            const Eigen::Ref<const RowMatrix>& goal, const Eigen::Ref<const RowMatrix>& goal_prev,
                            const Eigen::Ref<const RowMatrix>& a, const Eigen::Ref<const RowMatrix>& a_prev,
                            Index passes, RandomStream& rng, std::vector<Index>& order) {
  const Index m = x_hat.rows();
  auto shape = [&](const Eigen::Ref<const RowMatrix>& X, Index cols, const char* name) {
    require(X.rows() == m && X.cols() == cols, "GoalBabbling.replay: ", name, " must be ", m, " x ", cols,
            " (rows of x_hat x ", cols == p_.latent_dim ? "latent_dim" : "action_dim", "), got ", X.rows(), " x ",
            X.cols());
    require_finite(X, name);
  };
  shape(x_hat, p_.latent_dim, "x_hat");
  shape(x_hat_prev, p_.latent_dim, "x_hat_prev");
  shape(goal, p_.latent_dim, "goal");
  shape(goal_prev, p_.latent_dim, "goal_prev");
  shape(a, p_.action_dim, "a");
  shape(a_prev, p_.action_dim, "a_prev");
  require(passes >= 0, "GoalBabbling.replay: passes must be >= 0, got ", passes);
  if (m == 0 || passes == 0) return 0.0;
  double wsum = 0.0;
  for (Index pass = 0; pass < passes; ++pass) {
    rng.permutation(order, m);
    for (Index k = 0; k < m; ++k) {
      const Index s = order[k];
      wsum += train_pair(x_hat.row(s).transpose(), x_hat_prev.row(s).transpose(), goal.row(s).transpose(),
                         goal_prev.row(s).transpose(), a.row(s).transpose(), a_prev.row(s).transpose(), false)
                  .w;
    }
  }
  return wsum / static_cast<double>(m * passes);
}

void GoalBabbling::save(ByteWriter& w) const {
  w.put_tag("GoalBabbling");
  w.put<std::uint32_t>(kFormatVersion);
  w.put<std::int64_t>(p_.latent_dim);
  w.put<std::int64_t>(p_.action_dim);
  for (double v : {p_.radius, p_.eta, p_.sigma, p_.sigma_delta_ratio, p_.cutoff, p_.home_probability}) w.put<double>(v);
  w.put<std::int64_t>(p_.home_interval);
  w.put<std::int64_t>(p_.home_steps);
  w.put<std::uint64_t>(p_.seed);
  w.put_eigen(home_);
  w.put_eigen(lower_);
  w.put_eigen(upper_);
  g_.save(w);
  rng_.save(w);
  w.put_eigen(A_);
  w.put_eigen(b_);
  w.put<double>(last_w_dir_);
  w.put<double>(last_w_eff_);
  w.put<std::int64_t>(n_clipped_);
  w.put<std::int64_t>(n_trained_);
  w.put<std::int64_t>(n_actions_);
  w.put<std::uint8_t>(last_home_step_ ? 1 : 0);
  w.put<std::int64_t>(home_left_);
  w.put<std::int64_t>(home_total_);
  w.put_eigen(home_from_);
  w.put_eigen(last_action_);
}

void GoalBabbling::load(ByteReader& r) {
  r.expect_tag("GoalBabbling");
  const auto ver = r.get<std::uint32_t>("version");
  if (ver != kFormatVersion) r.fail("version", msg("unsupported GoalBabbling format ", ver));
  GoalBabblingParams p;
  p.latent_dim = r.get<std::int64_t>("latent_dim");
  p.action_dim = r.get<std::int64_t>("action_dim");
  for (double* v : {&p.radius, &p.eta, &p.sigma, &p.sigma_delta_ratio, &p.cutoff, &p.home_probability})
    *v = r.get<double>("params");
  p.home_interval = r.get<std::int64_t>("home_interval");
  p.home_steps = r.get<std::int64_t>("home_steps");
  p.seed = r.get<std::uint64_t>("seed");
  auto vec = [&](const char* field, Index n) {
    Eigen::MatrixXd m = r.get_eigen(field);
    if (m.rows() != n || m.cols() != 1) r.fail(field, "wrong shape");
    return Vector(m.col(0));
  };
  if (p.latent_dim < 1 || p.action_dim < 1 || p.latent_dim > 4096 || p.action_dim > 4096)
    r.fail("shape", "implausible dimensions");
  p.home = vec("home", p.action_dim);
  p.lower = vec("lower", p.action_dim);
  p.upper = vec("upper", p.action_dim);
  GoalBabbling m = [&] {
    try {
      return GoalBabbling(p);
    } catch (const std::invalid_argument& e) {
      r.fail("params", e.what());
    }
  }();
  m.g_.load(r);
  if (m.g_.input_dim() != p.latent_dim || m.g_.output_dim() != p.action_dim)
    r.fail("model", "inverse-model dimensions do not match the parameters");
  m.rng_.load(r);
  Eigen::MatrixXd A = r.get_eigen("A");
  if (A.rows() != p.action_dim || A.cols() != p.latent_dim || !A.allFinite()) r.fail("A", "wrong shape or non-finite");
  m.A_ = A;
  m.b_ = vec("b", p.action_dim);
  m.last_w_dir_ = r.get<double>("last_w_dir");
  m.last_w_eff_ = r.get<double>("last_w_eff");
  m.n_clipped_ = r.get<std::int64_t>("n_clipped");
  m.n_trained_ = r.get<std::int64_t>("n_trained");
  m.n_actions_ = r.get<std::int64_t>("n_actions");
  m.last_home_step_ = r.get<std::uint8_t>("last_home_step") != 0;
  m.home_left_ = r.get<std::int64_t>("home_left");
  m.home_total_ = r.get<std::int64_t>("home_total");
  if (m.home_left_ < 0 || m.home_total_ < 0 || m.home_left_ > m.home_total_) r.fail("home_left", "inconsistent");
  m.home_from_ = vec("home_from", p.action_dim);
  m.last_action_ = vec("last_action", p.action_dim);
  *this = std::move(m);
}

std::string GoalBabbling::to_bytes() const { return save_to_bytes(*this); }

GoalBabbling GoalBabbling::from_bytes(const std::string& data) {
  GoalBabbling m;
  load_from_bytes(m, data, "GoalBabbling.from_bytes");
  return m;
}

bool GoalBabbling::operator==(const GoalBabbling& o) const {
  return g_ == o.g_ && rng_ == o.rng_ && A_ == o.A_ && b_ == o.b_ && n_clipped_ == o.n_clipped_ &&
         n_trained_ == o.n_trained_ && n_actions_ == o.n_actions_ && home_left_ == o.home_left_ &&
         last_home_step_ == o.last_home_step_ && home_ == o.home_ && lower_ == o.lower_ && upper_ == o.upper_;
}

}  // namespace lga

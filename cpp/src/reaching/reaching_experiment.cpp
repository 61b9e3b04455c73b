#include "lga/reaching/reaching_experiment.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "lga/byte_stream.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {

// Stream ids of derive_seed (fixed: changing them changes every result).
enum : std::uint64_t { kStreamObject = 1, kStreamNoise = 2, kStreamBabbling = 3, kStreamReplay = 4, kStreamLGA = 5 };

// Format 2 added gb_replay_passes to the params, format 3 distal_limit and object_angle_exponent,
// format 4 hand_intensity; an older state loads with the fields' LGA_REACHING_LEGACY values.
constexpr int kFormat = 4;
constexpr const char* kTag = "ReachingExperiment/4";
constexpr const char* kTagV3 = "ReachingExperiment/3";
constexpr const char* kTagV2 = "ReachingExperiment/2";
constexpr const char* kTagV1 = "ReachingExperiment/1";
#define LGA_REACHING_SINCE(type, name, value, rule, since, doc) \
  static_assert(since >= 1 && since <= kFormat, "ReachingParams::" #name ": since must be a known format");
LGA_REACHING_PARAMS(LGA_REACHING_SINCE)
#undef LGA_REACHING_SINCE

// ---- the rules of LGA_REACHING_PARAMS: check_<rule>(params, value, field name) ----
void check_positive(const ReachingParams&, double v, const char* name) {
  require(std::isfinite(v) && v > 0.0, "ReachingParams: ", name, " must be finite and > 0, got ", v);
}
void check_non_negative(const ReachingParams&, double v, const char* name) {
  require(std::isfinite(v) && v >= 0.0, "ReachingParams: ", name, " must be finite and >= 0, got ", v);
}
void check_probability(const ReachingParams&, double v, const char* name) {
  require(std::isfinite(v) && v >= 0.0 && v <= 1.0, "ReachingParams: ", name, " must be in [0, 1], got ", v);
}
void check_fraction(const ReachingParams&, double v, const char* name) {
  require(std::isfinite(v) && v >= 0.0 && v < 1.0, "ReachingParams: ", name, " must be in [0, 1), got ", v);
}
void check_count(const ReachingParams&, Index v, const char* name) {
  require(v >= 1, "ReachingParams: ", name, " must be >= 1, got ", v);
}
// The replay ring buffer holds (c, a, r) per sample: refused above 4 GiB before it is allocated.
void check_replay_buffer(const ReachingParams& p, Index v, const char* name) {
  check_count(p, v, name);
  const double row = 8.0 * static_cast<double>(4 + std::clamp<Index>(p.noise_dims, 0, 16) + 3 + 1);
  const double gib = static_cast<double>(v) * row / static_cast<double>(1ull << 30);
  require(gib <= 4.0, "ReachingParams: ", name, " = ", v, " would need a replay buffer of ", std::round(gib * 10) / 10,
          " GiB (", row, " bytes per sample), more than the 4 GiB allowed");
}
void check_passes(const ReachingParams&, Index v, const char* name) {
  require(v >= 0, "ReachingParams: ", name, " must be >= 0, got ", v);
}
void check_flag(const ReachingParams&, bool, const char*) {}
// Object region (ObjectMotionParams::validate repeats these with its own names).
void check_above_r_min(const ReachingParams& p, double v, const char* name) {
  require(std::isfinite(v) && v > p.object_r_min, "ReachingParams: ", name, " must be > object_r_min (", p.object_r_min,
          "), got ", v);
}
void check_angle_range_start(const ReachingParams&, double, const char*) {}  // checked with object_angle_max
void check_angle_range(const ReachingParams& p, double v, const char* name) {
  require(std::isfinite(p.object_angle_min) && std::isfinite(v) && v > p.object_angle_min, "ReachingParams: ", name,
          " must be > object_angle_min, got ", p.object_angle_min, " .. ", v);
}
void check_noise_dims_range(const ReachingParams&, Index v, const char* name) {
  require(v >= 0 && v <= 16, "ReachingParams: ", name, " must be in [0, 16], got ", v);
}
void check_latent_plane(const ReachingParams&, Index v, const char* name) {
  require(v == 2, "ReachingParams: ", name,
          " must be 2 (the reaching experiment's latent space is the 2-D "
          "goal/outcome plane; the evaluation and the inverse model assume n = 2), got ",
          v);
}
void check_above_one(const ReachingParams&, double v, const char* name) {
  require(std::isfinite(v) && v > 1.0, "ReachingParams: ", name, " must be > 1, got ", v);
}
void check_home_joint(const ReachingParams&, double, const char*) {}  // checked with home_q3
void check_home_posture(const ReachingParams& p, double, const char*) {
  require(std::isfinite(p.home_q1) && std::isfinite(p.home_q2) && std::isfinite(p.home_q3),
          "ReachingParams: home_q1..3 must be finite, got (", p.home_q1, ", ", p.home_q2, ", ", p.home_q3, ")");
}

ObjectMotionParams object_params(const ReachingParams& p) {
  ObjectMotionParams o;
  o.r_min = p.object_r_min;
  o.r_max = p.object_r_max;
  o.angle_min = p.object_angle_min;
  o.angle_max = p.object_angle_max;
  o.speed = p.object_speed;
  o.angle_exponent = p.object_angle_exponent;
  return o;
}

// q1 ∈ [−π, π], q2, q3 ∈ [−distal_limit, distal_limit].
ArmParams arm_params(const ReachingParams& p) {
  ArmParams a;
  a.lower = Eigen::Vector3d(-kPi, -p.distal_limit, -p.distal_limit);
  a.upper = Eigen::Vector3d(kPi, p.distal_limit, p.distal_limit);
  return a;
}

RenderParams render_params(const ReachingParams& p) {
  RenderParams r;
  r.hand_intensity = p.hand_intensity;
  return r;
}

SaliencyParams saliency_params(const ReachingParams& p) {
  SaliencyParams s;
  s.sigma = p.saliency_sigma;
  s.normaliser = p.reward_normaliser;
  return s;
}

OnlineLGAParams lga_params(const ReachingParams& p, std::uint64_t seed) {
  OnlineLGAParams l;
  l.context_dim = 4 + p.noise_dims;
  l.action_dim = 3;
  l.latent_dim = p.latent_dim;
  l.radius_h = p.radius_h;
  l.radius_f = p.radius_f;
  l.radius_ec = p.radius_ec;
  l.radius_ea = p.radius_ea;
  l.eta_d = p.eta_d;
  l.eta_c = p.eta_c;
  l.epsilon = p.epsilon;
  l.init_sd = p.init_sd;
  l.cutoff = p.cutoff;
  l.seed = derive_seed(seed, kStreamLGA);
  return l;
}

GoalBabblingParams gb_params(const ReachingParams& p, const PlanarArm& arm, std::uint64_t seed) {
  GoalBabblingParams g;
  g.latent_dim = p.latent_dim;
  g.action_dim = 3;
  g.radius = p.gb_radius;
  g.eta = p.gb_eta;
  g.sigma = p.gb_sigma;
  g.sigma_delta_ratio = p.gb_sigma_delta_ratio;
  g.cutoff = p.cutoff;
  g.home = Vector(3);
  g.home << p.home_q1, p.home_q2, p.home_q3;
  g.lower = arm.params().lower;
  g.upper = arm.params().upper;
  g.home_probability = p.home_probability;
  g.home_interval = p.home_interval;
  g.home_steps = p.home_interval;
  g.seed = derive_seed(seed, kStreamBabbling);
  return g;
}

}  // namespace

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  // splitmix64 over (seed, stream): independent-looking streams from one user seed.
  return mix64(seed * 0x9E3779B97F4A7C15ULL + (stream + 1) * 0xD1B54A32D192ED03ULL);
}

void ReachingParams::validate() const {
#define LGA_REACHING_CHECK(type, name, value, rule, since, doc) check_##rule(*this, name, #name);
  LGA_REACHING_PARAMS(LGA_REACHING_CHECK)
#undef LGA_REACHING_CHECK
}

ReachingExperiment::ReachingExperiment(const ReachingParams& params, std::uint64_t seed)
    : p_((params.validate(), params)),
      seed_(seed),
      arm_(arm_params(params)),
      reward_(SceneRenderer(arm_, render_params(params)), saliency_params(params)),
      object_(object_params(params), derive_seed(seed, kStreamObject)),
      lga_(lga_params(params, seed)),
      gb_(gb_params(params, arm_, seed)),
      noise_rng_(derive_seed(seed, kStreamNoise)),
      replay_rng_(derive_seed(seed, kStreamReplay)) {
  a_prev_ = gb_.home();
  x_prev_ = arm_.hand(PlanarArm::Joints(a_prev_(0), a_prev_(1), a_prev_(2)));
  goal_prev_ = Vector::Zero(p_.latent_dim);
  const Index dc = 4 + p_.noise_dims;
  buf_c_.resize(p_.replay_size, dc);
  buf_a_.resize(p_.replay_size, 3);
  buf_r_.resize(p_.replay_size);
}

Vector ReachingExperiment::context_for(const Eigen::Vector2d& o, const Eigen::Ref<const Vector>& noise) const {
  require(noise.size() == 0 || noise.size() == p_.noise_dims, "context_for: noise must have ", p_.noise_dims,
          " entries (or none), got ", noise.size());
  Vector c(4 + p_.noise_dims);
  c << o, x_prev_, (noise.size() ? Vector(noise) : Vector::Zero(p_.noise_dims));
  return c;
}

EpochRecord ReachingExperiment::run_epoch() {
  const Index N = p_.epoch_samples, n = p_.latent_dim, dc = 4 + p_.noise_dims;
  EpochRecord rec;
  rec.context.resize(N, dc);
  rec.object.resize(N, 2);
  rec.hand.resize(N, 2);
  rec.action.resize(N, 3);
  rec.outcome.resize(N, n);
  rec.goal.resize(N, n);
  rec.inverse_action.resize(N, 3);
  rec.inverse_hand.resize(N, 2);
  rec.reward.resize(N);
  rec.error.resize(N);
  rec.gb_weight.resize(N);
  rec.hand_contact.assign(N, 0);
  rec.arm_contact.assign(N, 0);

  Vector c(dc), goal(n), xhat(n), xhat_now(n), xhat_prev(n);
  for (Index i = 0; i < N; ++i) {
    // o_t: the object moves on; c_t = (o_t; x_{t−1}; ε_t)
    const Eigen::Vector2d o = object_.step();
    c.head<2>() = o;
    c.segment<2>(2) = x_prev_;
    for (Index j = 0; j < p_.noise_dims; ++j) c(4 + j) = noise_rng_.normal(0.0, p_.noise_std);
    // x̂*_t = ĥ(c_t), a_t = clip(g(x̂*_t) + E_t(x̂*_t))
    lga_.goal_into(c, goal);
    const Vector a = gb_.action(goal);
    const PlanarArm::Joints q(a(0), a(1), a(2));
    const Eigen::Vector2d x = arm_.hand(q);
    // r_t = saliency of the after-action image
    const double r = reward_.reward(q, o);
    // evaluation: x̂_t = f̂(a_t) before the update; noise-free a⁰_t = clip(g(x̂*_t)) and its contacts
    lga_.outcome_into(a, xhat);
    const Vector a0 = gb_.inverse(goal);
    const PlanarArm::Joints q0(a0(0), a0(1), a0(2));
    rec.inverse_hand.row(i) = arm_.hand(q0).transpose();
    rec.hand_contact[i] = arm_.hand_contact(q0, o) ? 1 : 0;
    rec.arm_contact[i] = arm_.arm_contact(q0, o) ? 1 : 0;
    // online LGA step
    rec.error(i) = lga_.update(c, a, r);
    // goal babbling on (x̂_t = f̂(a_t), a_t), x̂_{t−1} = f̂(a_{t−1}) with the current f̂
    double w = 0.0;
    if (has_prev_) {
      lga_.outcome_into(a, xhat_now);
      lga_.outcome_into(a_prev_, xhat_prev);
      w = gb_.train(xhat_now, xhat_prev, goal, goal_prev_, a, a_prev_);
    }
    // replay buffer
    buf_c_.row(head_) = c.transpose();
    buf_a_.row(head_) = a.transpose();
    buf_r_(head_) = r;
    head_ = (head_ + 1) % p_.replay_size;
    if (stored_ < p_.replay_size) ++stored_;

    rec.context.row(i) = c.transpose();
    rec.object.row(i) = o.transpose();
    rec.hand.row(i) = x.transpose();
    rec.action.row(i) = a.transpose();
    rec.outcome.row(i) = xhat.transpose();
    rec.goal.row(i) = goal.transpose();
    rec.inverse_action.row(i) = a0.transpose();
    rec.reward(i) = r;
    rec.gb_weight(i) = w;

    x_prev_ = x;
    a_prev_ = a;
    goal_prev_ = goal;
    has_prev_ = true;
    ++t_;
  }
  if (p_.consolidation) consolidate(rec);
  ++epoch_;
  rec.epoch = epoch_;
  rec.samples = t_;
  rec.models_h = lga_.h().size();
  rec.models_f = lga_.f().size();
  rec.models_ec = lga_.ec().size();
  rec.models_ea = lga_.ea().size();
  rec.models_g = gb_.model().size();
  rec.gb_clipped = gb_.n_clipped();
  return rec;
}

void ReachingExperiment::consolidate(EpochRecord& rec) {
  // Replay the last min(stored, replay_size) samples replay_passes times, each pass in a fresh
  // random order (Fisher–Yates with the replay stream), through the LGA update only. The replay
  // memo reuses every sample's neighbour sets from its second visit on (bit-identical: no model is
  // inserted during the replay, every sample was trained on before).
  const Index m = stored_;
  if (m > 0 && p_.replay_passes > 0)
    rec.replay_mse =
        lga_.replay(buf_c_.topRows(m), buf_a_.topRows(m), buf_r_.head(m), p_.replay_passes, replay_rng_, memo_, order_);
  if (p_.gb_replay_passes > 0) consolidate_babbling(rec);
}

void ReachingExperiment::consolidate_babbling(EpochRecord& rec) {
  // Every stored sample but the oldest has its time predecessor in the buffer: the ring's oldest
  // row is head_ once full, row 0 before. Pairs in time order, recomputed with the current ĥ, f̂.
  const Index m = stored_, size = p_.replay_size, n = p_.latent_dim;
  if (m < 2) return;
  const Index oldest = (m == size) ? head_ : 0;
  const Index pairs = m - 1;
  for (RowMatrix* X : {&gb_x_, &gb_xp_, &gb_g_, &gb_gp_}) X->resize(pairs, n);
  gb_a_.resize(pairs, 3);
  gb_ap_.resize(pairs, 3);
  Vector x(n), xp(n), g(n), gp(n);
  Index prev = oldest;
  lga_.outcome_into(buf_a_.row(prev).transpose(), xp);  // x̂_{t−1} = f̂(a_{t−1})
  lga_.goal_into(buf_c_.row(prev).transpose(), gp);     // x̂*_{t−1} = ĥ(c_{t−1})
  for (Index k = 0; k < pairs; ++k) {
    const Index j = (oldest + 1 + k) % size;
    lga_.outcome_into(buf_a_.row(j).transpose(), x);
    lga_.goal_into(buf_c_.row(j).transpose(), g);
    gb_x_.row(k) = x.transpose();
    gb_xp_.row(k) = xp.transpose();
    gb_g_.row(k) = g.transpose();
    gb_gp_.row(k) = gp.transpose();
    gb_a_.row(k) = buf_a_.row(j);
    gb_ap_.row(k) = buf_a_.row(prev);
    xp = x;
    gp = g;
    prev = j;
  }
  rec.gb_replay_weight =
      gb_.replay(gb_x_, gb_xp_, gb_g_, gb_gp_, gb_a_, gb_ap_, p_.gb_replay_passes, replay_rng_, order_);
}

// ---- state ----

namespace {
// One field of the params in the state: double, Index as int64, bool as uint8.
void put_field(ByteWriter& w, double v) { w.put(v); }
void put_field(ByteWriter& w, Index v) { w.put<std::int64_t>(v); }
void put_field(ByteWriter& w, bool v) { w.put<std::uint8_t>(v ? 1 : 0); }
void get_field(ByteReader& r, const char* name, double& v) { v = r.get<double>(name); }
void get_field(ByteReader& r, const char* name, Index& v) { v = r.get<std::int64_t>(name); }
void get_field(ByteReader& r, const char* name, bool& v) { v = r.get<std::uint8_t>(name) != 0; }

void put_params(ByteWriter& w, const ReachingParams& p) {
  // Every field, in declaration order; load() compares them.
#define LGA_REACHING_PUT(type, name, value, rule, since, doc) put_field(w, p.name);
  LGA_REACHING_PARAMS(LGA_REACHING_PUT)
#undef LGA_REACHING_PUT
}
std::string params_bytes(const ReachingParams& p) {
  ByteWriter w;
  put_params(w, p);
  return w.take();
}
// The fields a state of `format` stores; the others keep their defaults.
ReachingParams get_params(ByteReader& r, int format) {
  ReachingParams p;
#define LGA_REACHING_OLD(name, value) p.name = value;
  LGA_REACHING_LEGACY(LGA_REACHING_OLD)
#undef LGA_REACHING_OLD
#define LGA_REACHING_GET(type, name, value, rule, since, doc) \
  if (format >= since) get_field(r, #name, p.name);
  LGA_REACHING_PARAMS(LGA_REACHING_GET)
#undef LGA_REACHING_GET
  return p;
}
// The format of a state: 4 (current), 3 (before hand_intensity), 2 (before distal_limit) or 1 (before
// gb_replay_passes).
int read_tag(ByteReader& r) {
  const std::string got = r.get_string("tag");
  if (got == kTag) return kFormat;
  if (got == kTagV3) return 3;
  if (got == kTagV2) return 2;
  if (got == kTagV1) return 1;
  r.fail("tag", msg("expected '", kTag, "', got '", got.substr(0, 40), "'"));
}
}  // namespace

void ReachingExperiment::write(ByteWriter& w) const {
  w.put_tag(kTag);
  put_params(w, p_);
  w.put(seed_);
  object_.save(w);
  lga_.save(w);
  gb_.save(w);
  noise_rng_.save(w);
  replay_rng_.save(w);
  w.put(x_prev_.x());
  w.put(x_prev_.y());
  w.put_eigen(a_prev_);
  w.put_eigen(goal_prev_);
  w.put<std::uint8_t>(has_prev_ ? 1 : 0);
  w.put(t_);
  w.put<std::int64_t>(epoch_);
  w.put<std::int64_t>(head_);
  w.put<std::int64_t>(stored_);
  // Only the stored rows of the ring buffer (all of it once full).
  w.put_eigen(buf_c_.topRows(stored_));
  w.put_eigen(buf_a_.topRows(stored_));
  w.put_eigen(buf_r_.head(stored_));
  w.put_tag("end");
}

void ReachingExperiment::read(ByteReader& r) {
  const ReachingParams p = get_params(r, read_tag(r));
  if (params_bytes(p) != params_bytes(p_)) r.fail("params", "the saved experiment has different ReachingParams");
  const auto seed = r.get<std::uint64_t>("seed");
  if (seed != seed_) r.fail("seed", msg("saved seed ", seed, " differs from this experiment's seed ", seed_));
  ObjectMotion object = object_;
  object.load(r);
  OnlineLGA lga = lga_;
  lga.load(r);
  GoalBabbling gb = gb_;
  gb.load(r);
  RandomStream noise, replay;
  noise.load(r);
  replay.load(r);
  Eigen::Vector2d xp;
  xp.x() = r.get<double>("x_prev");
  xp.y() = r.get<double>("x_prev");
  const Matrix apm = r.get_eigen("a_prev");
  const Matrix gpm = r.get_eigen("goal_prev");
  if (apm.rows() != 3 || apm.cols() != 1 || gpm.rows() != p_.latent_dim || gpm.cols() != 1)
    r.fail("a_prev/goal_prev", "wrong size");
  const Vector ap = apm.col(0), gp = gpm.col(0);
  const bool has_prev = r.get<std::uint8_t>("has_prev") != 0;
  const auto t = r.get<std::int64_t>("samples");
  const auto epoch = r.get<std::int64_t>("epoch");
  const auto head = r.get<std::int64_t>("head");
  const auto stored = r.get<std::int64_t>("stored");
  if (stored < 0 || stored > p_.replay_size || head < 0 || head >= p_.replay_size || t < 0 || epoch < 0)
    r.fail("replay", "inconsistent replay-buffer counters");
  const Matrix bc = r.get_eigen("replay_c");
  const Matrix ba = r.get_eigen("replay_a");
  const Matrix br = r.get_eigen("replay_r");
  if (bc.rows() != stored || bc.cols() != buf_c_.cols() || ba.rows() != stored || ba.cols() != 3 ||
      br.rows() != stored || (stored > 0 && br.cols() != 1))
    r.fail("replay", "replay-buffer shapes do not match");
  r.expect_tag("end");
  if (!r.at_end()) r.fail("end", "trailing bytes after the state");
  // Commit (nothing above modified *this).
  object_ = std::move(object);
  lga_ = std::move(lga);
  gb_ = std::move(gb);
  noise_rng_ = noise;
  replay_rng_ = replay;
  x_prev_ = xp;
  a_prev_ = ap;
  goal_prev_ = gp;
  has_prev_ = has_prev;
  t_ = t;
  epoch_ = epoch;
  head_ = head;
  stored_ = stored;
  if (stored > 0) {
    buf_c_.topRows(stored) = bc;
    buf_a_.topRows(stored) = ba;
    buf_r_.head(stored) = br.col(0);
  }
}

std::string ReachingExperiment::save() const {
  ByteWriter w;
  write(w);
  return w.take();
}

void ReachingExperiment::load(const std::string& data) {
  ByteReader r(data, "ReachingExperiment");
  read(r);
}

ReachingExperiment ReachingExperiment::from_bytes(const std::string& data) {
  // Read the params and seed first to construct a matching experiment, then load the full state.
  ByteReader r(data, "ReachingExperiment");
  const ReachingParams p = get_params(r, read_tag(r));
  try {
    p.validate();
  } catch (const std::invalid_argument& e) {
    r.fail("params", e.what());
  }
  const auto seed = r.get<std::uint64_t>("seed");
  ReachingExperiment e(p, seed);
  e.load(data);
  return e;
}

bool ReachingExperiment::operator==(const ReachingExperiment& o) const { return save() == o.save(); }

}  // namespace lga

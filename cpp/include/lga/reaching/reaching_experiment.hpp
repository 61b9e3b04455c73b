// The reaching experiment of the paper (Sec. V, Fig. 5; docs/design/reaching.md): the complete per-sample
// closed loop in C++, run one epoch at a time.
//
// Per sample t (all in run_epoch):
//   o_t        = ObjectMotion.step()                          (object on a continuous path)
//   ε_t        ~ N(0, noise_std²) per noise dimension        (own RandomStream "noise")
//   c_t        = (o_t; x_{t−1}; ε_t) ∈ R⁶                     (x_{t−1}: true hand after the previous action)
//   x̂*_t       = ĥ(c_t)                                       (goal-detection, OnlineLGA::goal)
//   a_t        = clip(g(x̂*_t) + E_t(x̂*_t))                    (goal babbling with exploratory noise)
//   x_t        = hand(a_t);  r_t = saliency(render(a_t, o_t))  (the reward, after-action image)
//   evaluation x̂_t = f̂(a_t) (before the update), a⁰_t = clip(g(x̂*_t)) (noise-free), its hand and
//              its hand/arm contact with o_t
//   LGA        OnlineLGA::update(c_t, a_t, r_t)                (docs/design/reaching.md §4)
//   babbling   GoalBabbling::train(f̂(a_t), f̂(a_{t−1}), x̂*_t, x̂*_{t−1}, a_t, a_{t−1})  — the learned
//              self-detection's outcome (both with the current f̂), never the true hand
//   replay     (c_t, a_t, r_t) appended to a ring buffer of replay_size samples
// After every epoch (epoch_samples samples), consolidation: the last min(stored, replay_size)
// samples are replayed replay_passes times, each pass in a fresh random order (own RandomStream
// "replay"), through the LGA update only (not goal babbling). Optionally (gb_replay_passes > 0, off
// by default: a prototype of the loop found it destabilises f̂) g is consolidated as well: every stored
// sample with its stored predecessor becomes a goal-babbling pair (f̂(a_t), f̂(a_{t−1}), ĥ(c_t),
// ĥ(c_{t−1}), a_t, a_{t−1}) recomputed with the consolidated learners, replayed gb_replay_passes
// times in random order through GoalBabbling::replay (same weights and clip as online).
//
// Every value of docs/design/reaching.md is a named field of ReachingParams with the paper's (or the design's)
// default. The RNG streams (object, noise dims, babbling noise, replay, h^/f^ initialisation) are
// seeded from one seed by a fixed derivation, so an experiment is a function of (params, seed);
// save() captures the complete state (learners, streams, replay buffer, noise process, counters),
// and load() of those bytes continues bit-identically.
//
// Not thread-safe (one object per thread); run_epoch is pure C++ and is called with the GIL released.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "lga/exclusive_use.hpp"
#include "lga/online/goal_babbling.hpp"
#include "lga/online/online_lga.hpp"
#include "lga/random_stream.hpp"
#include "lga/reaching/object_motion.hpp"
#include "lga/reaching/planar_arm.hpp"
#include "lga/reaching/saliency_reward.hpp"
#include "lga/reaching/scene_renderer.hpp"
#include "lga/types.hpp"

namespace lga {

class ByteReader;
class ByteWriter;

// C of the experiment's scene (the turned region, distal limits ±3π/4, the hand disk at intensity
// 1.0; docs/design/reaching.md §3). studies/saliency_normaliser.py --objects 400 --postures 2000
// --hand-intensity 1.0 measures the 99th percentile of max Ŝ over its hand-contact scenes as 0.8907;
// C is that times 0.644 / 0.6698, the ratio of kSaliencyNormaliser to the same measurement of the
// scene with the hand at 0.5 (whose rewards every earlier run used). The rewards thus keep that
// scale (median with hand contact 0.937 against 0.943, without contact 0.691 against 0.685): the
// brighter hand changes how the reward orders hand against forearm contact, not its range.
inline constexpr double kReachingRewardNormaliser = 0.8564;

// σ_Δ / σ of the experiment's exploratory noise (docs/design/reaching.md §6, §14): 10, so that each
// step keeps ν = 0.1 of the noise map and consecutive steps explore nearly independent
// perturbations, instead of GoalBabblingParams' 0.1 (ν = 0.995, ≈ 200 steps). With persistent noise
// the hand's offset from the object recurs from step to step, and the goal detection learns to shift
// the goal against it through x_{t−1} in the context; the goal NRMSE then stays ≈ 0.09 instead of
// the paper's 0.05 (at σ_Δ/σ = 3, ν = 0.32, a share of that shift is still left).
inline constexpr double kReachingSigmaDeltaRatio = 10.0;

// The fields of ReachingParams, one line each, in declaration order (= the order of the saved state, of
// the Python properties and of ReachingParams.field_names):
//   X(type, name, default, rule, since, doc)
// type     double, Index (saved as int64) or bool (saved as uint8);
// default  the paper's (or the design's) value;
// rule     the check of validate() (reaching_experiment.cpp, check_<rule>), each error naming the field:
//            positive     finite and > 0          non_negative  finite and >= 0
//            probability  in [0, 1]               fraction      in [0, 1)
//            count        integer >= 1            passes        integer >= 0
//            flag         none (a bool)
//          and the rules of single fields, written out there: above_r_min (object_r_max > object_r_min),
//          angle_range (object_angle_max > object_angle_min; object_angle_min: angle_range_start),
//          noise_dims_range ([0, 16]), latent_plane (n = 2), above_one (cutoff > 1), home_posture
//          (home_q1..3 finite; home_q1, home_q2: home_joint);
// since    the first state format that stores the field: a state of an older format loads with the
//          value of LGA_REACHING_LEGACY (a field is only ever added at the end);
// doc      the docstring of the Python property.
#define LGA_REACHING_PARAMS(X)                                                                                     \
  /* --- world (docs/design/reaching.md §1) --- */                                                                \
  X(double, object_r_min, 0.4, non_negative, 1, "inner radius of the object region (0.4 <= |o| <= 0.9)")           \
  X(double, object_r_max, 0.9, above_r_min, 1, "outer radius of the object region")                                \
  X(double, object_angle_min, -kPi / 2, angle_range_start, 1, "angle range of the object region [rad]: start")     \
  X(double, object_angle_max, kPi / 2, angle_range, 1, "angle range of the object region [rad]: end")              \
  X(double, object_speed, 0.02, positive, 1, "path length of the object per step")                                 \
  X(Index, noise_dims, 2, noise_dims_range, 1, "number of noise dimensions: ε ∈ R^noise_dims in the context")      \
  X(double, noise_std, 0.5, non_negative, 1, "ε_i ~ N(0, noise_std²) (paper: \"N(0.5, 0)\", a typo)")              \
  /* --- reward (docs/design/reaching.md §3); the geometry of SceneRenderer/SaliencyReward defaults --- */        \
  X(double, reward_normaliser, kReachingRewardNormaliser, positive, 1, "C of r = max(Ŝ) / C")                      \
  X(double, saliency_sigma, 10.0, positive, 1, "blur of the visual field [px]")                                    \
  /* --- online LGA (docs/design/reaching.md §4) --- */                                                           \
  X(Index, latent_dim, 2, latent_plane, 1, "n, the dimension of the latent goal/outcome space")                    \
  X(double, eta_d, 0.015, positive, 1, "η_d")                                                                      \
  X(double, eta_c, 0.005, positive, 1, "η_c")                                                                      \
  X(double, epsilon, 0.05, fraction, 1, "ε")                                                                       \
  X(double, radius_h, 2.0, positive, 1, "LLM radius of ĥ")                                                         \
  X(double, radius_f, 0.25, positive, 1, "LLM radius of f̂")                                                        \
  X(double, radius_ec, 0.5, positive, 1, "LLM radius of ê_c")                                                      \
  X(double, radius_ea, 0.5, positive, 1, "LLM radius of ê_a")                                                      \
  X(double, init_sd, 0.01, non_negative, 1, "ĥ, f̂ initial parameters N(0, init_sd²)")                              \
  X(double, cutoff, 3.0, above_one, 1, "LLM neighbour cutoff (units of radius)")                                   \
  /* --- goal babbling (docs/design/reaching.md §6) --- */                                                        \
  X(double, gb_eta, 0.02, positive, 1, "η of goal babbling")                                                       \
  X(double, gb_radius, GoalBabblingParams::kPaperRadius, positive, 1,                                              \
    "LLM radius of g, the paper's 0.15 latent (GoalBabbling's: 0.06, docs/design/reaching.md §14)")                \
  X(double, gb_sigma, 0.15, non_negative, 1, "exploration amplitude σ")                                            \
  X(double, gb_sigma_delta_ratio, kReachingSigmaDeltaRatio, non_negative, 1, "σ_Δ / σ (GoalBabbling's: 0.1)")      \
  X(double, home_q1, -kPi / 4, home_joint, 1, "a_home, joint 1 [rad] (its hand at the region's middle)")           \
  X(double, home_q2, kPi / 4, home_joint, 1, "a_home, joint 2 [rad]")                                              \
  X(double, home_q3, kPi / 4, home_posture, 1, "a_home, joint 3 [rad]")                                            \
  X(double, home_probability, 0.0, probability, 1,                                                                 \
    "probability of a home return (off by default; 0.1 as an option, docs/design/reaching.md §6)")                 \
  X(Index, home_interval, 25, count, 1, "steps between home returns")                                              \
  /* --- epochs and consolidation --- */                                                                           \
  X(Index, epoch_samples, 1000, count, 1, "samples per epoch")                                                     \
  X(bool, consolidation, true, flag, 1, "replay the buffer after every epoch")                                     \
  X(Index, replay_size, 10000, replay_buffer, 1, "samples of the replay ring buffer")                              \
  X(Index, replay_passes, 10, passes, 1, "replay passes of the LGA update per consolidation")                      \
  X(Index, gb_replay_passes, 0, passes, 2,                                                                         \
    "replay passes of goal babbling per consolidation (0 = off, the paper's); independent of replay_passes")       \
  /* --- added in format 3 (docs/design/reaching.md §1, §10) --- */                                              \
  X(double, distal_limit, 3 * kPi / 4, positive, 3, "joint limits of q2, q3: [-distal_limit, distal_limit] [rad]") \
  X(double, object_angle_exponent, 0.5, positive, 3,                                                               \
    "γ of the object's target angle (1 = uniform; < 1 visits the ends of the angle range more often)")             \
  /* --- added in format 4 (docs/design/reaching.md §2) --- */                                                    \
  X(double, hand_intensity, 1.0, non_negative, 4, "intensity of the hand disk in the camera image (segments: 0.5)")

// The value a field added after format 1 had before it existed (what a state of an older format is
// read with; the field's default may differ): X(name, value).
#define LGA_REACHING_LEGACY(X)  \
  X(gb_replay_passes, 0)        \
  X(distal_limit, kPi / 2)      \
  X(object_angle_exponent, 1.0) \
  X(hand_intensity, 0.5)

struct ReachingParams {
#define LGA_REACHING_MEMBER(type, name, value, rule, since, doc) type name = value;
  LGA_REACHING_PARAMS(LGA_REACHING_MEMBER)
#undef LGA_REACHING_MEMBER

  // The field names in declaration order.
  static constexpr const char* field_names[] = {
#define LGA_REACHING_NAME(type, name, value, rule, since, doc) #name,
      LGA_REACHING_PARAMS(LGA_REACHING_NAME)
#undef LGA_REACHING_NAME
  };

  // Throws std::invalid_argument naming the offending field (the first in declaration order).
  void validate() const;
};

// What the evaluation needs from one epoch (N = epoch_samples rows, in time order).
struct EpochRecord {
  Index epoch = 0;                         // 1-based number of this epoch
  std::int64_t samples = 0;                // samples seen after this epoch
  RowMatrix context;                       // c_t (N x 6)
  RowMatrix object;                        // o_t (N x 2)
  RowMatrix hand;                          // x_t = hand(a_t), true (N x 2)
  RowMatrix action;                        // a_t executed (N x 3)
  RowMatrix outcome;                       // x̂_t = f̂(a_t) before the update (N x n)
  RowMatrix goal;                          // x̂*_t = ĥ(c_t) (N x n)
  RowMatrix inverse_action;                // a⁰_t = clip(g(ĥ(c_t))), noise-free (N x 3)
  RowMatrix inverse_hand;                  // hand(a⁰_t) (N x 2)
  Vector reward;                           // r_t (N)
  Vector error;                            // e_t of the online update (N)
  Vector gb_weight;                        // w_t of goal babbling (N)
  std::vector<std::uint8_t> hand_contact;  // of a⁰_t with o_t
  std::vector<std::uint8_t> arm_contact;
  double replay_mse = 0.0;        // mean e² of the consolidation updates (0 without consolidation)
  double gb_replay_weight = 0.0;  // mean w of the consolidation of g (0 when gb_replay_passes = 0)
  // model counts after the epoch
  Index models_h = 0, models_f = 0, models_ec = 0, models_ea = 0, models_g = 0;
  std::int64_t gb_clipped = 0;  // cumulative count of w_eff clips
};

class ReachingExperiment {
 public:
  explicit ReachingExperiment(const ReachingParams& params = ReachingParams(), std::uint64_t seed = 0);

  const ReachingParams& params() const noexcept { return p_; }
  std::uint64_t seed() const noexcept { return seed_; }
  std::int64_t samples() const noexcept { return t_; }
  Index epochs() const noexcept { return epoch_; }
  Index replay_stored() const noexcept { return stored_; }

  // Run one epoch (epoch_samples samples + consolidation) and return its record.
  EpochRecord run_epoch();

  // Pieces, for pictures and diagnostics.
  const OnlineLGA& lga() const noexcept { return lga_; }
  const GoalBabbling& babbling() const noexcept { return gb_; }
  const ObjectMotion& object() const noexcept { return object_; }
  const PlanarArm& arm() const noexcept { return arm_; }
  SaliencyReward& saliency() noexcept { return reward_; }
  const Eigen::Vector2d& previous_hand() const noexcept { return x_prev_; }
  const Vector& previous_action() const noexcept { return a_prev_; }
  // The context the next sample would see for object position o with noise ε (zeros if empty).
  Vector context_for(const Eigen::Vector2d& o, const Eigen::Ref<const Vector>& noise) const;

  // Complete state as bytes (tagged; load() checks that the params match).
  std::string save() const;
  void load(const std::string& data);
  static ReachingExperiment from_bytes(const std::string& data);
  bool operator==(const ReachingExperiment& o) const;

  // Busy flag of the one-caller-at-a-time contract of the bindings (lga/exclusive_use.hpp).
  const ExclusiveUse& exclusive_use() const noexcept { return in_use_; }

 private:
  ExclusiveUse in_use_;
  void write(ByteWriter& w) const;
  void read(ByteReader& r);
  void consolidate(EpochRecord& rec);
  void consolidate_babbling(EpochRecord& rec);

  ReachingParams p_;
  std::uint64_t seed_;
  PlanarArm arm_;
  SaliencyReward reward_;
  ObjectMotion object_;
  OnlineLGA lga_;
  GoalBabbling gb_;
  RandomStream noise_rng_, replay_rng_;
  // closed-loop state
  Eigen::Vector2d x_prev_;  // x_{t−1}
  Vector a_prev_;           // a_{t−1}
  Vector goal_prev_;        // x̂*_{t−1}
  bool has_prev_ = false;
  std::int64_t t_ = 0;
  Index epoch_ = 0;
  // replay ring buffer (c, a, r)
  RowMatrix buf_c_, buf_a_;
  Vector buf_r_;
  Index head_ = 0, stored_ = 0;
  std::vector<Index> order_;    // scratch of consolidation
  OnlineLGA::ReplayMemo memo_;  // scratch of consolidation: the replayed samples' neighbour sets
  RowMatrix gb_x_, gb_xp_, gb_g_, gb_gp_, gb_a_, gb_ap_;  // scratch of the consolidation of g
};

// Derived seed of stream `stream` for experiment seed `seed` (splitmix64 of both).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

}  // namespace lga

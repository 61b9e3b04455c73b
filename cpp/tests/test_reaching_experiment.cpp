#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "lga/byte_stream.hpp"
#include "lga/reaching/reaching_experiment.hpp"

using lga::EpochRecord;
using lga::ReachingExperiment;
using lga::ReachingParams;

namespace {
ReachingParams small() {
  ReachingParams p;
  p.epoch_samples = 200;
  p.replay_size = 500;
  p.replay_passes = 2;
  return p;
}
}  // namespace

TEST(ReachingExperiment, DefaultsAreThePapersValues) {
  const ReachingParams p;
  EXPECT_EQ(p.epoch_samples, 1000);
  EXPECT_EQ(p.replay_size, 10000);
  EXPECT_EQ(p.replay_passes, 10);
  EXPECT_TRUE(p.consolidation);
  EXPECT_DOUBLE_EQ(p.eta_d, 0.015);
  EXPECT_DOUBLE_EQ(p.eta_c, 0.005);
  EXPECT_DOUBLE_EQ(p.epsilon, 0.05);
  EXPECT_DOUBLE_EQ(p.radius_h, 2.0);
  EXPECT_DOUBLE_EQ(p.radius_f, 0.25);
  EXPECT_DOUBLE_EQ(p.radius_ec, 0.5);
  EXPECT_DOUBLE_EQ(p.radius_ea, 0.5);
  EXPECT_DOUBLE_EQ(p.gb_eta, 0.02);
  EXPECT_DOUBLE_EQ(p.gb_sigma, 0.15);
  EXPECT_DOUBLE_EQ(p.noise_std, 0.5);
  EXPECT_EQ(p.noise_dims, 2);
  EXPECT_EQ(p.latent_dim, 2);
}

TEST(ReachingExperiment, EpochRecordIsConsistent) {
  ReachingExperiment e(small(), 1);
  const EpochRecord r = e.run_epoch();
  EXPECT_EQ(r.epoch, 1);
  EXPECT_EQ(r.samples, 200);
  ASSERT_EQ(r.context.rows(), 200);
  ASSERT_EQ(r.context.cols(), 6);
  for (lga::Index i = 0; i < 200; ++i) {
    // c_t = (o_t; x_{t-1}; eps_t): the object part is o_t, the hand part the previous true hand.
    EXPECT_EQ(r.context.row(i).head(2), r.object.row(i));
    if (i > 0) {
      EXPECT_EQ(r.context.row(i).segment(2, 2), r.hand.row(i - 1));
    }
    // x_t = hand(a_t), and the actions respect the joint limits.
    const lga::PlanarArm::Joints q = r.action.row(i).transpose();
    EXPECT_TRUE(e.arm().within_limits(q));
    EXPECT_LT((e.arm().hand(q) - r.hand.row(i).transpose()).norm(), 1e-12);
    const lga::PlanarArm::Joints q0 = r.inverse_action.row(i).transpose();
    EXPECT_EQ(r.hand_contact[i] != 0, e.arm().hand_contact(q0, r.object.row(i).transpose()));
    if (r.hand_contact[i]) {
      EXPECT_TRUE(r.arm_contact[i]);
    }
    EXPECT_TRUE(std::isfinite(r.reward(i)));
    EXPECT_GE(r.reward(i), 0.0);
  }
  // The noise dimensions have the configured spread N(0, 0.5^2).
  const double sd = std::sqrt(r.context.col(4).array().square().mean());
  EXPECT_NEAR(sd, 0.5, 0.08);
  EXPECT_GT(r.replay_mse, 0.0);
  EXPECT_EQ(e.replay_stored(), 200);
  EXPECT_GE(r.models_h, 1);
  EXPECT_GE(r.models_ec, 1);
}

TEST(ReachingExperiment, DeterministicAndSaveLoadContinuesBitIdentically) {
  ReachingExperiment a(small(), 42), b(small(), 42), c(small(), 43);
  a.run_epoch();
  b.run_epoch();
  c.run_epoch();
  EXPECT_TRUE(a == b);
  EXPECT_FALSE(a == c);
  a.run_epoch();
  a.run_epoch();  // the replay buffer wraps (600 > 500)
  const std::string state = a.save();
  ReachingExperiment d = ReachingExperiment::from_bytes(state);
  EXPECT_EQ(d.samples(), 600);
  EXPECT_EQ(d.epochs(), 3);
  const EpochRecord ra = a.run_epoch();
  const EpochRecord rd = d.run_epoch();
  EXPECT_EQ(ra.reward, rd.reward);
  EXPECT_EQ(ra.goal, rd.goal);
  EXPECT_EQ(ra.outcome, rd.outcome);
  EXPECT_EQ(ra.replay_mse, rd.replay_mse);
  EXPECT_TRUE(a == d);
}

TEST(ReachingExperiment, CorruptStateIsRejectedAndLeavesTheExperimentUnchanged) {
  ReachingExperiment a(small(), 5);
  a.run_epoch();
  const std::string state = a.save();
  ReachingExperiment b(small(), 5);
  const std::string before = b.save();
  EXPECT_THROW(b.load(state.substr(0, state.size() / 2)), std::invalid_argument);
  EXPECT_EQ(b.save(), before);
  ReachingExperiment other_seed(small(), 6);
  EXPECT_THROW(other_seed.load(state), std::invalid_argument);
  ReachingParams p = small();
  p.replay_passes = 3;
  ReachingExperiment other_params(p, 5);
  EXPECT_THROW(other_params.load(state), std::invalid_argument);
  EXPECT_THROW(ReachingExperiment::from_bytes("garbage"), std::invalid_argument);
}

TEST(ReachingExperiment, BadParametersRaiseNamingTheField) {
  auto expect_bad = [](auto set, const char* name) {
    ReachingParams p;
    set(p);
    try {
      ReachingExperiment e(p, 0);
      ADD_FAILURE() << "no exception for " << name;
    } catch (const std::invalid_argument& ex) {
      EXPECT_NE(std::string(ex.what()).find(name), std::string::npos) << ex.what();
    }
  };
  expect_bad([](ReachingParams& p) { p.object_r_min = -0.1; }, "object_r_min");
  expect_bad([](ReachingParams& p) { p.radius_f = -1.0; }, "radius_f");
  expect_bad([](ReachingParams& p) { p.epoch_samples = 0; }, "epoch_samples");
  expect_bad([](ReachingParams& p) { p.latent_dim = 3; }, "latent_dim");
  expect_bad([](ReachingParams& p) { p.epsilon = 1.0; }, "epsilon");
  expect_bad([](ReachingParams& p) { p.noise_std = NAN; }, "noise_std");
  expect_bad([](ReachingParams& p) { p.replay_size = 0; }, "replay_size");
}

TEST(ReachingExperiment, WithoutConsolidationNoReplay) {
  ReachingParams p = small();
  p.consolidation = false;
  ReachingExperiment e(p, 2);
  const EpochRecord r = e.run_epoch();
  EXPECT_EQ(r.replay_mse, 0.0);
  EXPECT_EQ(e.lga().n_updates(), 200);
}

TEST(ReachingExperiment, ConsolidationOfGoalBabblingTrainsOnlyG) {
  // gb_replay_passes > 0 replays the buffer through goal babbling after the LGA replay: after the
  // first epoch the LGA learners are exactly those of the run without it, g is not; deterministic.
  ReachingParams p = small();
  p.gb_replay_passes = 3;
  ReachingExperiment off(small(), 9), on(p, 9), again(p, 9);
  const EpochRecord r_off = off.run_epoch();
  const EpochRecord r_on = on.run_epoch();
  again.run_epoch();
  EXPECT_EQ(on.lga().to_bytes(), off.lga().to_bytes());
  EXPECT_EQ(r_on.replay_mse, r_off.replay_mse);
  EXPECT_FALSE(on.babbling().model() == off.babbling().model());
  EXPECT_EQ(on.babbling().n_trained(), off.babbling().n_trained());  // the replay is not counted as online
  EXPECT_GT(r_on.gb_replay_weight, 0.0);
  EXPECT_EQ(r_off.gb_replay_weight, 0.0);
  EXPECT_TRUE(on == again);
  // Save/load continues it bit-identically, through a wrap of the ring buffer (600 > 500).
  on.run_epoch();
  ReachingExperiment d = ReachingExperiment::from_bytes(on.save());
  const EpochRecord ra = on.run_epoch(), rd = d.run_epoch();
  EXPECT_EQ(ra.gb_replay_weight, rd.gb_replay_weight);
  EXPECT_TRUE(on == d);
  // Without the LGA's replay passes g is still consolidated (the two counts are independent).
  ReachingParams only_g = p;
  only_g.replay_passes = 0;
  ReachingParams none = only_g;
  none.gb_replay_passes = 0;
  ReachingExperiment g_only(only_g, 9), neither(none, 9);
  const EpochRecord r_g = g_only.run_epoch();
  neither.run_epoch();
  EXPECT_EQ(r_g.replay_mse, 0.0);
  EXPECT_GT(r_g.gb_replay_weight, 0.0);
  EXPECT_EQ(g_only.lga().to_bytes(), neither.lga().to_bytes());
  EXPECT_FALSE(g_only.babbling().model() == neither.babbling().model());
  p.gb_replay_passes = -1;
  EXPECT_THROW(ReachingExperiment(p, 0), std::invalid_argument);
}

// Format 1 (before gb_replay_passes) = format 4 with tag ".../1" and without the four fields added
// since (the int64 gb_replay_passes, the doubles distal_limit, object_angle_exponent and
// hand_intensity, stored last); format 2 = format 4 without the three doubles; format 3 = format 4
// without hand_intensity. The experiment is built with the older formats' values of those fields,
// so the cut state loads as the same experiment.
namespace {
ReachingParams legacy_params(int format) {
  ReachingParams p = small();
  if (format < 4) p.hand_intensity = 0.5;
  if (format < 3) {
    p.distal_limit = lga::kPi / 2;
    p.object_angle_exponent = 1.0;
  }
  if (format < 2) p.gb_replay_passes = 0;
  return p;
}

// A state of `format` made from a format-4 state of `marked` (gb_replay_passes marked to find it).
std::string older_state(const ReachingParams& marked, int format) {
  std::string v = ReachingExperiment(marked, 4).save();
  const std::int64_t mark = marked.gb_replay_passes;
  const std::string needle(reinterpret_cast<const char*>(&mark), sizeof mark);
  const auto at = v.find(needle);
  EXPECT_NE(at, std::string::npos);
  EXPECT_EQ(v.find(needle, at + 1), std::string::npos);
  if (format == 1) v.erase(at, sizeof mark + 3 * sizeof(double));
  if (format == 2) v.erase(at + sizeof mark, 3 * sizeof(double));
  if (format == 3) v.erase(at + sizeof mark + 2 * sizeof(double), sizeof(double));
  const auto tag = v.find("ReachingExperiment/4");
  EXPECT_NE(tag, std::string::npos);
  v[tag + 19] = static_cast<char>('0' + format);
  return v;
}
}  // namespace

TEST(ReachingExperiment, LoadsStatesOfFormat1WithoutGoalBabblingConsolidation) {
  ReachingParams marked = legacy_params(2);
  marked.gb_replay_passes = 0x5A17C0DE42LL;
  std::string v1 = older_state(marked, 1);
  ReachingExperiment loaded = ReachingExperiment::from_bytes(v1);
  EXPECT_EQ(loaded.params().gb_replay_passes, 0);
  EXPECT_EQ(loaded.params().distal_limit, lga::kPi / 2);
  EXPECT_EQ(loaded.params().object_angle_exponent, 1.0);
  EXPECT_EQ(loaded.params().hand_intensity, 0.5);
  EXPECT_TRUE(loaded == ReachingExperiment(legacy_params(1), 4));
  const auto tag = v1.find("ReachingExperiment/1");
  ASSERT_NE(tag, std::string::npos);
  v1[tag + 19] = '9';  // an unknown format
  EXPECT_THROW(ReachingExperiment::from_bytes(v1), std::invalid_argument);
}

TEST(ReachingExperiment, LoadsStatesOfFormat2WithTheUpperSceneLimits) {
  ReachingParams marked = legacy_params(2);
  marked.gb_replay_passes = 0x5A17C0DE42LL;
  ReachingExperiment loaded = ReachingExperiment::from_bytes(older_state(marked, 2));
  EXPECT_EQ(loaded.params().gb_replay_passes, 0x5A17C0DE42LL);
  EXPECT_EQ(loaded.params().distal_limit, lga::kPi / 2);
  EXPECT_EQ(loaded.params().object_angle_exponent, 1.0);
  EXPECT_TRUE(loaded == ReachingExperiment(marked, 4));
}

TEST(ReachingExperiment, LoadsStatesOfFormat3WithTheHandAtTheArmsIntensity) {
  ReachingParams marked = legacy_params(3);
  marked.gb_replay_passes = 0x5A17C0DE42LL;
  marked.distal_limit = 2.0;  // format 3 stores these two: they must survive the load
  marked.object_angle_exponent = 0.7;
  ReachingExperiment loaded = ReachingExperiment::from_bytes(older_state(marked, 3));
  EXPECT_EQ(loaded.params().gb_replay_passes, 0x5A17C0DE42LL);
  EXPECT_EQ(loaded.params().distal_limit, 2.0);
  EXPECT_EQ(loaded.params().object_angle_exponent, 0.7);
  EXPECT_EQ(loaded.params().hand_intensity, 0.5);
  EXPECT_TRUE(loaded == ReachingExperiment(marked, 4));
  ReachingParams bright = marked;
  bright.hand_intensity = 1.0;
  EXPECT_FALSE(loaded == ReachingExperiment(bright, 4));
}

TEST(ReachingExperiment, SavedTagParamsAndSeedAreByteIdenticalToFormat4) {
  // The leading part of save() (tag, every ReachingParams field, seed) written by the format-4 layout
  // that checkpoints on disk have: its FNV-1a (lga::fnv1a64) and length are fixed. The rest of the state
  // (learners, streams, buffer) depends on floating-point contraction of the build and is not compared.
  auto prefix_of = [](const std::string& state) {
    const std::size_t n = 28 + 28 * 8 + 7 * 8 + 1 + 8;  // tag "ReachingExperiment/4"; doubles, int64s, bool; seed
    const std::string object_tag = state.substr(n + 8, 14);
    EXPECT_EQ(object_tag, "ObjectMotion/2");  // the object's part follows the seed
    return std::make_pair(n, lga::fnv1a64(state.data(), n));
  };
  // The pinned bytes hold the parameter values too: σ_Δ/σ and g's radius are set to their values when
  // they were pinned.
  ReachingParams p0;
  p0.gb_sigma_delta_ratio = 0.1;
  p0.gb_radius = 0.06;
  const auto initial = prefix_of(ReachingExperiment(p0).save());
  EXPECT_EQ(initial.first, 317u);
  EXPECT_EQ(initial.second, 0xf6112aea2792d38eULL);
  ReachingParams p = p0;
  p.epoch_samples = 50;
  p.replay_size = 120;
  ReachingExperiment e(p, 7);
  for (int k = 0; k < 3; ++k) e.run_epoch();
  EXPECT_EQ(prefix_of(e.save()).second, 0xdf32a0e82792d38eULL);
}

TEST(ReachingExperiment, FieldNamesFollowTheDeclarationOrder) {
  const std::vector<std::string> names(std::begin(ReachingParams::field_names), std::end(ReachingParams::field_names));
  ASSERT_EQ(names.size(), 36u);
  EXPECT_EQ(names.front(), "object_r_min");
  EXPECT_EQ(names[5], "noise_dims");
  EXPECT_EQ(names[29], "consolidation");
  EXPECT_EQ(names[32], "gb_replay_passes");
  EXPECT_EQ(names[34], "object_angle_exponent");
  EXPECT_EQ(names.back(), "hand_intensity");
}

TEST(ReachingExperiment, EachValidationRuleHasItsMessage) {
  auto message = [](auto set) {
    ReachingParams p;
    set(p);
    try {
      p.validate();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  EXPECT_EQ(message([](ReachingParams& p) { p.object_speed = 0.0; }),
            "ReachingParams: object_speed must be finite and > 0, got 0");
  EXPECT_EQ(message([](ReachingParams& p) { p.init_sd = -1.0; }),
            "ReachingParams: init_sd must be finite and >= 0, got -1");
  EXPECT_EQ(message([](ReachingParams& p) { p.object_r_max = 0.3; }),
            "ReachingParams: object_r_max must be > object_r_min (0.4), got 0.3");
  EXPECT_EQ(message([](ReachingParams& p) { p.object_angle_min = 4.0; }),
            "ReachingParams: object_angle_max must be > object_angle_min, got 4 .. 1.5708");
  EXPECT_EQ(message([](ReachingParams& p) { p.noise_dims = 17; }),
            "ReachingParams: noise_dims must be in [0, 16], got 17");
  EXPECT_EQ(message([](ReachingParams& p) { p.epsilon = -0.5; }),
            "ReachingParams: epsilon must be in [0, 1), got -0.5");
  EXPECT_EQ(message([](ReachingParams& p) { p.cutoff = 1.0; }), "ReachingParams: cutoff must be > 1, got 1");
  EXPECT_EQ(message([](ReachingParams& p) { p.home_q1 = INFINITY; }),
            "ReachingParams: home_q1..3 must be finite, got (inf, 0.785398, 0.785398)");
  EXPECT_EQ(message([](ReachingParams& p) { p.home_probability = 2.0; }),
            "ReachingParams: home_probability must be in [0, 1], got 2");
  EXPECT_EQ(message([](ReachingParams& p) { p.home_interval = 0; }),
            "ReachingParams: home_interval must be >= 1, got 0");
  EXPECT_EQ(message([](ReachingParams& p) { p.replay_passes = -2; }),
            "ReachingParams: replay_passes must be >= 0, got -2");
  EXPECT_EQ(message([](ReachingParams& p) { p.latent_dim = 1; }),
            "ReachingParams: latent_dim must be 2 (the reaching experiment's latent space is the 2-D goal/outcome "
            "plane; the evaluation and the inverse model assume n = 2), got 1");
  // The first bad field in declaration order is reported.
  EXPECT_EQ(message([](ReachingParams& p) { p.replay_size = 0, p.eta_d = -1.0; }),
            "ReachingParams: eta_d must be finite and > 0, got -1");
  EXPECT_EQ(message([](ReachingParams&) {}), "no exception");
}

// Goal babbling: the inverse model g: x^* -> a of the reaching experiment (docs/design/reaching.md §6,
// "Goal babbling"; paper Sec. V, after Rolf, Steil & Gienger 2010).
//
//   inverse model    g: a LocalLinearMap latent -> action, eta = 0.02, starting as g = a_home
//                    (one constant model, M = 0, created at the first training input).
//   exploration      E_t(x*) = A_t x* + b_t, every entry of A_t (action_dim x latent_dim) and b_t
//                    (action_dim) starts ~N(0, sigma^2); after every action() each entry e becomes
//                    nu (e + N(0, sigma_D^2)), sigma_D = 0.1 sigma, nu = sqrt(sigma^2/(sigma^2+sigma_D^2))
//                    (so the variance stays sigma^2). Own RandomStream.
//   action           a_t = clip(g(x^*_t) + E_t(x^*_t), lower, upper)
//   training         pair (x^_t = f^(a_t), a_t), weight w_t = w_dir * w_eff:
//                    w_dir = 1/2 (1 + cos angle(x^_t - x^_{t-1}, x^*_t - x^*_{t-1}))   (1/2 if either is 0)
//                    w_eff = ||x^_t - x^_{t-1}|| / ||a_t - a_{t-1}||                   (0 if ||da|| = 0)
//                    clipped to w_eff <= 1 (n_clipped() counts it); then the LLM step
//                    g <- g + eta w (a_t - g(x^_t)) at x^_t (skipped when w = 0, so no model is inserted).
//
// Radius. The paper's "local model distance 0.15" is in latent units whose scale the method does
// not fix; in a prototype of the loop the latent space came out at ~0.4 x world units, so 0.15 latent
// ~ 0.37 world was far too coarse (1-3 models for 50 epochs) and 0.06 latent (~0.15 world) improved
// every metric. Default radius = 0.06 (kDefaultRadius); the paper's value is kPaperRadius = 0.15.
// The reaching experiment (ReachingParams::gb_radius) uses kPaperRadius: its latent space has about
// one latent unit per world unit, and with its fast-changing noise 0.15 reaches in every trial
// (docs/design/reaching.md §14).
//
// Consolidation of g (off in the reaching experiment by default; docs/design/reaching.md §6):
// replay() trains g on stored pairs again, each row one training pair with its predecessor
// (x^_t, x^_{t-1}, x^*_t, x^*_{t-1}, a_t, a_{t-1}), passes times, each pass in a fresh random order,
// with the same weights and clip as train() (w_dir as computed: no home-return override).
//
// Home returns (off by default, home_probability = 0): every home_interval actions, with probability
// home_probability, the next home_steps actions follow a noise-free straight path in joint space
// from the last action to a_home; during it train() uses w = w_eff (w_dir = 1).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lga/exclusive_use.hpp"
#include "lga/online/local_linear_map.hpp"
#include "lga/random_stream.hpp"
#include "lga/types.hpp"

namespace lga {

class ByteReader;
class ByteWriter;

struct GoalBabblingParams {
  static constexpr double kDefaultRadius = 0.06;
  static constexpr double kPaperRadius = 0.15;

  Index latent_dim = 2;
  Index action_dim = 3;
  double radius = kDefaultRadius;  // LLM radius of g in latent units (see the header comment)
  double eta = 0.02;               // learning rate of g
  double sigma = 0.15;             // exploration amplitude sigma
  double sigma_delta_ratio = 0.1;  // sigma_D = ratio * sigma
  double cutoff = 3.0;             // LLM neighbour cutoff (units of radius)
  Vector home;                     // a_home; empty -> (0, pi/4, pi/4) for action_dim 3, else 0
  Vector lower, upper;             // joint limits; empty -> unbounded
  double home_probability = 0.0;   // home returns off by default
  Index home_interval = 25;
  Index home_steps = 25;
  std::uint64_t seed = 0;

  void validate() const;
};

class GoalBabbling {
 public:
  explicit GoalBabbling(const GoalBabblingParams& params = GoalBabblingParams());

  const GoalBabblingParams& params() const noexcept { return p_; }
  const Vector& home() const noexcept { return home_; }
  const Vector& lower() const noexcept { return lower_; }
  const Vector& upper() const noexcept { return upper_; }

  // a_t = clip(g(goal) + E_t(goal)); then advances the noise process one step (and the home-return
  // schedule). During a home return: the next point of the straight path to a_home.
  Vector action(const Eigen::Ref<const Vector>& goal);
  // clip(g(goal)), no noise, no state change.
  Vector inverse(const Eigen::Ref<const Vector>& goal) const;
  RowMatrix inverse_many(const Eigen::Ref<const RowMatrix>& goals) const;
  // E_t(goal) = A_t goal + b_t with the current A_t, b_t.
  Vector noise(const Eigen::Ref<const Vector>& goal) const;
  const RowMatrix& noise_matrix() const noexcept { return A_; }  // A_t
  const Vector& noise_offset() const noexcept { return b_; }     // b_t
  void advance_noise();                                          // one step of the noise process

  // Weighted training step (see the header comment); returns w = w_dir * w_eff.
  double train(const Eigen::Ref<const Vector>& x_hat, const Eigen::Ref<const Vector>& x_hat_prev,
               const Eigen::Ref<const Vector>& goal, const Eigen::Ref<const Vector>& goal_prev,
               const Eigen::Ref<const Vector>& a, const Eigen::Ref<const Vector>& a_prev);
  // Replays rows of stored training pairs (N x latent_dim resp. N x action_dim each) `passes` times,
  // each pass a Fisher-Yates order drawn from rng (`order` is scratch); returns the mean weight w.
  // Leaves last_w_*, the counters, the noise process and the home-return state unchanged.
  double replay(const Eigen::Ref<const RowMatrix>& x_hat, const Eigen::Ref<const RowMatrix>& x_hat_prev,
                const Eigen::Ref<const RowMatrix>& goal, const Eigen::Ref<const RowMatrix>& goal_prev,
                const Eigen::Ref<const RowMatrix>& a, const Eigen::Ref<const RowMatrix>& a_prev, Index passes,
                RandomStream& rng, std::vector<Index>& order);
  // The weights alone (no state change): returns (w_dir, w_eff before clipping).
  static std::pair<double, double> weights(const Eigen::Ref<const Vector>& x_hat,
                                           const Eigen::Ref<const Vector>& x_hat_prev,
                                           const Eigen::Ref<const Vector>& goal,
                                           const Eigen::Ref<const Vector>& goal_prev, const Eigen::Ref<const Vector>& a,
                                           const Eigen::Ref<const Vector>& a_prev);

  double last_w_dir() const noexcept { return last_w_dir_; }
  double last_w_eff() const noexcept { return last_w_eff_; }  // after clipping
  std::int64_t n_clipped() const noexcept { return n_clipped_; }
  std::int64_t n_trained() const noexcept { return n_trained_; }
  std::int64_t n_actions() const noexcept { return n_actions_; }
  bool returning_home() const noexcept { return home_left_ > 0; }

  const LocalLinearMap& model() const noexcept { return g_; }
  LocalLinearMap& model_mut() noexcept { return g_; }

  void save(ByteWriter& w) const;
  void load(ByteReader& r);
  std::string to_bytes() const;
  static GoalBabbling from_bytes(const std::string& data);
  bool operator==(const GoalBabbling& o) const;

  // Busy flag of the one-caller-at-a-time contract of the bindings (lga/exclusive_use.hpp).
  const ExclusiveUse& exclusive_use() const noexcept { return in_use_; }

 private:
  ExclusiveUse in_use_;
  void check(const Eigen::Ref<const Vector>& v, Index n, const char* name) const;
  void clip(Vector& a) const;
  // w = w_dir * w_eff (w_dir = 1 on a home step), w_eff clipped to <= 1; the LLM step when w > 0.
  // Returns (w, w_dir, w_eff after the clip, clipped?).
  struct Step {
    double w, w_dir, w_eff;
    bool clipped;
  };
  using CRef = Eigen::Ref<const Vector>;
  Step train_pair(const CRef& x_hat, const CRef& x_hat_prev, const CRef& goal, const CRef& goal_prev, const CRef& a,
                  const CRef& a_prev, bool home_step);

  GoalBabblingParams p_;
  Vector home_, lower_, upper_;
  double nu_, sigma_delta_;
  LocalLinearMap g_;
  RandomStream rng_;
  RowMatrix A_;
  Vector b_;
  double last_w_dir_ = 0.0, last_w_eff_ = 0.0;
  std::int64_t n_clipped_ = 0, n_trained_ = 0, n_actions_ = 0;
  // home-return state
  bool last_home_step_ = false;  // the last action() was part of a home return
  Index home_left_ = 0;
  Vector home_from_, last_action_;
  Index home_total_ = 0;
};

}  // namespace lga

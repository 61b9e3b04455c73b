// Online Latent Goal Analysis (paper Sec. V "Online learning algorithm"; docs/design/reaching.md §4).
//
//   reward model     r^(c, a) = -||h^(c) - f^(a)||^2 + e^_c(c) + e^_a(a) + k
//                    h^: context -> latent (goal detection, x^* = h^(c)), f^: action -> latent
//                    (self detection, x^ = f^(a)), e^_c, e^_a: scalar "effort"/bias terms, k a constant.
//   error            e_t = r_t - r^(c_t, a_t)
//   updates          s = e_t + eps [e^_a(a_t) + e^_c(c_t)]
//                    d theta_f = +eta_d s (x^*_t - x^_t)^T df^/dtheta_f
//                    d theta_h = -eta_d s (x^*_t - x^_t)^T dh^/dtheta_h
//                    d theta_a = eta_c (e_t - eps e^_a(a_t)) de^_a/dtheta_a
//                    d theta_c = eta_c (e_t - eps e^_c(c_t)) de^_c/dtheta_c,   dk = eta_c e_t
//   With eps = 0 this is gradient descent on e^2/2: d theta = -eta grad(e^2/2) with eta = eta_c for
//   e^_c, e^_a, k and eta = eta_d / 2 for h^, f^ (because dr^/dx^ = 2 (x^* - x^)).
//
// All four functions are LocalLinearMaps (radii 2.0, 0.25, 0.5, 0.5 by default). h^ and f^ start
// with small random parameters N(0, init_sd^2) (symmetry breaking: with h^ = f^ = 0 the gradient
// vanishes); e^_c, e^_a and k start at 0. Insertion (docs/design/reaching.md §5) happens in update(), before the step,
// at c_t in h^ and e^_c and at a_t in f^ and e^_a; it leaves r^ unchanged.
//
// Cost: one update = four gathers + four LLM steps; a replayed update (replay(), ReplayMemo) skips
// the gathers from its second visit on; see bench/bench_online_lga.py.
// Not thread-safe (the maps reuse scratch buffers); use one object per thread.
#pragma once

#include <cstdint>
#include <string>

#include <vector>

#include "lga/exclusive_use.hpp"
#include "lga/online/local_linear_map.hpp"
#include "lga/random_stream.hpp"
#include "lga/types.hpp"

namespace lga {

class ByteReader;
class ByteWriter;

struct OnlineLGAParams {
  Index context_dim = 6;   // c = (o; x_{t-1}; noise) in the reaching experiment
  Index action_dim = 3;    // joint angles
  Index latent_dim = 2;    // n
  double radius_h = 2.0;   // LLM radius of h^ (context space)
  double radius_f = 0.25;  // f^ (action space)
  double radius_ec = 0.5;  // e^_c (context space)
  double radius_ea = 0.5;  // e^_a (action space)
  double eta_d = 0.015;    // rate of h^, f^
  double eta_c = 0.005;    // rate of e^_c, e^_a, k
  double epsilon = 0.05;   // eps, decay of the e^ terms
  double init_sd = 0.01;   // initial random parameters of h^ and f^
  double cutoff = 3.0;     // neighbour cutoff of all maps, in units of each map's radius
  std::uint64_t seed = 0;

  void validate() const;  // throws std::invalid_argument naming the parameter
};

class OnlineLGA {
 public:
  explicit OnlineLGA(const OnlineLGAParams& params = OnlineLGAParams());

  const OnlineLGAParams& params() const noexcept { return p_; }

  // r^(c, a)
  double predict(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a) const;
  // x^* = h^(c) (latent goal), x^ = f^(a) (latent outcome)
  Vector goal(const Eigen::Ref<const Vector>& c) const;
  Vector outcome(const Eigen::Ref<const Vector>& a) const;
  void goal_into(const Eigen::Ref<const Vector>& c, Eigen::Ref<Vector> out) const;
  void outcome_into(const Eigen::Ref<const Vector>& a, Eigen::Ref<Vector> out) const;
  double effort_context(const Eigen::Ref<const Vector>& c) const;  // e^_c(c)
  double effort_action(const Eigen::Ref<const Vector>& a) const;   // e^_a(a)
  double bias() const noexcept { return k_; }                      // k

  // One online step with sample (c, a, r); returns the error e_t = r - r^(c, a) before the step.
  double update(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r);
  // The same step for a sample that recurs (consolidation's replay): the four maps' neighbour sets
  // at (c, a) are taken from / stored in slot `slot` of memo (LocalLinearMap::NeighbourMemo), which
  // skips the distance scans and kernels on every visit after the first. Bit for bit the same as
  // update(c, a, r).
  struct ReplayMemo {
    LocalLinearMap::NeighbourMemo h, f, ec, ea;
    void reset(Index slots) {
      h.reset(slots);
      f.reset(slots);
      ec.reset(slots);
      ea.reset(slots);
    }
    void prepare(Index slots) {
      h.prepare(slots);
      f.prepare(slots);
      ec.prepare(slots);
      ea.prepare(slots);
    }
    void set_max_entries(std::size_t n) noexcept {
      h.set_max_entries(n);
      f.set_max_entries(n);
      ec.set_max_entries(n);
      ea.set_max_entries(n);
    }
    void prefetch_index(Index slot) const noexcept {
      h.prefetch_index(slot);
      f.prefetch_index(slot);
      ec.prefetch_index(slot);
      ea.prefetch_index(slot);
    }
    void prefetch(Index slot) const noexcept {
      h.prefetch(slot);
      f.prefetch(slot);
      ec.prefetch(slot);
      ea.prefetch(slot);
    }
  };
  double update(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r, ReplayMemo& memo,
                Index slot);
  // Consolidation (docs/design/reaching.md §4: "replay the last 10,000 stored samples in random order 10 times"):
  // `passes` passes over the rows of C (N x context_dim), A (N x action_dim), R (N), each pass in a fresh random order
  // (Fisher-Yates with rng), every row through update(c, a, r, memo, row) (so from the second pass on its neighbour
  // sets come from memo; memo.prepare(N) first, so a row that is unchanged since the last replay with
  // the same centres finds its entry on the first pass already). Returns the mean e^2 of the N x passes updates (0 when
  // there are none). order is scratch (resized).
  double replay(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A,
                const Eigen::Ref<const Vector>& R, Index passes, RandomStream& rng, ReplayMemo& memo,
                std::vector<Index>& order);
  // Rows of C (N x context_dim), A (N x action_dim), R (N) in order; returns the errors (N).
  Vector update_many(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A,
                     const Eigen::Ref<const Vector>& R);

  // Batched evaluation: rows in, rows out.
  RowMatrix goals(const Eigen::Ref<const RowMatrix>& C) const;     // N x latent_dim
  RowMatrix outcomes(const Eigen::Ref<const RowMatrix>& A) const;  // N x latent_dim
  Vector predict_many(const Eigen::Ref<const RowMatrix>& C, const Eigen::Ref<const RowMatrix>& A) const;

  // The learners (read access; tests and diagnostics may also modify parameters through the
  // mutable accessors).
  const LocalLinearMap& h() const noexcept { return h_; }
  const LocalLinearMap& f() const noexcept { return f_; }
  const LocalLinearMap& ec() const noexcept { return ec_; }
  const LocalLinearMap& ea() const noexcept { return ea_; }
  LocalLinearMap& h_mut() noexcept { return h_; }
  LocalLinearMap& f_mut() noexcept { return f_; }
  LocalLinearMap& ec_mut() noexcept { return ec_; }
  LocalLinearMap& ea_mut() noexcept { return ea_; }
  void set_bias(double k);
  // The neighbour search of all four maps (results are the same; for benchmarks).
  void set_neighbour_search(LocalLinearMap::NeighbourSearch mode) noexcept {
    h_.set_neighbour_search(mode);
    f_.set_neighbour_search(mode);
    ec_.set_neighbour_search(mode);
    ea_.set_neighbour_search(mode);
  }
  std::int64_t n_updates() const noexcept { return n_updates_; }

  void save(ByteWriter& w) const;
  void load(ByteReader& r);
  std::string to_bytes() const;
  static OnlineLGA from_bytes(const std::string& data);
  bool operator==(const OnlineLGA& o) const;

  // Busy flag of the one-caller-at-a-time contract of the bindings (lga/exclusive_use.hpp).
  const ExclusiveUse& exclusive_use() const noexcept { return in_use_; }

 private:
  ExclusiveUse in_use_;
  // The update after its inputs were checked (update() and replay() check them once).
  double step(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r);
  double replay_step(const Eigen::Ref<const Vector>& c, const Eigen::Ref<const Vector>& a, double r, ReplayMemo& memo,
                     Index slot);
  void check_c(const Eigen::Ref<const Vector>& c) const;
  void check_a(const Eigen::Ref<const Vector>& a) const;

  OnlineLGAParams p_;
  LocalLinearMap h_, f_, ec_, ea_;
  double k_ = 0.0;
  std::int64_t n_updates_ = 0;
  // scratch of the hot path
  Vector xs_, xh_, diff_, u_;
  Vector s1_;
};

}  // namespace lga

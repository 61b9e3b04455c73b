// The planar 3-joint arm of the reaching experiment (paper Sec. V; docs/design/reaching.md §1): forward kinematics,
// joint limits and clipping, segment geometry and the contact tests of the evaluation.
//
// Shoulder at the world origin, y up. Segment k (k = 1, 2, 3) has the absolute angle
// θ_k = q1 + ... + qk, so the hand is x = Σ_k l_k (cos θ_k, sin θ_k). With the default lengths 1/3
// the hand reaches radii 1/3 ... 1.
//
// All member functions are const, allocation-free and thread-safe; they validate their inputs
// (finite values) and throw std::invalid_argument naming the argument.
#pragma once

#include <Eigen/Core>
#include <random>

#include "lga/types.hpp"

namespace lga {

// Default geometry of the contact tests, taken from the rendering geometry (docs/design/reaching.md §2 and
// "Evaluation"): 24 pixels per world unit, an object disk of radius 0.1 (2.4 px), a hand disk of
// radius 2.5 px and 1-px wide segments.
inline constexpr double kObjectRadius = 0.1;             // world units
inline constexpr double kHandRadius = 2.5 / 24.0;        // 2.5 px at 24 px per unit
inline constexpr double kSegmentHalfwidth = 1.0 / 48.0;  // arm-contact margin: half of a 1-px line at 24 px per unit

struct ArmParams {
  // Segment lengths l1, l2, l3 (> 0, finite).
  Eigen::Vector3d lengths{1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0};
  // Joint limits: q1 ∈ [−π, π], q2, q3 ∈ [−π/2, π/2] (lower < upper, finite).
  Eigen::Vector3d lower{-kPi, -kPi / 2, -kPi / 2};
  Eigen::Vector3d upper{kPi, kPi / 2, kPi / 2};

  // Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class PlanarArm {
 public:
  using Joints = Eigen::Vector3d;                      // q = (q1, q2, q3), relative joint angles [rad]
  using Point = Eigen::Vector2d;                       // a world position (x, y)
  using JointPositions = Eigen::Matrix<double, 2, 4>;  // columns: shoulder, elbow, wrist, hand
  using Jacobian = Eigen::Matrix<double, 2, 3>;        // ∂x/∂q of the hand

  explicit PlanarArm(const ArmParams& params = ArmParams());

  const ArmParams& params() const noexcept { return params_; }
  // l1 + l2 + l3: the largest hand radius.
  double reach() const noexcept { return params_.lengths.sum(); }

  // q clipped to the joint limits, entry by entry (the action that is executed and learned).
  Joints clip(const Joints& q) const;
  // True when every entry of q lies within the joint limits (inclusive).
  bool within_limits(const Joints& q) const;

  // Forward kinematics x = Σ_k l_k (cos θ_k, sin θ_k), θ_k = q1 + ... + qk.
  Point hand(const Joints& q) const;
  // Shoulder (the origin), elbow, wrist and hand positions as the columns of a 2×4 matrix.
  JointPositions joints(const Joints& q) const;
  // ∂x/∂q_j = Σ_{k ≥ j} l_k (−sin θ_k, cos θ_k).
  Jacobian jacobian(const Joints& q) const;

  // Euclidean distance from o to each of the three segments (shoulder–elbow, elbow–wrist,
  // wrist–hand), and the smallest of them.
  Eigen::Vector3d segment_distances(const Joints& q, const Point& o) const;
  double segment_distance(const Joints& q, const Point& o) const;

  // Hand contact: the hand disk and the object disk overlap, ‖hand − o‖ ≤ object_radius + hand_radius
  // (default 0.1 + 2.5/24).
  bool hand_contact(const Joints& q, const Point& o, double object_radius = kObjectRadius,
                    double hand_radius = kHandRadius) const;
  // Arm contact: some segment comes within object_radius + margin of o (default
  // 0.1 + 1/48), or the hand touches (hand_contact with hand_radius).
  bool arm_contact(const Joints& q, const Point& o, double object_radius = kObjectRadius,
                   double margin = kSegmentHalfwidth, double hand_radius = kHandRadius) const;

  // A posture drawn uniformly within the joint limits from the caller's engine.
  Joints sample_posture(std::mt19937_64& rng) const;

 private:
  ArmParams params_;
};

}  // namespace lga

#include "lga/reaching/planar_arm.hpp"

#include <algorithm>
#include <cmath>

#include "lga/errors.hpp"

namespace lga {

namespace {

void require_finite_q(const PlanarArm::Joints& q) { require_finite(q.transpose(), "q"); }
void require_finite_o(const PlanarArm::Point& o) { require_finite(o.transpose(), "o"); }

void require_radius(double r, const char* name) {
  require(std::isfinite(r) && r >= 0.0, name, " must be finite and >= 0, got ", r);
}

// Distance from p to the segment [a, b] (a point when a == b).
double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

}  // namespace

void ArmParams::validate() const {
  for (int k = 0; k < 3; ++k) {
    require(std::isfinite(lengths[k]) && lengths[k] > 0.0, "lengths[", k, "] must be finite and > 0, got ", lengths[k]);
    require(std::isfinite(lower[k]), "lower[", k, "] must be finite, got ", lower[k]);
    require(std::isfinite(upper[k]), "upper[", k, "] must be finite, got ", upper[k]);
    require(lower[k] < upper[k], "joint limits must satisfy lower < upper, got lower[", k, "] = ", lower[k],
            " and upper[", k, "] = ", upper[k]);
  }
}

PlanarArm::PlanarArm(const ArmParams& params) : params_(params) { params_.validate(); }

PlanarArm::Joints PlanarArm::clip(const Joints& q) const {
  require_finite_q(q);
  return q.cwiseMax(params_.lower).cwiseMin(params_.upper);
}

bool PlanarArm::within_limits(const Joints& q) const {
  require_finite_q(q);
  return (q.array() >= params_.lower.array()).all() && (q.array() <= params_.upper.array()).all();
}

PlanarArm::Point PlanarArm::hand(const Joints& q) const {
  require_finite_q(q);
  Point x = Point::Zero();
  double theta = 0.0;  // θ_k = q1 + ... + qk
  for (int k = 0; k < 3; ++k) {
    theta += q[k];
    x += params_.lengths[k] * Point(std::cos(theta), std::sin(theta));
  }
  return x;
}

PlanarArm::JointPositions PlanarArm::joints(const Joints& q) const {
  require_finite_q(q);
  JointPositions p;
  p.col(0).setZero();  // shoulder at the origin
  double theta = 0.0;
  for (int k = 0; k < 3; ++k) {
    theta += q[k];
    p.col(k + 1) = p.col(k) + params_.lengths[k] * Point(std::cos(theta), std::sin(theta));
  }
  return p;
}

PlanarArm::Jacobian PlanarArm::jacobian(const Joints& q) const {
  require_finite_q(q);
  // Column j: Σ_{k ≥ j} l_k (−sin θ_k, cos θ_k); accumulate from the hand inwards.
  Eigen::Matrix<double, 2, 3> terms;
  double theta = 0.0;
  for (int k = 0; k < 3; ++k) {
    theta += q[k];
    terms.col(k) = params_.lengths[k] * Point(-std::sin(theta), std::cos(theta));
  }
  Jacobian J;
  J.col(2) = terms.col(2);
  J.col(1) = J.col(2) + terms.col(1);
  J.col(0) = J.col(1) + terms.col(0);
  return J;
}

Eigen::Vector3d PlanarArm::segment_distances(const Joints& q, const Point& o) const {
  require_finite_o(o);
  const JointPositions p = joints(q);
  Eigen::Vector3d d;
  for (int k = 0; k < 3; ++k) d[k] = point_segment_distance(o, p.col(k), p.col(k + 1));
  return d;
}

double PlanarArm::segment_distance(const Joints& q, const Point& o) const { return segment_distances(q, o).minCoeff(); }

bool PlanarArm::hand_contact(const Joints& q, const Point& o, double object_radius, double hand_radius) const {
  require_radius(object_radius, "object_radius");
  require_radius(hand_radius, "hand_radius");
  require_finite_o(o);
  return (hand(q) - o).norm() <= object_radius + hand_radius;
}

bool PlanarArm::arm_contact(const Joints& q, const Point& o, double object_radius, double margin,
                            double hand_radius) const {
  require_radius(object_radius, "object_radius");
  require_radius(margin, "margin");
  require_radius(hand_radius, "hand_radius");
  const Eigen::Vector3d d = segment_distances(q, o);
  if (d.minCoeff() <= object_radius + margin) return true;
  return (hand(q) - o).norm() <= object_radius + hand_radius;
}

PlanarArm::Joints PlanarArm::sample_posture(std::mt19937_64& rng) const {
  // u = 53 random bits / 2^53 ∈ [0, 1): the same stream on every standard library (unlike
  // std::uniform_real_distribution).
  Joints q;
  for (int k = 0; k < 3; ++k) {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    q[k] = params_.lower[k] + u * (params_.upper[k] - params_.lower[k]);
  }
  return q;
}

}  // namespace lga

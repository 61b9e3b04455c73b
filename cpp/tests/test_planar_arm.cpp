#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "lga/reaching/planar_arm.hpp"

namespace {

using lga::kPi;
using lga::PlanarArm;

TEST(PlanarArm, HandOfKnownPostures) {
  const PlanarArm arm;
  EXPECT_TRUE(arm.hand(PlanarArm::Joints(0, 0, 0)).isApprox(PlanarArm::Point(1, 0), 1e-12));
  EXPECT_NEAR((arm.hand(PlanarArm::Joints(kPi / 2, 0, 0)) - PlanarArm::Point(0, 1)).norm(), 0.0, 1e-12);
  // θ = (0, π/2, 0): (1/3, 0) + (0, 1/3) + (1/3, 0).
  EXPECT_NEAR((arm.hand(PlanarArm::Joints(0, kPi / 2, -kPi / 2)) - PlanarArm::Point(2.0 / 3, 1.0 / 3)).norm(), 0.0,
              1e-12);
  // Fully folded: θ = (0, π/2, π): (1/3, 0) + (0, 1/3) + (−1/3, 0).
  EXPECT_NEAR((arm.hand(PlanarArm::Joints(0, kPi / 2, kPi / 2)) - PlanarArm::Point(0, 1.0 / 3)).norm(), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(arm.reach(), 1.0);
}

TEST(PlanarArm, JointsAreShoulderElbowWristHand) {
  const PlanarArm arm;
  const PlanarArm::Joints q(0, kPi / 2, -kPi / 2);
  const auto p = arm.joints(q);
  EXPECT_NEAR(p.col(0).norm(), 0.0, 1e-15);
  EXPECT_NEAR((p.col(1) - PlanarArm::Point(1.0 / 3, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p.col(2) - PlanarArm::Point(1.0 / 3, 1.0 / 3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((p.col(3) - arm.hand(q)).norm(), 0.0, 1e-15);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR((p.col(k + 1) - p.col(k)).norm(), 1.0 / 3, 1e-12);
}

TEST(PlanarArm, CustomLengths) {
  lga::ArmParams p;
  p.lengths = Eigen::Vector3d(0.5, 0.25, 0.125);
  const PlanarArm arm(p);
  EXPECT_NEAR((arm.hand(PlanarArm::Joints(kPi / 2, -kPi / 2, 0)) - PlanarArm::Point(0.375, 0.5)).norm(), 0.0, 1e-12);
}

TEST(PlanarArm, JacobianMatchesFiniteDifferences) {
  const PlanarArm arm;
  std::mt19937_64 rng(7);
  for (int t = 0; t < 20; ++t) {
    const PlanarArm::Joints q = arm.sample_posture(rng);
    const auto J = arm.jacobian(q);
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      PlanarArm::Joints qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const PlanarArm::Point fd = (arm.hand(qp) - arm.hand(qm)) / (2 * h);
      EXPECT_NEAR((J.col(j) - fd).norm(), 0.0, 1e-8);
    }
  }
}

TEST(PlanarArm, ClipToJointLimits) {
  const PlanarArm arm;
  const PlanarArm::Joints c = arm.clip(PlanarArm::Joints(4.0, -2.0, 0.3));
  EXPECT_DOUBLE_EQ(c[0], kPi);
  EXPECT_DOUBLE_EQ(c[1], -kPi / 2);
  EXPECT_DOUBLE_EQ(c[2], 0.3);
  EXPECT_FALSE(arm.within_limits(PlanarArm::Joints(4.0, -2.0, 0.3)));
  EXPECT_TRUE(arm.within_limits(c));
  EXPECT_EQ(arm.clip(PlanarArm::Joints(0.1, 0.2, 0.3)), PlanarArm::Joints(0.1, 0.2, 0.3));
}

TEST(PlanarArm, SamplePostureWithinLimitsAndSeeded) {
  const PlanarArm arm;
  std::mt19937_64 a(3), b(3);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(10), hi = Eigen::Vector3d::Constant(-10);
  for (int i = 0; i < 2000; ++i) {
    const PlanarArm::Joints q = arm.sample_posture(a);
    EXPECT_EQ(q, arm.sample_posture(b));
    EXPECT_TRUE(arm.within_limits(q));
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  // Covers the ranges: within 1% of each limit.
  EXPECT_LT(lo[0], -kPi * 0.99);
  EXPECT_GT(hi[0], kPi * 0.99);
  EXPECT_LT(lo[2], -kPi / 2 * 0.99);
  EXPECT_GT(hi[2], kPi / 2 * 0.99);
}

TEST(PlanarArm, SegmentDistances) {
  const PlanarArm arm;
  const PlanarArm::Joints q(0, 0, 0);  // along the x axis to (1, 0)
  const Eigen::Vector3d d = arm.segment_distances(q, PlanarArm::Point(0.5, 0.2));
  EXPECT_NEAR(d[0], std::hypot(0.5 - 1.0 / 3, 0.2), 1e-12);
  EXPECT_NEAR(d[1], 0.2, 1e-12);
  EXPECT_NEAR(d[2], std::hypot(2.0 / 3 - 0.5, 0.2), 1e-12);
  EXPECT_NEAR(arm.segment_distance(q, PlanarArm::Point(1.5, 0)), 0.5, 1e-12);  // past the hand
}

TEST(PlanarArm, HandContact) {
  const PlanarArm arm;
  const PlanarArm::Joints q(0, 0, 0);  // hand at (1, 0)
  const double reach = lga::kObjectRadius + lga::kHandRadius;
  EXPECT_TRUE(arm.hand_contact(q, PlanarArm::Point(1 + reach - 1e-9, 0)));
  EXPECT_FALSE(arm.hand_contact(q, PlanarArm::Point(1 + reach + 1e-9, 0)));
  EXPECT_TRUE(arm.hand_contact(q, PlanarArm::Point(1, 0.15), 0.1, 0.05));
  EXPECT_FALSE(arm.hand_contact(q, PlanarArm::Point(1, 0.15), 0.1, 0.04));
  // "Hand inside the object": radius 0 for the hand.
  EXPECT_TRUE(arm.hand_contact(q, PlanarArm::Point(1.09, 0), 0.1, 0.0));
}

TEST(PlanarArm, ArmContact) {
  const PlanarArm arm;
  const PlanarArm::Joints q(0, 0, 0);
  const double r = lga::kObjectRadius + lga::kSegmentHalfwidth;  // 0.1 + 1/48
  // Beside the middle segment: arm contact without hand contact.
  EXPECT_TRUE(arm.arm_contact(q, PlanarArm::Point(0.5, r - 1e-9)));
  EXPECT_FALSE(arm.hand_contact(q, PlanarArm::Point(0.5, r - 1e-9)));
  EXPECT_FALSE(arm.arm_contact(q, PlanarArm::Point(0.5, r + 1e-9)));
  // Beyond the hand: only the (larger) hand disk touches.
  const PlanarArm::Point beyond(1 + r + 0.05, 0);
  EXPECT_GT((beyond - arm.hand(q)).norm(), r);
  EXPECT_TRUE(arm.hand_contact(q, beyond));
  EXPECT_TRUE(arm.arm_contact(q, beyond));
  // A larger margin reaches further.
  EXPECT_TRUE(arm.arm_contact(q, PlanarArm::Point(0.5, 0.2), 0.1, 0.11));
}

TEST(PlanarArm, BadParametersAndInputsThrow) {
  lga::ArmParams p;
  p.lengths[1] = 0.0;
  EXPECT_THROW(PlanarArm{p}, std::invalid_argument);
  p.lengths[1] = -1.0;
  EXPECT_THROW(PlanarArm{p}, std::invalid_argument);
  p.lengths[1] = std::nan("");
  EXPECT_THROW(PlanarArm{p}, std::invalid_argument);
  lga::ArmParams lim;
  lim.lower[2] = 2.0;
  EXPECT_THROW(PlanarArm{lim}, std::invalid_argument);
  try {
    lga::ArmParams bad;
    bad.lengths[2] = -0.5;
    PlanarArm a(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lengths[2]"), std::string::npos);
  }
  const PlanarArm arm;
  EXPECT_THROW(arm.hand(PlanarArm::Joints(0, std::nan(""), 0)), std::invalid_argument);
  EXPECT_THROW(arm.hand_contact(PlanarArm::Joints::Zero(), PlanarArm::Point(INFINITY, 0)), std::invalid_argument);
  EXPECT_THROW(arm.hand_contact(PlanarArm::Joints::Zero(), PlanarArm::Point(0, 0), -0.1), std::invalid_argument);
  EXPECT_THROW(arm.arm_contact(PlanarArm::Joints::Zero(), PlanarArm::Point(0, 0), 0.1, std::nan("")),
               std::invalid_argument);
}

}  // namespace

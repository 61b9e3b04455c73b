#include <gtest/gtest.h>

#include <cmath>

#include "lga/byte_stream.hpp"
#include "lga/reaching/object_motion.hpp"

using lga::ObjectMotion;
using lga::ObjectMotionParams;

TEST(ObjectMotion, StaysInUpperHalfAnnulusAndMovesContinuously) {
  ObjectMotion m(ObjectMotionParams(), 7);
  Eigen::Vector2d prev = m.position();
  EXPECT_TRUE(m.contains(prev));
  double rmin = 1e9, rmax = 0, ymin = 1e9;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d p = m.step();
    const double r = p.norm();
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
    ymin = std::min(ymin, p.y());
    ASSERT_GE(r, 0.4 - 1e-9) << "step " << i;
    ASSERT_LE(r, 0.9 + 1e-9) << "step " << i;
    ASSERT_GE(p.y(), -1e-9) << "step " << i;
    // Continuous: never more than `speed` from the previous position (equal on a straight segment).
    ASSERT_LE((p - prev).norm(), 0.02 + 1e-12) << "step " << i;
    prev = p;
  }
  EXPECT_GT(m.targets_drawn(), 50);
  // The path explores the region.
  EXPECT_LT(rmin, 0.5);
  EXPECT_GT(rmax, 0.8);
}

TEST(ObjectMotion, ConstantSpeedOnSegments) {
  ObjectMotion m(ObjectMotionParams(), 3);
  int exact = 0;
  Eigen::Vector2d prev = m.position();
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d p = m.step();
    if (std::abs((p - prev).norm() - 0.02) < 1e-12) ++exact;
    prev = p;
  }
  // Only steps that turn at a target are shorter as the crow flies.
  EXPECT_GT(exact, 1900);
}

TEST(ObjectMotion, DeterministicAndSeedDependent) {
  ObjectMotion a(ObjectMotionParams(), 11), b(ObjectMotionParams(), 11), c(ObjectMotionParams(), 12);
  for (int i = 0; i < 500; ++i) {
    a.step();
    b.step();
    c.step();
  }
  EXPECT_EQ(a.position(), b.position());
  EXPECT_TRUE(a == b);
  EXPECT_NE(a.position(), c.position());
}

TEST(ObjectMotion, TargetsUniformByArea) {
  // Uniform by area: P(|o| <= r) = (r^2 - r_min^2) / (r_max^2 - r_min^2); at the mid radius 0.65
  // this is 0.4; uniform in r would give 0.5. Start positions are draws of the same distribution.
  int inside = 0;
  const int n = 4000;
  for (int s = 0; s < n; ++s) {
    ObjectMotion m(ObjectMotionParams(), 1000 + s);
    if (m.position().norm() <= 0.65) ++inside;
  }
  const double frac = static_cast<double>(inside) / n;
  EXPECT_NEAR(frac, (0.65 * 0.65 - 0.16) / (0.81 - 0.16), 0.03);
}

TEST(ObjectMotion, WideSectorStaysInside) {
  ObjectMotionParams p;
  p.angle_min = -0.25 * M_PI;
  p.angle_max = 1.25 * M_PI;  // wider than pi: not convex, segments are checked against the rays
  ObjectMotion m(p, 5);
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector2d q = m.step();
    ASSERT_TRUE(m.contains(q)) << "step " << i << " at (" << q.x() << ", " << q.y() << ")";
  }
}

TEST(ObjectMotion, SaveLoadContinuesIdentically) {
  ObjectMotion a(ObjectMotionParams(), 21);
  for (int i = 0; i < 123; ++i) a.step();
  lga::ByteWriter w;
  a.save(w);
  ObjectMotion b(ObjectMotionParams(), 999);
  lga::ByteReader r(w.str(), "test");
  b.load(r);
  EXPECT_TRUE(a == b);
  for (int i = 0; i < 300; ++i) ASSERT_EQ(a.step(), b.step());
  // Truncated state is rejected with a clear error and leaves the object unchanged.
  const std::string cut = w.str().substr(0, w.str().size() - 5);
  lga::ByteReader rc(cut, "test");
  const Eigen::Vector2d before = b.position();
  EXPECT_THROW(b.load(rc), std::invalid_argument);
  EXPECT_EQ(b.position(), before);
}

TEST(ObjectMotion, BadParametersRaise) {
  auto make = [](auto set) {
    ObjectMotionParams p;
    set(p);
    return ObjectMotion(p, 0);
  };
  EXPECT_THROW(make([](ObjectMotionParams& p) { p.r_min = -0.1; }), std::invalid_argument);
  EXPECT_THROW(make([](ObjectMotionParams& p) { p.r_max = 0.3; }), std::invalid_argument);
  EXPECT_THROW(make([](ObjectMotionParams& p) { p.speed = 0.0; }), std::invalid_argument);
  EXPECT_THROW(make([](ObjectMotionParams& p) { p.angle_max = p.angle_min; }), std::invalid_argument);
  EXPECT_THROW(make([](ObjectMotionParams& p) { p.r_max = NAN; }), std::invalid_argument);
  try {
    make([](ObjectMotionParams& p) { p.r_min = -1.0; });
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("r_min"), std::string::npos);
  }
}

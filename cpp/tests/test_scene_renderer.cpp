#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "lga/reaching/scene_renderer.hpp"

namespace {

using lga::kPi;
using lga::PlanarArm;
using lga::SceneRenderer;

// Intensity-weighted centroid (col, row) of an image.
Eigen::Vector2d centroid(const cv::Mat& m) {
  double s = 0, sc = 0, sr = 0;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const double v = m.at<float>(r, c);
      s += v;
      sc += v * c;
      sr += v * r;
    }
  return Eigen::Vector2d(sc / s, sr / s);
}

TEST(SceneRenderer, PixelMapping) {
  const SceneRenderer ren;
  EXPECT_EQ(ren.to_pixel(PlanarArm::Point(0, 0)), Eigen::Vector2d(24, 24));
  EXPECT_EQ(ren.to_pixel(PlanarArm::Point(1, 0)), Eigen::Vector2d(48, 24));
  EXPECT_EQ(ren.to_pixel(PlanarArm::Point(0, 1)), Eigen::Vector2d(24, 0));
  EXPECT_EQ(ren.to_pixel(PlanarArm::Point(-0.5, -0.25)), Eigen::Vector2d(12, 30));
}

TEST(SceneRenderer, ImageTypeAndBufferReuse) {
  SceneRenderer ren;
  const cv::Mat& img = ren.render(PlanarArm::Joints(0.2, 0.3, 0.4), PlanarArm::Point(0.3, 0.4));
  EXPECT_EQ(img.type(), CV_32FC1);
  EXPECT_EQ(img.rows, 48);
  EXPECT_EQ(img.cols, 48);
  const uchar* p = img.data;
  std::mt19937_64 rng(1);
  for (int i = 0; i < 50; ++i) ren.render(ren.arm().sample_posture(rng), PlanarArm::Point(0.1 * i - 2, 0.5));
  EXPECT_EQ(ren.image().data, p);
  SceneRenderer copy(ren);
  EXPECT_NE(copy.image().data, ren.image().data);
  EXPECT_EQ(cv::norm(copy.image(), ren.image(), cv::NORM_INF), 0.0);
}

TEST(SceneRenderer, HandDiskCentredAtTheHand) {
  SceneRenderer ren;
  const PlanarArm::Joints q(0, kPi / 2, -kPi / 2);  // hand (2/3, 1/3) -> pixel (40, 16)
  const cv::Mat& img = ren.render(q);
  EXPECT_FLOAT_EQ(img.at<float>(16, 40), 0.5f);
  EXPECT_FLOAT_EQ(img.at<float>(16, 42), 0.5f);  // inside the 2.5-px disk
  EXPECT_FLOAT_EQ(img.at<float>(14, 40), 0.5f);
  EXPECT_FLOAT_EQ(img.at<float>(18, 40), 0.5f);
  // Outside the disk away from the last segment (which arrives from the left, along row 16): at
  // 4 px only OpenCV's anti-aliasing fringe, at 5 px nothing.
  EXPECT_LT(img.at<float>(16, 44), 0.01f);
  EXPECT_LT(img.at<float>(12, 40), 0.01f);
  EXPECT_LT(img.at<float>(20, 40), 0.01f);
  EXPECT_FLOAT_EQ(img.at<float>(16, 45), 0.0f);
  EXPECT_FLOAT_EQ(img.at<float>(11, 40), 0.0f);
  EXPECT_FLOAT_EQ(img.at<float>(21, 40), 0.0f);
  // The object layer is empty without an object.
  EXPECT_EQ(cv::countNonZero(ren.object_layer()), 0);
}

TEST(SceneRenderer, ArmLayerIsMaxCombinedAtHalfIntensity) {
  SceneRenderer ren;
  std::mt19937_64 rng(2);
  for (int i = 0; i < 200; ++i) {
    ren.render(ren.arm().sample_posture(rng));
    double mx = 0;
    cv::minMaxLoc(ren.arm_layer(), nullptr, &mx);
    EXPECT_LE(mx, 0.5 + 1e-6);  // segments crossing or meeting at a joint never exceed 0.5
    EXPECT_GE(mx, 0.5 - 1e-6);  // the hand disk's centre is fully covered
  }
}

TEST(SceneRenderer, AdditiveOverlapReachesOneAndAHalf) {
  SceneRenderer ren;
  const PlanarArm::Joints q(0, kPi / 2, -kPi / 2);
  const cv::Mat& img = ren.render(q, ren.arm().hand(q));
  EXPECT_FLOAT_EQ(img.at<float>(16, 40), 1.5f);
  cv::Mat sum = ren.arm_layer() + ren.object_layer();
  EXPECT_EQ(cv::norm(sum, img, cv::NORM_INF), 0.0);
  double mx = 0;
  cv::minMaxLoc(ren.object_layer(), nullptr, &mx);
  EXPECT_FLOAT_EQ(static_cast<float>(mx), 1.0f);
}

TEST(SceneRenderer, HandIntensityOfItsOwnScalesOnlyTheHandDisk) {
  // A = max(segments · 0.5, hand · 1.0) = max(the arm without its hand disk, 2 · the hand disk alone),
  // exactly (the scales differ by a power of 2); at the arm's own intensity nothing changes.
  lga::RenderParams bright, no_hand, hand_only, same;
  bright.hand_intensity = 1.0;
  no_hand.hand_radius_px = 0.0;
  hand_only.arm_intensity = 0.0;
  same.hand_intensity = same.arm_intensity;
  SceneRenderer rb(PlanarArm(), bright), rn(PlanarArm(), no_hand), rh(PlanarArm(), hand_only), rs(PlanarArm(), same),
      rd;
  std::mt19937_64 rng(5);
  for (int i = 0; i < 50; ++i) {
    const PlanarArm::Joints q = rb.arm().sample_posture(rng);
    const PlanarArm::Point o = rb.arm().hand(q);
    rb.render(q, o);
    rn.render(q, o);
    rh.render(q, o);
    cv::Mat expect = cv::max(rn.arm_layer(), 2.0 * rh.arm_layer());
    EXPECT_EQ(cv::norm(rb.arm_layer(), expect, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(rb.image(), rb.arm_layer() + rb.object_layer(), cv::NORM_INF), 0.0);
    double mx = 0;
    cv::minMaxLoc(rb.arm_layer(), nullptr, &mx);
    EXPECT_FLOAT_EQ(static_cast<float>(mx), 1.0f);  // the hand disk's centre
    EXPECT_EQ(cv::norm(rs.render(q, o), rd.render(q, o), cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(rb.params().hand_intensity, 1.0);
  EXPECT_EQ(rd.params().hand_intensity, rd.params().arm_intensity);
}

TEST(SceneRenderer, ObjectDiskHasSubPixelPosition) {
  SceneRenderer ren;
  const PlanarArm::Joints far(kPi, 0, 0);  // arm along −x, far from the object
  double prev = -1;
  for (double dx : {0.0, 0.25 / 24, 0.5 / 24, 0.75 / 24}) {
    const PlanarArm::Point o(0.3 + dx, 0.2);
    ren.render(far, o);
    const Eigen::Vector2d c = centroid(ren.object_layer());
    EXPECT_NEAR(c.x(), ren.to_pixel(o).x(), 0.1);
    EXPECT_NEAR(c.y(), ren.to_pixel(o).y(), 0.1);
    if (prev >= 0) {
      EXPECT_NEAR(c.x() - prev, 0.25, 0.1);  // quarter-pixel steps are resolved
    }
    prev = c.x();
    // OpenCV's anti-aliased disk of radius 2.4 covers about π·(2.4 + 0.2)² (its AA edge is wide).
    const double area = cv::sum(ren.object_layer())[0];
    EXPECT_GT(area, kPi * 2.4 * 2.4);
    EXPECT_LT(area, kPi * 2.7 * 2.7);
  }
}

TEST(SceneRenderer, OutsideTheImageIsSafe) {
  lga::ArmParams p;
  p.lengths = Eigen::Vector3d(1e6, 1e6, 1e6);
  SceneRenderer ren{PlanarArm(p)};
  const cv::Mat& img = ren.render(PlanarArm::Joints(0.3, 0.1, -0.2), PlanarArm::Point(1e12, -1e12));
  EXPECT_TRUE(cv::checkRange(img));
  EXPECT_EQ(cv::countNonZero(ren.object_layer()), 0);
  // The first segment still crosses the image from the centre.
  EXPECT_GT(cv::countNonZero(ren.arm_layer()), 10);
  // Object just outside the border: its anti-aliased fringe may touch, nothing breaks.
  SceneRenderer d;
  d.render(PlanarArm::Joints(0, 0, 0), PlanarArm::Point(1.05, 1.05));
  EXPECT_TRUE(cv::checkRange(d.image()));
}

TEST(SceneRenderer, BadParametersThrow) {
  lga::RenderParams p;
  p.size = 47;
  EXPECT_THROW(SceneRenderer(PlanarArm(), p), std::invalid_argument);
  p = lga::RenderParams();
  p.pixels_per_unit = 0;
  EXPECT_THROW(SceneRenderer(PlanarArm(), p), std::invalid_argument);
  p = lga::RenderParams();
  p.hand_radius_px = -1;
  EXPECT_THROW(SceneRenderer(PlanarArm(), p), std::invalid_argument);
  p = lga::RenderParams();
  p.arm_intensity = std::nan("");
  EXPECT_THROW(SceneRenderer(PlanarArm(), p), std::invalid_argument);
  p = lga::RenderParams();
  p.hand_intensity = -0.1;
  try {
    SceneRenderer bad(PlanarArm(), p);
    ADD_FAILURE() << "a negative hand_intensity was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hand_intensity"), std::string::npos) << e.what();
  }
  SceneRenderer ren;
  EXPECT_THROW(ren.render(PlanarArm::Joints(0, 0, 0), PlanarArm::Point(std::nan(""), 0)), std::invalid_argument);
  EXPECT_THROW(ren.render(PlanarArm::Joints(INFINITY, 0, 0)), std::invalid_argument);
}

}  // namespace

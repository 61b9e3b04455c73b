#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "lga/reaching/saliency_reward.hpp"

namespace {

using lga::kPi;
using lga::PlanarArm;
using lga::SaliencyReward;

double max_abs(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_INF); }

// Object uniform by area in the upper half-annulus 0.4 <= |o| <= 0.9.
PlanarArm::Point sample_object(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double r = std::sqrt(0.16 + u(rng) * (0.81 - 0.16)), a = kPi * u(rng);
  return PlanarArm::Point(r * std::cos(a), r * std::sin(a));
}

TEST(SaliencyReward, PipelineMatchesOpenCV) {
  SaliencyReward s;
  std::mt19937_64 rng(11);
  for (int t = 0; t < 20; ++t) {
    const double r = s.reward(s.renderer().arm().sample_posture(rng), sample_object(rng));
    // Pyramid sizes and levels: L(k+1) = pyrDown(Lk).
    const int sizes[5] = {48, 24, 12, 6, 3};
    cv::Mat L = s.renderer().image().clone();
    EXPECT_EQ(max_abs(s.level(0), L), 0.0);
    for (int k = 1; k < 5; ++k) {
      cv::Mat next;
      cv::pyrDown(L, next);
      L = next;
      ASSERT_EQ(s.level(k).rows, sizes[k]);
      EXPECT_EQ(max_abs(s.level(k), L), 0.0);
      cv::Mat U = L;
      for (int j = 0; j < k; ++j) {
        cv::Mat up;
        cv::pyrUp(U, up);
        U = up;
      }
      EXPECT_EQ(max_abs(s.upsampled(k), U), 0.0);
    }
    // S = Σ_{i<j} |Ui − Uj|.
    cv::Mat S = cv::Mat::zeros(48, 48, CV_32F), d;
    for (int i = 0; i < 5; ++i)
      for (int j = i + 1; j < 5; ++j) {
        cv::absdiff(s.upsampled(i), s.upsampled(j), d);
        S += d;
      }
    EXPECT_LT(max_abs(s.saliency(), S), 1e-6);
    // Ŝ = GaussianBlur(S, σ = 10, BORDER_CONSTANT): the matrix form agrees with OpenCV.
    cv::Mat B;
    cv::GaussianBlur(s.saliency(), B, cv::Size(0, 0), 10.0, 10.0, cv::BORDER_CONSTANT);
    EXPECT_LT(max_abs(s.smoothed(), B), 1e-6);
    double mx = 0;
    cv::Point loc;
    cv::minMaxLoc(s.smoothed(), nullptr, &mx, nullptr, &loc);
    EXPECT_EQ(s.max_saliency(), mx);
    EXPECT_EQ(s.argmax(), loc);
    EXPECT_DOUBLE_EQ(r, mx / lga::kSaliencyNormaliser);
  }
}

TEST(SaliencyReward, MirroredBorderOptionMatchesOpenCVDefault) {
  lga::SaliencyParams p;
  p.constant_border = false;
  SaliencyReward s(lga::SceneRenderer(), p);
  s.reward(PlanarArm::Joints(0.4, 0.3, 0.2), PlanarArm::Point(0.6, 0.5));
  cv::Mat B;
  cv::GaussianBlur(s.saliency(), B, cv::Size(0, 0), 10.0, 10.0, cv::BORDER_DEFAULT);
  EXPECT_EQ(max_abs(s.smoothed(), B), 0.0);
  SaliencyReward z;
  z.reward(PlanarArm::Joints(0.4, 0.3, 0.2), PlanarArm::Point(0.6, 0.5));
  EXPECT_GT(s.max_saliency(), z.max_saliency());  // the mirrored border adds saliency
}

TEST(SaliencyReward, AllocationFree) {
  SaliencyReward s;
  s.reward(PlanarArm::Joints(0, 0, 0), PlanarArm::Point(0.5, 0.5));
  std::vector<const uchar*> ptrs;
  for (int k = 0; k < 5; ++k) {
    ptrs.push_back(s.level(k).data);
    ptrs.push_back(s.upsampled(k).data);
  }
  ptrs.push_back(s.saliency().data);
  ptrs.push_back(s.smoothed().data);
  ptrs.push_back(s.renderer().image().data);
  std::mt19937_64 rng(5);
  for (int t = 0; t < 100; ++t) s.reward(s.renderer().arm().sample_posture(rng), sample_object(rng));
  cv::Mat d64(48, 48, CV_64F, cv::Scalar(0.25));
  s.score(d64);
  std::vector<const uchar*> after;
  for (int k = 0; k < 5; ++k) {
    after.push_back(s.level(k).data);
    after.push_back(s.upsampled(k).data);
  }
  after.push_back(s.saliency().data);
  after.push_back(s.smoothed().data);
  after.push_back(s.renderer().image().data);
  EXPECT_EQ(ptrs, after);
  SaliencyReward copy(s);
  EXPECT_NE(copy.smoothed().data, s.smoothed().data);
  EXPECT_EQ(copy.score(d64), s.score(d64));
}

TEST(SaliencyReward, DegenerateImagesAreFinite) {
  SaliencyReward s;
  EXPECT_EQ(s.score(cv::Mat::zeros(48, 48, CV_32F)), 0.0);
  const double c = s.score(cv::Mat(48, 48, CV_32F, cv::Scalar(1.0)));
  EXPECT_TRUE(std::isfinite(c));
  EXPECT_LT(c, 1e-5);  // a constant image has no centre-surround contrast
  EXPECT_TRUE(std::isfinite(s.reward(PlanarArm::Joints(0.1, 0.2, 0.3))));  // no object
  lga::ArmParams far;
  far.lengths = Eigen::Vector3d(1e3, 1e3, 1e3);
  SaliencyReward outside{lga::SceneRenderer(PlanarArm(far))};
  const double r = outside.reward(PlanarArm::Joints(0, 0, 0), PlanarArm::Point(50, 50));
  EXPECT_TRUE(std::isfinite(r));
  cv::Mat spike = cv::Mat::zeros(48, 48, CV_32F);
  spike.at<float>(0, 0) = 1e6f;
  EXPECT_TRUE(std::isfinite(s.score(spike)));
}

TEST(SaliencyReward, BadImagesThrow) {
  SaliencyReward s;
  EXPECT_THROW(s.score(cv::Mat::zeros(47, 48, CV_32F)), std::invalid_argument);
  EXPECT_THROW(s.score(cv::Mat::zeros(48, 48, CV_8U)), std::invalid_argument);
  EXPECT_THROW(s.score(cv::Mat::zeros(48, 48, CV_32FC3)), std::invalid_argument);
  EXPECT_THROW(s.score(cv::Mat()), std::invalid_argument);
  cv::Mat nan = cv::Mat::zeros(48, 48, CV_32F);
  nan.at<float>(3, 4) = std::nanf("");
  EXPECT_THROW(s.score(nan), std::invalid_argument);
  try {
    s.score(cv::Mat::zeros(24, 48, CV_32F));
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("48x48"), std::string::npos);
  }
  EXPECT_THROW(s.level(5), std::out_of_range);
  EXPECT_THROW(s.upsampled(-1), std::out_of_range);
}

TEST(SaliencyReward, BadParametersThrow) {
  lga::SaliencyParams p;
  p.sigma = 0;
  EXPECT_THROW(SaliencyReward(lga::SceneRenderer(), p), std::invalid_argument);
  p = lga::SaliencyParams();
  p.normaliser = -1;
  EXPECT_THROW(SaliencyReward(lga::SceneRenderer(), p), std::invalid_argument);
  p = lga::SaliencyParams();
  p.levels = 1;
  EXPECT_THROW(SaliencyReward(lga::SceneRenderer(), p), std::invalid_argument);
  p = lga::SaliencyParams();
  p.levels = 6;  // 48 is not divisible by 32
  EXPECT_THROW(SaliencyReward(lga::SceneRenderer(), p), std::invalid_argument);
}

TEST(SaliencyReward, BatchedRewardsAgreeAndValidate) {
  SaliencyReward s;
  std::mt19937_64 rng(9);
  lga::RowMatrix Q(30, 3), O(30, 2);
  for (int i = 0; i < 30; ++i) {
    const PlanarArm::Joints q = s.renderer().arm().sample_posture(rng);
    const PlanarArm::Point o = sample_object(rng);
    for (int k = 0; k < 3; ++k) Q(i, k) = q[k];
    for (int k = 0; k < 2; ++k) O(i, k) = o[k];
  }
  const lga::Vector r = s.rewards(Q, O);
  const lga::Vector r1 = s.rewards(Q, O.topRows(1));
  for (int i = 0; i < 30; ++i) {
    const PlanarArm::Joints q(Q(i, 0), Q(i, 1), Q(i, 2));
    const PlanarArm::Point o(O(i, 0), O(i, 1)), o0(O(0, 0), O(0, 1));
    EXPECT_EQ(r[i], s.reward(q, o));
    EXPECT_EQ(r1[i], s.reward(q, o0));
  }
  const lga::Vector rp = s.rewards_parallel(Q, O, 3);  // 30 rows: one thread (>= 64 rows each)
  EXPECT_EQ((rp - r).cwiseAbs().maxCoeff(), 0.0);
  lga::RowMatrix Qb(300, 3);
  for (int i = 0; i < 300; ++i)
    for (int k = 0; k < 3; ++k) Qb(i, k) = Q(i % 30, k);
  const lga::Vector rb = s.rewards_parallel(Qb, O.topRows(1), 3);  // three threads
  for (int i = 0; i < 300; ++i) EXPECT_EQ(rb[i], r1[i % 30]);
  EXPECT_THROW(s.rewards_parallel(Q, O, 0), std::invalid_argument);
  lga::RowMatrix Qnan = Qb;
  Qnan(250, 0) = NAN;
  EXPECT_THROW(s.rewards_parallel(Qnan, O.topRows(1), 3), std::invalid_argument);
  EXPECT_THROW(s.rewards(Q.leftCols(2), O), std::invalid_argument);
  EXPECT_THROW(s.rewards(Q, O.topRows(2)), std::invalid_argument);
  lga::RowMatrix bad = Q;
  bad(3, 1) = NAN;
  EXPECT_THROW(s.rewards(bad, O), std::invalid_argument);
}

// The acceptance test in miniature (the full 50 × 5000 version runs in pytest): the best of
// 1000 random postures has the hand inside the object for at least 8 of 10 objects (47 of 50 in
// a Python run with 1000 postures; 50 of 50 with 5000), and
// hand contact scores above arm-only contact above no contact.
TEST(SaliencyReward, MaximumSitsAtTheHand) {
  SaliencyReward s;
  const PlanarArm& arm = s.renderer().arm();
  std::mt19937_64 rng(2026);
  int inside = 0;
  std::vector<double> hand, armonly, none;
  for (int t = 0; t < 10; ++t) {
    const PlanarArm::Point o = sample_object(rng);
    double best = -1;
    PlanarArm::Joints qbest;
    for (int i = 0; i < 1000; ++i) {
      const PlanarArm::Joints q = arm.sample_posture(rng);
      const double r = s.reward(q, o);
      EXPECT_GE(r, 0.0);
      EXPECT_LE(r, 1.1);
      if (r > best) best = r, qbest = q;
      if (arm.hand_contact(q, o))
        hand.push_back(r);
      else if (arm.arm_contact(q, o))
        armonly.push_back(r);
      else
        none.push_back(r);
    }
    inside += (arm.hand(qbest) - o).norm() <= 0.1;
  }
  EXPECT_GE(inside, 8);
  std::printf("best posture with the hand inside the object: %d of 10\n", inside);
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  ASSERT_FALSE(hand.empty());
  ASSERT_FALSE(armonly.empty());
  EXPECT_GT(median(hand), median(armonly));
  EXPECT_GT(median(armonly), median(none));
}

}  // namespace

// The camera image of the reaching experiment (docs/design/reaching.md §2): a 48×48 float image of
// the planar arm and the object, background 0.
//
//   world → pixel: col = c0 + s·x, row = c0 − s·y   (c0 = size/2 = 24, s = 24 px per world unit)
//   arm layer    A = max(3 segments as 1-px anti-aliased lines · 0.5, hand disk of radius 2.5 px · 0.5)
//                (the hand's intensity is a parameter of its own, by default the segments')
//   object layer B = object disk of radius 2.4 px · 1.0
//   image        I = A + B        (additive: the hand over the object reaches 1.5; no occlusion)
//
// Drawing uses OpenCV's cv::line / cv::circle with LINE_AA and 4 fractional bits (sub-pixel
// precision). OpenCV's anti-aliasing only works on 8-bit images (on CV_32F LINE_AA silently falls
// back to aliased 8-connected drawing), so every primitive is drawn at 255 into its own 8-bit
// buffer, the segments are combined by a per-pixel max, the hand disk is kept apart, and they are scaled by
// intensity/255 into the float image. Primitives are clipped in double precision first, so any
// finite posture or object position (also far outside the image) is safe.
//
// All buffers are allocated once in the constructor and reused: render() allocates nothing. A
// SceneRenderer is not thread-safe (it writes its buffers); copies get their own buffers, so one
// copy per thread is the way to render in parallel.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "lga/reaching/planar_arm.hpp"

namespace lga {

struct RenderParams {
  int size = 48;                  // image side in pixels (> 0, even)
  double pixels_per_unit = 24.0;  // s: pixels per world unit (> 0); [−1, 1]² fills the 48×48 image
  double hand_radius_px = 2.5;    // hand disk radius [px] (>= 0)
  double object_radius_px = 2.4;  // object disk radius [px] (>= 0), = 0.1 world units
  double arm_intensity = 0.5;     // intensity of the segments (finite, >= 0)
  double hand_intensity = 0.5;    // intensity of the hand disk (finite, >= 0); the arm's by default
  double object_intensity = 1.0;  // intensity of the object disk (finite, >= 0)

  // Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class SceneRenderer {
 public:
  using Joints = PlanarArm::Joints;
  using Point = PlanarArm::Point;

  explicit SceneRenderer(const PlanarArm& arm = PlanarArm(), const RenderParams& params = RenderParams());
  // Copies get fresh buffers of their own (cv::Mat copies would share pixel data).
  SceneRenderer(const SceneRenderer& other);
  SceneRenderer& operator=(const SceneRenderer& other);
  SceneRenderer(SceneRenderer&&) noexcept = default;
  SceneRenderer& operator=(SceneRenderer&&) noexcept = default;

  const PlanarArm& arm() const noexcept { return arm_; }
  const RenderParams& params() const noexcept { return params_; }
  int size() const noexcept { return params_.size; }

  // Pixel coordinates (col, row) of a world point: (c0 + s·x, c0 − s·y).
  Eigen::Vector2d to_pixel(const Point& x) const;

  // Render arm posture q (not clipped here: pass arm().clip(q) for an executed action) and the
  // object at o. Returns the internal CV_32F image (valid until the next call; clone to keep it).
  const cv::Mat& render(const Joints& q, const Point& o);
  // The arm alone (object absent).
  const cv::Mat& render(const Joints& q);

  // Layers of the last render (CV_32F, size×size): arm layer A, object layer B, image I = A + B.
  const cv::Mat& arm_layer() const noexcept { return arm_f_; }
  const cv::Mat& object_layer() const noexcept { return object_f_; }
  const cv::Mat& image() const noexcept { return image_; }

 private:
  void allocate();
  void draw_arm(const Joints& q);
  void draw_object(const Point* o);
  void compose();

  PlanarArm arm_;
  RenderParams params_;
  cv::Mat arm8_;      // CV_8U: max of the segments (255 = full coverage)
  cv::Mat prim8_;     // CV_8U: scratch for one primitive
  cv::Mat hand8_;     // CV_8U: hand disk
  cv::Mat object8_;   // CV_8U: object disk
  cv::Mat arm_f_;     // CV_32F arm layer
  cv::Mat object_f_;  // CV_32F object layer
  cv::Mat image_;     // CV_32F image
};

}  // namespace lga

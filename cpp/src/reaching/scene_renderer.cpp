#include "lga/reaching/scene_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

#include "lga/errors.hpp"

namespace lga {

namespace {

constexpr int kShift = 4;               // fractional bits of the drawing coordinates
constexpr double kScale = 1 << kShift;  // 16 sub-pixel steps per pixel
constexpr double kMarginPx = 4.0;       // clip primitives to the image grown by this margin

cv::Point fixed_point(double col, double row) {
  return cv::Point(static_cast<int>(std::lround(col * kScale)), static_cast<int>(std::lround(row * kScale)));
}

// Liang–Barsky: clip the segment p0–p1 (pixel coordinates) to [lo, hi]²; false when nothing is left.
bool clip_segment(Eigen::Vector2d& p0, Eigen::Vector2d& p1, double lo, double hi) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = p1 - p0;
  for (int axis = 0; axis < 2; ++axis) {
    const double p[2] = {-d[axis], d[axis]};
    const double q[2] = {p0[axis] - lo, hi - p0[axis]};
    for (int s = 0; s < 2; ++s) {
      if (p[s] == 0.0) {
        if (q[s] < 0.0) return false;  // parallel to this edge and outside
      } else {
        const double t = q[s] / p[s];
        if (p[s] < 0.0)
          t0 = std::max(t0, t);
        else
          t1 = std::min(t1, t);
      }
    }
  }
  if (t0 > t1) return false;
  const Eigen::Vector2d a = p0 + t0 * d, b = p0 + t1 * d;
  p0 = a;
  p1 = b;
  return true;
}

// Zero a continuous buffer (cv::Mat::setTo first builds a 1024-element pattern byte by byte, which
// cost more than the drawing itself at 48×48).
void clear(cv::Mat& m) { std::memset(m.data, 0, m.total() * m.elemSize()); }

// a = max(a, b) per pixel (continuous CV_8U buffers of the same size).
void max_into(cv::Mat& a, const cv::Mat& b) {
  uchar* pa = a.ptr<uchar>(0);
  const uchar* pb = b.ptr<uchar>(0);
  const size_t n = a.total();
  for (size_t i = 0; i < n; ++i) pa[i] = std::max(pa[i], pb[i]);
}

// True when a disk of radius r (px) centred at c can touch the image [0, size−1]² (with a 1-px AA fringe).
bool disk_visible(const Eigen::Vector2d& c, double r, int size) {
  const double lo = -r - 1.0, hi = size - 1 + r + 1.0;
  return c.x() >= lo && c.x() <= hi && c.y() >= lo && c.y() <= hi;
}

}  // namespace

void RenderParams::validate() const {
  require(size > 0 && size % 2 == 0 && size <= 4096, "size must be a positive even number <= 4096, got ", size);
  require(std::isfinite(pixels_per_unit) && pixels_per_unit > 0.0, "pixels_per_unit must be finite and > 0, got ",
          pixels_per_unit);
  require(std::isfinite(hand_radius_px) && hand_radius_px >= 0.0 && hand_radius_px <= size,
          "hand_radius_px must be finite, >= 0 and <= size, got ", hand_radius_px);
  require(std::isfinite(object_radius_px) && object_radius_px >= 0.0 && object_radius_px <= size,
          "object_radius_px must be finite, >= 0 and <= size, got ", object_radius_px);
  require(std::isfinite(arm_intensity) && arm_intensity >= 0.0, "arm_intensity must be finite and >= 0, got ",
          arm_intensity);
  require(std::isfinite(hand_intensity) && hand_intensity >= 0.0, "hand_intensity must be finite and >= 0, got ",
          hand_intensity);
  require(std::isfinite(object_intensity) && object_intensity >= 0.0, "object_intensity must be finite and >= 0, got ",
          object_intensity);
}

SceneRenderer::SceneRenderer(const PlanarArm& arm, const RenderParams& params) : arm_(arm), params_(params) {
  params_.validate();
  allocate();
}

SceneRenderer::SceneRenderer(const SceneRenderer& other) : arm_(other.arm_), params_(other.params_) {
  allocate();
  other.image_.copyTo(image_);
  other.arm_f_.copyTo(arm_f_);
  other.object_f_.copyTo(object_f_);
}

SceneRenderer& SceneRenderer::operator=(const SceneRenderer& other) {
  if (this != &other) {
    SceneRenderer tmp(other);
    *this = std::move(tmp);
  }
  return *this;
}

void SceneRenderer::allocate() {
  const int n = params_.size;
  arm8_ = cv::Mat::zeros(n, n, CV_8UC1);
  prim8_ = cv::Mat::zeros(n, n, CV_8UC1);
  hand8_ = cv::Mat::zeros(n, n, CV_8UC1);
  object8_ = cv::Mat::zeros(n, n, CV_8UC1);
  arm_f_ = cv::Mat::zeros(n, n, CV_32FC1);
  object_f_ = cv::Mat::zeros(n, n, CV_32FC1);
  image_ = cv::Mat::zeros(n, n, CV_32FC1);
}

Eigen::Vector2d SceneRenderer::to_pixel(const Point& x) const {
  const double c0 = 0.5 * params_.size, s = params_.pixels_per_unit;
  return Eigen::Vector2d(c0 + s * x.x(), c0 - s * x.y());  // col = 24 + 24x, row = 24 − 24y
}

void SceneRenderer::draw_arm(const Joints& q) {
  const PlanarArm::JointPositions p = arm_.joints(q);  // validates q
  const int n = params_.size;
  const double lo = -kMarginPx, hi = n - 1 + kMarginPx;
  clear(arm8_);
  // Three segments, each a 1-px anti-aliased line in its own buffer, combined by max.
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector2d a = to_pixel(p.col(k)), b = to_pixel(p.col(k + 1));
    if (!clip_segment(a, b, lo, hi)) continue;
    clear(prim8_);
    cv::line(prim8_, fixed_point(a.x(), a.y()), fixed_point(b.x(), b.y()), cv::Scalar(255), 1, cv::LINE_AA, kShift);
    max_into(arm8_, prim8_);
  }
  // Hand disk of radius 2.5 px, in its own buffer: compose() scales it by the hand's intensity.
  clear(hand8_);
  const Eigen::Vector2d h = to_pixel(p.col(3));
  if (params_.hand_radius_px > 0.0 && disk_visible(h, params_.hand_radius_px, n))
    cv::circle(hand8_, fixed_point(h.x(), h.y()), static_cast<int>(std::lround(params_.hand_radius_px * kScale)),
               cv::Scalar(255), cv::FILLED, cv::LINE_AA, kShift);
}

void SceneRenderer::draw_object(const Point* o) {
  clear(object8_);
  if (o == nullptr) return;
  const Eigen::Vector2d c = to_pixel(*o);
  if (params_.object_radius_px > 0.0 && disk_visible(c, params_.object_radius_px, params_.size))
    cv::circle(object8_, fixed_point(c.x(), c.y()), static_cast<int>(std::lround(params_.object_radius_px * kScale)),
               cv::Scalar(255), cv::FILLED, cv::LINE_AA, kShift);
}

void SceneRenderer::compose() {
  // B = 1.0 · object coverage, I = A + B (into the preallocated buffers).
  const float sa = static_cast<float>(params_.arm_intensity / 255.0);
  const float so = static_cast<float>(params_.object_intensity / 255.0);
  const uchar* a8 = arm8_.ptr<uchar>(0);
  const uchar* o8 = object8_.ptr<uchar>(0);
  float* A = arm_f_.ptr<float>(0);
  float* B = object_f_.ptr<float>(0);
  float* I = image_.ptr<float>(0);
  const size_t n = image_.total();
  // A = max(segments · arm_intensity, hand disk · hand_intensity). At equal intensities this is
  // the scaled max of the two coverages, bit for bit (scaling by a positive float is monotone).
  const float sh = static_cast<float>(params_.hand_intensity / 255.0);
  const uchar* h8 = hand8_.ptr<uchar>(0);
  for (size_t i = 0; i < n; ++i) {
    A[i] = std::max(sa * a8[i], sh * h8[i]);
    B[i] = so * o8[i];
    I[i] = A[i] + B[i];
  }
}

const cv::Mat& SceneRenderer::render(const Joints& q, const Point& o) {
  require_finite(o.transpose(), "o");
  draw_arm(q);
  draw_object(&o);
  compose();
  return image_;
}

const cv::Mat& SceneRenderer::render(const Joints& q) {
  draw_arm(q);
  draw_object(nullptr);
  compose();
  return image_;
}

}  // namespace lga

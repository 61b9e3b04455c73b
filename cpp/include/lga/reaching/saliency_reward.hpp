// The visual-saliency reward of the reaching experiment (paper Sec. V; docs/design/reaching.md §3 "Saliency
// reward"): a centre-surround saliency over a Gaussian pyramid of the camera image, smoothed by a
// wide Gaussian "visual field", whose maximum is the reward.
//
//   L0 = I, L(k+1) = pyrDown(Lk), k = 0..3           (48, 24, 12, 6, 3 px)
//   Uk = pyrUp^k(Lk)                                  (each level back to 48×48)
//   S  = Σ_{i<j} |Ui − Uj|                             (10 pairs)
//   Ŝ  = GaussianBlur(S, σ = 10, BORDER_CONSTANT)     (zero outside the image)
//   r  = max(Ŝ) / C                                    (C frozen: see kSaliencyNormaliser)
//
// The three choices that make the maximum sit at the hand (hand disk, additive layers, zero border)
// are explained in docs/saliency.md.
//
// score(image) validates its input and runs on preallocated buffers: no allocation per call (the
// data pointers of all intermediate maps stay the same). A SaliencyReward is not thread-safe;
// copies get their own buffers (one copy per thread). By default the constructor calls
// cv::setNumThreads(1) (a process-wide OpenCV setting): a 48×48 image is far too small for
// OpenCV's internal threading to pay off, and parallelism belongs to independent trials.
#pragma once

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>

#include "lga/reaching/planar_arm.hpp"
#include "lga/reaching/scene_renderer.hpp"
#include "lga/types.hpp"

namespace lga {

// C: the default normaliser of the reward, measured once for SceneRenderer's default geometry (see
// docs/saliency.md and studies/saliency_normaliser.py for the procedure and the number).
// Measured with studies/saliency_normaliser.py --objects 400 --postures 2000 --seed 0: the 99th
// percentile of max Ŝ over the 33,067 of 800,000 random scenes with hand contact was 0.6440
// (median 0.588); the largest reward over all 800,000 scenes is then 1.049.
inline constexpr double kSaliencyNormaliser = 0.644;

struct SaliencyParams {
  int levels = 5;                           // pyramid levels L0..L(levels−1) (2..8); 48 px needs ≤ 5
  double sigma = 10.0;                      // σ of the visual-field blur [px] (> 0)
  bool constant_border = true;              // BORDER_CONSTANT (zero outside) for the blur; false = OpenCV default
  double normaliser = kSaliencyNormaliser;  // C (> 0)
  bool single_threaded = true;              // call cv::setNumThreads(1) in the constructor

  // Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class SaliencyReward {
 public:
  using Joints = PlanarArm::Joints;
  using Point = PlanarArm::Point;
  static constexpr int kMaxLevels = 8;

  explicit SaliencyReward(const SceneRenderer& renderer = SceneRenderer(),
                          const SaliencyParams& params = SaliencyParams());
  SaliencyReward(const SaliencyReward& other);
  SaliencyReward& operator=(const SaliencyReward& other);
  SaliencyReward(SaliencyReward&&) noexcept = default;
  SaliencyReward& operator=(SaliencyReward&&) noexcept = default;

  const SaliencyParams& params() const noexcept { return params_; }
  SceneRenderer& renderer() noexcept { return renderer_; }
  const SceneRenderer& renderer() const noexcept { return renderer_; }
  int size() const noexcept { return renderer_.size(); }

  // r = max(Ŝ) / C for a size×size single-channel CV_32F (or CV_64F, converted) image. Throws
  // std::invalid_argument for a wrong size, type or channel count and for non-finite pixels.
  double score(const cv::Mat& image);
  // max(Ŝ) of the last call (before division by C).
  double max_saliency() const noexcept { return max_; }
  // Pixel (col, row) of the maximum of Ŝ in the last call.
  cv::Point argmax() const noexcept { return argmax_; }

  // Render posture q with the object at o (or absent) and score the image.
  double reward(const Joints& q, const Point& o);
  double reward(const Joints& q);

  // Batched rewards: row i of Q (N×3) with row i of O (N×2), or with the single row of O (1×2)
  // for every posture. Throws std::invalid_argument for bad shapes or non-finite values.
  Vector rewards(const Eigen::Ref<const RowMatrix>& Q, const Eigen::Ref<const RowMatrix>& O);
  // The same rewards computed by n_threads std::threads (>= 1), each on its own copy of this
  // object (own buffers) over a contiguous block of rows; this object is not modified. Results are
  // identical to rewards(); exceptions of a worker are rethrown here.
  Vector rewards_parallel(const Eigen::Ref<const RowMatrix>& Q, const Eigen::Ref<const RowMatrix>& O,
                          int n_threads) const;

  // Intermediate maps of the last call (CV_32F), for pictures: pyramid level Lk (k < levels),
  // level Uk brought back to size×size, saliency S and smoothed saliency Ŝ.
  const cv::Mat& level(int k) const;
  const cv::Mat& upsampled(int k) const;
  const cv::Mat& saliency() const noexcept { return saliency_; }
  const cv::Mat& smoothed() const noexcept { return smoothed_; }

 private:
  void allocate();
  double score_unchecked(const cv::Mat& image);
  void blur_constant_border();  // Ŝ = G S Gᵀ from saliency_ into smoothed_

  SceneRenderer renderer_;
  SaliencyParams params_;
  std::array<cv::Mat, kMaxLevels> pyr_;  // Lk
  std::array<cv::Mat, kMaxLevels> up_;   // Uk (size×size)
  std::array<cv::Mat, kMaxLevels> tmp_;  // scratch for the pyrUp chains (one per intermediate size)
  cv::Mat input_;                        // CV_32F copy when the caller passes CV_64F
  cv::Mat diff_;                         // |Ui − Uj| scratch
  cv::Mat saliency_;                     // S
  cv::Mat smoothed_;                     // Ŝ
  cv::Mat blur_tmp_;                     // S Gᵀ (row pass of the blur)
  cv::Mat blur_matrix_;                  // G (n×n, symmetric): the σ-blur with zero border
  double max_ = 0.0;
  cv::Point argmax_{0, 0};
};

}  // namespace lga

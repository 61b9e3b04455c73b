#include "lga/reaching/saliency_reward.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>
#include <thread>
#include <vector>

#include "lga/errors.hpp"

namespace lga {

void SaliencyParams::validate() const {
  require(levels >= 2 && levels <= SaliencyReward::kMaxLevels, "levels must be in [2, ", SaliencyReward::kMaxLevels,
          "], got ", levels);
  require(std::isfinite(sigma) && sigma > 0.0, "sigma must be finite and > 0, got ", sigma);
  require(std::isfinite(normaliser) && normaliser > 0.0, "normaliser must be finite and > 0, got ", normaliser);
}

SaliencyReward::SaliencyReward(const SceneRenderer& renderer, const SaliencyParams& params)
    : renderer_(renderer), params_(params) {
  params_.validate();
  const int n = renderer_.size(), f = 1 << (params_.levels - 1);
  require(n % f == 0, "the image size (", n, ") must be divisible by 2^(levels - 1) = ", f,
          " so that pyrUp brings every level back to the full size; got levels = ", params_.levels);
  if (params_.single_threaded) cv::setNumThreads(1);  // process-wide OpenCV setting, see the header
  allocate();
}

SaliencyReward::SaliencyReward(const SaliencyReward& other) : renderer_(other.renderer_), params_(other.params_) {
  allocate();
  max_ = other.max_;
  argmax_ = other.argmax_;
}

SaliencyReward& SaliencyReward::operator=(const SaliencyReward& other) {
  if (this != &other) {
    SaliencyReward tmp(other);
    *this = std::move(tmp);
  }
  return *this;
}

void SaliencyReward::allocate() {
  const int n = renderer_.size();
  for (int k = 0; k < params_.levels; ++k) {
    const int m = n >> k;
    pyr_[k] = cv::Mat::zeros(m, m, CV_32FC1);  // Lk: 48, 24, 12, 6, 3
    tmp_[k] = cv::Mat::zeros(m, m, CV_32FC1);  // pyrUp chain scratch at size m
    up_[k] = cv::Mat::zeros(n, n, CV_32FC1);   // Uk
  }
  input_ = cv::Mat::zeros(n, n, CV_32FC1);
  diff_ = cv::Mat::zeros(n, n, CV_32FC1);
  saliency_ = cv::Mat::zeros(n, n, CV_32FC1);
  smoothed_ = cv::Mat::zeros(n, n, CV_32FC1);
  blur_tmp_ = cv::Mat::zeros(n, n, CV_32FC1);
  // The visual-field blur with a zero border as an n×n matrix: Ŝ = G S Gᵀ with G[r][c] = g[c − r + R]
  // for |c − r| ≤ R, where g is the kernel cv::GaussianBlur uses for float images (OpenCV 4:
  // ksize = round(8σ + 1) | 1, cv::getGaussianKernel(ksize, σ, CV_32F)). Same taps, same order
  // (rows, then columns) and float accumulation as cv::GaussianBlur(..., BORDER_CONSTANT): the
  // results agree to float rounding (checked in the tests), at a fraction of the cost for 48×48.
  const int ksize = cvRound(params_.sigma * 4 * 2 + 1) | 1, R = ksize / 2;
  const cv::Mat g = cv::getGaussianKernel(ksize, params_.sigma, CV_32F);
  blur_matrix_ = cv::Mat::zeros(n, n, CV_32FC1);
  for (int r = 0; r < n; ++r)
    for (int c = std::max(0, r - R); c <= std::min(n - 1, r + R); ++c)
      blur_matrix_.at<float>(r, c) = g.at<float>(c - r + R);
}

namespace {

// out = A · B for n×n row-major float matrices, row by row: out[r][:] = Σ_k A[r][k] B[k][:].
// N > 0 fixes n at compile time so that the accumulator row lives in vector registers (the
// 48×48 case is ~5× faster than the runtime-n loop, which reloads and stores the row for every k).
template <int N>
void matmul_rows(const float* A, const float* B, float* out, int n) {
  const int m = N > 0 ? N : n;
  for (int r = 0; r < m; ++r) {
    const float* a = A + static_cast<size_t>(r) * m;
    if constexpr (N > 0) {
      float acc[N] = {};
      for (int k = 0; k < N; ++k) {
        const float w = a[k];
        const float* bk = B + static_cast<size_t>(k) * N;
        for (int c = 0; c < N; ++c) acc[c] += w * bk[c];
      }
      std::copy(acc, acc + N, out + static_cast<size_t>(r) * N);
    } else {
      float* o = out + static_cast<size_t>(r) * m;
      std::fill(o, o + m, 0.0f);
      for (int k = 0; k < m; ++k) {
        const float w = a[k];
        const float* bk = B + static_cast<size_t>(k) * m;
        for (int c = 0; c < m; ++c) o[c] += w * bk[c];
      }
    }
  }
}

}  // namespace

void SaliencyReward::blur_constant_border() {
  // Ŝ = G S Gᵀ = G (S G) since G is symmetric (g is): the row pass T = S G, then the column pass
  // Ŝ = G T, each a product of n×n row-major matrices.
  const int n = renderer_.size();
  const float* G = blur_matrix_.ptr<float>(0);
  if (n == 48) {
    matmul_rows<48>(saliency_.ptr<float>(0), G, blur_tmp_.ptr<float>(0), n);
    matmul_rows<48>(G, blur_tmp_.ptr<float>(0), smoothed_.ptr<float>(0), n);
  } else {
    matmul_rows<0>(saliency_.ptr<float>(0), G, blur_tmp_.ptr<float>(0), n);
    matmul_rows<0>(G, blur_tmp_.ptr<float>(0), smoothed_.ptr<float>(0), n);
  }
}

const cv::Mat& SaliencyReward::level(int k) const {
  if (k < 0 || k >= params_.levels)
    throw std::out_of_range(msg("level index k must be in [0, ", params_.levels, "), got ", k));
  return pyr_[k];
}

const cv::Mat& SaliencyReward::upsampled(int k) const {
  if (k < 0 || k >= params_.levels)
    throw std::out_of_range(msg("level index k must be in [0, ", params_.levels, "), got ", k));
  return up_[k];
}

double SaliencyReward::score(const cv::Mat& image) {
  const int n = renderer_.size();
  require(!image.empty() && image.dims == 2, "image must be a non-empty 2-D image");
  require(image.channels() == 1, "image must have a single channel, got ", image.channels());
  require(image.depth() == CV_32F || image.depth() == CV_64F, "image must be CV_32F or CV_64F, got depth ",
          image.depth());
  require(image.rows == n && image.cols == n, "image must be ", n, "x", n, ", got ", image.rows, "x", image.cols);
  require(cv::checkRange(image), "image contains non-finite pixels");
  if (image.depth() == CV_32F) {
    image.copyTo(pyr_[0]);
  } else {
    image.convertTo(pyr_[0], CV_32F);
  }
  return score_unchecked(pyr_[0]);
}

double SaliencyReward::score_unchecked(const cv::Mat& image) {
  const int n = renderer_.size(), L = params_.levels;
  if (image.data != pyr_[0].data) image.copyTo(pyr_[0]);  // L0 = I (no reallocation: same size/type)
  // Gaussian pyramid L(k+1) = pyrDown(Lk).
  for (int k = 0; k + 1 < L; ++k) cv::pyrDown(pyr_[k], pyr_[k + 1], pyr_[k + 1].size());
  // Uk = pyrUp^k(Lk): each level back to n×n through the intermediate sizes.
  pyr_[0].copyTo(up_[0]);
  for (int k = 1; k < L; ++k) {
    const cv::Mat* src = &pyr_[k];
    for (int j = k - 1; j >= 1; --j) {
      cv::pyrUp(*src, tmp_[j], tmp_[j].size());
      src = &tmp_[j];
    }
    cv::pyrUp(*src, up_[k], up_[k].size());
  }
  // S = Σ_{i<j} |Ui − Uj| (10 pairs for 5 levels); the buffers are continuous, so each pair is one
  // vectorised pass over n² floats.
  const int npix = n * n;
  float* S = saliency_.ptr<float>(0);
  std::fill(S, S + npix, 0.0f);
  for (int i = 0; i < L; ++i)
    for (int j = i + 1; j < L; ++j) {
      const float* ui = up_[i].ptr<float>(0);
      const float* uj = up_[j].ptr<float>(0);
      for (int p = 0; p < npix; ++p) S[p] += std::fabs(ui[p] - uj[p]);
    }
  // Visual field Ŝ = GaussianBlur(S, σ) with a zero border.
  if (params_.constant_border)
    blur_constant_border();
  else
    cv::GaussianBlur(saliency_, smoothed_, cv::Size(0, 0), params_.sigma, params_.sigma, cv::BORDER_DEFAULT);
  // max Ŝ and its first location in row-major order (as cv::minMaxLoc).
  const float* sm = smoothed_.ptr<float>(0);
  int best = 0;
  for (int p = 1; p < npix; ++p)
    if (sm[p] > sm[best]) best = p;
  max_ = sm[best];
  argmax_ = cv::Point(best % n, best / n);
  return max_ / params_.normaliser;  // r = max Ŝ / C
}

double SaliencyReward::reward(const Joints& q, const Point& o) { return score_unchecked(renderer_.render(q, o)); }

double SaliencyReward::reward(const Joints& q) { return score_unchecked(renderer_.render(q)); }

namespace {
// Q: N postures (q1, q2, q3); O: one object position (x, y) or N of them; all finite.
void check_postures_and_objects(const Eigen::Ref<const RowMatrix>& Q, const Eigen::Ref<const RowMatrix>& O) {
  require(Q.cols() == 3, "Q must have 3 columns (q1, q2, q3), got shape (", Q.rows(), ", ", Q.cols(), ")");
  require(O.cols() == 2, "O must have 2 columns (x, y), got shape (", O.rows(), ", ", O.cols(), ")");
  require(O.rows() == Q.rows() || O.rows() == 1, "O must have 1 row or as many rows as Q (", Q.rows(), "), got ",
          O.rows());
  require_finite(Q, "Q");
  require_finite(O, "O");
}
}  // namespace

Vector SaliencyReward::rewards(const Eigen::Ref<const RowMatrix>& Q, const Eigen::Ref<const RowMatrix>& O) {
  check_postures_and_objects(Q, O);
  const Index N = Q.rows();
  Vector r(N);
  for (Index i = 0; i < N; ++i) {
    const Joints q = Q.row(i).transpose();
    const Point o = O.row(O.rows() == 1 ? 0 : i).transpose();
    r[i] = reward(q, o);
  }
  return r;
}

Vector SaliencyReward::rewards_parallel(const Eigen::Ref<const RowMatrix>& Q, const Eigen::Ref<const RowMatrix>& O,
                                        int n_threads) const {
  require(n_threads >= 1, "n_threads must be >= 1, got ", n_threads);
  check_postures_and_objects(Q, O);
  const Index N = Q.rows();
  Vector r(N);
  const Index T = std::max<Index>(1, std::min<Index>(n_threads, N / 64));  // >= 64 rows per thread
  std::vector<std::exception_ptr> errors(static_cast<size_t>(T));
  auto work = [&](Index t) {
    try {
      SaliencyReward local(*this);
      const Index lo = N * t / T, hi = N * (t + 1) / T;
      for (Index i = lo; i < hi; ++i) {
        const Joints q = Q.row(i).transpose();
        const Point o = O.row(O.rows() == 1 ? 0 : i).transpose();
        r[i] = local.reward(q, o);
      }
    } catch (...) {
      errors[static_cast<size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (Index t = 1; t < T; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return r;
}

}  // namespace lga

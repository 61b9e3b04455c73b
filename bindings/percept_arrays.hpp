// Helpers shared by the bindings of the reaching experiment's perception (bind_planar_arm.cpp,
// bind_scene_renderer.cpp, bind_saliency_reward.cpp): postures/points as (3,) or (N, 3) / (2,) or
// (N, 2) arrays, and cv::Mat → NumPy copies (also used by bind_reaching_experiment.cpp).
#pragma once

#include <cstring>
#include <opencv2/core.hpp>

#include "common.hpp"

namespace lga_py {

// A (k,) array as one row, or an (N, k) array; `single` tells which. Names the argument on error.
inline Eigen::Map<const lga::RowMatrix> as_rows(const DoubleArray& a, Eigen::Index k, const char* name, bool& single) {
  if (a.ndim() == 1) {
    if (a.shape(0) != k)
      throw std::invalid_argument(
          lga::msg(name, " must have shape (", k, ",) or (N, ", k, "), got (", a.shape(0), ",)"));
    single = true;
    return Eigen::Map<const lga::RowMatrix>(a.data(), 1, k);
  }
  if (a.ndim() == 2) {
    if (a.shape(1) != k)
      throw std::invalid_argument(
          lga::msg(name, " must have shape (", k, ",) or (N, ", k, "), got (", a.shape(0), ", ", a.shape(1), ")"));
    single = false;
    return Eigen::Map<const lga::RowMatrix>(a.data(), a.shape(0), k);
  }
  throw std::invalid_argument(lga::msg(name, " must be a 1-D or 2-D array, got ", a.ndim(), " dimensions"));
}

// One posture q = (q1, q2, q3) and one point (x, y).
inline Eigen::Vector3d as_posture(const DoubleArray& q) { return as_sized_vector(q, 3, "q", " (q1, q2, q3)"); }
inline Eigen::Vector2d as_point(const DoubleArray& o, const char* name) {
  return as_sized_vector(o, 2, name, " (x, y)");
}

// Row i of O, broadcasting a single row.
inline Eigen::Vector2d row_or_single(const Eigen::Map<const lga::RowMatrix>& O, Eigen::Index i) {
  return O.row(O.rows() == 1 ? 0 : i).transpose();
}

// The number of rows of a batched call with broadcasting of single rows; ValueError on mismatch.
inline Eigen::Index broadcast_rows(Eigen::Index nq, Eigen::Index no, const char* qname, const char* oname) {
  if (nq == no || no == 1) return nq;
  if (nq == 1) return no;
  throw std::invalid_argument(
      lga::msg(qname, " and ", oname, " must have the same number of rows (or one of them 1), got ", nq, " and ", no));
}

// A copy of a single-channel image (CV_8U, CV_32F, CV_64F) as a 2-D NumPy array of T, whose OpenCV
// depth is `depth` (converted only when the image's depth differs).
template <class T, int depth>
py::array_t<T> image_to_array(const cv::Mat& m) {
  cv::Mat f;
  if (m.type() == CV_MAKETYPE(depth, 1))
    f = m;
  else
    m.convertTo(f, depth);
  py::array_t<T> out({static_cast<py::ssize_t>(f.rows), static_cast<py::ssize_t>(f.cols)});
  auto* dst = out.mutable_data();
  for (int r = 0; r < f.rows; ++r)
    std::memcpy(dst + static_cast<std::size_t>(r) * f.cols, f.ptr<T>(r), sizeof(T) * static_cast<std::size_t>(f.cols));
  return out;
}

// The rendered images and saliency maps of SceneRenderer and SaliencyReward as float32 arrays.
inline py::array_t<float> image_to_float32_array(const cv::Mat& m) { return image_to_array<float, CV_32F>(m); }
// The same as float64 arrays (ReachingExperiment.scene).
inline py::array_t<double> image_to_float64_array(const cv::Mat& m) { return image_to_array<double, CV_64F>(m); }

}  // namespace lga_py

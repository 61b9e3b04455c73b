// Common Eigen types of the core. Row-major matrices match NumPy's default C order so that
// arrays cross the Python boundary without copies.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace lga {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;  // column-major, for linear algebra
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using IndexVector = Eigen::Matrix<std::int64_t, Eigen::Dynamic, 1>;
using Index = Eigen::Index;

// π in double precision (the joint limits, the object's angle range, a_home).
inline constexpr double kPi = 3.14159265358979323846;

}  // namespace lga

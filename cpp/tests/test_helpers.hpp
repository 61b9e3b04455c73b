// Helpers shared by the GoogleTest files of lga_tests: random vectors and matrices from a seeded
// engine (no global RNG), and integer vectors from lists. One definition each; a test file includes
// this header and uses what it needs.
#pragma once

#include <Eigen/QR>
#include <cstdint>
#include <random>
#include <vector>

#include "lga/random_stream.hpp"
#include "lga/types.hpp"

namespace lga_test {

using lga::Index;

// v_i ~ N(0, sd²), drawn in order from the stream (the online learners' tests).
inline lga::Vector randn(lga::RandomStream& rng, Index n, double sd = 1.0) {
  lga::Vector v(n);
  for (Index i = 0; i < n; ++i) v[i] = sd * rng.normal();
  return v;
}

// M_ij ~ N(0, sd²), drawn row by row from the stream.
inline lga::RowMatrix randm(lga::RandomStream& rng, Index r, Index c, double sd = 1.0) {
  lga::RowMatrix m(r, c);
  for (Index i = 0; i < r; ++i)
    for (Index j = 0; j < c; ++j) m(i, j) = sd * rng.normal();
  return m;
}

// M_ij ~ N(0, 1) from a std::mt19937_64, drawn column by column (the batch tests).
inline lga::Matrix randn_matrix(Index r, Index c, std::mt19937_64& rng) {
  std::normal_distribution<double> nd(0.0, 1.0);
  lga::Matrix M(r, c);
  for (Index j = 0; j < c; ++j)
    for (Index i = 0; i < r; ++i) M(i, j) = nd(rng);
  return M;
}

// scale · (G + Gᵀ)/2 with G ~ N(0, 1)^(d×d).
inline lga::Matrix random_symmetric(Index d, std::mt19937_64& rng, double scale = 1.0) {
  const lga::Matrix G = randn_matrix(d, d, rng);
  return scale * 0.5 * (G + G.transpose());
}

// The Q of the QR decomposition of an N(0, 1) matrix: a random orthonormal basis.
inline lga::Matrix random_orthonormal(Index n, std::mt19937_64& rng) {
  return Eigen::HouseholderQR<lga::Matrix>(randn_matrix(n, n, rng)).householderQ();
}

// s_i ~ U(0.3, 3): positive scales away from 0.
inline lga::Vector random_positive(Index n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.3, 3.0);
  lga::Vector s(n);
  for (Index i = 0; i < n; ++i) s(i) = u(rng);
  return s;
}

// An lga::IndexVector of the given values, e.g. index_vector({0, 2, 4}).
inline lga::IndexVector index_vector(const std::vector<std::int64_t>& v) {
  lga::IndexVector out(static_cast<Index>(v.size()));
  for (std::size_t k = 0; k < v.size(); ++k) out(static_cast<Index>(k)) = v[k];
  return out;
}

}  // namespace lga_test

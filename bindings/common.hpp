// Shared conversions of the bindings: array views without copies, shape checks that name the
// argument. No algorithm logic lives in bindings/.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "lga/errors.hpp"
#include "lga/types.hpp"

namespace lga_py {

namespace py = pybind11;

// C-contiguous float64 array (converted only when dtype/order differ).
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Int64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// Read-only Eigen view of a 2-D C-contiguous float64 array; checks ndim and names the argument.
inline Eigen::Map<const lga::RowMatrix> as_matrix(const DoubleArray& a, const char* name) {
  if (a.ndim() != 2)
    throw std::invalid_argument(lga::msg(name, " must be a 2-D array, got ", a.ndim(), " dimension(s)"));
  return Eigen::Map<const lga::RowMatrix>(a.data(), a.shape(0), a.shape(1));
}

// Read-only Eigen view of a 1-D float64 array.
inline Eigen::Map<const lga::Vector> as_vector(const DoubleArray& a, const char* name) {
  if (a.ndim() != 1)
    throw std::invalid_argument(lga::msg(name, " must be a 1-D array, got ", a.ndim(), " dimension(s)"));
  return Eigen::Map<const lga::Vector>(a.data(), a.shape(0));
}

// A 1-D float64 array of exactly n entries; `entries` names them in the message (e.g. " (x, y)").
inline Eigen::Map<const lga::Vector> as_sized_vector(const DoubleArray& a, Eigen::Index n, const char* name,
                                                     const char* entries = "") {
  auto v = as_vector(a, name);
  if (v.size() != n)
    throw std::invalid_argument(lga::msg(name, " must have ", n, " entries", entries, ", got ", v.size()));
  return v;
}

inline Eigen::Map<const lga::IndexVector> as_index_vector(const Int64Array& a, const char* name) {
  if (a.ndim() != 1)
    throw std::invalid_argument(lga::msg(name, " must be a 1-D integer array, got ", a.ndim(), " dimension(s)"));
  return Eigen::Map<const lga::IndexVector>(a.data(), a.shape(0));
}

// bind_<class>(m) for every bindings/bind_<class>.cpp is declared and called by the generated
// bind_registry.inc (see bindings/CMakeLists.txt); nothing to add here for a new class.

}  // namespace lga_py

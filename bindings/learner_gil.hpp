// GIL handling of the online learners' batched calls (LocalLinearMap, OnlineLGA, GoalBabbling).
//
// These objects reuse member scratch buffers, so two threads must never run inside the same object
// at once. A batched call therefore releases the GIL only while it works on a private copy made
// under the GIL: another Python thread using the same object meanwhile cannot corrupt it (no
// crash, whatever the user does with threads). A mutating call moves its copy back afterwards
// (all-or-nothing: on an exception the object is unchanged). Batches below kReleaseRows rows run
// in place with the GIL held (the copy would cost more than the parallelism gains).
//
// A second mutating call while one works on its copy would be lost when the first moves its copy
// back, so the object is marked busy meanwhile (lga/exclusive_use.hpp): other mutating calls get a
// RuntimeError naming `what` instead of silently losing their updates.
#pragma once

#include <utility>

#include "common.hpp"
#include "lga/exclusive_use.hpp"

namespace lga_py {

constexpr lga::Index kReleaseRows = 256;

template <class T, class F>
auto const_call_without_gil(const T& obj, lga::Index rows, F&& f) {
  if (rows < kReleaseRows) return f(obj);
  const T copy(obj);
  py::gil_scoped_release nogil;
  return f(copy);
}

template <class T, class F>
auto mutating_call_without_gil(T& obj, lga::Index rows, const char* what, F&& f) {
  if (rows < kReleaseRows) {
    obj.exclusive_use().check_idle(what);
    return f(obj);
  }
  const lga::ExclusiveUse::Scope busy(obj.exclusive_use(), what);
  T work(obj);
  decltype(f(work)) out;
  {
    py::gil_scoped_release nogil;
    out = f(work);
  }
  obj = std::move(work);
  return out;
}

}  // namespace lga_py

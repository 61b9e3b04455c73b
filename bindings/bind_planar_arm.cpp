// Bindings of lga/planar_arm.hpp: lga_cpp.PlanarArm. Every posture argument is a (3,) array or an
// (N, 3) batch; object positions are (2,) or (N, 2) and broadcast against the postures.
#include <cmath>
#include <random>

#include "lga/reaching/planar_arm.hpp"
#include "percept_arrays.hpp"

namespace lga_py {

namespace {

lga::ArmParams make_arm_params(const py::object& lengths, const DoubleArray& lower, const DoubleArray& upper) {
  lga::ArmParams p;
  if (py::isinstance<py::float_>(lengths) || py::isinstance<py::int_>(lengths)) {
    p.lengths.setConstant(lengths.cast<double>());
  } else {
    DoubleArray l = lengths.cast<DoubleArray>();
    auto v = as_vector(l, "lengths");
    lga::require(v.size() == 3, "lengths must be a number or 3 numbers, got ", v.size());
    p.lengths = v;
  }
  p.lower = as_sized_vector(lower, 3, "lower");
  p.upper = as_sized_vector(upper, 3, "upper");
  return p;
}

py::array_t<double> vec_array(const Eigen::Vector3d& v) { return py::array_t<double>(3, v.data()); }

// Apply f(q, o) -> bool over a batch.
template <class F>
py::object contact_batch(const lga::PlanarArm& arm, const DoubleArray& q, const DoubleArray& o, F f) {
  bool sq = false, so = false;
  auto Q = as_rows(q, 3, "q", sq);
  auto O = as_rows(o, 2, "o", so);
  const Eigen::Index n = broadcast_rows(Q.rows(), O.rows(), "q", "o");
  py::array_t<bool> out(n);
  auto* d = out.mutable_data();
  for (Eigen::Index i = 0; i < n; ++i) d[i] = f(arm, Q.row(Q.rows() == 1 ? 0 : i).transpose(), row_or_single(O, i));
  if (sq && so) return py::bool_(d[0]);
  return std::move(out);
}

}  // namespace

void bind_planar_arm(py::module_& m) {
  using lga::PlanarArm;
  m.attr("OBJECT_RADIUS") = lga::kObjectRadius;
  m.attr("HAND_RADIUS") = lga::kHandRadius;
  m.attr("SEGMENT_MARGIN") = lga::kSegmentHalfwidth;
  const double pi = lga::kPi;
  py::class_<PlanarArm>(m, "PlanarArm", R"doc(The planar 3-joint arm of the reaching experiment (paper Sec. V).

Shoulder at the origin, y up; segment k has the absolute angle θ_k = q1 + … + qk and length l_k
(default 1/3 each: the hand reaches radii 1/3 … 1). Joint limits q1 ∈ [−π, π], q2, q3 ∈ [−π/2, π/2].
Posture arguments are (3,) arrays or (N, 3) batches; object positions (2,) or (N, 2), broadcast.)doc")
      .def(py::init([](const py::object& lengths, const DoubleArray& lower, const DoubleArray& upper) {
             return PlanarArm(make_arm_params(lengths, lower, upper));
           }),
           py::arg("lengths") = 1.0 / 3.0, py::arg("lower") = std::vector<double>{-pi, -pi / 2, -pi / 2},
           py::arg("upper") = std::vector<double>{pi, pi / 2, pi / 2},
           "lengths: a number (all three segments) or 3 numbers, each finite and > 0; lower/upper: joint limits.")
      .def_property_readonly("lengths", [](const PlanarArm& a) { return vec_array(a.params().lengths); })
      .def_property_readonly("lower", [](const PlanarArm& a) { return vec_array(a.params().lower); })
      .def_property_readonly("upper", [](const PlanarArm& a) { return vec_array(a.params().upper); })
      .def_property_readonly("reach", &PlanarArm::reach, "l1 + l2 + l3, the largest hand radius.")
      .def(
          "clip",
          [](const PlanarArm& a, const DoubleArray& q) -> py::object {
            bool s = false;
            auto Q = as_rows(q, 3, "q", s);
            lga::RowMatrix out(Q.rows(), 3);
            for (Eigen::Index i = 0; i < Q.rows(); ++i) out.row(i) = a.clip(Q.row(i).transpose()).transpose();
            if (s) return py::array_t<double>(3, out.data());
            return py::array_t<double>({out.rows(), Eigen::Index(3)}, out.data());
          },
          py::arg("q"), "q clipped to the joint limits entry by entry (the executed action).")
      .def(
          "within_limits",
          [](const PlanarArm& a, const DoubleArray& q) -> py::object {
            bool s = false;
            auto Q = as_rows(q, 3, "q", s);
            py::array_t<bool> out(Q.rows());
            for (Eigen::Index i = 0; i < Q.rows(); ++i) out.mutable_data()[i] = a.within_limits(Q.row(i).transpose());
            if (s) return py::bool_(out.data()[0]);
            return std::move(out);
          },
          py::arg("q"))
      .def(
          "hand",
          [](const PlanarArm& a, const DoubleArray& q) -> py::object {
            bool s = false;
            auto Q = as_rows(q, 3, "q", s);
            lga::RowMatrix out(Q.rows(), 2);
            for (Eigen::Index i = 0; i < Q.rows(); ++i) out.row(i) = a.hand(Q.row(i).transpose()).transpose();
            if (s) return py::array_t<double>(2, out.data());
            return py::array_t<double>({out.rows(), Eigen::Index(2)}, out.data());
          },
          py::arg("q"), "Hand position x = Σ_k l_k (cos θ_k, sin θ_k): (2,) or (N, 2).")
      .def(
          "joints",
          [](const PlanarArm& a, const DoubleArray& q) -> py::object {
            bool s = false;
            auto Q = as_rows(q, 3, "q", s);
            py::array_t<double> out({Q.rows(), Eigen::Index(4), Eigen::Index(2)});
            double* d = out.mutable_data();
            for (Eigen::Index i = 0; i < Q.rows(); ++i) {
              const PlanarArm::JointPositions p = a.joints(Q.row(i).transpose());
              for (int k = 0; k < 4; ++k) {
                d[(i * 4 + k) * 2] = p(0, k);
                d[(i * 4 + k) * 2 + 1] = p(1, k);
              }
            }
            if (s) return out[py::int_(0)];
            return std::move(out);
          },
          py::arg("q"), "Shoulder, elbow, wrist and hand positions as rows: (4, 2) or (N, 4, 2).")
      .def(
          "jacobian",
          [](const PlanarArm& a, const DoubleArray& q) {
            const Eigen::Matrix<double, 2, 3, Eigen::RowMajor> J = a.jacobian(as_sized_vector(q, 3, "q"));
            return py::array_t<double>({2, 3}, J.data());
          },
          py::arg("q"), "∂hand/∂q (2, 3) at one posture.")
      .def(
          "segment_distances",
          [](const PlanarArm& a, const DoubleArray& q, const DoubleArray& o) -> py::object {
            bool sq = false, so = false;
            auto Q = as_rows(q, 3, "q", sq);
            auto O = as_rows(o, 2, "o", so);
            const Eigen::Index n = broadcast_rows(Q.rows(), O.rows(), "q", "o");
            lga::RowMatrix out(n, 3);
            for (Eigen::Index i = 0; i < n; ++i)
              out.row(i) =
                  a.segment_distances(Q.row(Q.rows() == 1 ? 0 : i).transpose(), row_or_single(O, i)).transpose();
            if (sq && so) return py::array_t<double>(3, out.data());
            return py::array_t<double>({n, Eigen::Index(3)}, out.data());
          },
          py::arg("q"), py::arg("o"), "Distances from o to the three segments: (3,) or (N, 3).")
      .def(
          "hand_contact",
          [](const PlanarArm& a, const DoubleArray& q, const DoubleArray& o, double object_radius, double hand_radius) {
            return contact_batch(a, q, o,
                                 [&](const PlanarArm& arm, const Eigen::Vector3d& qi, const Eigen::Vector2d& oi) {
                                   return arm.hand_contact(qi, oi, object_radius, hand_radius);
                                 });
          },
          py::arg("q"), py::arg("o"), py::arg("object_radius") = lga::kObjectRadius,
          py::arg("hand_radius") = lga::kHandRadius,
          "‖hand − o‖ ≤ object_radius + hand_radius (defaults 0.1 and 2.5/24): bool or (N,) bool.")
      .def(
          "arm_contact",
          [](const PlanarArm& a, const DoubleArray& q, const DoubleArray& o, double object_radius, double margin,
             double hand_radius) {
            return contact_batch(a, q, o,
                                 [&](const PlanarArm& arm, const Eigen::Vector3d& qi, const Eigen::Vector2d& oi) {
                                   return arm.arm_contact(qi, oi, object_radius, margin, hand_radius);
                                 });
          },
          py::arg("q"), py::arg("o"), py::arg("object_radius") = lga::kObjectRadius,
          py::arg("margin") = lga::kSegmentHalfwidth, py::arg("hand_radius") = lga::kHandRadius,
          "Some segment within object_radius + margin of o (defaults 0.1 + 1/48), or hand contact.")
      .def(
          "sample_postures",
          [](const PlanarArm& a, Eigen::Index n, std::uint64_t seed) {
            lga::require(n >= 0, "n must be >= 0, got ", n);
            std::mt19937_64 rng(seed);
            lga::RowMatrix out(n, 3);
            for (Eigen::Index i = 0; i < n; ++i) out.row(i) = a.sample_posture(rng).transpose();
            return py::array_t<double>({n, Eigen::Index(3)}, out.data());
          },
          py::arg("n"), py::arg("seed"), "n postures uniform within the joint limits (seeded std::mt19937_64).")
      .def("__repr__",
           [](const PlanarArm& a) {
             const auto& l = a.params().lengths;
             return lga::msg("PlanarArm(lengths=(", l[0], ", ", l[1], ", ", l[2], "))");
           })
      .def(py::pickle(
          [](const PlanarArm& a) {
            const auto& p = a.params();
            return py::make_tuple(vec_array(p.lengths), vec_array(p.lower), vec_array(p.upper));
          },
          [](py::tuple t) {
            lga::require(t.size() == 3, "invalid PlanarArm pickle state");
            return PlanarArm(make_arm_params(t[0], t[1].cast<DoubleArray>(), t[2].cast<DoubleArray>()));
          }));
}

}  // namespace lga_py

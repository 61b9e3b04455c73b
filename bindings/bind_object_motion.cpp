// lga_cpp.ObjectMotion: the moving object of the reaching experiment (no algorithm logic here).
#include "common.hpp"
#include "lga/byte_stream.hpp"
#include "lga/reaching/object_motion.hpp"

namespace lga_py {

void bind_object_motion(py::module_& m) {
  using lga::ObjectMotion;
  using lga::ObjectMotionParams;
  py::class_<ObjectMotion>(m, "ObjectMotion",
                           "Continuous object path: straight segments at constant speed between random targets\n"
                           "uniform by area in the annulus sector r_min <= |o| <= r_max, angle_min..angle_max.")
      .def(py::init([](double r_min, double r_max, double angle_min, double angle_max, double speed, std::uint64_t seed,
                       double angle_exponent) {
             ObjectMotionParams p;
             p.r_min = r_min;
             p.r_max = r_max;
             p.angle_min = angle_min;
             p.angle_max = angle_max;
             p.speed = speed;
             p.angle_exponent = angle_exponent;
             return ObjectMotion(p, seed);
           }),
           py::arg("r_min") = 0.4, py::arg("r_max") = 0.9, py::arg("angle_min") = 0.0, py::arg("angle_max") = lga::kPi,
           py::arg("speed") = 0.02, py::arg("seed") = 0, py::arg("angle_exponent") = 1.0)
      .def_property_readonly("r_min", [](const ObjectMotion& o) { return o.params().r_min; })
      .def_property_readonly("r_max", [](const ObjectMotion& o) { return o.params().r_max; })
      .def_property_readonly("angle_min", [](const ObjectMotion& o) { return o.params().angle_min; })
      .def_property_readonly("angle_max", [](const ObjectMotion& o) { return o.params().angle_max; })
      .def_property_readonly("speed", [](const ObjectMotion& o) { return o.params().speed; })
      .def_property_readonly("angle_exponent", [](const ObjectMotion& o) { return o.params().angle_exponent; })
      .def_property_readonly(
          "position", [](const ObjectMotion& o) { return Eigen::Vector2d(o.position()); }, "o_t, the current position")
      .def_property_readonly("target", [](const ObjectMotion& o) { return Eigen::Vector2d(o.target()); })
      .def_property_readonly("steps", &ObjectMotion::steps)
      .def_property_readonly("targets_drawn", &ObjectMotion::targets_drawn)
      .def(
          "step", [](ObjectMotion& o) { return Eigen::Vector2d(o.step()); }, "Advance one step; returns o_t.")
      .def(
          "path",
          [](ObjectMotion& o, lga::Index n) {
            lga::require(n >= 0, "n must be >= 0, got ", n);
            lga::RowMatrix P(n, 2);
            {
              py::gil_scoped_release release;
              for (lga::Index i = 0; i < n; ++i) P.row(i) = o.step().transpose();
            }
            return P;
          },
          py::arg("n"), "Advance n steps; returns the n positions (n x 2).")
      .def(
          "contains", [](const ObjectMotion& o, const Eigen::Vector2d& p) { return o.contains(p); }, py::arg("p"))
      .def("save",
           [](const ObjectMotion& o) {
             lga::ByteWriter w;
             o.save(w);
             return py::bytes(w.str());
           })
      .def(
          "load",
          [](ObjectMotion& o, const py::bytes& b) {
            const std::string s = b;
            lga::ByteReader r(s, "ObjectMotion");
            o.load(r);
          },
          py::arg("data"))
      .def("__eq__", [](const ObjectMotion& a, const ObjectMotion& b) { return a == b; })
      .def("__repr__", [](const ObjectMotion& o) {
        return lga::msg("ObjectMotion(r_min=", o.params().r_min, ", r_max=", o.params().r_max,
                        ", angle_min=", o.params().angle_min, ", angle_max=", o.params().angle_max,
                        ", speed=", o.params().speed, ", steps=", o.steps(), ")");
      });
}

}  // namespace lga_py

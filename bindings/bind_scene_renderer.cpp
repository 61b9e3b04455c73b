// Bindings of lga/scene_renderer.hpp: lga_cpp.SceneRenderer (images out as float32 NumPy copies).
#include <optional>

#include "lga/reaching/scene_renderer.hpp"
#include "percept_arrays.hpp"

namespace lga_py {

lga::SceneRenderer make_scene_renderer(const lga::PlanarArm* arm, int size, double pixels_per_unit,
                                       double hand_radius_px, double object_radius_px, double arm_intensity,
                                       double object_intensity, double hand_intensity) {
  lga::RenderParams p;
  p.size = size;
  p.pixels_per_unit = pixels_per_unit;
  p.hand_radius_px = hand_radius_px;
  p.object_radius_px = object_radius_px;
  p.arm_intensity = arm_intensity;
  p.object_intensity = object_intensity;
  p.hand_intensity = hand_intensity;
  return lga::SceneRenderer(arm ? *arm : lga::PlanarArm(), p);
}

void bind_scene_renderer(py::module_& m) {
  using lga::SceneRenderer;
  py::class_<SceneRenderer>(m, "SceneRenderer", R"doc(The 48×48 camera image of the reaching experiment.

Pixel (col, row) = (24 + 24x, 24 − 24y). Arm layer: three 1-px anti-aliased segments at intensity
arm_intensity (0.5) and a hand disk of radius 2.5 px at hand_intensity (None: arm_intensity),
combined by max; object layer: a disk of radius 2.4 px at 1.0; image = arm layer + object layer
(overlap reaches 1.5). render() returns a float32 copy.)doc")
      .def(py::init([](const lga::PlanarArm* arm, int size, double pixels_per_unit, double hand_radius_px,
                       double object_radius_px, double arm_intensity, double object_intensity,
                       std::optional<double> hand_intensity) {
             return make_scene_renderer(arm, size, pixels_per_unit, hand_radius_px, object_radius_px, arm_intensity,
                                        object_intensity, hand_intensity.value_or(arm_intensity));
           }),
           py::arg("arm") = py::none(), py::arg("size") = 48, py::arg("pixels_per_unit") = 24.0,
           py::arg("hand_radius_px") = 2.5, py::arg("object_radius_px") = 2.4, py::arg("arm_intensity") = 0.5,
           py::arg("object_intensity") = 1.0, py::arg("hand_intensity") = py::none())
      .def_property_readonly("size", &SceneRenderer::size)
      .def_property_readonly("arm", [](const SceneRenderer& r) { return r.arm(); })
      .def_property_readonly("pixels_per_unit", [](const SceneRenderer& r) { return r.params().pixels_per_unit; })
      .def_property_readonly("hand_radius_px", [](const SceneRenderer& r) { return r.params().hand_radius_px; })
      .def_property_readonly("object_radius_px", [](const SceneRenderer& r) { return r.params().object_radius_px; })
      .def_property_readonly("arm_intensity", [](const SceneRenderer& r) { return r.params().arm_intensity; })
      .def_property_readonly("object_intensity", [](const SceneRenderer& r) { return r.params().object_intensity; })
      .def_property_readonly("hand_intensity", [](const SceneRenderer& r) { return r.params().hand_intensity; })
      .def(
          "to_pixel",
          [](const SceneRenderer& r, const DoubleArray& x) {
            const Eigen::Vector2d p = r.to_pixel(as_point(x, "x"));
            return py::array_t<double>(2, p.data());
          },
          py::arg("x"), "(col, row) = (c0 + s·x, c0 − s·y) of a world point.")
      .def(
          "render",
          [](SceneRenderer& r, const DoubleArray& q, const py::object& o) {
            const Eigen::Vector3d qq = as_posture(q);
            if (o.is_none()) return image_to_float32_array(r.render(qq));
            return image_to_float32_array(r.render(qq, as_point(o.cast<DoubleArray>(), "o")));
          },
          py::arg("q"), py::arg("o") = py::none(),
          "Image (size, size) float32 of posture q and the object at o (None: no object).")
      .def_property_readonly(
          "arm_layer", [](const SceneRenderer& r) { return image_to_float32_array(r.arm_layer()); },
          "Arm layer of the last render.")
      .def_property_readonly(
          "object_layer", [](const SceneRenderer& r) { return image_to_float32_array(r.object_layer()); },
          "Object layer of the last render.")
      .def_property_readonly(
          "image", [](const SceneRenderer& r) { return image_to_float32_array(r.image()); },
          "Image of the last render.")
      .def("__repr__",
           [](const SceneRenderer& r) {
             return lga::msg("SceneRenderer(size=", r.size(), ", pixels_per_unit=", r.params().pixels_per_unit, ")");
           })
      .def(py::pickle(
          [](const SceneRenderer& r) {
            const lga::RenderParams& p = r.params();
            return py::make_tuple(py::cast(r.arm()), p.size, p.pixels_per_unit, p.hand_radius_px, p.object_radius_px,
                                  p.arm_intensity, p.object_intensity, p.hand_intensity);
          },
          [](py::tuple t) {
            // 8 fields; a state of 7 predates hand_intensity (the hand drawn at the arm's intensity).
            lga::require(t.size() == 7 || t.size() == 8, "invalid SceneRenderer pickle state");
            const lga::PlanarArm arm = t[0].cast<lga::PlanarArm>();
            const double arm_intensity = t[5].cast<double>();
            return make_scene_renderer(&arm, t[1].cast<int>(), t[2].cast<double>(), t[3].cast<double>(),
                                       t[4].cast<double>(), arm_intensity, t[6].cast<double>(),
                                       t.size() == 8 ? t[7].cast<double>() : arm_intensity);
          }));
}

}  // namespace lga_py

// lga_cpp.LocalLinearMap: the local linear map of the online learners (see local_linear_map.hpp).
#include <string>

#include "common.hpp"
#include "learner_gil.hpp"
#include "lga/online/local_linear_map.hpp"

namespace lga_py {

namespace {
using lga::LocalLinearMap;
using NS = LocalLinearMap::NeighbourSearch;

NS parse_search(const std::string& s) {
  if (s == "auto") return NS::Auto;
  if (s == "brute") return NS::Brute;
  if (s == "occupied_cells") return NS::OccupiedCells;
  if (s == "neighbour_cells") return NS::NeighbourCells;
  throw std::invalid_argument(
      lga::msg("neighbour_search must be 'auto', 'brute', 'occupied_cells' or "
               "'neighbour_cells', got '",
               s, "'"));
}
const char* search_name(NS m) {
  switch (m) {
    case NS::Brute:
      return "brute";
    case NS::OccupiedCells:
      return "occupied_cells";
    case NS::NeighbourCells:
      return "neighbour_cells";
    default:
      return "auto";
  }
}

// 1-D x -> 1-D result; 2-D X -> one row per input.
py::object predict_any(const LocalLinearMap& m, const DoubleArray& x) {
  if (x.ndim() == 2) {
    auto X = as_matrix(x, "x");
    lga::RowMatrix Y =
        const_call_without_gil(m, X.rows(), [&](const LocalLinearMap& mm) { return mm.predict_many(X); });
    return py::cast(Y);
  }
  return py::cast(m.predict(as_vector(x, "x")));
}
}  // namespace

void bind_local_linear_map(py::module_& m) {
  py::class_<LocalLinearMap>(m, "LocalLinearMap", R"doc(
Local linear map y(x) = sum_k phi_k (o_k + M_k (x - c_k)), phi = softmax(-||x - c_k||^2 / r^2).

Models within cutoff * radius of x contribute (found with a spatial grid). ``update(x, u, eta)``
first inserts a model at x if no centre lies within ``radius`` (value and slope preserving), then
applies o_k += eta phi_k u, M_k += eta phi_k u (x - c_k)^T. An empty map is the constant
``init_value``; the first inserted model gets N(0, init_sd^2) random parameters around it.
)doc")
      .def(py::init([](lga::Index input_dim, lga::Index output_dim, double radius, double cutoff, py::object init_value,
                       double init_sd, std::uint64_t seed) {
             LocalLinearMap map(input_dim, output_dim, radius, cutoff);
             lga::Vector iv = lga::Vector::Zero(output_dim);
             if (!init_value.is_none()) {
               DoubleArray a = init_value.cast<DoubleArray>();
               iv = as_vector(a, "init_value");
             }
             map.set_init(iv, init_sd, seed);
             return map;
           }),
           py::arg("input_dim"), py::arg("output_dim"), py::arg("radius"), py::arg("cutoff") = 3.0,
           py::arg("init_value") = py::none(), py::arg("init_sd") = 0.0, py::arg("seed") = 0)
      .def_property_readonly("input_dim", &LocalLinearMap::input_dim)
      .def_property_readonly("output_dim", &LocalLinearMap::output_dim)
      .def_property_readonly("radius", &LocalLinearMap::radius)
      .def_property_readonly("cutoff", &LocalLinearMap::cutoff)
      .def_property_readonly("n_models", &LocalLinearMap::size, "number of local models")
      .def_property_readonly("n_cells", &LocalLinearMap::n_cells, "occupied cells of the neighbour grid")
      .def_property_readonly("n_parameters", &LocalLinearMap::n_parameters)
      .def_property_readonly("init_value", &LocalLinearMap::init_value)
      .def_property_readonly("init_sd", &LocalLinearMap::init_sd)
      .def_property(
          "neighbour_search", [](const LocalLinearMap& m) { return search_name(m.neighbour_search()); },
          [](LocalLinearMap& m, const std::string& s) { m.set_neighbour_search(parse_search(s)); },
          "'auto' (default), 'brute', 'occupied_cells' or 'neighbour_cells': same result, different cost")
      .def("__len__", &LocalLinearMap::size)
      .def_property_readonly("centres", &LocalLinearMap::centres, "c_k, one row per model")
      .def_property_readonly(
          "offsets",
          [](const LocalLinearMap& m) {
            lga::RowMatrix o(m.size(), m.output_dim());
            for (lga::Index k = 0; k < m.size(); ++k) o.row(k) = m.offset(k).transpose();
            return o;
          },
          "o_k, one row per model")
      .def_property_readonly(
          "matrices",
          [](const LocalLinearMap& m) {
            py::array_t<double> out({m.size(), m.output_dim(), m.input_dim()});
            auto v = out.mutable_unchecked<3>();
            for (lga::Index k = 0; k < m.size(); ++k) {
              const lga::RowMatrix M = m.matrix(k);
              for (lga::Index i = 0; i < m.output_dim(); ++i)
                for (lga::Index j = 0; j < m.input_dim(); ++j) v(k, i, j) = M(i, j);
            }
            return out;
          },
          "M_k, shape (n_models, output_dim, input_dim)")
      .def(
          "add_model",
          [](LocalLinearMap& m, const DoubleArray& c, const DoubleArray& o, const DoubleArray& M) {
            m.add_model(as_vector(c, "centre"), as_vector(o, "offset"), as_matrix(M, "matrix"));
          },
          py::arg("centre"), py::arg("offset"), py::arg("matrix"))
      .def("predict", &predict_any, py::arg("x"), "y(x) for one input (1-D) or one per row (2-D)")
      .def(
          "predict_exact",
          [](const LocalLinearMap& m, const DoubleArray& x) { return m.predict_exact(as_vector(x, "x")); },
          py::arg("x"), "y(x) summed over all models (no cutoff)")
      .def(
          "jacobian", [](const LocalLinearMap& m, const DoubleArray& x) { return m.jacobian(as_vector(x, "x")); },
          py::arg("x"), "dy/dx, shape (output_dim, input_dim)")
      .def(
          "weights", [](const LocalLinearMap& m, const DoubleArray& x) { return m.weights(as_vector(x, "x")); },
          py::arg("x"), "phi_k(x) for all models (0 beyond the cutoff)")
      .def(
          "neighbours", [](const LocalLinearMap& m, const DoubleArray& x) { return m.neighbours(as_vector(x, "x")); },
          py::arg("x"), "indices of the contributing models")
      .def(
          "nearest_distance",
          [](const LocalLinearMap& m, const DoubleArray& x) { return m.nearest_distance(as_vector(x, "x")); },
          py::arg("x"))
      .def(
          "ensure_model", [](LocalLinearMap& m, const DoubleArray& x) { return m.ensure_model(as_vector(x, "x")); },
          py::arg("x"), "insertion rule; True if a model was added")
      .def(
          "update",
          [](LocalLinearMap& m, const DoubleArray& x, const DoubleArray& u, double eta) {
            m.update(as_vector(x, "x"), as_vector(u, "u"), eta);
          },
          py::arg("x"), py::arg("u"), py::arg("eta"),
          "insertion, then o_k += eta phi_k u, M_k += eta phi_k u (x-c_k)^T")
      .def(
          "train",
          [](LocalLinearMap& m, const DoubleArray& x, const DoubleArray& t, double eta) {
            m.train(as_vector(x, "x"), as_vector(t, "target"), eta);
          },
          py::arg("x"), py::arg("target"), py::arg("eta"), "update(x, target - y(x), eta)")
      .def("parameters", &LocalLinearMap::parameters, "flat theta: per model o_k then M_k row-major")
      .def(
          "set_parameters", [](LocalLinearMap& m, const DoubleArray& t) { m.set_parameters(as_vector(t, "theta")); },
          py::arg("theta"))
      .def(
          "parameter_gradient",
          [](const LocalLinearMap& m, const DoubleArray& x, const DoubleArray& u) {
            return m.parameter_gradient(as_vector(x, "x"), as_vector(u, "u"));
          },
          py::arg("x"), py::arg("u"), "(dy/dtheta)^T u at x")
      .def("to_bytes", [](const LocalLinearMap& m) { return py::bytes(m.to_bytes()); })
      .def_static(
          "from_bytes", [](const py::bytes& b) { return LocalLinearMap::from_bytes(std::string(b)); }, py::arg("data"))
      .def("__eq__", [](const LocalLinearMap& a, const LocalLinearMap& b) { return a == b; })
      .def("__copy__", [](const LocalLinearMap& m) { return LocalLinearMap(m); })
      .def("__deepcopy__", [](const LocalLinearMap& m, py::dict) { return LocalLinearMap(m); })
      .def(py::pickle([](const LocalLinearMap& m) { return py::bytes(m.to_bytes()); },
                      [](const py::bytes& b) { return LocalLinearMap::from_bytes(std::string(b)); }))
      .def("__repr__", [](const LocalLinearMap& m) {
        return lga::msg("LocalLinearMap(input_dim=", m.input_dim(), ", output_dim=", m.output_dim(),
                        ", radius=", m.radius(), ", cutoff=", m.cutoff(), ", n_models=", m.size(), ")");
      });
}

}  // namespace lga_py

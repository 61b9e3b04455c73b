// lga_cpp.OnlineLGA: online Latent Goal Analysis (see online_lga.hpp).
#include <algorithm>
#include <string>
#include <vector>

#include "common.hpp"
#include "learner_gil.hpp"
#include "lga/online/online_lga.hpp"

namespace lga_py {

namespace {
using lga::OnlineLGA;
using lga::OnlineLGAParams;

py::dict params_dict(const OnlineLGAParams& p) {
  py::dict d;
  d["context_dim"] = p.context_dim;
  d["action_dim"] = p.action_dim;
  d["latent_dim"] = p.latent_dim;
  d["radius_h"] = p.radius_h;
  d["radius_f"] = p.radius_f;
  d["radius_ec"] = p.radius_ec;
  d["radius_ea"] = p.radius_ea;
  d["eta_d"] = p.eta_d;
  d["eta_c"] = p.eta_c;
  d["epsilon"] = p.epsilon;
  d["init_sd"] = p.init_sd;
  d["cutoff"] = p.cutoff;
  d["seed"] = p.seed;
  return d;
}
}  // namespace

void bind_online_lga(py::module_& m) {
  py::class_<OnlineLGA>(m, "OnlineLGA", R"doc(
Online LGA: r^(c, a) = -||h^(c) - f^(a)||^2 + e^_c(c) + e^_a(a) + k, learned sample by sample.

h^ (goal detection, context -> latent), f^ (self detection, action -> latent), e^_c, e^_a are
local linear maps (radii 2.0, 0.25, 0.5, 0.5); ``update(c, a, r)`` applies the paper's rules
(eta_d = 0.015, eta_c = 0.005, epsilon = 0.05) and returns the error e = r - r^(c, a).
The defaults are the reaching experiment's (context_dim 6, action_dim 3, latent_dim 2).
)doc")
      .def(py::init([](lga::Index context_dim, lga::Index action_dim, lga::Index latent_dim, double radius_h,
                       double radius_f, double radius_ec, double radius_ea, double eta_d, double eta_c, double epsilon,
                       double init_sd, double cutoff, std::uint64_t seed) {
             OnlineLGAParams p;
             p.context_dim = context_dim;
             p.action_dim = action_dim;
             p.latent_dim = latent_dim;
             p.radius_h = radius_h;
             p.radius_f = radius_f;
             p.radius_ec = radius_ec;
             p.radius_ea = radius_ea;
             p.eta_d = eta_d;
             p.eta_c = eta_c;
             p.epsilon = epsilon;
             p.init_sd = init_sd;
             p.cutoff = cutoff;
             p.seed = seed;
             return OnlineLGA(p);
           }),
           py::kw_only(), py::arg("context_dim") = 6, py::arg("action_dim") = 3, py::arg("latent_dim") = 2,
           py::arg("radius_h") = 2.0, py::arg("radius_f") = 0.25, py::arg("radius_ec") = 0.5,
           py::arg("radius_ea") = 0.5, py::arg("eta_d") = 0.015, py::arg("eta_c") = 0.005, py::arg("epsilon") = 0.05,
           py::arg("init_sd") = 0.01, py::arg("cutoff") = 3.0, py::arg("seed") = 0)
      .def_property_readonly("params", [](const OnlineLGA& m) { return params_dict(m.params()); })
      .def_property_readonly("context_dim", [](const OnlineLGA& m) { return m.params().context_dim; })
      .def_property_readonly("action_dim", [](const OnlineLGA& m) { return m.params().action_dim; })
      .def_property_readonly("latent_dim", [](const OnlineLGA& m) { return m.params().latent_dim; })
      .def(
          "predict",
          [](const OnlineLGA& m, const DoubleArray& c, const DoubleArray& a) -> py::object {
            if (c.ndim() == 2 || a.ndim() == 2) {
              auto C = as_matrix(c, "c");
              auto A = as_matrix(a, "a");
              lga::Vector out =
                  const_call_without_gil(m, C.rows(), [&](const OnlineLGA& mm) { return mm.predict_many(C, A); });
              return py::cast(out);
            }
            return py::cast(m.predict(as_vector(c, "c"), as_vector(a, "a")));
          },
          py::arg("c"), py::arg("a"), "r^(c, a) for one sample (1-D) or one per row (2-D)")
      .def(
          "goal", [](const OnlineLGA& m, const DoubleArray& c) { return m.goal(as_vector(c, "c")); }, py::arg("c"),
          "latent goal x^* = h^(c)")
      .def(
          "outcome", [](const OnlineLGA& m, const DoubleArray& a) { return m.outcome(as_vector(a, "a")); },
          py::arg("a"), "latent outcome x^ = f^(a)")
      .def(
          "goals",
          [](const OnlineLGA& m, const DoubleArray& C) {
            auto Cm = as_matrix(C, "C");
            return const_call_without_gil(m, Cm.rows(), [&](const OnlineLGA& mm) { return mm.goals(Cm); });
          },
          py::arg("C"), "h^ of every row of C")
      .def(
          "outcomes",
          [](const OnlineLGA& m, const DoubleArray& A) {
            auto Am = as_matrix(A, "A");
            return const_call_without_gil(m, Am.rows(), [&](const OnlineLGA& mm) { return mm.outcomes(Am); });
          },
          py::arg("A"), "f^ of every row of A")
      .def(
          "effort_context",
          [](const OnlineLGA& m, const DoubleArray& c) { return m.effort_context(as_vector(c, "c")); }, py::arg("c"),
          "e^_c(c)")
      .def(
          "effort_action", [](const OnlineLGA& m, const DoubleArray& a) { return m.effort_action(as_vector(a, "a")); },
          py::arg("a"), "e^_a(a)")
      .def_property_readonly("bias", &OnlineLGA::bias, "k")
      .def(
          "update",
          [](OnlineLGA& m, const DoubleArray& c, const DoubleArray& a, double r) {
            m.exclusive_use().check_idle("OnlineLGA.update");
            return m.update(as_vector(c, "c"), as_vector(a, "a"), r);
          },
          py::arg("c"), py::arg("a"), py::arg("r"), "one online step; returns e = r - r^(c, a) before it")
      .def(
          "update_many",
          [](OnlineLGA& m, const DoubleArray& C, const DoubleArray& A, const DoubleArray& R) {
            auto Cm = as_matrix(C, "C");
            auto Am = as_matrix(A, "A");
            auto Rv = as_vector(R, "r");
            return mutating_call_without_gil(m, Cm.rows(), "OnlineLGA.update_many",
                                             [&](OnlineLGA& mm) { return mm.update_many(Cm, Am, Rv); });
          },
          py::arg("C"), py::arg("A"), py::arg("r"), "update with every row in order; returns the errors")
      .def(
          "replay",
          [](OnlineLGA& m, const DoubleArray& C, const DoubleArray& A, const DoubleArray& R, lga::Index passes,
             std::uint64_t seed) {
            auto Cm = as_matrix(C, "C");
            auto Am = as_matrix(A, "A");
            auto Rv = as_vector(R, "r");
            return mutating_call_without_gil(m, Cm.rows() * std::max<lga::Index>(passes, 0), "OnlineLGA.replay",
                                             [&](OnlineLGA& mm) {
                                               lga::RandomStream rng(seed);
                                               OnlineLGA::ReplayMemo memo;
                                               std::vector<lga::Index> order;
                                               return mm.replay(Cm, Am, Rv, passes, rng, memo, order);
                                             });
          },
          py::arg("C"), py::arg("A"), py::arg("r"), py::arg("passes") = 10, py::arg("seed") = 0,
          R"doc(Consolidation: ``passes`` passes over the rows of (C, A, r), each in a fresh random order
(seeded by ``seed``), every row through ``update``. Each row's neighbour sets are computed on its
first visit and reused on the others (bit for bit what the same updates give one by one). Returns the
mean squared error of the ``len(r) * passes`` updates.)doc")
      .def(
          "partial_fit",
          [](OnlineLGA& m, const DoubleArray& C, const DoubleArray& A, const DoubleArray& R) -> OnlineLGA& {
            auto Cm = as_matrix(C, "C");
            auto Am = as_matrix(A, "A");
            auto Rv = as_vector(R, "r");
            mutating_call_without_gil(m, Cm.rows(), "OnlineLGA.partial_fit",
                                      [&](OnlineLGA& mm) { return mm.update_many(Cm, Am, Rv); });
            return m;
          },
          py::arg("C"), py::arg("A"), py::arg("r"), py::return_value_policy::reference_internal,
          "scikit-learn style: update_many, returns self")
      .def(
          "set_neighbour_search",
          [](OnlineLGA& m, const std::string& mode) {
            using NS = lga::LocalLinearMap::NeighbourSearch;
            NS ns;
            if (mode == "auto")
              ns = NS::Auto;
            else if (mode == "brute")
              ns = NS::Brute;
            else if (mode == "occupied_cells")
              ns = NS::OccupiedCells;
            else if (mode == "neighbour_cells")
              ns = NS::NeighbourCells;
            else
              throw std::invalid_argument(
                  lga::msg("neighbour_search must be 'auto', 'brute', 'occupied_cells' or "
                           "'neighbour_cells', got '",
                           mode, "'"));
            m.set_neighbour_search(ns);
          },
          py::arg("mode"), "neighbour search of all four maps (same results; for benchmarks)")
      .def_property_readonly("n_updates", &OnlineLGA::n_updates)
      .def_property_readonly(
          "model_counts",
          [](const OnlineLGA& m) {
            py::dict d;
            d["h"] = m.h().size();
            d["f"] = m.f().size();
            d["ec"] = m.ec().size();
            d["ea"] = m.ea().size();
            return d;
          },
          "number of local models of h^, f^, e^_c, e^_a")
      .def_property_readonly(
          "h", [](const OnlineLGA& m) { return m.h(); }, "copy of h^ (LocalLinearMap)")
      .def_property_readonly(
          "f", [](const OnlineLGA& m) { return m.f(); }, "copy of f^")
      .def_property_readonly(
          "ec", [](const OnlineLGA& m) { return m.ec(); }, "copy of e^_c")
      .def_property_readonly(
          "ea", [](const OnlineLGA& m) { return m.ea(); }, "copy of e^_a")
      .def("to_bytes", [](const OnlineLGA& m) { return py::bytes(m.to_bytes()); })
      .def_static(
          "from_bytes", [](const py::bytes& b) { return OnlineLGA::from_bytes(std::string(b)); }, py::arg("data"))
      .def("__eq__", [](const OnlineLGA& a, const OnlineLGA& b) { return a == b; })
      .def("__copy__", [](const OnlineLGA& m) { return OnlineLGA(m); })
      .def("__deepcopy__", [](const OnlineLGA& m, py::dict) { return OnlineLGA(m); })
      .def(py::pickle([](const OnlineLGA& m) { return py::bytes(m.to_bytes()); },
                      [](const py::bytes& b) { return OnlineLGA::from_bytes(std::string(b)); }))
      .def("__repr__", [](const OnlineLGA& m) {
        return lga::msg("OnlineLGA(context_dim=", m.params().context_dim, ", action_dim=", m.params().action_dim,
                        ", latent_dim=", m.params().latent_dim, ", n_updates=", m.n_updates(),
                        ", models h/f/ec/ea=", m.h().size(), "/", m.f().size(), "/", m.ec().size(), "/", m.ea().size(),
                        ")");
      });
}

}  // namespace lga_py

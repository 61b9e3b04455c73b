// Bindings of LatentGoalAnalysis (latent_goal_analysis.hpp) as lga_cpp._core._LatentGoalAnalysis; the
// scikit-learn estimator around it is python/lga_cpp/lga.py.
#include "common.hpp"
#include "lga/batch/latent_goal_analysis.hpp"

namespace lga_py {

py::dict solution_to_dict(const lga::GoalSpaceSolution& s);  // bind_goal_space_search.cpp

void bind_latent_goal_analysis(py::module_& m) {
  using L = lga::LatentGoalAnalysis;
  using lga::RowMatrix;
  using lga::SparseRowMatrix;
  using lga::Vector;
  py::class_<L>(m, "_LatentGoalAnalysis", "C++ core of lga_cpp.LatentGoalAnalysis (use that class)")
      .def(py::init([](long long n_components, const std::string& norm, const std::string& scope,
                       const std::string& solver, int n_restarts, std::uint64_t seed, long long max_iter, double tol,
                       double paper_step, int n_check_samples) {
             lga::LatentGoalAnalysisOptions o;
             o.n_components = n_components;
             o.norm = lga::parse_cost_norm(norm);
             o.scope = lga::parse_cost_scope(scope);
             o.solver = lga::parse_goal_solver(solver);
             o.n_restarts = n_restarts;
             o.seed = seed;
             o.max_iter = max_iter;
             o.tol = tol;
             o.paper_step = paper_step;
             o.n_check_samples = n_check_samples;
             return L(o);
           }),
           py::arg("n_components") = 1, py::arg("norm") = "squared-frobenius", py::arg("scope") = "projected",
           py::arg("solver") = "lbfgs", py::arg("n_restarts") = 4, py::arg("seed") = 0, py::arg("max_iter") = -1,
           py::arg("tol") = -1.0, py::arg("paper_step") = 1e-3, py::arg("n_check_samples") = 8)
      .def(
          "fit",
          [](L& self, const DoubleArray& K, long long n_context_features) {
            const lga::Matrix Km(as_matrix(K, "K"));
            py::gil_scoped_release release;
            self.fit(Km, n_context_features);
          },
          py::arg("K"), py::arg("n_context_features"))
      .def(
          "set_latent_basis",
          [](L& self, const DoubleArray& v, const DoubleArray& s) {
            self.set_latent_basis(lga::Matrix(as_matrix(v, "v")), Vector(as_vector(s, "s")));
          },
          py::arg("v"), py::arg("s"))
      .def_property_readonly("fitted", &L::fitted)
      .def_property_readonly("K", &L::K)
      .def_property_readonly("Kcc", &L::Kcc)
      .def_property_readonly("Kca", &L::Kca)
      .def_property_readonly("Kaa", &L::Kaa)
      .def_property_readonly("H", &L::H)
      .def_property_readonly("M", &L::M)
      .def_property_readonly("Rc", &L::Rc)
      .def_property_readonly("Ra", &L::Ra)
      .def_property_readonly("U", &L::U)
      .def_property_readonly("V", &L::V)
      .def_property_readonly("X", &L::X)
      .def_property_readonly("v", &L::v)
      .def_property_readonly("s", &L::s)
      .def_property_readonly("singular_values", &L::singular_values)
      .def_property_readonly("rank", &L::rank)
      .def_property_readonly("n_components", &L::n_components)
      .def_property_readonly("n_context_features", &L::n_context_features)
      .def_property_readonly("n_action_features", &L::n_action_features)
      .def_property_readonly("solution", [](const L& self) { return solution_to_dict(self.solution()); })
      .def_property_readonly("self_check",
                             [](const L& self) {
                               const auto& c = self.self_check();
                               py::dict d;
                               d["factorization"] = c.factorization;
                               d["reward"] = c.reward;
                               d["stationarity"] = c.stationarity;
                               return d;
                             })
      .def_property_readonly("problem_A", [](const L& self) { return self.problem().A(); })
      .def_property_readonly("problem_B", [](const L& self) { return self.problem().B(); })
      // Dense and CSR overloads (the dense one first: numpy arrays never go through scipy).
      .def(
          "goals", [](const L& self, const DoubleArray& c) { return self.goals(as_matrix(c, "psi_c")); },
          py::arg("psi_c"))
      .def(
          "goals_sparse", [](const L& self, const SparseRowMatrix& c) { return self.goals(c); }, py::arg("psi_c"))
      .def(
          "outcomes", [](const L& self, const DoubleArray& a) { return self.outcomes(as_matrix(a, "psi_a")); },
          py::arg("psi_a"))
      .def(
          "context_cost", [](const L& self, const DoubleArray& c) { return self.context_cost(as_matrix(c, "psi_c")); },
          py::arg("psi_c"))
      .def(
          "context_cost_sparse", [](const L& self, const SparseRowMatrix& c) { return self.context_cost(c); },
          py::arg("psi_c"))
      .def(
          "action_cost", [](const L& self, const DoubleArray& a) { return self.action_cost(as_matrix(a, "psi_a")); },
          py::arg("psi_a"))
      .def(
          "reward",
          [](const L& self, const DoubleArray& c, const DoubleArray& a) {
            return self.reward(as_matrix(c, "psi_c"), as_matrix(a, "psi_a"));
          },
          py::arg("psi_c"), py::arg("psi_a"))
      .def(
          "reward_sparse",
          [](const L& self, const SparseRowMatrix& c, const DoubleArray& a) {
            return self.reward(c, as_matrix(a, "psi_a"));
          },
          py::arg("psi_c"), py::arg("psi_a"))
      .def(
          "truncated_reward",
          [](const L& self, const DoubleArray& c, const DoubleArray& a) {
            return self.truncated_reward(as_matrix(c, "psi_c"), as_matrix(a, "psi_a"));
          },
          py::arg("psi_c"), py::arg("psi_a"))
      .def(
          "policy_scores",
          [](const L& self, const DoubleArray& c, const DoubleArray& a, bool with_action_cost) {
            auto cm = as_matrix(c, "psi_c");
            auto am = as_matrix(a, "psi_a");
            py::gil_scoped_release release;
            return self.policy_scores(cm, am, with_action_cost);
          },
          py::arg("psi_c"), py::arg("psi_a"), py::arg("with_action_cost") = true)
      .def(
          "policy_scores_sparse",
          [](const L& self, const SparseRowMatrix& c, const DoubleArray& a, bool with_action_cost) {
            auto am = as_matrix(a, "psi_a");
            py::gil_scoped_release release;
            return self.policy_scores(c, am, with_action_cost);
          },
          py::arg("psi_c"), py::arg("psi_a"), py::arg("with_action_cost") = true);
}

}  // namespace lga_py

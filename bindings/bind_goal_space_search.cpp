// Bindings of the constrained gradient search for v, s (goal_space_search.hpp): the n-dim problem
// E(X) with its gradients (for finite-difference checks and experiments) and the two solvers.
#include "common.hpp"
#include "lga/batch/goal_space_search.hpp"

namespace lga_py {

namespace {

lga::Matrix to_matrix(const DoubleArray& a, const char* name) { return lga::Matrix(as_matrix(a, name)); }
lga::Vector to_vector(const DoubleArray& a, const char* name) { return lga::Vector(as_vector(a, name)); }

}  // namespace

py::dict solution_to_dict(const lga::GoalSpaceSolution& s) {
  py::dict d;
  d["X"] = s.X;
  d["v"] = s.v;
  d["s"] = s.s;
  d["objective"] = s.objective;
  d["gradient_norm"] = s.gradient_norm;
  d["relative_gradient"] = s.relative_gradient;
  d["n_iter"] = s.iterations;
  d["total_iterations"] = s.total_iterations;
  d["n_starts"] = s.starts;
  d["best_start"] = s.best_start;
  d["start_objectives"] = s.start_objectives;
  d["converged"] = s.converged;
  d["diverged"] = s.diverged;
  d["solver"] = s.solver;
  d["message"] = s.message;
  return d;
}

void bind_goal_space_search(py::module_& m) {
  using P = lga::GoalSpaceProblem;
  py::class_<P>(m, "GoalSpaceProblem",
                "The n-dim problem of choosing X = v s^2 v^T (docs/design/lga_batch.md §3):\n"
                "E(X) = N(A + D X^-1 D) + N(B + X), D = diag(d), N = squared Frobenius or Frobenius norm\n"
                "(offset_c/offset_a add the constant parts of the full Rc, Ra norms).")
      .def(py::init([](const DoubleArray& A, const DoubleArray& B, const DoubleArray& d, const std::string& norm,
                       double offset_c, double offset_a) {
             return P(to_matrix(A, "A"), to_matrix(B, "B"), to_vector(d, "d"), lga::parse_cost_norm(norm), offset_c,
                      offset_a);
           }),
           py::arg("A"), py::arg("B"), py::arg("d"), py::arg("norm") = "squared-frobenius", py::arg("offset_c") = 0.0,
           py::arg("offset_a") = 0.0)
      .def_property_readonly("n", &P::n)
      .def_property_readonly("A", &P::A)
      .def_property_readonly("B", &P::B)
      .def_property_readonly("d", &P::d)
      .def_property_readonly("norm", [](const P& p) { return lga::cost_norm_name(p.norm()); })
      .def(
          "objective", [](const P& p, const DoubleArray& X) { return p.objective(to_matrix(X, "X")); }, py::arg("X"),
          "E(X); +inf where X is not positive definite")
      .def(
          "gradient", [](const P& p, const DoubleArray& X) { return p.gradient(to_matrix(X, "X")); }, py::arg("X"),
          "grad_X E = Ga - X^-1 D Gc D X^-1")
      .def(
          "objective_L", [](const P& p, const DoubleArray& L) { return p.objective_L(to_matrix(L, "L")); },
          py::arg("L"), "E(L L^T) for lower-triangular L")
      .def(
          "gradient_L", [](const P& p, const DoubleArray& L) { return p.gradient_L(to_matrix(L, "L")); }, py::arg("L"),
          "grad_L E = 2 tril(grad_X E L)")
      .def(
          "objective_vs",
          [](const P& p, const DoubleArray& v, const DoubleArray& s) {
            return p.objective_vs(to_matrix(v, "v"), to_vector(s, "s"));
          },
          py::arg("v"), py::arg("s"), "E(v, s) = N(A + D v s^-2 v^T D) + N(B + v s^2 v^T)")
      .def(
          "gradient_vs",
          [](const P& p, const DoubleArray& v, const DoubleArray& s) {
            return p.gradient_vs(to_matrix(v, "v"), to_vector(s, "s"));
          },
          py::arg("v"), py::arg("s"), "(dE/dv, dE/ds) of the paper's parametrisation (v free)")
      .def(
          "cost_matrices", [](const P& p, const DoubleArray& X) { return p.cost_matrices(to_matrix(X, "X")); },
          py::arg("X"), "(Rc^(n), Ra^(n)) = (A + D X^-1 D, B + X)")
      .def(
          "stationarity", [](const P& p, const DoubleArray& X) { return p.stationarity(to_matrix(X, "X")); },
          py::arg("X"), "(X Ga X, D Gc D): equal at a stationary point")
      .def("__repr__", [](const P& p) {
        return lga::msg("GoalSpaceProblem(n=", p.n(), ", norm='", lga::cost_norm_name(p.norm()), "')");
      });

  m.def(
      "solve_goal_space_lbfgs",
      [](const P& p, double gradient_tol, int max_iter, int history, int n_starts, std::uint64_t seed) {
        lga::LbfgsOptions o;
        o.gradient_tol = gradient_tol;
        o.max_iter = max_iter;
        o.history = history;
        o.n_starts = n_starts;
        o.seed = seed;
        lga::GoalSpaceSolution s;
        {
          py::gil_scoped_release release;
          s = lga::solve_lbfgs(p, o);
        }
        return solution_to_dict(s);
      },
      py::arg("problem"), py::arg("gradient_tol") = 1e-10, py::arg("max_iter") = 1000, py::arg("history") = 10,
      py::arg("n_starts") = 1, py::arg("seed") = 0,
      "Default solver: normalise by c = max(d), L-BFGS over X = L L^T from X0 = D/c (+ n_starts-1 seeded random SPD "
      "starts), keep the best; returns a dict (X, v, s, objective, n_iter, best_start, ...)");
  m.def(
      "solve_goal_space_paper",
      [](const P& p, double step, double tol, long long max_iter) {
        lga::PaperSolverOptions o;
        o.step = step;
        o.tol = tol;
        o.max_iter = max_iter;
        lga::GoalSpaceSolution s;
        {
          py::gil_scoped_release release;
          s = lga::solve_paper(p, o);
        }
        return solution_to_dict(s);
      },
      py::arg("problem"), py::arg("step") = 1e-3, py::arg("tol") = 1e-12, py::arg("max_iter") = 1000000,
      "The paper's solver: v = s = I, fixed step on (v, s), polar re-orthonormalisation of v; divergence is "
      "reported in the dict (diverged, message), never as NaNs");
}

}  // namespace lga_py

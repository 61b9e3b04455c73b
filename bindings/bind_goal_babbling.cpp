// lga_cpp.GoalBabbling: the inverse model of the reaching experiment (see goal_babbling.hpp).
#include <algorithm>
#include <string>
#include <vector>

#include "common.hpp"
#include "learner_gil.hpp"
#include "lga/online/goal_babbling.hpp"
#include "lga/random_stream.hpp"

namespace lga_py {

namespace {
using lga::GoalBabbling;
using lga::GoalBabblingParams;

lga::Vector opt_vector(const py::object& o, const char* name) {
  if (o.is_none()) return lga::Vector();
  DoubleArray a = o.cast<DoubleArray>();
  return as_vector(a, name);
}
}  // namespace

void bind_goal_babbling(py::module_& m) {
  py::class_<GoalBabbling> cls(m, "GoalBabbling", R"doc(
Goal babbling of the inverse model g: latent goal x^* -> action a (a local linear map).

``action(goal)`` = clip(g(goal) + E_t(goal)) with the slowly varying exploratory linear map
E_t(x) = A_t x + b_t (entries N(0, sigma^2), each step e <- nu (e + N(0, (0.1 sigma)^2)));
``train(x_hat, x_hat_prev, goal, goal_prev, a, a_prev)`` steps g toward a at x_hat with weight
w = w_dir * w_eff. g starts as the constant ``home`` = (0, pi/4, pi/4). Radius default 0.06 (latent
units; the paper's 0.15 is ``GoalBabbling.PAPER_RADIUS``, which the reaching experiment uses).
``lower``/``upper``: joint limits (None = unbounded).
)doc");
  cls.def(py::init([](lga::Index latent_dim, lga::Index action_dim, double radius, double eta, double sigma,
                      double sigma_delta_ratio, double cutoff, py::object home, py::object lower, py::object upper,
                      double home_probability, lga::Index home_interval, lga::Index home_steps, std::uint64_t seed) {
            GoalBabblingParams p;
            p.latent_dim = latent_dim;
            p.action_dim = action_dim;
            p.radius = radius;
            p.eta = eta;
            p.sigma = sigma;
            p.sigma_delta_ratio = sigma_delta_ratio;
            p.cutoff = cutoff;
            p.home = opt_vector(home, "home");
            p.lower = opt_vector(lower, "lower");
            p.upper = opt_vector(upper, "upper");
            p.home_probability = home_probability;
            p.home_interval = home_interval;
            p.home_steps = home_steps;
            p.seed = seed;
            return GoalBabbling(p);
          }),
          py::kw_only(), py::arg("latent_dim") = 2, py::arg("action_dim") = 3,
          py::arg("radius") = GoalBabblingParams::kDefaultRadius, py::arg("eta") = 0.02, py::arg("sigma") = 0.15,
          py::arg("sigma_delta_ratio") = 0.1, py::arg("cutoff") = 3.0, py::arg("home") = py::none(),
          py::arg("lower") = py::none(), py::arg("upper") = py::none(), py::arg("home_probability") = 0.0,
          py::arg("home_interval") = 25, py::arg("home_steps") = 25, py::arg("seed") = 0)
      .def_property_readonly_static("DEFAULT_RADIUS", [](py::object) { return GoalBabblingParams::kDefaultRadius; })
      .def_property_readonly_static("PAPER_RADIUS", [](py::object) { return GoalBabblingParams::kPaperRadius; })
      .def_property_readonly("latent_dim", [](const GoalBabbling& g) { return g.params().latent_dim; })
      .def_property_readonly("action_dim", [](const GoalBabbling& g) { return g.params().action_dim; })
      .def_property_readonly("radius", [](const GoalBabbling& g) { return g.params().radius; })
      .def_property_readonly("eta", [](const GoalBabbling& g) { return g.params().eta; })
      .def_property_readonly("sigma", [](const GoalBabbling& g) { return g.params().sigma; })
      .def_property_readonly("home", &GoalBabbling::home)
      .def_property_readonly("lower", &GoalBabbling::lower)
      .def_property_readonly("upper", &GoalBabbling::upper)
      .def(
          "action", [](GoalBabbling& g, const DoubleArray& goal) { return g.action(as_vector(goal, "goal")); },
          py::arg("goal"), "clip(g(goal) + E_t(goal)); advances the noise process")
      .def(
          "inverse",
          [](const GoalBabbling& g, const DoubleArray& goal) -> py::object {
            if (goal.ndim() == 2) {
              auto G = as_matrix(goal, "goal");
              lga::RowMatrix out =
                  const_call_without_gil(g, G.rows(), [&](const GoalBabbling& gg) { return gg.inverse_many(G); });
              return py::cast(out);
            }
            return py::cast(g.inverse(as_vector(goal, "goal")));
          },
          py::arg("goal"), "clip(g(goal)), noise-free (1-D goal or one per row)")
      .def(
          "noise", [](const GoalBabbling& g, const DoubleArray& goal) { return g.noise(as_vector(goal, "goal")); },
          py::arg("goal"), "E_t(goal) = A_t goal + b_t")
      .def_property_readonly("noise_matrix", &GoalBabbling::noise_matrix, "A_t")
      .def_property_readonly("noise_offset", &GoalBabbling::noise_offset, "b_t")
      .def("advance_noise", &GoalBabbling::advance_noise)
      .def(
          "train",
          [](GoalBabbling& g, const DoubleArray& x_hat, const DoubleArray& x_hat_prev, const DoubleArray& goal,
             const DoubleArray& goal_prev, const DoubleArray& a, const DoubleArray& a_prev) {
            g.exclusive_use().check_idle("GoalBabbling.train");
            return g.train(as_vector(x_hat, "x_hat"), as_vector(x_hat_prev, "x_hat_prev"), as_vector(goal, "goal"),
                           as_vector(goal_prev, "goal_prev"), as_vector(a, "a"), as_vector(a_prev, "a_prev"));
          },
          py::arg("x_hat"), py::arg("x_hat_prev"), py::arg("goal"), py::arg("goal_prev"), py::arg("a"),
          py::arg("a_prev"), "weighted step of g toward a at x_hat; returns w = w_dir * w_eff")
      .def(
          "replay",
          [](GoalBabbling& g, const DoubleArray& x_hat, const DoubleArray& x_hat_prev, const DoubleArray& goal,
             const DoubleArray& goal_prev, const DoubleArray& a, const DoubleArray& a_prev, lga::Index passes,
             std::uint64_t seed) {
            auto X = as_matrix(x_hat, "x_hat");
            auto Xp = as_matrix(x_hat_prev, "x_hat_prev");
            auto G = as_matrix(goal, "goal");
            auto Gp = as_matrix(goal_prev, "goal_prev");
            auto Am = as_matrix(a, "a");
            auto Ap = as_matrix(a_prev, "a_prev");
            return mutating_call_without_gil(g, X.rows() * std::max<lga::Index>(passes, 0), "GoalBabbling.replay",
                                             [&](GoalBabbling& gg) {
                                               lga::RandomStream rng(seed);
                                               std::vector<lga::Index> order;
                                               return gg.replay(X, Xp, G, Gp, Am, Ap, passes, rng, order);
                                             });
          },
          py::arg("x_hat"), py::arg("x_hat_prev"), py::arg("goal"), py::arg("goal_prev"), py::arg("a"),
          py::arg("a_prev"), py::arg("passes") = 10, py::arg("seed") = 0,
          R"doc(Consolidation of g: ``passes`` passes over the rows (one training pair each, with its
predecessor), each pass in a fresh random order seeded by ``seed``, with the weights and the clip of
``train`` (no home-return override). Leaves the counters, ``last_w_*`` and the noise process alone.
Returns the mean weight w.)doc")
      .def_static(
          "weights",
          [](const DoubleArray& x_hat, const DoubleArray& x_hat_prev, const DoubleArray& goal,
             const DoubleArray& goal_prev, const DoubleArray& a, const DoubleArray& a_prev) {
            return GoalBabbling::weights(as_vector(x_hat, "x_hat"), as_vector(x_hat_prev, "x_hat_prev"),
                                         as_vector(goal, "goal"), as_vector(goal_prev, "goal_prev"), as_vector(a, "a"),
                                         as_vector(a_prev, "a_prev"));
          },
          py::arg("x_hat"), py::arg("x_hat_prev"), py::arg("goal"), py::arg("goal_prev"), py::arg("a"),
          py::arg("a_prev"), "(w_dir, w_eff before clipping)")
      .def_property_readonly("last_w_dir", &GoalBabbling::last_w_dir)
      .def_property_readonly("last_w_eff", &GoalBabbling::last_w_eff)
      .def_property_readonly("n_clipped", &GoalBabbling::n_clipped, "how often w_eff was clipped to 1")
      .def_property_readonly("n_trained", &GoalBabbling::n_trained)
      .def_property_readonly("n_actions", &GoalBabbling::n_actions)
      .def_property_readonly("returning_home", &GoalBabbling::returning_home)
      .def_property_readonly("n_models", [](const GoalBabbling& g) { return g.model().size(); })
      .def_property_readonly(
          "model", [](const GoalBabbling& g) { return g.model(); }, "copy of g (LocalLinearMap)")
      .def("to_bytes", [](const GoalBabbling& g) { return py::bytes(g.to_bytes()); })
      .def_static(
          "from_bytes", [](const py::bytes& b) { return GoalBabbling::from_bytes(std::string(b)); }, py::arg("data"))
      .def("__eq__", [](const GoalBabbling& a, const GoalBabbling& b) { return a == b; })
      .def("__copy__", [](const GoalBabbling& g) { return GoalBabbling(g); })
      .def("__deepcopy__", [](const GoalBabbling& g, py::dict) { return GoalBabbling(g); })
      .def(py::pickle([](const GoalBabbling& g) { return py::bytes(g.to_bytes()); },
                      [](const py::bytes& b) { return GoalBabbling::from_bytes(std::string(b)); }))
      .def("__repr__", [](const GoalBabbling& g) {
        return lga::msg("GoalBabbling(latent_dim=", g.params().latent_dim, ", action_dim=", g.params().action_dim,
                        ", radius=", g.params().radius, ", n_models=", g.model().size(), ", n_actions=", g.n_actions(),
                        ")");
      });
}

}  // namespace lga_py

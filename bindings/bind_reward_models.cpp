// Bindings of lga::QuadraticRewardModel and lga::BilinearRewardModel (fit from RewardStatistics,
// predict, policy scores). The scikit-learn estimators live in lga_cpp/regression.py.
#include "common.hpp"
#include "lga/batch/bilinear_reward_model.hpp"
#include "lga/batch/quadratic_reward_model.hpp"
#include "reward_batch.hpp"

namespace lga_py {

namespace {
lga::RewardFitOptions make_options(const std::string& solver, double ridge, const std::string& gauge,
                                   py::object constant_feature, double step, long epochs, double whitened_step,
                                   long whitened_epochs) {
  lga::RewardFitOptions o;
  o.solver = solver;
  o.ridge = ridge;
  o.gauge = gauge;
  if (constant_feature.is_none()) {
    o.constant_feature = -2;  // detect from the statistics
  } else {
    o.constant_feature = constant_feature.cast<lga::Index>();
    if (o.constant_feature < -1)
      throw std::invalid_argument(
          lga::msg("constant_feature must be None, -1 or a column index, got ", o.constant_feature));
  }
  o.step = step;
  o.epochs = epochs;
  o.whitened_step = whitened_step;
  o.whitened_epochs = whitened_epochs;
  return o;
}

py::object none_if_negative(lga::Index c) { return c < 0 ? py::object(py::none()) : py::object(py::int_(c)); }

template <class Model>
void bind_common(py::class_<Model>& c) {
  c.def_property_readonly("fitted", &Model::fitted)
      .def_property_readonly("n_context_features", &Model::n_context_features)
      .def_property_readonly("n_action_features", &Model::n_action_features)
      .def_property_readonly("one_hot_actions", &Model::one_hot_actions)
      .def_property_readonly("solver", &Model::solver)
      .def_property_readonly("constant_feature", [](const Model& m) { return none_if_negative(m.constant_feature()); })
      .def_property_readonly("train_rmse", &Model::train_rmse)
      .def_property_readonly("whitening", [](const Model& m) { return to_numpy(m.whitening()); })
      .def_property_readonly("loss_history", &Model::loss_history)
      .def_property_readonly("ridge_lambda", &Model::ridge_lambda)
      .def_property_readonly("n_active_parameters", &Model::n_active_parameters)
      .def(
          "predict",
          [](const Model& m, py::handle contexts, py::handle actions) {
            ContextHolder ch;
            make_contexts(contexts, ch);
            ActionHolder ah;
            make_actions(actions, m.n_action_features(), ah);
            lga::Vector out;
            {
              py::gil_scoped_release release;
              out = m.predict(*ch.batch, *ah.batch);
            }
            DoubleArray a(out.size());
            std::copy(out.data(), out.data() + out.size(), a.mutable_data());
            return a;
          },
          py::arg("contexts"), py::arg("actions"), "predicted rewards (N)")
      .def(
          "scores",
          [](const Model& m, py::handle contexts) {
            ContextHolder ch;
            make_contexts(contexts, ch);
            lga::RowMatrix S;
            {
              py::gil_scoped_release release;
              S = m.scores(*ch.batch);
            }
            DoubleArray a({S.rows(), S.cols()});
            std::copy(S.data(), S.data() + S.size(), a.mutable_data());
            return a;
          },
          py::arg("contexts"), "policy scores (N×m) for one-hot actions");
}

#define LGA_FIT_ARGS                                                                                                 \
  py::arg("statistics"), py::kw_only(), py::arg("solver") = "exact", py::arg("ridge") = 0.0,                         \
                                        py::arg("gauge") = "minimum-norm", py::arg("constant_feature") = py::none(), \
                                        py::arg("step") = 0.01, py::arg("epochs") = 10000,                           \
                                        py::arg("whitened_step") = 1e-4, py::arg("whitened_epochs") = 1000
}  // namespace

void bind_reward_models(py::module_& m) {
  using Q = lga::QuadraticRewardModel;
  py::class_<Q> q(m, "QuadraticRewardModel", R"doc(
Quadratic reward model r = φᵀKφ = ψcᵀKccψc + 2ψcᵀKcaψa + ψaᵀKaaψa (paper Sec. III), fitted from
RewardStatistics(design='quadratic'). solver 'exact' (minimum-norm least squares) or 'paper' (batch
gradient descent: epochs × step from 0, then whitened contexts, whitened_epochs × whitened_step).
gauge 'minimum-norm' or 'ranking' (same predictions, Kca centred over actions; docs/design/lga_batch.md §4).)doc");
  q.def(py::init<>())
      .def(
          "fit",
          [](Q& self, const lga::RewardStatistics& s, const std::string& solver, double ridge, const std::string& gauge,
             py::object c0, double step, long epochs, double wstep, long wepochs) -> Q& {
            auto o = make_options(solver, ridge, gauge, c0, step, epochs, wstep, wepochs);
            s.settle();  // under the GIL: pending counts are added once, by one thread
            py::gil_scoped_release release;
            return self.fit(s, o);
          },
          LGA_FIT_ARGS, py::return_value_policy::reference_internal)
      .def_static("from_matrix", &Q::from_matrix, py::arg("K"), py::arg("n_context_features"),
                  py::arg("one_hot_actions") = true, py::arg("solver") = "given", py::arg("gauge") = "given")
      .def_property_readonly("K", [](const Q& s) { return to_numpy(s.K()); })
      .def_property_readonly("Kcc", [](const Q& s) { return to_numpy(s.Kcc()); })
      .def_property_readonly("Kca", [](const Q& s) { return to_numpy(s.Kca()); })
      .def_property_readonly("Kaa", [](const Q& s) { return to_numpy(s.Kaa()); })
      .def_property_readonly("gauge", &Q::gauge)
      .def("theta", &Q::theta, py::arg("layout"), "θ in the layout of the given quadratic statistics")
      .def_static(
          "apply_ranking_gauge",
          [](const DoubleArray& K, lga::Index p, lga::Index c0) {
            lga::Matrix Km = as_matrix(K, "K");
            lga::require(Km.rows() == Km.cols() && p >= 1 && p < Km.rows(),
                         "K must be square with n_context_features < its size");
            lga::QuadraticRewardModel::apply_ranking_gauge(Km, p, c0);
            return to_numpy(Km);
          },
          py::arg("K"), py::arg("n_context_features"), py::arg("constant_feature"))
      .def("__repr__", [](const Q& s) {
        return s.fitted() ? lga::msg("QuadraticRewardModel(p'=", s.n_context_features(), ", m'=", s.n_action_features(),
                                     ", solver='", s.solver(), "', gauge='", s.gauge(), "')")
                          : std::string("QuadraticRewardModel(not fitted)");
      });
  bind_common(q);

  using B = lga::BilinearRewardModel;
  py::class_<B> b(m, "BilinearRewardModel", R"doc(
Bilinear reward model r = ψcᵀBψa (baseline, docs/design/lga_batch.md §5), fitted from RewardStatistics(design='bilinear').
Only the 'minimum-norm' gauge.)doc");
  b.def(py::init<>())
      .def(
          "fit",
          [](B& self, const lga::RewardStatistics& s, const std::string& solver, double ridge, const std::string& gauge,
             py::object c0, double step, long epochs, double wstep, long wepochs) -> B& {
            auto o = make_options(solver, ridge, gauge, c0, step, epochs, wstep, wepochs);
            s.settle();  // under the GIL: pending counts are added once, by one thread
            py::gil_scoped_release release;
            return self.fit(s, o);
          },
          LGA_FIT_ARGS, py::return_value_policy::reference_internal)
      .def_static("from_matrix", &B::from_matrix, py::arg("B"), py::arg("one_hot_actions") = true,
                  py::arg("solver") = "given")
      .def_property_readonly("B", [](const B& s) { return to_numpy(s.B()); })
      .def("theta", &B::theta)
      .def("__repr__", [](const B& s) {
        return s.fitted() ? lga::msg("BilinearRewardModel(p'=", s.n_context_features(), ", m'=", s.n_action_features(),
                                     ", solver='", s.solver(), "')")
                          : std::string("BilinearRewardModel(not fitted)");
      });
  bind_common(b);
}

}  // namespace lga_py

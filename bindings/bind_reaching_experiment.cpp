// lga_cpp.ReachingParams / lga_cpp.ReachingExperiment: the closed loop of the reaching experiment
// (conversions only; the loop is lga::ReachingExperiment).
#include "lga/reaching/reaching_experiment.hpp"
#include "percept_arrays.hpp"

namespace lga_py {

namespace {

py::array_t<bool> bool_array(const std::vector<std::uint8_t>& v) {
  py::array_t<bool> out(static_cast<py::ssize_t>(v.size()));
  auto* p = out.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i) p[i] = v[i] != 0;
  return out;
}

py::dict record_to_dict(lga::EpochRecord&& r) {
  py::dict d;
  d["epoch"] = r.epoch;
  d["samples"] = r.samples;
  d["context"] = std::move(r.context);
  d["object"] = std::move(r.object);
  d["hand"] = std::move(r.hand);
  d["action"] = std::move(r.action);
  d["outcome"] = std::move(r.outcome);
  d["goal"] = std::move(r.goal);
  d["inverse_action"] = std::move(r.inverse_action);
  d["inverse_hand"] = std::move(r.inverse_hand);
  d["reward"] = std::move(r.reward);
  d["error"] = std::move(r.error);
  d["gb_weight"] = std::move(r.gb_weight);
  d["hand_contact"] = bool_array(r.hand_contact);
  d["arm_contact"] = bool_array(r.arm_contact);
  d["replay_mse"] = r.replay_mse;
  d["gb_replay_weight"] = r.gb_replay_weight;
  py::dict models;
  models["h"] = r.models_h;
  models["f"] = r.models_f;
  models["ec"] = r.models_ec;
  models["ea"] = r.models_ea;
  models["g"] = r.models_g;
  d["models"] = models;
  d["gb_clipped"] = r.gb_clipped;
  return d;
}

// A finite 1-D array of exactly n entries.
lga::Vector check_len(const DoubleArray& a, lga::Index n, const char* name) {
  auto v = as_sized_vector(a, n, name);
  lga::require_finite(v, name);
  return v;
}

// The experiment, after checking that no run_epoch works on it without the GIL (lga/exclusive_use.hpp).
template <class E>
E& idle(E& e, const char* what) {
  e.exclusive_use().check_idle(what);
  return e;
}

}  // namespace

void bind_reaching_experiment(py::module_& m) {
  using lga::ReachingExperiment;
  using lga::ReachingParams;
  m.attr("REACHING_REWARD_NORMALISER") = lga::kReachingRewardNormaliser;
  m.attr("REACHING_SIGMA_DELTA_RATIO") = lga::kReachingSigmaDeltaRatio;
  auto P = py::class_<ReachingParams>(
      m, "ReachingParams",
      "Every parameter of the reaching experiment; defaults = the paper's values or docs/design/reaching.md's.");
  P.def(py::init<>());
#define LGA_REACHING_PROPERTY(type, name, value, rule, since, doc) P.def_readwrite(#name, &ReachingParams::name, doc);
  LGA_REACHING_PARAMS(LGA_REACHING_PROPERTY)
#undef LGA_REACHING_PROPERTY
  P.def("validate", &ReachingParams::validate, "Raise ValueError naming the first bad field.");
  P.def_property_readonly_static("field_names", [](py::object) {
    return std::vector<std::string>(std::begin(ReachingParams::field_names), std::end(ReachingParams::field_names));
  });

  py::class_<ReachingExperiment>(m, "ReachingExperiment",
                                 "The closed loop of the reaching experiment (paper Sec. V), one epoch per call.")
      .def(py::init<const ReachingParams&, std::uint64_t>(), py::arg("params") = ReachingParams(), py::arg("seed") = 0)
      .def_property_readonly("params", &ReachingExperiment::params)
      .def_property_readonly("seed", &ReachingExperiment::seed)
      .def_property_readonly("samples", &ReachingExperiment::samples)
      .def_property_readonly("epochs", &ReachingExperiment::epochs)
      .def_property_readonly("replay_stored", &ReachingExperiment::replay_stored)
      .def_property_readonly(
          "joint_limits",
          [](const ReachingExperiment& e) {
            return py::make_tuple(Eigen::Vector3d(e.arm().params().lower), Eigen::Vector3d(e.arm().params().upper));
          },
          "(lower, upper) joint limits of the arm: q1 in [-pi, pi], q2, q3 in [-distal_limit, distal_limit]")
      .def(
          "run_epoch",
          [](ReachingExperiment& e) {
            lga::EpochRecord r;
            {
              const lga::ExclusiveUse::Scope busy(e.exclusive_use(), "ReachingExperiment.run_epoch");
              py::gil_scoped_release release;
              r = e.run_epoch();
            }
            return record_to_dict(std::move(r));
          },
          "Run epoch_samples samples and the consolidation; returns the epoch's arrays (dict).")
      .def(
          "goal",
          [](const ReachingExperiment& e, const DoubleArray& c) {
            return idle(e, "ReachingExperiment.goal").lga().goal(check_len(c, 4 + e.params().noise_dims, "c"));
          },
          py::arg("c"), "x̂* = ĥ(c)")
      .def(
          "outcome",
          [](const ReachingExperiment& e, const DoubleArray& a) {
            return idle(e, "ReachingExperiment.outcome").lga().outcome(check_len(a, 3, "a"));
          },
          py::arg("a"), "x̂ = f̂(a)")
      .def(
          "inverse",
          [](const ReachingExperiment& e, const DoubleArray& g) {
            return idle(e, "ReachingExperiment.inverse")
                .babbling()
                .inverse(check_len(g, e.params().latent_dim, "goal"));
          },
          py::arg("goal"), "clip(g(goal)), the noise-free inverse model")
      .def(
          "context_for",
          [](const ReachingExperiment& e, const DoubleArray& o, const DoubleArray& noise) {
            return idle(e, "ReachingExperiment.context_for")
                .context_for(check_len(o, 2, "o"), check_len(noise, e.params().noise_dims, "noise"));
          },
          py::arg("o"), py::arg("noise"))
      .def_property_readonly("previous_hand",
                             [](const ReachingExperiment& e) {
                               return Eigen::Vector2d(idle(e, "ReachingExperiment.previous_hand").previous_hand());
                             })
      .def_property_readonly(
          "object_position",
          [](const ReachingExperiment& e) {
            return Eigen::Vector2d(idle(e, "ReachingExperiment.object_position").object().position());
          })
      .def(
          "joints",
          [](const ReachingExperiment& e, const DoubleArray& q) {
            const lga::Vector v = check_len(q, 3, "q");
            return lga::RowMatrix(e.arm().joints(lga::PlanarArm::Joints(v(0), v(1), v(2))).transpose());
          },
          py::arg("q"), "Shoulder, elbow, wrist, hand positions (4 x 2) of posture q.")
      .def(
          "scene",
          [](ReachingExperiment& e, const DoubleArray& q, const DoubleArray& o) {
            const lga::Vector v = check_len(q, 3, "q");
            const lga::Vector ov = check_len(o, 2, "o");
            auto& s = idle(e, "ReachingExperiment.scene").saliency();
            const double r = s.reward(lga::PlanarArm::Joints(v(0), v(1), v(2)), Eigen::Vector2d(ov(0), ov(1)));
            py::dict d;
            d["reward"] = r;
            d["image"] = image_to_float64_array(s.renderer().image());
            d["saliency"] = image_to_float64_array(s.saliency());
            d["smoothed"] = image_to_float64_array(s.smoothed());
            d["argmax"] = py::make_tuple(s.argmax().x, s.argmax().y);
            return d;
          },
          py::arg("q"), py::arg("o"), "Render posture q with the object at o: image, saliency maps, reward.")
      .def_property_readonly(
          "lga", [](const ReachingExperiment& e) { return idle(e, "ReachingExperiment.lga").lga(); },
          "copy of the online LGA learner (lga_cpp.OnlineLGA)")
      .def_property_readonly(
          "babbling", [](const ReachingExperiment& e) { return idle(e, "ReachingExperiment.babbling").babbling(); },
          "copy of the goal-babbling inverse model (lga_cpp.GoalBabbling)")
      .def("model_counts",
           [](const ReachingExperiment& e) {
             idle(e, "ReachingExperiment.model_counts");
             py::dict d;
             d["h"] = e.lga().h().size();
             d["f"] = e.lga().f().size();
             d["ec"] = e.lga().ec().size();
             d["ea"] = e.lga().ea().size();
             d["g"] = e.babbling().model().size();
             return d;
           })
      .def(
          "save", [](const ReachingExperiment& e) { return py::bytes(idle(e, "ReachingExperiment.save").save()); },
          "The complete state as bytes.")
      .def(
          "load",
          [](ReachingExperiment& e, const py::bytes& b) { idle(e, "ReachingExperiment.load").load(std::string(b)); },
          py::arg("data"), "Restore a state saved by an experiment with the same params and seed.")
      .def_static(
          "from_bytes", [](const py::bytes& b) { return ReachingExperiment::from_bytes(std::string(b)); },
          py::arg("data"))
      .def("__eq__",
           [](const ReachingExperiment& a, const ReachingExperiment& b) {
             return idle(a, "ReachingExperiment.__eq__") == idle(b, "ReachingExperiment.__eq__");
           })
      .def(py::pickle(
          [](const ReachingExperiment& e) { return py::bytes(idle(e, "ReachingExperiment.__getstate__").save()); },
          [](const py::bytes& b) { return ReachingExperiment::from_bytes(std::string(b)); }))
      .def("__repr__", [](const ReachingExperiment& e) {
        return lga::msg("ReachingExperiment(seed=", e.seed(), ", epochs=", e.epochs(), ", samples=", e.samples(), ")");
      });
}

}  // namespace lga_py

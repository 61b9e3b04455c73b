// Binding of lga::RewardStatistics: accumulation from NumPy / scipy CSR, merge, bytes and pickling.
#include "common.hpp"
#include "lga/batch/reward_statistics.hpp"
#include "reward_batch.hpp"

namespace lga_py {

namespace {
// A read-only NumPy view of an Eigen (column-major) matrix owned by `owner` (no copy of G).
py::array view_of(const lga::Matrix& M, py::handle owner) {
  py::array a(py::dtype::of<double>(), {M.rows(), M.cols()},
              {static_cast<py::ssize_t>(sizeof(double)), static_cast<py::ssize_t>(sizeof(double) * M.rows())}, M.data(),
              owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
py::array view_of(const lga::Vector& v, py::handle owner) {
  py::array a(py::dtype::of<double>(), {v.size()}, {static_cast<py::ssize_t>(sizeof(double))}, v.data(), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
// The statistics of `self` with their pending counts added (under the GIL; refused while another thread
// accumulates into them).
const lga::RewardStatistics& settled(py::object self, const char* what) {
  const auto& s = self.cast<const lga::RewardStatistics&>();
  s.exclusive_use().check_idle(what);
  s.settle();
  return s;
}
}  // namespace

void bind_reward_statistics(py::module_& m) {
  using S = lga::RewardStatistics;
  py::class_<S>(m, "RewardStatistics", R"doc(
Sufficient statistics of a reward regression (docs/design/lga_batch.md §4): G = ZᵀZ, b = Zᵀr, Σr², N.

design "quadratic": r = φᵀKφ, θ = upper triangle of K (z_ij = φiφj, ×2 off the diagonal; with one-hot
actions only the Kaa diagonal). design "bilinear": r = ψcᵀBψa, θ = vec(B). Accumulate batches with
accumulate(), combine shards with merge() (exactly the statistics of the concatenated data), serialise
with to_bytes()/from_bytes() or pickle.)doc")
      .def(py::init([](const std::string& design, lga::Index p, lga::Index m, bool one_hot) {
             return S(lga::parse_reward_design(design), p, m, one_hot);
           }),
           py::arg("design"), py::arg("n_context_features"), py::arg("n_action_features"),
           py::arg("one_hot_actions") = true,
           "design: 'quadratic' or 'bilinear'; n_action_features = number of actions when one_hot_actions.")
      .def(
          "accumulate",
          [](S& s, py::handle contexts, py::handle actions, const DoubleArray& rewards, int n_threads) {
            ContextHolder ch;
            make_contexts(contexts, ch);
            ActionHolder ah;
            make_actions(actions, s.n_action_features(), ah);
            auto r = as_vector(rewards, "rewards");
            // entered under the GIL: the calls that keep it only check it (lga/exclusive_use.hpp)
            const lga::ExclusiveUse::Scope busy(s.exclusive_use(), "RewardStatistics.accumulate");
            py::gil_scoped_release release;
            s.accumulate(*ch.batch, *ah.batch, r.data(), r.size(), n_threads);
          },
          py::arg("contexts"), py::arg("actions"), py::arg("rewards"), py::arg("n_threads") = 0,
          "Adds a batch: contexts (N×p' float array or CSR matrix), actions (N integer indices or N×m' floats), "
          "rewards (N). Binary contexts with one-hot actions take the fast subset-count path.")
      .def(
          "settle",
          [](const S& s) {
            const lga::ExclusiveUse::Scope busy(s.exclusive_use(), "RewardStatistics.settle");
            py::gil_scoped_release release;
            s.settle();
          },
          "Adds the pending subset counts of binary batches into G, b and the context moments (every reader\n"
          "of the statistics does it first; accumulating batch by batch defers it to one assembly).")
      .def(
          "bilinear_part",
          [](const S& s) {
            const lga::ExclusiveUse::Scope busy(s.exclusive_use(), "RewardStatistics.bilinear_part");
            py::gil_scoped_release release;
            return s.bilinear_part();
          },
          "The bilinear design's statistics on the same events, read off these quadratic one-hot statistics\n"
          "(G_B = G[ca, ca]/4, b_B = b[ca]/2: bit-identical to accumulating them on binary contexts).")
      .def(
          "merge",
          [](S& s, const S& other) -> S& {
            s.exclusive_use().check_idle("RewardStatistics.merge");
            other.exclusive_use().check_idle("RewardStatistics.merge (other)");
            s.merge(other);
            return s;
          },
          py::arg("other"), py::return_value_policy::reference_internal,
          "self += other (same design and dimensions); returns self.")
      .def("to_bytes",
           [](const S& s) {
             std::string b;
             {
               const lga::ExclusiveUse::Scope busy(s.exclusive_use(), "RewardStatistics.to_bytes");
               py::gil_scoped_release release;
               b = s.to_bytes();
             }
             return py::bytes(b);
           })
      .def_static(
          "from_bytes",
          [](const py::bytes& b) {
            std::string str = b;
            py::gil_scoped_release release;
            return S::from_bytes(str);
          },
          py::arg("data"))
      .def(py::pickle(
          [](const S& s) {
            s.exclusive_use().check_idle("RewardStatistics.__getstate__");
            return py::make_tuple(py::bytes(s.to_bytes()));
          },
          [](py::tuple t) {
            if (t.size() != 1) throw std::invalid_argument("RewardStatistics: bad pickle state");
            return S::from_bytes(t[0].cast<std::string>());
          }))
      .def("__copy__",
           [](const S& s) {
             s.exclusive_use().check_idle("RewardStatistics.__copy__");
             return S(s);
           })
      .def(
          "__deepcopy__",
          [](const S& s, py::dict) {
            s.exclusive_use().check_idle("RewardStatistics.__deepcopy__");
            return S(s);
          },
          py::arg("memo"))
      .def_property_readonly("design", [](const S& s) { return lga::to_string(s.design()); })
      .def_property_readonly("n_context_features", &S::n_context_features)
      .def_property_readonly("n_action_features", &S::n_action_features)
      .def_property_readonly(
          "n_actions",
          [](const S& s) -> py::object {
            return s.one_hot_actions() ? py::object(py::int_(s.n_action_features())) : py::object(py::none());
          },
          "number of actions (one-hot) or None")
      .def_property_readonly("one_hot_actions", &S::one_hot_actions)
      .def_property_readonly("n_parameters", &S::n_parameters)
      .def_property_readonly("n_events", &S::n_events)
      .def_property_readonly(
          "gram", [](py::object self) { return view_of(settled(self, "RewardStatistics.gram").gram(), self); },
          "G = ZᵀZ (q×q, read-only view)")
      .def_property_readonly(
          "moment", [](py::object self) { return view_of(settled(self, "RewardStatistics.moment").moment(), self); },
          "b = Zᵀr (read-only view)")
      .def_property_readonly("sum_squared_rewards", &S::sum_squared_rewards)
      .def_property_readonly("sum_rewards", &S::sum_rewards)
      .def_property_readonly(
          "context_sum",
          [](py::object self) { return view_of(settled(self, "RewardStatistics.context_sum").context_sum(), self); })
      .def_property_readonly(
          "context_gram",
          [](py::object self) { return view_of(settled(self, "RewardStatistics.context_gram").context_gram(), self); })
      .def_property_readonly(
          "constant_feature",
          [](const S& s) -> py::object {
            const auto c = s.constant_feature();
            return c < 0 ? py::object(py::none()) : py::object(py::int_(c));
          },
          "index of a context feature equal to 1 in every event, or None")
      .def(
          "loss", [](const S& s, const DoubleArray& theta) { return s.loss(as_vector(theta, "theta")); },
          py::arg("theta"), "(1/2N)‖Zθ − r‖² from the statistics")
      .def(
          "cc_index",
          [](const S& s, lga::Index i, lga::Index j) {
            lga::require(s.design() == lga::RewardDesign::Quadratic, "cc_index needs the quadratic design");
            if (i > j) std::swap(i, j);
            if (i < 0 || j >= s.n_context_features())
              throw std::out_of_range(lga::msg("cc_index: (", i, ", ", j, ") out of range"));
            return s.cc_index(i, j);
          },
          py::arg("i"), py::arg("j"))
      .def(
          "ca_index",
          [](const S& s, lga::Index i, lga::Index k) {
            if (i < 0 || i >= s.n_context_features() || k < 0 || k >= s.n_action_features())
              throw std::out_of_range(lga::msg("ca_index: (", i, ", ", k, ") out of range"));
            return s.ca_index(i, k);
          },
          py::arg("i"), py::arg("k"))
      .def(
          "aa_index",
          [](const S& s, lga::Index k, lga::Index l) {
            lga::require(s.design() == lga::RewardDesign::Quadratic, "aa_index needs the quadratic design");
            if (k > l) std::swap(k, l);
            if (k < 0 || l >= s.n_action_features())
              throw std::out_of_range(lga::msg("aa_index: (", k, ", ", l, ") out of range"));
            if (s.one_hot_actions() && k != l)
              throw std::out_of_range("aa_index: with one-hot actions only the Kaa diagonal is a parameter");
            return s.aa_index(k, l);
          },
          py::arg("k"), py::arg("l"))
      .def("__repr__", [](const S& s) {
        return lga::msg("RewardStatistics(design='", lga::to_string(s.design()),
                        "', n_context_features=", s.n_context_features(), ", n_action_features=", s.n_action_features(),
                        ", one_hot_actions=", s.one_hot_actions() ? "True" : "False", ", n_events=", s.n_events(),
                        ", n_parameters=", s.n_parameters(), ")");
      });
}

}  // namespace lga_py

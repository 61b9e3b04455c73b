// Bindings of lga/saliency_reward.hpp: lga_cpp.SaliencyReward.
#include "lga/reaching/saliency_reward.hpp"
#include "percept_arrays.hpp"

namespace lga_py {

namespace {

// cv::Mat view of a 2-D float32/float64 NumPy array (copied to C order if needed). Other dtypes and
// shapes raise ValueError; the size is checked by SaliencyReward::score.
template <class T>
double score_typed(lga::SaliencyReward& s, const py::array& image) {
  auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(image);
  if (!a) throw py::error_already_set();
  if (a.ndim() != 2)
    throw std::invalid_argument(lga::msg("image must be a 2-D array, got ", a.ndim(), " dimension(s)"));
  const cv::Mat m(static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1)), cv::DataType<T>::type,
                  const_cast<T*>(a.data()));
  return s.score(m);
}

}  // namespace

void bind_saliency_reward(py::module_& m) {
  using lga::SaliencyReward;
  m.attr("SALIENCY_NORMALISER") = lga::kSaliencyNormaliser;
  py::class_<SaliencyReward>(m, "SaliencyReward", R"doc(The visual-saliency reward of the reaching experiment.

L0 = image, L(k+1) = pyrDown(Lk) (48, 24, 12, 6, 3); Uk = pyrUp^k(Lk); S = Σ_{i<j} |Ui − Uj|;
Ŝ = GaussianBlur(S, σ = 10, BORDER_CONSTANT); r = max Ŝ / C. `renderer` defaults to SceneRenderer().
The constructor calls cv::setNumThreads(1) when single_threaded (a process-wide OpenCV setting).)doc")
      .def(py::init([](const lga::SceneRenderer* renderer, int levels, double sigma, bool constant_border,
                       double normaliser, bool single_threaded) {
             lga::SaliencyParams p;
             p.levels = levels;
             p.sigma = sigma;
             p.constant_border = constant_border;
             p.normaliser = normaliser;
             p.single_threaded = single_threaded;
             return SaliencyReward(renderer ? *renderer : lga::SceneRenderer(), p);
           }),
           py::arg("renderer") = py::none(), py::arg("levels") = 5, py::arg("sigma") = 10.0,
           py::arg("constant_border") = true, py::arg("normaliser") = lga::kSaliencyNormaliser,
           py::arg("single_threaded") = true)
      .def_property_readonly("levels", [](const SaliencyReward& s) { return s.params().levels; })
      .def_property_readonly("sigma", [](const SaliencyReward& s) { return s.params().sigma; })
      .def_property_readonly("constant_border", [](const SaliencyReward& s) { return s.params().constant_border; })
      .def_property_readonly(
          "normaliser", [](const SaliencyReward& s) { return s.params().normaliser; }, "C: reward = max Ŝ / C.")
      .def_property_readonly(
          "renderer", [](const SaliencyReward& s) { return s.renderer(); }, "A copy of the renderer.")
      .def_property_readonly("size", &SaliencyReward::size)
      .def(
          "score",
          [](SaliencyReward& s, const py::array& image) {
            if (image.dtype().is(py::dtype::of<float>())) return score_typed<float>(s, image);
            if (image.dtype().is(py::dtype::of<double>())) return score_typed<double>(s, image);
            throw std::invalid_argument(
                lga::msg("image must be float32 or float64, got dtype ", py::str(image.dtype()).cast<std::string>()));
          },
          py::arg("image"), "r = max Ŝ / C of a (size, size) float32/float64 image.")
      .def(
          "reward",
          [](SaliencyReward& s, const DoubleArray& q, const py::object& o) {
            const Eigen::Vector3d qv = as_posture(q);
            if (o.is_none()) return s.reward(qv);
            return s.reward(qv, as_point(o.cast<DoubleArray>(), "o"));
          },
          py::arg("q"), py::arg("o") = py::none(), "Render posture q with the object at o (None: absent) and score.")
      .def(
          "rewards",
          [](const SaliencyReward& s, const DoubleArray& Q, const DoubleArray& O, int n_threads) {
            auto Qm = as_matrix(Q, "Q");
            bool single = false;
            auto Om = as_rows(O, 2, "O", single);
            lga::Vector r;
            {
              py::gil_scoped_release release;
              // Private copies (own buffers): concurrent calls from several Python threads are safe and
              // maps() keeps showing the last score()/reward() call.
              r = s.rewards_parallel(Qm, Om, n_threads);
            }
            return py::array_t<double>(r.size(), r.data());
          },
          py::arg("Q"), py::arg("O"), py::arg("n_threads") = 1,
          "Rewards of the postures Q (N, 3) with objects O (N, 2) or one object (2,)/(1, 2); GIL released.\n"
          "n_threads > 1 splits the rows over that many threads (each with its own buffers); same results.")
      .def_property_readonly("max_saliency", &SaliencyReward::max_saliency, "max Ŝ of the last call.")
      .def_property_readonly(
          "argmax", [](const SaliencyReward& s) { return py::make_tuple(s.argmax().x, s.argmax().y); },
          "(col, row) of the maximum of Ŝ in the last call.")
      .def(
          "maps",
          [](const SaliencyReward& s) {
            py::dict d;
            py::list lv, up;
            for (int k = 0; k < s.params().levels; ++k) {
              lv.append(image_to_float32_array(s.level(k)));
              up.append(image_to_float32_array(s.upsampled(k)));
            }
            d["image"] = image_to_float32_array(s.level(0));
            d["levels"] = lv;
            d["upsampled"] = up;
            d["saliency"] = image_to_float32_array(s.saliency());
            d["smoothed"] = image_to_float32_array(s.smoothed());
            d["argmax"] = py::make_tuple(s.argmax().x, s.argmax().y);
            d["max_saliency"] = s.max_saliency();
            d["reward"] = s.max_saliency() / s.params().normaliser;
            return d;
          },
          "Intermediate maps of the last score()/reward() call (copies): image, levels Lk, upsampled Uk, "
          "saliency S, smoothed Ŝ, argmax (col, row), max_saliency, reward.")
      .def("__repr__",
           [](const SaliencyReward& s) {
             return lga::msg("SaliencyReward(levels=", s.params().levels, ", sigma=", s.params().sigma,
                             ", normaliser=", s.params().normaliser, ")");
           })
      .def(py::pickle(
          [](const SaliencyReward& s) {
            const lga::SaliencyParams& p = s.params();
            return py::make_tuple(py::cast(s.renderer()), p.levels, p.sigma, p.constant_border, p.normaliser,
                                  p.single_threaded);
          },
          [](py::tuple t) {
            lga::require(t.size() == 6, "invalid SaliencyReward pickle state");
            lga::SaliencyParams p;
            p.levels = t[1].cast<int>();
            p.sigma = t[2].cast<double>();
            p.constant_border = t[3].cast<bool>();
            p.normaliser = t[4].cast<double>();
            p.single_threaded = t[5].cast<bool>();
            return SaliencyReward(t[0].cast<lga::SceneRenderer>(), p);
          }));
}

}  // namespace lga_py

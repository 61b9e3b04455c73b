// PYBIND11_MODULE(_core): one bind_<class>(m) per bindings/bind_<class>.cpp, listed by hand.
// Order matters where a signature names another bound class (pybind11 renders a signature when
// the function is defined): a class is bound before the functions that take or return it.
#include "common.hpp"

namespace lga_py {
void bind_errors(py::module_& m);
void bind_goal_babbling(py::module_& m);
void bind_goal_space_search(py::module_& m);
void bind_latent_goal_analysis(py::module_& m);
void bind_local_linear_map(py::module_& m);
void bind_object_motion(py::module_& m);
void bind_online_lga(py::module_& m);
void bind_planar_arm(py::module_& m);
void bind_r6b_reader(py::module_& m);
void bind_r6b_writer(py::module_& m);
void bind_reaching_experiment(py::module_& m);
void bind_greedy_policy(py::module_& m);
void bind_reward_models(py::module_& m);
void bind_reward_solver(py::module_& m);
void bind_reward_statistics(py::module_& m);
void bind_saliency_reward(py::module_& m);
void bind_scene_renderer(py::module_& m);
void bind_version(py::module_& m);
}  // namespace lga_py

PYBIND11_MODULE(_core, m) {
  m.doc() = "lga_cpp._core: the compiled core of Latent Goal Analysis (Rolf & Asada)";
  using namespace lga_py;
  bind_errors(m);  // exception translators first
  bind_goal_babbling(m);
  bind_goal_space_search(m);
  bind_latent_goal_analysis(m);
  bind_local_linear_map(m);
  bind_object_motion(m);
  bind_online_lga(m);
  bind_planar_arm(m);
  bind_r6b_reader(m);
  bind_r6b_writer(m);
  bind_reaching_experiment(m);
  bind_greedy_policy(m);
  bind_reward_models(m);
  bind_reward_solver(m);
  bind_reward_statistics(m);
  bind_saliency_reward(m);
  bind_scene_renderer(m);
  bind_version(m);
}

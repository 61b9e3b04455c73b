# One pybind11 module lga_cpp._core built from one bind_<class>.cpp per class; module.cpp calls
# each bind_<class>(m) in the order it lists them.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.12 CONFIG REQUIRED)
set(LGA_BIND_SOURCES
  module.cpp
  bind_errors.cpp
  bind_version.cpp
  # batch
  bind_reward_statistics.cpp
  bind_reward_models.cpp
  bind_reward_solver.cpp
  bind_goal_space_search.cpp
  bind_latent_goal_analysis.cpp
  # online
  bind_local_linear_map.cpp
  bind_online_lga.cpp
  bind_goal_babbling.cpp
  # recommend
  bind_r6b_reader.cpp
  bind_r6b_writer.cpp
  bind_greedy_policy.cpp
  # reaching
  bind_planar_arm.cpp
  bind_scene_renderer.cpp
  bind_saliency_reward.cpp
  bind_object_motion.cpp
  bind_reaching_experiment.cpp
)
pybind11_add_module(_core MODULE ${LGA_BIND_SOURCES})
target_link_libraries(_core PRIVATE lga_core)
if(DEFINED SKBUILD)
  install(TARGETS _core DESTINATION lga_cpp)
else()
  # In-tree development build: put the module next to the Python sources so that
  # PYTHONPATH=python imports it (see CONTRIBUTING.md).
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_SOURCE_DIR}/python/lga_cpp)
endif()

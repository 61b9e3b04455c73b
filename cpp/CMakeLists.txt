# The core: a static library with no Python inside, in four parts with one-way dependencies:
# batch LGA <- online learning <- reaching; batch LGA <- news recommendation.
set(LGA_CORE_SOURCES
  src/random_stream.cpp
  src/version.cpp
  # batch: the quadratic and bilinear reward regressions and their decomposition (paper Sec. III)
  src/batch/reward_features.cpp
  src/batch/reward_statistics.cpp
  src/batch/reward_solver.cpp
  src/batch/quadratic_reward_model.cpp
  src/batch/bilinear_reward_model.cpp
  src/batch/goal_space_search.cpp
  src/batch/latent_goal_analysis.cpp
  # online: local linear maps, online LGA, goal babbling (Sec. V)
  src/online/local_linear_map.cpp
  src/online/online_lga.cpp
  src/online/goal_babbling.cpp
  # recommend: the Yahoo! R6B click log and the greedy policy (Sec. IV)
  src/recommend/compressed_file.cpp
  src/recommend/r6b_batch.cpp
  src/recommend/r6b_reader.cpp
  src/recommend/r6b_writer.cpp
  src/recommend/greedy_policy.cpp
  src/recommend/low_rank_policy.cpp
  # reaching: the arm, its rendering, the saliency reward, the object, the experiment (Sec. V)
  src/reaching/planar_arm.cpp
  src/reaching/scene_renderer.cpp
  src/reaching/saliency_reward.cpp
  src/reaching/object_motion.cpp
  src/reaching/reaching_experiment.cpp
)
add_library(lga_core STATIC ${LGA_CORE_SOURCES})
target_include_directories(lga_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lga_core PUBLIC Eigen3::Eigen lga::opencv)
target_link_libraries(lga_core PRIVATE ZLIB::ZLIB)
if(OpenMP_CXX_FOUND)
  target_link_libraries(lga_core PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_definitions(lga_core PUBLIC LGA_VERSION="${PROJECT_VERSION}")

# The core: a static library with no Python inside.
file(GLOB LGA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lga_core STATIC ${LGA_CORE_SOURCES})
target_include_directories(lga_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lga_core PUBLIC Eigen3::Eigen lga::opencv)
if(OpenMP_CXX_FOUND)
  target_link_libraries(lga_core PUBLIC OpenMP::OpenMP_CXX)
endif()
target_compile_definitions(lga_core PUBLIC LGA_VERSION="${PROJECT_VERSION}")

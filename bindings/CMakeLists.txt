# One pybind11 module lga_cpp._core built from one bind_<class>.cpp per class.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.12 CONFIG REQUIRED)
file(GLOB LGA_BIND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_core MODULE ${LGA_BIND_SOURCES})
target_link_libraries(_core PRIVATE lga_core)
if(DEFINED SKBUILD)
  install(TARGETS _core DESTINATION lga_cpp)
else()
  # In-tree development build: put the module next to the Python sources so that
  # PYTHONPATH=python imports it (see CONTRIBUTING.md).
  set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${PROJECT_SOURCE_DIR}/python/lga_cpp)
endif()

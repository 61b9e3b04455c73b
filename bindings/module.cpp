// PYBIND11_MODULE(_core): calls bind_<class>(m) for each class, in dependency order.
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() = "lga_cpp._core: the compiled core of Latent Goal Analysis (Rolf & Asada)";
  lga_py::bind_errors(m);
  lga_py::bind_version(m);
}

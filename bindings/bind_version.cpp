// lga_cpp._core.__version__ (the C++ core's version string, = the package version).
#include "common.hpp"
#include "lga/version.hpp"

namespace lga_py {

void bind_version(py::module_& m) { m.attr("__version__") = lga::version(); }

}  // namespace lga_py

// The one choke point for C++ exceptions that are not standard: NotFittedError and ParseError
// become the Python classes defined in lga_cpp/exceptions.py. Standard exceptions are translated
// by pybind11 (invalid_argument -> ValueError, out_of_range -> IndexError, runtime_error ->
// RuntimeError, bad_alloc -> MemoryError).
#include "common.hpp"
#include "lga/version.hpp"

namespace lga_py {

void bind_errors(py::module_& m) {
  py::module_ exc = py::module_::import("lga_cpp.exceptions");
  // Keep references alive for the lifetime of the interpreter.
  static py::handle not_fitted = py::object(exc.attr("NotFittedError")).release();
  static py::handle parse_error = py::object(exc.attr("ParseError")).release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const lga::NotFittedError& e) {
      PyErr_SetString(not_fitted.ptr(), e.what());
    } catch (const lga::ParseError& e) {
      py::object err = py::reinterpret_borrow<py::object>(parse_error)(e.what(), e.file(), e.line());
      PyErr_SetObject(parse_error.ptr(), err.ptr());
    }
  });
}

}  // namespace lga_py

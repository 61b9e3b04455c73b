// lga_cpp._core.R6BWriter: writes events in the R6B format (plain or gzip); GIL released while writing.
#include "common.hpp"
#include "lga/recommend/r6b_writer.hpp"

namespace lga_py {

namespace {
using I32 = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>;
using U8 = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

template <class A>
std::size_t len1(const A& a, const char* name) {
  if (a.ndim() != 1)
    throw std::invalid_argument(lga::msg(name, " must be a 1-D array, got ", a.ndim(), " dimension(s)"));
  return static_cast<std::size_t>(a.shape(0));
}
}  // namespace

void bind_r6b_writer(py::module_& m) {
  py::class_<lga::R6BWriter>(m, "R6BWriter", "Writer of the R6B click-log format (plain or gzip).")
      .def(py::init<const std::string&, std::vector<std::string>, int, bool>(), py::arg("path"),
           py::arg("article_names"), py::arg("gzip_level") = 0, py::arg("append") = false)
      .def(
          "write",
          [](lga::R6BWriter& w, const Int64Array& timestamps, const Int64Array& displayed, const U8& clicks,
             const I32& feature_indptr, const I32& feature_indices, const Int64Array& pool_indptr,
             const I32& pool_indices) {
            const std::size_t n = len1(timestamps, "timestamps");
            lga::require(len1(displayed, "displayed") == n, "displayed must have ", n, " entries, got ",
                         displayed.shape(0));
            lga::require(len1(clicks, "clicks") == n, "clicks must have ", n, " entries, got ", clicks.shape(0));
            lga::require(len1(feature_indptr, "feature_indptr") == n + 1, "feature_indptr must have ", n + 1,
                         " entries, got ", feature_indptr.shape(0));
            lga::require(len1(pool_indptr, "pool_indptr") == n + 1, "pool_indptr must have ", n + 1, " entries, got ",
                         pool_indptr.shape(0));
            lga::R6BEventsView v;
            v.n = n;
            v.timestamp = timestamps.data();
            v.displayed = displayed.data();
            v.click = clicks.data();
            v.feature_indptr = feature_indptr.data();
            v.feature_indices = feature_indices.data();
            v.feature_nnz = len1(feature_indices, "feature_indices");
            v.pool_indptr = pool_indptr.data();
            v.pool_indices = pool_indices.data();
            v.pool_nnz = len1(pool_indices, "pool_indices");
            py::gil_scoped_release release;
            w.write(v);
          },
          py::arg("timestamps"), py::arg("displayed"), py::arg("clicks"), py::arg("feature_indptr"),
          py::arg("feature_indices"), py::arg("pool_indptr"), py::arg("pool_indices"))
      .def("close", &lga::R6BWriter::close, py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("events_written", &lga::R6BWriter::events_written);
}

}  // namespace lga_py

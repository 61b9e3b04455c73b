// lga_cpp._core.R6BReader: the streaming R6B reader. Each batch comes back as a dict of NumPy
// arrays that own the C++ vectors (moved, never copied); the GIL is released while parsing.
#include <memory>

#include "common.hpp"
#include "lga/recommend/r6b_reader.hpp"

namespace lga_py {

namespace {

// One capsule per vector: an array frees its vector as soon as it is dropped, whatever the batch's other
// arrays do (ClickLog keeps int64 copies of the int32 pools, so their int32 originals die with read_log).
template <class T>
py::array_t<T> own(std::vector<T>&& v) {
  auto* held = new std::vector<T>(std::move(v));
  py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>({static_cast<py::ssize_t>(held->size())}, {static_cast<py::ssize_t>(sizeof(T))}, held->data(),
                        owner);
}

py::object batch_to_dict(std::unique_ptr<lga::R6BBatch> b) {
  py::dict d;
  d["timestamps"] = own(std::move(b->timestamp));
  d["displayed"] = own(std::move(b->displayed));
  d["clicks"] = own(std::move(b->click));
  d["feature_indptr"] = own(std::move(b->feature_indptr));
  d["feature_indices"] = own(std::move(b->feature_indices));
  d["pool_indptr"] = own(std::move(b->pool_indptr));
  d["pool_indices"] = own(std::move(b->pool_indices));
  d["line_numbers"] = own(std::move(b->line));
  d["file_indices"] = own(std::move(b->file_index));
  return std::move(d);
}

}  // namespace

void bind_r6b_reader(py::module_& m) {
  m.attr("R6B_N_FEATURES") = lga::kR6BFeatureCount;
  py::class_<lga::R6BReader>(
      m, "R6BReader", "Streaming reader of Yahoo! R6B click logs (plain or gzip); see lga_cpp.recommend.r6b.R6BReader.")
      .def(py::init([](std::vector<std::string> paths, std::size_t batch_size, bool skip_malformed,
                       std::size_t max_reported, std::vector<std::string> articles, bool extend_articles,
                       std::size_t buffer_bytes, std::size_t max_line_bytes) {
             lga::R6BReaderOptions o;
             o.batch_size = batch_size;
             o.skip_malformed = skip_malformed;
             o.max_reported = max_reported;
             o.articles = std::move(articles);
             o.extend_articles = extend_articles;
             o.buffer_bytes = buffer_bytes;
             o.max_line_bytes = max_line_bytes;
             return std::make_unique<lga::R6BReader>(std::move(paths), std::move(o));
           }),
           py::arg("paths"), py::arg("batch_size") = 100000, py::arg("skip_malformed") = false,
           py::arg("max_reported") = 10, py::arg("articles") = std::vector<std::string>{},
           py::arg("extend_articles") = false, py::arg("buffer_bytes") = std::size_t(1) << 22,
           py::arg("max_line_bytes") = std::size_t(1) << 20)
      .def(
          "next_batch",
          [](lga::R6BReader& r) -> py::object {
            auto b = std::make_unique<lga::R6BBatch>();
            bool got = false;
            {
              // entered under the GIL: the calls below that keep the GIL only check it
              const lga::ExclusiveUse::Scope busy(r.exclusive_use(), "R6BReader.next_batch");
              py::gil_scoped_release release;
              got = r.next(*b);
            }
            if (!got) return py::none();
            return batch_to_dict(std::move(b));
          },
          "The next batch as a dict of arrays (timestamps, displayed, clicks, feature_indptr, feature_indices, "
          "pool_indptr, pool_indices, line_numbers, file_indices), or None at the end.")
      .def("article_names",
           [](const lga::R6BReader& r) {
             r.exclusive_use().check_idle("R6BReader.article_names");
             return r.article_names();
           })
      .def("article_numbers",
           [](const lga::R6BReader& r) {
             r.exclusive_use().check_idle("R6BReader.article_numbers");
             return r.article_numbers();
           })
      .def(
          "article_index",
          [](const lga::R6BReader& r, const std::string& token) {
            r.exclusive_use().check_idle("R6BReader.article_index");
            return r.article_index(token);
          },
          py::arg("token"))
      .def_property_readonly("n_articles", &lga::R6BReader::n_articles)  // scalars: read whatever the state
      .def_property_readonly("paths", &lga::R6BReader::paths)
      .def_property_readonly("bytes_read", &lga::R6BReader::bytes_read)
      .def_property_readonly("total_bytes", &lga::R6BReader::total_bytes)
      .def_property_readonly("lines_read", &lga::R6BReader::lines_read)
      .def_property_readonly("events_read", &lga::R6BReader::events_read)
      .def_property_readonly("malformed_count", &lga::R6BReader::malformed_count)
      .def_property_readonly("malformed_lines",
                             [](const lga::R6BReader& r) {
                               r.exclusive_use().check_idle("R6BReader.malformed_lines");
                               py::list out;
                               for (const auto& e : r.malformed_lines())
                                 out.append(py::make_tuple(e.file, e.line, e.what));
                               return out;
                             })
      .def_property_readonly("current_file", &lga::R6BReader::current_file);
}

}  // namespace lga_py

#include "lga/recommend/r6b_writer.hpp"

#include <charconv>
#include <stdexcept>

#include "compressed_file.hpp"
#include "lga/errors.hpp"

namespace lga {

struct R6BWriter::Impl {
  std::unique_ptr<detail::OutputByteFile> out;
  std::vector<std::string> names;
  std::string buf;
};

R6BWriter::R6BWriter(const std::string& path, std::vector<std::string> article_names, int gzip_level, bool append)
    : impl_(std::make_unique<Impl>()) {
  require(gzip_level >= 0 && gzip_level <= 9, "gzip_level must be in 0..9, got ", gzip_level);
  for (std::size_t i = 0; i < article_names.size(); ++i) {
    const std::string& a = article_names[i];
    std::int64_t key = 0;
    require(parse_article_id(a.data(), a.data() + a.size(), &key), "article_names[", i,
            "] must be an article id 'id-NNNNNN', got '", a, "'");
  }
  impl_->names = std::move(article_names);
  impl_->out = std::make_unique<detail::OutputByteFile>(path, gzip_level, append);
  impl_->buf.reserve(std::size_t(1) << 23);
}

R6BWriter::~R6BWriter() {
  try {
    close();
  } catch (...) {  // a destructor never throws; call close() to see I/O errors
  }
}

namespace {
template <class I>
void check_csr(const I* indptr, std::size_t n, std::size_t nnz, const char* name) {
  require(indptr != nullptr || n == 0, name, "_indptr is missing");
  if (n == 0) return;
  require(indptr[0] == 0, name, "_indptr[0] must be 0, got ", indptr[0]);
  for (std::size_t t = 0; t < n; ++t)
    require(indptr[t + 1] >= indptr[t], name, "_indptr must be non-decreasing, got ", indptr[t + 1], " < ", indptr[t],
            " at ", t + 1);
  require(static_cast<std::size_t>(indptr[n]) == nnz, name, "_indptr[-1] must equal the number of indices (", nnz,
          "), got ", indptr[n]);
}
inline void put_int(std::string& s, std::int64_t v) {
  char tmp[24];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  s.append(tmp, r.ptr);
}
}  // namespace

void R6BWriter::write(const R6BEventsView& ev) {
  Impl& m = *impl_;
  require(m.out != nullptr, "R6BWriter: write after close");
  const std::size_t n = ev.n;
  if (n == 0) return;
  const auto n_art = static_cast<std::int64_t>(m.names.size());
  check_csr(ev.feature_indptr, n, ev.feature_nnz, "feature");
  check_csr(ev.pool_indptr, n, ev.pool_nnz, "pool");
  for (std::size_t i = 0; i < ev.feature_nnz; ++i)
    require(ev.feature_indices[i] >= 0 && ev.feature_indices[i] < kR6BFeatureCount, "feature_indices[", i,
            "] must be a column in 0..", kR6BFeatureCount - 1, ", got ", ev.feature_indices[i]);
  for (std::size_t i = 0; i < ev.pool_nnz; ++i)
    require(ev.pool_indices[i] >= 0 && ev.pool_indices[i] < n_art, "pool_indices[", i,
            "] must be an article index in 0..", n_art - 1, ", got ", ev.pool_indices[i]);
  for (std::size_t t = 0; t < n; ++t) {
    require(ev.timestamp[t] >= 0, "timestamp[", t, "] must be >= 0, got ", ev.timestamp[t]);
    require(ev.click[t] <= 1, "click[", t, "] must be 0 or 1, got ", int(ev.click[t]));
    require(ev.pool_indptr[t + 1] > ev.pool_indptr[t], "pool of event ", t, " is empty");
    bool found = false;
    for (std::int64_t j = ev.pool_indptr[t]; j < ev.pool_indptr[t + 1]; ++j)
      found |= ev.pool_indices[j] == ev.displayed[t];
    require(found, "displayed[", t, "] = ", ev.displayed[t], " is not in the pool of event ", t);
  }
  std::string& s = m.buf;
  for (std::size_t t = 0; t < n; ++t) {
    put_int(s, ev.timestamp[t]);
    s += ' ';
    s += m.names[static_cast<std::size_t>(ev.displayed[t])];
    s += ev.click[t] ? " 1 |user" : " 0 |user";
    for (std::int32_t j = ev.feature_indptr[t]; j < ev.feature_indptr[t + 1]; ++j) {
      s += ' ';
      put_int(s, ev.feature_indices[j] + 1);  // column j -> feature id j+1
    }
    for (std::int64_t j = ev.pool_indptr[t]; j < ev.pool_indptr[t + 1]; ++j) {
      s += " |";
      s += m.names[static_cast<std::size_t>(ev.pool_indices[j])];
    }
    s += '\n';
    if (s.size() > (std::size_t(1) << 22)) {
      m.out->write(s.data(), s.size());
      s.clear();
    }
  }
  events_ += n;
}

void R6BWriter::close() {
  Impl& m = *impl_;
  if (!m.out) return;
  if (!m.buf.empty()) m.out->write(m.buf.data(), m.buf.size());
  m.buf.clear();
  m.out->close();
  m.out.reset();
}

}  // namespace lga

// Binary state serialisation shared by the online learners (checkpoints). A ByteWriter appends
// little-endian PODs (the byte order of every supported platform; checked at compile time), Eigen
// vectors/matrices, strings and std::mt19937_64 states (via the engine's standard stream operators);
// a ByteReader reads them back with bounds checks, so a truncated or corrupt blob raises
// std::invalid_argument naming what was being read instead of reading past the end.
//
// Every stateful class has `void save(ByteWriter&) const` and `void load(ByteReader&)`; a checkpoint
// is the concatenation of the parts, and a run resumed from it continues bit-identically.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "lga/errors.hpp"

namespace lga {

static_assert(
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
    __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
#else
    true,
#endif
    "ByteWriter/ByteReader write raw little-endian PODs");

// FNV-1a over the 64-bit little-endian words of data[0, n), then over its trailing n mod 8 bytes one by
// one, prime 1099511628211, offset basis 1469598103934665603 (the standard 14695981039346656037 without
// its last digit; part of the format, do not change): the checksum of a serialised blob
// (RewardStatistics::to_bytes) and a fast hash of int64 arrays (their words).
inline std::uint64_t fnv1a64(const char* data, std::size_t n) {
  std::uint64_t h = 1469598103934665603ULL;
  std::size_t k = 0;
  for (; k + 8 <= n; k += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + k, 8);
    h = (h ^ w) * 1099511628211ULL;
  }
  for (; k < n; ++k) h = (h ^ static_cast<unsigned char>(data[k])) * 1099511628211ULL;
  return h;
}

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "put() needs a trivially copyable type");
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.append(p, sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.append(s);
  }
  void put_doubles(const double* data, std::size_t n) {
    put<std::uint64_t>(n);
    buf_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
  }
  void put_vector(const std::vector<double>& v) { put_doubles(v.data(), v.size()); }
  // Raw bytes and doubles without a count (the reader knows n: a magic number, a payload of known shape).
  void put_bytes(const char* data, std::size_t n) { buf_.append(data, n); }
  void put_raw_doubles(const double* data, std::size_t n) {
    buf_.append(reinterpret_cast<const char*>(data), n * sizeof(double));
  }
  template <class Derived>
  void put_eigen(const Eigen::DenseBase<Derived>& m) {
    put<std::int64_t>(m.rows());
    put<std::int64_t>(m.cols());
    for (Eigen::Index i = 0; i < m.rows(); ++i)
      for (Eigen::Index j = 0; j < m.cols(); ++j) put<double>(m(i, j));
  }
  void put_rng(const std::mt19937_64& e) {
    std::ostringstream os;
    os << e;
    put_string(os.str());
  }
  // A tag that the reader checks: catches blobs of the wrong class or version early.
  void put_tag(const char* tag) { put_string(tag); }
  void reserve(std::size_t n) { buf_.reserve(n); }
  const std::string& str() const noexcept { return buf_; }
  std::string take() { return std::move(buf_); }

 private:
  std::string buf_;
};

class ByteReader {
 public:
  // The reader keeps a reference to data: it must outlive the reader (temporaries are refused).
  ByteReader(const std::string& data, std::string what) : data_(data), what_(std::move(what)) {}
  ByteReader(std::string&&, std::string) = delete;

  template <class T>
  T get(const char* field) {
    static_assert(std::is_trivially_copyable<T>::value, "get() needs a trivially copyable type");
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string(const char* field) {
    const auto n = get<std::uint64_t>(field);
    need(n, field);
    std::string s = data_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::vector<double> get_vector(const char* field) {
    const auto n = get<std::uint64_t>(field);
    need_count(n, sizeof(double), field);
    std::vector<double> v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
    return v;
  }
  // Counterparts of put_bytes / put_raw_doubles: n bytes skipped, n doubles read into data.
  void skip(std::size_t n, const char* field) {
    need(n, field);
    pos_ += n;
  }
  void get_raw_doubles(double* data, std::size_t n, const char* field) {
    need_count(n, sizeof(double), field);
    if (n) std::memcpy(data, data_.data() + pos_, n * sizeof(double));
    pos_ += n * sizeof(double);
  }
  Eigen::MatrixXd get_eigen(const char* field) {
    const auto r = get<std::int64_t>(field);
    const auto c = get<std::int64_t>(field);
    if (r < 0 || c < 0) fail(field, "negative shape");
    // r·c may overflow: compare r with what the rest of the buffer can hold per column instead
    if ((c == 0 && static_cast<std::uint64_t>(r) > data_.size()) ||
        (c > 0 &&
         static_cast<std::uint64_t>(r) > (data_.size() - pos_) / sizeof(double) / static_cast<std::uint64_t>(c)))
      fail(field, msg("a ", r, " x ", c, " matrix does not fit into the ", data_.size() - pos_, " bytes left"));
    Eigen::MatrixXd m(r, c);
    for (Eigen::Index i = 0; i < r; ++i)
      for (Eigen::Index j = 0; j < c; ++j) m(i, j) = get<double>(field);
    return m;
  }
  void get_rng(std::mt19937_64& e, const char* field) {
    std::istringstream is(get_string(field));
    std::mt19937_64 tmp;
    is >> tmp;
    if (is.fail()) fail(field, "not a std::mt19937_64 state");
    e = tmp;
  }
  void expect_tag(const char* tag) {
    const std::string got = get_string("tag");
    if (got != tag) fail("tag", msg("expected '", tag, "', got '", got.substr(0, 40), "'"));
  }
  bool at_end() const noexcept { return pos_ == data_.size(); }
  std::size_t position() const noexcept { return pos_; }
  [[noreturn]] void fail(const char* field, const std::string& why) const {
    throw std::invalid_argument(msg(what_, ": corrupt or truncated state while reading '", field, "' at byte ", pos_,
                                    " of ", data_.size(), ": ", why));
  }

 private:
  void need(std::uint64_t n, const char* field) const {
    if (n > data_.size() - pos_) fail(field, msg("needs ", n, " more bytes"));
  }
  void need_count(std::uint64_t n, std::uint64_t size, const char* field) const {
    if (n > (data_.size() - pos_) / size) fail(field, msg("needs ", n, " values"));
  }
  const std::string& data_;
  std::string what_;
  std::size_t pos_ = 0;
};

// The bytes of x.save(w) alone: to_bytes() of a class with save(ByteWriter&) const.
template <class T>
std::string save_to_bytes(const T& x) {
  ByteWriter w;
  x.save(w);
  return w.take();
}

// x.load(r) from exactly `data` (trailing bytes are an error); `what` names the blob in messages.
template <class T>
void load_from_bytes(T& x, const std::string& data, const char* what) {
  ByteReader r(data, what);
  x.load(r);
  if (!r.at_end()) r.fail("end", "trailing bytes");
}

}  // namespace lga

#include "lga/random_stream.hpp"

#include <cmath>

#include "lga/byte_stream.hpp"

namespace lga {

double RandomStream::normal() {
  // u1 in (0, 1] so that log(u1) is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586476925 * u2);
}

std::uint64_t RandomStream::below(std::uint64_t n) {
  require(n >= 1, "RandomStream::below: n must be >= 1, got ", n);
  const std::uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  std::uint64_t v;
  do {
    v = engine_();
  } while (v >= limit);
  return v % n;
}

void RandomStream::save(ByteWriter& w) const {
  w.put_tag("RandomStream");
  w.put_rng(engine_);
}

void RandomStream::load(ByteReader& r) {
  r.expect_tag("RandomStream");
  r.get_rng(engine_, "engine");
}

}  // namespace lga

// A seeded random stream carried in an object (no global RNG). The engine is std::mt19937_64, whose
// sequence is fixed by the C++ standard; uniform and normal variates are derived here (53-bit
// uniforms, Box-Muller without a cached second value) so that the stream is reproducible across
// standard libraries and its complete state is just the engine (serialised with the checkpoint).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace lga {

class ByteReader;
class ByteWriter;

// The splitmix64 finaliser: a bijective 64-bit mix (seed derivation, fingerprints).
inline std::uint64_t mix64(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed = 0) : engine_(seed) {}

  // U[0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // N(0, 1) by Box-Muller; every call consumes exactly two engine outputs.
  double normal();
  double normal(double mean, double sd) { return mean + sd * normal(); }
  // Uniform integer in [0, n) (n >= 1), unbiased (rejection).
  std::uint64_t below(std::uint64_t n);
  std::uint64_t raw() { return engine_(); }
  // order = a uniformly random permutation of 0 .. m-1 (Fisher-Yates from the back, m - 1 draws of
  // below()): the pass order of the consolidations (OnlineLGA::replay, GoalBabbling::replay).
  template <class IndexT>
  void permutation(std::vector<IndexT>& order, IndexT m) {
    order.resize(static_cast<std::size_t>(m));
    for (IndexT k = 0; k < m; ++k) order[k] = k;
    for (IndexT k = m - 1; k > 0; --k) std::swap(order[k], order[below(static_cast<std::uint64_t>(k + 1))]);
  }

  void save(ByteWriter& w) const;
  void load(ByteReader& r);
  bool operator==(const RandomStream& o) const { return engine_ == o.engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace lga

// One batch of Yahoo! R6B click-log events (paper Sec. IV): the visits of a stretch of the log as
// flat arrays. Context c_t = the visitor's active binary features (CSR, column k-1 for feature id k,
// 136 columns), action a_t = the displayed article, reward r_t = click, A(t) = the pool (CSR of
// article indices). Shared by the reader (r6b_reader.hpp) and the writer (r6b_writer.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace lga {

// Number of user feature ids in R6B (ids 1..136; id 1 is the constant every line carries).
constexpr int kR6BFeatureCount = 136;

struct R6BBatch {
  std::vector<std::int64_t> timestamp;        // t, unix seconds (UTC)
  std::vector<std::int64_t> displayed;        // a_t, article index (int64: what ClickLog holds, no copy)
  std::vector<std::uint8_t> click;            // r_t in {0, 1}
  std::vector<std::int32_t> feature_indptr;   // size n+1; row t = feature_indices[indptr[t]:indptr[t+1]]
  std::vector<std::int32_t> feature_indices;  // column k-1 of feature id k, in file order
  std::vector<std::int64_t> pool_indptr;      // size n+1
  std::vector<std::int32_t> pool_indices;     // A(t): article indices, in file order (int32: ≈ 27 per event)
  std::vector<std::int64_t> line;             // 1-based line number of the event in its file
  std::vector<std::int32_t> file_index;       // index of the event's file in the reader's paths

  std::size_t size() const { return timestamp.size(); }
  void clear();
};

// Read-only view of the event arrays of a batch (what the writer consumes; the bindings build one
// over NumPy buffers without copies).
struct R6BEventsView {
  std::size_t n = 0;
  const std::int64_t* timestamp = nullptr;
  const std::int64_t* displayed = nullptr;
  const std::uint8_t* click = nullptr;
  const std::int32_t* feature_indptr = nullptr;  // n+1 entries
  const std::int32_t* feature_indices = nullptr;
  std::size_t feature_nnz = 0;
  const std::int64_t* pool_indptr = nullptr;  // n+1 entries
  const std::int32_t* pool_indices = nullptr;
  std::size_t pool_nnz = 0;

  static R6BEventsView of(const R6BBatch& b);
};

// Article ids of R6B are tokens "id-NNNNNN". parse_article_id returns true and sets *key for a
// well-formed id (digits only, at most 15 of them). The key keeps the digit count so that
// "id-012" and "id-12" stay distinct and article_name(key) gives back the exact token.
bool parse_article_id(const char* begin, const char* end, std::int64_t* key);
std::string article_name(std::int64_t key);     // "id-" + digits
std::int64_t article_number(std::int64_t key);  // the numeric part NNNNNN

}  // namespace lga

#include "lga/recommend/r6b_batch.hpp"

namespace lga {

void R6BBatch::clear() {
  timestamp.clear();
  displayed.clear();
  click.clear();
  feature_indptr.assign(1, 0);
  feature_indices.clear();
  pool_indptr.assign(1, 0);
  pool_indices.clear();
  line.clear();
  file_index.clear();
}

R6BEventsView R6BEventsView::of(const R6BBatch& b) {
  R6BEventsView v;
  v.n = b.size();
  v.timestamp = b.timestamp.data();
  v.displayed = b.displayed.data();
  v.click = b.click.data();
  v.feature_indptr = b.feature_indptr.data();
  v.feature_indices = b.feature_indices.data();
  v.feature_nnz = b.feature_indices.size();
  v.pool_indptr = b.pool_indptr.data();
  v.pool_indices = b.pool_indices.data();
  v.pool_nnz = b.pool_indices.size();
  return v;
}

// key = number * 16 + digit count (1..15), so number < 10^15 keeps it far from int64 overflow.
bool parse_article_id(const char* begin, const char* end, std::int64_t* key) {
  if (end - begin < 4 || begin[0] != 'i' || begin[1] != 'd' || begin[2] != '-') return false;
  const char* p = begin + 3;
  const std::ptrdiff_t ndigits = end - p;
  if (ndigits < 1 || ndigits > 15) return false;
  std::int64_t v = 0;
  for (; p < end; ++p) {
    const unsigned d = static_cast<unsigned char>(*p) - '0';
    if (d > 9) return false;
    v = v * 10 + static_cast<std::int64_t>(d);
  }
  *key = v * 16 + ndigits;
  return true;
}

std::int64_t article_number(std::int64_t key) { return key / 16; }

std::string article_name(std::int64_t key) {
  const int ndigits = static_cast<int>(key % 16);
  std::string digits = std::to_string(key / 16);
  if (static_cast<int>(digits.size()) < ndigits)
    digits.insert(0, static_cast<std::size_t>(ndigits) - digits.size(), '0');
  return "id-" + digits;
}

}  // namespace lga

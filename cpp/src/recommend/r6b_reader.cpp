// Streaming R6B reader (see r6b_reader.hpp): a hand-written tokenizer over large buffered reads.
#include "lga/recommend/r6b_reader.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "compressed_file.hpp"
#include "lga/errors.hpp"

namespace lga {

namespace {

// White space of the format: runs of space, tab, CR, VT, FF separate tokens ('\n' ends a line).
struct WsTable {
  bool t[256];
  constexpr WsTable() : t() {
    t[static_cast<unsigned char>(' ')] = t[static_cast<unsigned char>('\t')] = t[static_cast<unsigned char>('\r')] =
        true;
    t[static_cast<unsigned char>('\v')] = t[static_cast<unsigned char>('\f')] = true;
  }
};
constexpr WsTable kWs{};
inline bool is_ws(char c) { return kWs.t[static_cast<unsigned char>(c)]; }

// Reserves the arrays of `batch` for about n_total events, at the per-event sizes of its events so far:
// the largest arrays (pools, features) then fill their capacity without regrowth copies. Capacity
// never written stays virtual.
void reserve_events(R6BBatch& batch, std::size_t n_total) {
  const std::size_t n = batch.size();
  if (n == 0 || n_total <= n) return;
  const double scale = static_cast<double>(n_total) / static_cast<double>(n);
  auto like = [scale](auto& v) { v.reserve(static_cast<std::size_t>(scale * static_cast<double>(v.size())) + 1); };
  like(batch.timestamp), like(batch.displayed), like(batch.click), like(batch.line), like(batch.file_index);
  like(batch.feature_indptr), like(batch.feature_indices), like(batch.pool_indptr), like(batch.pool_indices);
}

// Printable excerpt of a token for error messages (at most 40 bytes).
std::string excerpt(const char* b, const char* e) {
  std::string s(b, static_cast<std::size_t>(std::min<std::ptrdiff_t>(e - b, 40)));
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  if (e - b > 40) s += "...";
  return s;
}

// Non-negative decimal integer with at most max_digits digits.
inline bool parse_uint(const char* b, const char* e, int max_digits, std::int64_t* out) {
  if (b == e || e - b > max_digits) return false;
  std::int64_t v = 0;
  for (; b < e; ++b) {
    const unsigned d = static_cast<unsigned char>(*b) - '0';
    if (d > 9) return false;
    v = v * 10 + static_cast<std::int64_t>(d);
  }
  *out = v;
  return true;
}

}  // namespace

struct R6BReader::Impl {
  std::unique_ptr<detail::InputByteFile> file;
  std::uint64_t raw_done = 0;  // raw bytes of the files already closed
  std::vector<char> buf;
  std::size_t pos = 0, end = 0;
  bool file_eof = false;  // no more bytes from the current file
  long long line_no = 0;  // lines consumed in the current file
  bool failed = false;
  std::unique_ptr<ParseError> failure;

  // Vocabulary: article key -> index, open addressing with linear probing (keys >= 16 > 0).
  std::vector<std::int64_t> tab_key;
  std::vector<std::int32_t> tab_idx;
  std::vector<std::int64_t> keys;  // index -> key
  bool fixed = false;

  // Per-line scratch.
  std::vector<std::int64_t> pool_keys;
  std::vector<std::int32_t> pool_idx;
  std::vector<std::uint32_t> stamp;  // per article index: line stamp (pool duplicate check)
  std::uint32_t cur_stamp = 0;
  // The pool text of the last valid line: consecutive lines mostly share the pool, and a memcmp is
  // much cheaper than tokenising it again. pool_idx and the stamps then still describe it.
  std::string prev_pool;
  bool prev_valid = false;

  static std::size_t hash(std::int64_t k, std::size_t mask) {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(k) * 0x9E3779B97F4A7C15ull) >> 20) & mask;
  }
  std::int32_t find(std::int64_t k) const {
    const std::size_t mask = tab_key.size() - 1;
    for (std::size_t h = hash(k, mask);; h = (h + 1) & mask) {
      if (tab_key[h] == k) return tab_idx[h];
      if (tab_key[h] == 0) return -1;
    }
  }
  void rehash(std::size_t cap) {
    tab_key.assign(cap, 0);
    tab_idx.assign(cap, -1);
    for (std::size_t i = 0; i < keys.size(); ++i) place(keys[i], static_cast<std::int32_t>(i));
  }
  void place(std::int64_t k, std::int32_t idx) {
    const std::size_t mask = tab_key.size() - 1;
    std::size_t h = hash(k, mask);
    while (tab_key[h] != 0) h = (h + 1) & mask;
    tab_key[h] = k;
    tab_idx[h] = idx;
  }
  std::int32_t insert(std::int64_t k) {
    if ((keys.size() + 1) * 2 > tab_key.size()) rehash(tab_key.size() * 2);
    const auto idx = static_cast<std::int32_t>(keys.size());
    keys.push_back(k);
    place(k, idx);
    stamp.push_back(0);
    return idx;
  }
};

R6BReader::R6BReader(std::vector<std::string> paths, R6BReaderOptions options)
    : paths_(std::move(paths)), opt_(std::move(options)), impl_(std::make_unique<Impl>()) {
  require(opt_.batch_size >= 1, "batch_size must be >= 1, got ", opt_.batch_size);
  require(opt_.buffer_bytes >= 4096, "buffer_bytes must be >= 4096, got ", opt_.buffer_bytes);
  require(opt_.max_line_bytes >= 64, "max_line_bytes must be >= 64, got ", opt_.max_line_bytes);
  for (const auto& p : paths_) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) throw std::invalid_argument(msg("paths: no such file '", p, "'"));
    if (!S_ISREG(st.st_mode)) throw std::invalid_argument(msg("paths: '", p, "' is not a regular file"));
    total_bytes_ += static_cast<std::uint64_t>(st.st_size);
  }
  Impl& m = *impl_;
  m.rehash(128);
  m.fixed = !opt_.articles.empty();
  for (std::size_t i = 0; i < opt_.articles.size(); ++i) {
    const std::string& a = opt_.articles[i];
    std::int64_t key = 0;
    require(parse_article_id(a.data(), a.data() + a.size(), &key), "articles[", i,
            "] must be an article id 'id-NNNNNN', got '", excerpt(a.data(), a.data() + a.size()), "'");
    require(m.find(key) < 0, "articles[", i, "] repeats '", a, "'");
    m.insert(key);
  }
  m.buf.resize(std::max(opt_.buffer_bytes, 2 * opt_.max_line_bytes) + 1);
}

R6BReader::~R6BReader() = default;

std::vector<std::string> R6BReader::article_names() const {
  std::vector<std::string> out;
  out.reserve(impl_->keys.size());
  for (auto k : impl_->keys) out.push_back(article_name(k));
  return out;
}

std::vector<std::int64_t> R6BReader::article_numbers() const {
  std::vector<std::int64_t> out;
  out.reserve(impl_->keys.size());
  for (auto k : impl_->keys) out.push_back(article_number(k));
  return out;
}

std::size_t R6BReader::n_articles() const { return impl_->keys.size(); }

std::int64_t R6BReader::article_index(const std::string& token) const {
  std::int64_t key = 0;
  if (!parse_article_id(token.data(), token.data() + token.size(), &key)) return -1;
  return impl_->find(key);
}

std::uint64_t R6BReader::bytes_read() const { return impl_->raw_done + (impl_->file ? impl_->file->raw_bytes() : 0); }

void R6BReader::report(long long line, const std::string& what) {
  const std::string& file = paths_[file_idx_];
  if (!opt_.skip_malformed) {
    impl_->failed = true;
    impl_->failure = std::make_unique<ParseError>(file, line, what);
    throw ParseError(file, line, what);
  }
  ++malformed_count_;
  if (malformed_.size() < opt_.max_reported) malformed_.push_back({file, line, what});
}

// Next complete line of the stream in [*begin, *end) (without '\n'); opens files in turn.
// Returns false at the end of the last file.
bool R6BReader::read_line(const char** begin, const char** end) {
  Impl& m = *impl_;
  bool skipping = false;  // inside an over-long line: discard up to its '\n'
  for (;;) {
    if (!m.file) {
      if (file_idx_ >= paths_.size()) return false;
      m.file = std::make_unique<detail::InputByteFile>(paths_[file_idx_], opt_.buffer_bytes);
      m.pos = m.end = 0;
      m.file_eof = false;
      m.line_no = 0;
    }
    char* base = m.buf.data();
    if (m.pos < m.end) {
      const void* nl = std::memchr(base + m.pos, '\n', m.end - m.pos);
      if (nl) {
        const std::size_t at = static_cast<const char*>(nl) - base;
        const std::size_t start = m.pos;
        m.pos = at + 1;
        ++m.line_no;
        ++lines_read_;
        if (skipping) {
          skipping = false;
          continue;
        }
        if (at - start > opt_.max_line_bytes) {
          report(m.line_no, msg("line longer than ", opt_.max_line_bytes, " bytes"));
          continue;
        }
        *begin = base + start;
        *end = base + at;
        return true;
      }
    }
    // No complete line in the buffer.
    if (skipping) {
      m.pos = m.end = 0;
    } else if (m.end - m.pos > opt_.max_line_bytes) {
      report(m.line_no + 1, msg("line longer than ", opt_.max_line_bytes, " bytes"));
      skipping = true;
      m.pos = m.end = 0;
    }
    if (!m.file_eof) {
      if (m.pos > 0) {
        std::memmove(base, base + m.pos, m.end - m.pos);
        m.end -= m.pos;
        m.pos = 0;
      }
      const std::size_t n = m.file->read(base + m.end, m.buf.size() - 1 - m.end);
      if (n > 0) {
        m.end += n;
        continue;
      }
      m.file_eof = true;
      if (const char* err = m.file->error()) {
        // The stream broke after line_no complete lines (every byte before the break has been
        // delivered, whatever the buffer size): the line it broke in is line_no + 1, one line.
        const std::string what = err;
        const long long ln = ++m.line_no;
        ++lines_read_;
        m.pos = m.end = 0;  // a partial line of a broken stream is never an event
        if (skipping) {     // that line was already counted as over-long: say why it ended, once
          skipping = false;
          if (!malformed_.empty() && malformed_.back().line == ln && malformed_.back().file == paths_[file_idx_])
            malformed_.back().what += "; then " + what;
          continue;
        }
        report(ln, what);  // throws unless skip_malformed
        continue;
      }
    }
    // End of this file: a last line without '\n' is still a line.
    if (m.pos < m.end && !skipping) {
      const std::size_t start = m.pos;
      const std::size_t stop = m.end;
      m.pos = m.end;
      ++m.line_no;
      ++lines_read_;
      if (stop - start > opt_.max_line_bytes) {
        report(m.line_no, msg("line longer than ", opt_.max_line_bytes, " bytes"));
        continue;
      }
      *begin = base + start;
      *end = base + stop;
      return true;
    }
    if (skipping) {
      ++m.line_no;
      ++lines_read_;
      skipping = false;
    }
    m.raw_done += m.file->raw_bytes();
    m.file.reset();
    ++file_idx_;
  }
}

// Parses one line into `batch`; on a malformed line calls report() and appends nothing.
void R6BReader::parse_line(const char* p, const char* e, R6BBatch& batch) {
  Impl& m = *impl_;
  const long long ln = m.line_no;
  auto next_token = [&](const char** tb, const char** te) {
    while (p < e && is_ws(*p)) ++p;
    if (p == e) return false;
    *tb = p;
    while (p < e && !is_ws(*p)) ++p;
    *te = p;
    return true;
  };
  const char *tb = nullptr, *te = nullptr;
  // t: timestamp
  if (!next_token(&tb, &te)) return report(ln, "empty line (expected: timestamp article click |user features |pool)");
  std::int64_t ts = 0;
  if (!parse_uint(tb, te, 18, &ts))
    return report(ln, msg("timestamp '", excerpt(tb, te), "' is not a non-negative integer"));
  // a_t: displayed article
  if (!next_token(&tb, &te)) return report(ln, "wrong field count: line ends after the timestamp");
  std::int64_t shown = 0;
  if (!parse_article_id(tb, te, &shown))
    return report(ln, msg("displayed article '", excerpt(tb, te), "' is not an article id id-NNNNNN"));
  // r_t: click
  if (!next_token(&tb, &te)) return report(ln, "wrong field count: line ends after the displayed article");
  if (te - tb != 1 || (*tb != '0' && *tb != '1')) return report(ln, msg("click '", excerpt(tb, te), "' is not 0 or 1"));
  const std::uint8_t click = static_cast<std::uint8_t>(*tb - '0');
  if (!next_token(&tb, &te)) return report(ln, "wrong field count: line ends after the click (expected '|user')");
  if (te - tb != 5 || std::memcmp(tb, "|user", 5) != 0)
    return report(ln, msg("expected '|user' as the fourth field, got '", excerpt(tb, te), "'"));
  // c_t: active features, as a bit mask over ids 1..136
  std::uint64_t mask[3] = {0, 0, 0};
  bool more = next_token(&tb, &te);
  while (more && *tb != '|') {
    std::int64_t k = 0;
    if (!parse_uint(tb, te, 4, &k)) return report(ln, msg("feature id '", excerpt(tb, te), "' is not an integer"));
    if (k < 1 || k > kR6BFeatureCount) return report(ln, msg("feature id ", k, " outside 1..", kR6BFeatureCount));
    const std::uint64_t bit = std::uint64_t(1) << (k & 63);
    if (mask[k >> 6] & bit) return report(ln, msg("feature id ", k, " repeated"));
    mask[k >> 6] |= bit;
    more = next_token(&tb, &te);
  }
  // A(t): the pool
  std::int32_t shown_idx = -1;
  if (!more) return report(ln, "wrong field count: no pool (|id-NNNNNN) after the features");
  const char* pool_b = tb;
  const char* pool_e = e;
  while (pool_e > pool_b && is_ws(pool_e[-1])) --pool_e;
  const std::size_t pool_len = static_cast<std::size_t>(pool_e - pool_b);
  if (m.prev_valid && pool_len == m.prev_pool.size() && std::memcmp(pool_b, m.prev_pool.data(), pool_len) == 0) {
    shown_idx = m.find(shown);  // same pool as the previous valid line: A(t) = A(t-1)
    if (shown_idx < 0 || m.stamp[shown_idx] != m.cur_stamp)
      return report(ln, msg("displayed article ", article_name(shown), " is not in its pool"));
  } else {
    m.prev_valid = false;
    m.pool_keys.clear();
    bool shown_in_pool = false;
    while (more) {
      std::int64_t key = 0;
      if (*tb != '|' || !parse_article_id(tb + 1, te, &key))
        return report(ln, msg("unknown token '", excerpt(tb, te), "' (expected a pool entry |id-NNNNNN)"));
      shown_in_pool |= key == shown;
      m.pool_keys.push_back(key);
      more = next_token(&tb, &te);
    }
    if (!shown_in_pool) return report(ln, msg("displayed article ", article_name(shown), " is not in its pool"));
    // Map to indices; duplicates and (with a fixed vocabulary) unknown articles are malformed.
    if (++m.cur_stamp == 0) {
      std::fill(m.stamp.begin(), m.stamp.end(), 0u);
      m.cur_stamp = 1;
    }
    m.pool_idx.clear();
    std::size_t n_new = 0;
    for (std::size_t i = 0; i < m.pool_keys.size(); ++i) {
      const std::int32_t idx = m.find(m.pool_keys[i]);
      if (idx >= 0) {
        if (m.stamp[idx] == m.cur_stamp)
          return report(ln, msg("pool entry |", article_name(m.pool_keys[i]), " repeated"));
        m.stamp[idx] = m.cur_stamp;
      } else {
        for (std::size_t j = 0; j < i; ++j)
          if (m.pool_keys[j] == m.pool_keys[i])
            return report(ln, msg("pool entry |", article_name(m.pool_keys[i]), " repeated"));
        if (m.fixed && !opt_.extend_articles)
          return report(ln, msg("article ", article_name(m.pool_keys[i]), " is not in the fixed vocabulary"));
        ++n_new;
      }
      m.pool_idx.push_back(idx);
    }
    // The line is valid: new articles get indices by first appearance (displayed first, then pool).
    if (n_new) {
      if (m.find(shown) < 0) m.stamp[m.insert(shown)] = m.cur_stamp;
      for (std::size_t i = 0; i < m.pool_keys.size(); ++i)
        if (m.pool_idx[i] < 0) {
          const std::int32_t idx = m.find(m.pool_keys[i]);
          m.pool_idx[i] = idx >= 0 ? idx : m.insert(m.pool_keys[i]);
          m.stamp[m.pool_idx[i]] = m.cur_stamp;
        }
    }
    shown_idx = m.find(shown);
    m.prev_pool.assign(pool_b, pool_len);
    m.prev_valid = true;
  }
  batch.timestamp.push_back(ts);
  batch.displayed.push_back(shown_idx);
  batch.click.push_back(click);
  for (int w = 0; w < 3; ++w)
    for (std::uint64_t bits = mask[w]; bits; bits &= bits - 1)
      batch.feature_indices.push_back(w * 64 + __builtin_ctzll(bits) - 1);  // id k -> column k-1
  batch.feature_indptr.push_back(static_cast<std::int32_t>(batch.feature_indices.size()));
  batch.pool_indices.insert(batch.pool_indices.end(), m.pool_idx.begin(), m.pool_idx.end());
  batch.pool_indptr.push_back(static_cast<std::int64_t>(batch.pool_indices.size()));
  batch.line.push_back(ln);
  batch.file_index.push_back(static_cast<std::int32_t>(file_idx_));
}

bool R6BReader::next(R6BBatch& batch) {
  batch.clear();
  if (impl_->failed) throw ParseError(*impl_->failure);
  const std::size_t want = opt_.batch_size;
  batch.timestamp.reserve(std::min<std::size_t>(want, 1 << 20));
  const char *b = nullptr, *e = nullptr;
  // After kProbe events, the bytes they took (compressed for gzip; up to one read buffer of error)
  // estimate the events left in the files: the batch is reserved for them, with a margin.
  constexpr std::size_t kProbe = std::size_t(1) << 17;
  const std::uint64_t start = bytes_read();
  bool sized = want <= kProbe;
  while (batch.size() < want && read_line(&b, &e)) {
    const std::size_t before = batch.size();
    parse_line(b, e, batch);
    events_read_ += batch.size() - before;
    if (!sized && batch.size() == kProbe) {
      sized = true;
      const std::uint64_t now = bytes_read(), used = now - start, left = total_bytes_ > now ? total_bytes_ - now : 0;
      if (used > 0) {
        const double more = 1.12 * static_cast<double>(left) * static_cast<double>(kProbe) / static_cast<double>(used);
        reserve_events(batch, kProbe + static_cast<std::size_t>(std::min(more, static_cast<double>(want - kProbe))));
      }
    }
  }
  return batch.size() > 0;
}

}  // namespace lga

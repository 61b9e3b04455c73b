// Streaming reader of the Yahoo! Webscope R6B click log ("ydata-fp-td-clicks-v2_0", paper Sec. IV).
//
// One visit per line, fields separated by runs of white space (space, tab, CR, VT, FF):
//   1317513291 id-560620 0 |user 1 9 11 13 ... |id-552077 |id-555224 ... |id-565822
// timestamp t, displayed article a_t, click r_t in {0,1}, "|user" and the active feature ids
// (1..136, any order) of the context c_t, then the pool A(t) as "|id-NNNNNN" tokens.
//
// Files are plain text or gzip (detected by the magic bytes, concatenated members allowed) and are
// streamed with large buffered reads: a file is never loaded at once. Feature id k becomes column
// k-1 (136 columns, the same in every file and shard). Article ids become indices by first
// appearance, or through a fixed vocabulary passed in (so that shards agree).
//
// Malformed lines (wrong field count, missing "|user", non-numeric ids, unknown tokens, feature ids
// outside 1..136, duplicated features or pool entries, click not 0/1, a displayed article not in
// its pool, an article outside a fixed vocabulary, over-long lines, a truncated or corrupt gzip
// stream) throw lga::ParseError(file, line, what). With skip_malformed they are skipped instead,
// counted, and the first max_reported of them are kept with file, line and reason.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lga/exclusive_use.hpp"
#include "lga/recommend/r6b_batch.hpp"

namespace lga {

struct R6BReaderOptions {
  std::size_t batch_size = 65536;                     // events per batch (>= 1)
  bool skip_malformed = false;                        // skip and count malformed lines instead of throwing
  std::size_t max_reported = 10;                      // malformed lines kept with their reason
  std::vector<std::string> articles;                  // fixed article vocabulary ("id-NNNNNN"), empty: none
  bool extend_articles = false;                       // with a vocabulary: append unseen articles (else error)
  std::size_t buffer_bytes = std::size_t(1) << 22;    // read buffer (decompressed text)
  std::size_t max_line_bytes = std::size_t(1) << 20;  // longer lines are malformed
};

struct R6BMalformedLine {
  std::string file;
  long long line = 0;
  std::string what;
};

class R6BReader {
 public:
  // Checks the options and that every path exists (std::invalid_argument / std::runtime_error
  // naming the argument or the path). Files are opened one at a time as the stream reaches them.
  explicit R6BReader(std::vector<std::string> paths, R6BReaderOptions options = {});
  ~R6BReader();
  R6BReader(const R6BReader&) = delete;
  R6BReader& operator=(const R6BReader&) = delete;

  // Clears `batch` and fills it with up to batch_size events. Returns false (and an empty batch)
  // once every file is exhausted. After a ParseError the reader is failed: next() throws again.
  bool next(R6BBatch& batch);

  // The article vocabulary: index -> token ("id-552077") and -> number (552077).
  std::vector<std::string> article_names() const;
  std::vector<std::int64_t> article_numbers() const;
  std::size_t n_articles() const;
  // Index of an article token, or -1 if it is not (yet) in the vocabulary.
  std::int64_t article_index(const std::string& token) const;

  const std::vector<std::string>& paths() const { return paths_; }
  const R6BReaderOptions& options() const { return opt_; }
  std::uint64_t bytes_read() const;                           // bytes consumed from disk so far (compressed for gzip)
  std::uint64_t total_bytes() const { return total_bytes_; }  // sum of the file sizes
  std::uint64_t lines_read() const { return lines_read_; }    // lines seen, malformed included
  std::uint64_t events_read() const { return events_read_; }  // events returned
  std::uint64_t malformed_count() const { return malformed_count_; }
  const std::vector<R6BMalformedLine>& malformed_lines() const { return malformed_; }
  // Index into paths() of the file being read (paths().size() at the end).
  std::size_t current_file() const { return file_idx_; }

  // Busy flag of the one-caller-at-a-time contract of the bindings (lga/exclusive_use.hpp).
  const ExclusiveUse& exclusive_use() const noexcept { return in_use_; }

 private:
  ExclusiveUse in_use_;
  struct Impl;
  std::vector<std::string> paths_;
  R6BReaderOptions opt_;
  std::uint64_t total_bytes_ = 0;
  std::uint64_t lines_read_ = 0, events_read_ = 0, malformed_count_ = 0;
  std::vector<R6BMalformedLine> malformed_;
  std::size_t file_idx_ = 0;
  std::unique_ptr<Impl> impl_;

  bool read_line(const char** begin, const char** end);
  void parse_line(const char* begin, const char* end, R6BBatch& batch);
  void report(long long line, const std::string& what);  // throws unless skip_malformed
};

}  // namespace lga

// Writer of the Yahoo! R6B click-log format (paper Sec. IV), plain or gzip: the simulator's output
// stage and the inverse of R6BReader. One line per event:
//   <t> <id of a_t> <r_t> |user <feature ids of c_t> |<id> ... (the pool A(t), in the given order)
// Feature column j is written as id j+1; article index i as article_names[i].
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "lga/recommend/r6b_batch.hpp"

namespace lga {

class R6BWriter {
 public:
  // gzip_level 0 writes plain text, 1..9 gzip. article_names are "id-NNNNNN" tokens (validated).
  R6BWriter(const std::string& path, std::vector<std::string> article_names, int gzip_level = 0, bool append = false);
  ~R6BWriter();
  R6BWriter(const R6BWriter&) = delete;
  R6BWriter& operator=(const R6BWriter&) = delete;

  // Appends the events of `ev`. Validates everything first (std::invalid_argument naming the array
  // and the offending entry), so that nothing is written from an invalid view: indptr starts at 0,
  // is non-decreasing and ends at the nnz; feature columns in 0..135; article indices in range;
  // clicks 0/1; timestamps >= 0; the displayed article in its pool; every pool non-empty.
  void write(const R6BEventsView& ev);
  void close();  // flushes and closes; further writes throw
  std::uint64_t events_written() const { return events_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t events_ = 0;
};

}  // namespace lga

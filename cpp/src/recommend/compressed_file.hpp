// Private to lga_core: byte streams over plain or gzip files with zlib (no iostreams).
//   InputByteFile  reads a file, inflating it when it starts with the gzip magic (1f 8b);
//                  concatenated gzip members are read one after the other.
//   OutputByteFile writes a file, deflating it as gzip when level > 0.
#pragma once

#include <zlib.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace lga::detail {

class InputByteFile {
 public:
  // Throws std::runtime_error naming the path if the file cannot be opened.
  InputByteFile(const std::string& path, std::size_t chunk_bytes);
  ~InputByteFile();
  InputByteFile(const InputByteFile&) = delete;
  InputByteFile& operator=(const InputByteFile&) = delete;

  // Reads up to cap bytes of (decompressed) text into dst; returns the count, 0 at the end.
  // At the end, error() tells whether the stream ended cleanly (nullptr) or not.
  std::size_t read(char* dst, std::size_t cap);
  const char* error() const { return error_.empty() ? nullptr : error_.c_str(); }
  bool gzip() const { return gz_; }
  std::uint64_t raw_bytes() const { return raw_bytes_; }  // bytes consumed from disk

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  bool gz_ = false;
  bool zinit_ = false;
  bool in_eof_ = false;
  bool in_member_ = false;   // inside a gzip member that has not ended yet
  bool need_reset_ = false;  // a member ended; reset inflate before the next one
  z_stream zs_{};
  std::vector<unsigned char> in_;
  std::size_t plain_pos_ = 0, plain_end_ = 0;  // plain bytes already in in_ (file start)
  std::uint64_t raw_bytes_ = 0;
  std::string error_;
  std::size_t refill();
};

class OutputByteFile {
 public:
  // level 0: plain text; 1..9: gzip with that deflate level. Throws std::runtime_error on failure.
  OutputByteFile(const std::string& path, int level, bool append);
  ~OutputByteFile();  // closes without throwing
  OutputByteFile(const OutputByteFile&) = delete;
  OutputByteFile& operator=(const OutputByteFile&) = delete;
  void write(const char* data, std::size_t n);
  void close();                                           // flushes; throws std::runtime_error on an I/O error
  std::uint64_t bytes_written() const { return bytes_; }  // bytes on disk

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  int level_ = 0;
  bool zinit_ = false;
  z_stream zs_{};
  std::vector<unsigned char> out_;
  std::uint64_t bytes_ = 0;
  void put(const unsigned char* p, std::size_t n);
  void deflate_all(int flush);
};

}  // namespace lga::detail

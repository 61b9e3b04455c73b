#include "compressed_file.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace lga::detail {

namespace {
std::string errno_text() { return std::strerror(errno); }
}  // namespace

InputByteFile::InputByteFile(const std::string& path, std::size_t chunk_bytes)
    : path_(path), in_(chunk_bytes < 4096 ? 4096 : chunk_bytes) {
  f_ = std::fopen(path.c_str(), "rb");
  if (!f_) throw std::runtime_error("cannot open '" + path + "': " + errno_text());
  std::setvbuf(f_, nullptr, _IONBF, 0);  // we buffer ourselves, in large chunks
  const std::size_t n = refill();
  if (n >= 2 && in_[0] == 0x1f && in_[1] == 0x8b) {
    gz_ = true;
    zs_.next_in = in_.data();
    zs_.avail_in = static_cast<uInt>(n);
    if (inflateInit2(&zs_, 15 + 16) != Z_OK) {
      std::fclose(f_);
      f_ = nullptr;
      throw std::runtime_error("cannot initialise zlib for '" + path + "'");
    }
    zinit_ = true;
    in_member_ = true;
  } else {
    plain_pos_ = 0;
    plain_end_ = n;
  }
}

InputByteFile::~InputByteFile() {
  if (zinit_) inflateEnd(&zs_);
  if (f_) std::fclose(f_);
}

std::size_t InputByteFile::refill() {
  if (in_eof_) return 0;
  const std::size_t n = std::fread(in_.data(), 1, in_.size(), f_);
  raw_bytes_ += n;
  if (n < in_.size()) {
    if (std::ferror(f_)) error_ = "read error: " + errno_text();
    in_eof_ = true;
  }
  return n;
}

std::size_t InputByteFile::read(char* dst, std::size_t cap) {
  if (cap == 0 || !error_.empty()) return 0;
  if (!gz_) {
    if (plain_pos_ < plain_end_) {
      std::size_t n = plain_end_ - plain_pos_;
      if (n > cap) n = cap;
      std::memcpy(dst, in_.data() + plain_pos_, n);
      plain_pos_ += n;
      return n;
    }
    if (in_eof_) return 0;
    const std::size_t n = std::fread(dst, 1, cap, f_);
    raw_bytes_ += n;
    if (n < cap) {
      if (std::ferror(f_)) error_ = "read error: " + errno_text();
      in_eof_ = true;
    }
    return n;
  }
  // gzip: inflate until some output is produced or the compressed input ends. When the stream breaks
  // (corrupt data, a bad trailer, a damaged next member) the text inflated before the break is still
  // returned, and error() is set for the next call: what a reader sees does not depend on cap.
  zs_.next_out = reinterpret_cast<Bytef*>(dst);
  zs_.avail_out = static_cast<uInt>(cap > (1u << 30) ? (1u << 30) : cap);
  const uInt out0 = zs_.avail_out;
  for (;;) {
    if (zs_.avail_in == 0) {
      const std::size_t n = refill();
      if (!error_.empty()) return out0 - zs_.avail_out;
      zs_.next_in = in_.data();
      zs_.avail_in = static_cast<uInt>(n);
      if (n == 0) {
        // No more input, but inflate may still hold decoded output (a pending match, whole symbols in
        // its bit buffer) that did not fit into an earlier, smaller dst: drain it before deciding.
        if (in_member_ && !need_reset_ && zs_.avail_out > 0) {
          const uInt before = zs_.avail_out;
          const int ret = inflate(&zs_, Z_NO_FLUSH);
          if (ret == Z_STREAM_END) {
            in_member_ = false;
            need_reset_ = true;
          } else if (ret != Z_OK && ret != Z_BUF_ERROR) {
            error_ =
                std::string("corrupt gzip stream (") + (zs_.msg ? zs_.msg : "zlib error " + std::to_string(ret)) + ")";
          } else if (zs_.avail_out == before) {
            error_ = "truncated gzip stream (unexpected end of file)";
          }
          return out0 - zs_.avail_out;
        }
        if (in_member_ && !need_reset_) error_ = "truncated gzip stream (unexpected end of file)";
        return out0 - zs_.avail_out;
      }
    }
    if (need_reset_) {  // another member follows the one that ended
      if (inflateReset(&zs_) != Z_OK) {
        error_ = "corrupt gzip stream (cannot reset inflate)";
        return out0 - zs_.avail_out;
      }
      need_reset_ = false;
      in_member_ = true;
    }
    const uInt in_before = zs_.avail_in, out_before = zs_.avail_out;
    const int ret = inflate(&zs_, Z_NO_FLUSH);
    if (ret == Z_STREAM_END) {
      in_member_ = false;
      need_reset_ = true;
    } else if (ret == Z_OK || ret == Z_BUF_ERROR) {
      if (ret == Z_BUF_ERROR && zs_.avail_in > 0 && zs_.avail_out > 0 && in_before == zs_.avail_in &&
          out_before == zs_.avail_out) {
        error_ = "corrupt gzip stream (inflate made no progress)";
        return out0 - zs_.avail_out;
      }
    } else {
      error_ = std::string("corrupt gzip stream (") + (zs_.msg ? zs_.msg : "zlib error " + std::to_string(ret)) + ")";
      return out0 - zs_.avail_out;
    }
    const uInt produced = out0 - zs_.avail_out;
    if (produced > 0 && (zs_.avail_out == 0 || ret == Z_STREAM_END || zs_.avail_in == 0)) return produced;
  }
}

OutputByteFile::OutputByteFile(const std::string& path, int level, bool append) : path_(path), level_(level) {
  if (level < 0 || level > 9) throw std::invalid_argument("gzip level must be in 0..9, got " + std::to_string(level));
  f_ = std::fopen(path.c_str(), append ? "ab" : "wb");
  if (!f_) throw std::runtime_error("cannot open '" + path + "' for writing: " + errno_text());
  if (level_ > 0) {
    out_.resize(std::size_t(1) << 20);
    if (deflateInit2(&zs_, level_, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
      std::fclose(f_);
      f_ = nullptr;
      throw std::runtime_error("cannot initialise zlib for '" + path + "'");
    }
    zinit_ = true;
  }
}

OutputByteFile::~OutputByteFile() {
  try {
    close();
  } catch (...) {
  }
  if (zinit_) deflateEnd(&zs_);
}

void OutputByteFile::put(const unsigned char* p, std::size_t n) {
  if (n && std::fwrite(p, 1, n, f_) != n) throw std::runtime_error("cannot write to '" + path_ + "': " + errno_text());
  bytes_ += n;
}

void OutputByteFile::deflate_all(int flush) {
  for (;;) {
    zs_.next_out = out_.data();
    zs_.avail_out = static_cast<uInt>(out_.size());
    const int ret = deflate(&zs_, flush);
    if (ret == Z_STREAM_ERROR) throw std::runtime_error("zlib deflate failed for '" + path_ + "'");
    put(out_.data(), out_.size() - zs_.avail_out);
    if (flush == Z_FINISH ? ret == Z_STREAM_END : (zs_.avail_out != 0 && zs_.avail_in == 0)) break;
  }
}

void OutputByteFile::write(const char* data, std::size_t n) {
  if (!f_) throw std::runtime_error("'" + path_ + "' is already closed");
  if (level_ == 0) {
    put(reinterpret_cast<const unsigned char*>(data), n);
    return;
  }
  while (n > 0) {
    const std::size_t chunk = n > (1u << 30) ? (1u << 30) : n;
    zs_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data));
    zs_.avail_in = static_cast<uInt>(chunk);
    deflate_all(Z_NO_FLUSH);
    data += chunk;
    n -= chunk;
  }
}

void OutputByteFile::close() {
  if (!f_) return;
  std::FILE* f = f_;
  if (level_ > 0) {
    zs_.next_in = nullptr;
    zs_.avail_in = 0;
    try {
      deflate_all(Z_FINISH);
    } catch (...) {
      f_ = nullptr;
      std::fclose(f);
      throw;
    }
  }
  f_ = nullptr;
  if (std::fclose(f) != 0) throw std::runtime_error("cannot close '" + path_ + "': " + errno_text());
}

}  // namespace lga::detail

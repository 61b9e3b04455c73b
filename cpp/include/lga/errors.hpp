// Error conventions of the core (see CONTRIBUTING.md):
//   std::invalid_argument  bad shapes, values, parameters      -> Python ValueError
//   std::out_of_range      bad indices                         -> Python IndexError
//   std::runtime_error     numerical breakdown, I/O            -> Python RuntimeError
//   lga::NotFittedError    a model used before it was fitted   -> lga_cpp.NotFittedError
//   lga::ParseError        malformed input file (file + line)  -> lga_cpp.ParseError
// Every message names the argument and the offending value (or the file and line).
#pragma once

#include <Eigen/Core>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lga {

class NotFittedError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string& file, long long line, const std::string& what)
      : std::runtime_error(file + ":" + std::to_string(line) + ": " + what), file_(file), line_(line) {}
  const std::string& file() const noexcept { return file_; }
  long long line() const noexcept { return line_; }

 private:
  std::string file_;
  long long line_;
};

namespace detail {
inline void append(std::ostringstream&) {}
template <class T, class... Rest>
void append(std::ostringstream& os, const T& v, const Rest&... rest) {
  os << v;
  append(os, rest...);
}
}  // namespace detail

// Concatenate the arguments into one message.
template <class... Args>
std::string msg(const Args&... args) {
  std::ostringstream os;
  detail::append(os, args...);
  return os.str();
}

// Throw std::invalid_argument(msg(args...)) unless cond holds.
template <class... Args>
void require(bool cond, const Args&... args) {
  if (!cond) throw std::invalid_argument(msg(args...));
}

// Throw std::invalid_argument naming `name` if any entry of x is NaN or infinite.
template <class Derived>
void require_finite(const Eigen::DenseBase<Derived>& x, const std::string& name) {
  if (!x.derived().allFinite()) {
    for (Eigen::Index j = 0; j < x.cols(); ++j)
      for (Eigen::Index i = 0; i < x.rows(); ++i) {
        const double v = static_cast<double>(x(i, j));
        if (!std::isfinite(v))
          throw std::invalid_argument(msg(name, " contains a non-finite value (", v, ") at [", i, ", ", j, "]"));
      }
  }
}

inline void require_finite(double v, const std::string& name) {
  if (!std::isfinite(v)) throw std::invalid_argument(msg(name, " must be finite, got ", v));
}

}  // namespace lga

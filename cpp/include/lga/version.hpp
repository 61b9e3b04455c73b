#pragma once
#include <string>
namespace lga {
// Version of the core library ("MAJOR.MINOR.PATCH"), the same as the Python package's.
std::string version();
}  // namespace lga

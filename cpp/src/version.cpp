#include "lga/version.hpp"
namespace lga {
std::string version() { return LGA_VERSION; }
}  // namespace lga

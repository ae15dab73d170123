#include "se3ba/io/errors.h"

#include <cerrno>
#include <cstring>

namespace se3ba {

std::string errno_text() { return std::strerror(errno); }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace se3ba

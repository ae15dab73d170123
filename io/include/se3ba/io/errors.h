// The errors of reading and writing files: every reader and writer of se3ba::io throws these
// (both are InputError, so an app maps them to its exit status in one place).
#pragma once

#include <string>

#include "se3ba/core/errors.h"

namespace se3ba {

// A malformed or invalid file: the message names the file, the line or record, and what was
// expected.
class FileFormatError : public InputError {
 public:
  using InputError::InputError;
};

// The file cannot be opened, read or written: the message names it and the system's reason.
class FileIoError : public InputError {
 public:
  using InputError::InputError;
};

// strerror(errno), for FileIoError messages.
std::string errno_text();

// True if `s` ends with `suffix`.
bool ends_with(const std::string& s, const std::string& suffix);

}  // namespace se3ba

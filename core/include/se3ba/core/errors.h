// Typed exceptions for untrusted input (files, flags, user-supplied poses).
// Hot inner functions assert instead; the checked entry points throw these.
#pragma once

#include <stdexcept>
#include <string>

namespace se3ba {

// Base of every error se3ba reports about its input.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A value that cannot be used: NaN/Inf, a zero quaternion, a non-rotation matrix, ...
class InvalidValueError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace se3ba

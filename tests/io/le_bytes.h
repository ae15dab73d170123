// Little-endian bytes built field by field, for checking binary layouts in the io tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>

namespace se3ba::testing {

class Bytes {
 public:
  template <typename T>
  Bytes& le(T v) {
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      s_.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
    }
    return *this;
  }
  Bytes& u64(std::uint64_t v) { return le(v); }
  Bytes& u32(std::uint32_t v) { return le(v); }
  Bytes& i32(std::int32_t v) { return le(static_cast<std::uint32_t>(v)); }
  Bytes& u8(std::uint8_t v) { return le(v); }
  Bytes& f64(double v) {
    std::uint64_t u;
    std::memcpy(&u, &v, 8);
    return le(u);
  }
  Bytes& str0(const std::string& s) {
    s_ += s;
    s_.push_back('\0');
    return *this;
  }
  const std::string& str() const { return s_; }

 private:
  std::string s_;
};

}  // namespace se3ba::testing

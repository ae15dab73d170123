// libFuzzer target: read_bal on arbitrary bytes (the plain-text path, and the bz2 path when the
// bytes happen to start with "BZh"). Only FileFormatError may come out; an accepted scene must
// validate and round-trip bit for bit (fuzz_common.h).
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = se3ba::fuzz::scratch_path("input.txt");
  se3ba::fuzz::write_bytes(path, data, size);
  se3ba::fuzz::read_and_check(path);
  std::remove(path.c_str());
  return 0;
}

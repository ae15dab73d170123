// libFuzzer target: the bzip2 path of read_bal. data[0] picks what is written to the file:
//   mode 0: bzip2(rest)                      — the parser behind a valid compressed stream;
//   mode 1: bzip2(rest) cut at data[1]/256    — a truncated stream;
//   mode 2: bzip2(rest) with one byte flipped — a corrupt stream (position from data[1..2]);
//   mode 3: rest as is                        — mutations of real .bz2 seeds.
// Only FileFormatError may come out (fuzz_common.h).
#include <bzlib.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "fuzz_common.h"

namespace {

std::vector<char> compress(const std::uint8_t* data, std::size_t size) {
  // bzip2's worst case is 1% + 600 bytes larger than its input.
  std::vector<char> out(size + size / 100 + 601);
  unsigned int out_size = static_cast<unsigned int>(out.size());
  const int rc = BZ2_bzBuffToBuffCompress(
      out.data(), &out_size, const_cast<char*>(reinterpret_cast<const char*>(data)),
      static_cast<unsigned int>(size), /*blockSize100k=*/1, /*verbosity=*/0, /*workFactor=*/0);
  if (rc != BZ_OK) se3ba::fuzz::finding("BZ2_bzBuffToBuffCompress failed: " + std::to_string(rc));
  out.resize(out_size);
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const int mode = data[0] % 4;
  const unsigned cut = data[1];
  const unsigned where = static_cast<unsigned>(data[1]) << 8 | data[2];
  const std::uint8_t* rest = data + 3;
  const std::size_t rest_size = size - 3;
  std::vector<char> bytes;
  if (mode == 3) {
    bytes.assign(reinterpret_cast<const char*>(rest),
                 reinterpret_cast<const char*>(rest) + rest_size);
  } else {
    bytes = compress(rest, rest_size);
    if (mode == 1) bytes.resize(bytes.size() * cut / 256);
    if (mode == 2 && !bytes.empty())
      bytes[where % bytes.size()] ^= static_cast<char>(1 + data[2] % 255);
  }
  const std::string path = se3ba::fuzz::scratch_path("input.txt.bz2");
  se3ba::fuzz::write_bytes(path, bytes.data(), bytes.size());
  se3ba::fuzz::read_and_check(path);
  std::remove(path.c_str());
  return 0;
}
